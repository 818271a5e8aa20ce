"""Erratum 12 on the surface: power first with a along +-h1 and s along +-hR1, generic cones.

Independent truths: the torus of attitudes built with scipy (turns about a and about s) and
sampled, and brute_force.relaxed_truth (the surface built from the geometry and sampled)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from analytic import surface
from conftest import prv_scipy, random_units

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "scenarios" / "errata"))
import surface_generic_cones  # noqa: E402


def _torus(a, s, R0, alpha, beta):
    """PRV(a, alpha) R0 PRV(s, beta) by scipy, for arrays of angles."""
    A = prv_scipy(np.broadcast_to(a, (*np.shape(alpha), 3)), alpha)
    B = prv_scipy(np.broadcast_to(s, (*np.shape(beta), 3)), beta)
    return A @ R0 @ B


def _problem(rng, n):
    a, s = random_units(rng, 2)
    R0, BN = Rotation.random(2, random_state=rng).as_matrix()
    u, v = random_units(rng, n), random_units(rng, n)
    theta, keep_in = rng.uniform(0.2, 2.9, n), rng.random(n) < 0.5
    lo, hi = np.where(keep_in, np.cos(theta), -2.0), np.where(keep_in, 2.0, np.cos(theta))
    return a, s, R0, BN, u, v, lo, hi


def test_the_forms_are_the_cosines_and_the_trace_on_the_torus(rng) -> None:
    a, s, R0, BN, u, v, _, _ = _problem(rng, 3)
    F = surface.forms(R0, BN, a, s, u, v)
    alpha, beta = rng.uniform(-np.pi, np.pi, (2, 50))
    R = _torus(a, s, R0, alpha, beta)
    w = lambda t: np.stack([np.ones_like(t), np.cos(t), np.sin(t)], -1)  # noqa: E731
    got = np.einsum("mi,kij,mj->mk", w(alpha), F, w(beta))
    want = np.concatenate([np.einsum("kp,mpq,kq->mk", u, R, v),
                           np.trace(R @ BN.T, axis1=1, axis2=2)[:, None]], 1)
    np.testing.assert_allclose(got, want, atol=1e-14)
    np.testing.assert_allclose(np.einsum("p,mpq,q->m", a, R, s), a @ R0 @ s, atol=1e-15)


@pytest.mark.parametrize("seed", range(6))
def test_the_surface_optimum_is_no_worse_than_a_sampled_torus(seed: int) -> None:
    # one or two cones in random order: no level worse than the best of a 361 x 361 grid of
    # scipy attitudes, and where every level ties the grid's, no farther from BN
    rng = np.random.default_rng(seed)
    n = 1 + seed % 2
    a, s, R0, BN, u, v, lo, hi = _problem(rng, n)
    alpha, beta = surface.surface_optimum(surface.forms(R0, BN, a, s, u, v), lo, hi, 1e-12)
    g = np.linspace(-np.pi, np.pi, 361)
    R = _torus(a, s, R0, *(x.ravel() for x in np.meshgrid(g, g)))
    R = np.concatenate([R, _torus(a, s, R0, np.array([alpha]), np.array([beta]))])
    c = np.einsum("kp,mpq,kq->mk", u, R, v)
    viol = np.maximum(np.maximum(lo - c, c - hi), 0.0)
    keep = np.ones(len(R), bool)
    for j in range(n):  # the lexicographic order on the grid, the optimum's row last
        best = viol[keep, j].min()
        assert viol[-1, j] <= best + 1e-12
        keep &= viol[:, j] <= best + 1e-12
    trace = np.trace(R @ BN.T, axis1=1, axis2=2)
    assert keep[-1] and trace[-1] >= trace[keep].max() - 1e-12


def test_generic_cones_after_two_parallel_pairs_are_solved_on_the_surface() -> None:
    # The erratum's scenario (a = h1, s = hR1) with random cones neither about +-hR1 nor of
    # body axis +-h1, exactly, at +-1 and +-4 ulp of a and s and in two random frames (every
    # third of those scenarios, surface_generic_cones.cases): power held, the
    # alignment error 90 deg, the cone no worse than the best of a 361 x 361 grid of the
    # surface (brute_force.relaxed_truth) and, where both hold it, no farther from BN. Before,
    # 10 of these 28 failed in both paths (the cone worse by up to 0.27, or 0.50 rad farther).
    for s in surface_generic_cones.cases(12, 1, variants_too=True)[::3]:
        for row in surface_generic_cones.compare(s).values():  # both paths
            assert row["power"] <= 1e-12 and abs(row["alignment"] - np.pi / 2) <= 1e-9, s.name
            assert row["cone_excess"] <= 1e-12, s.name
            assert row["slew_excess"] <= 1e-9, s.name


def test_the_surface_is_solved_only_when_both_pairs_are_parallel(rng) -> None:
    a, s, R0, BN, u, v, lo, hi = _problem(rng, 1)
    h1 = np.cross(a, random_units(rng, 1)[0])
    u_B, v_N = np.stack([a, h1 / np.linalg.norm(h1), u[0]]), np.stack([s, s, v[0]])
    bounds = np.array([-0.1, 1.0, lo[0]]), np.array([0.1, 1.0, hi[0]])
    assert not surface.on_surface(BN, R0, u_B, v_N, *bounds, 1e-12)[0]
    u_B[1] = a
    flat, R = surface.on_surface(BN, R0, u_B, v_N, *bounds, 1e-12)
    assert flat and abs(a @ R @ s - a @ R0 @ s) <= 1e-15
