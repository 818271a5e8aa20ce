"""The convex bound against closed forms and dense sampling of the circle it relaxes.

Over conv(SO(3)) the relaxation of "maximise q^T T q" is exact: min -trace(T Z) over Z PSD with
trace 1 is -lambda_max(T), attained by the top eigenvector. On the plane of aligned attitudes
every form is a0 + a1 cos(theta) + a2 sin(theta); with held rows, the optimum over the circle
is found by sampling theta densely, and every relaxation must stay below it, the moment
relaxations no lower than the disk.
"""

from __future__ import annotations

import numpy as np
import pytest

from oracle import Requirement
from oracle.bound import MOMENT_DEGREES, relax_level, restrict
from oracle.nlp import Row


def _symmetric(rng: np.random.Generator) -> np.ndarray:
    A = rng.normal(size=(4, 4))
    return 0.5 * (A + A.T)


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _plane(rng: np.random.Generator) -> np.ndarray:
    """4 x 2 basis of the quaternions of a random alignment."""
    V = restrict(np.eye(4), Requirement.align(_unit(rng), _unit(rng)).form())
    assert V.shape == (4, 2)
    return V


@pytest.mark.parametrize("seed", range(6))
def test_relaxation_of_a_form_over_all_attitudes_is_its_top_eigenvalue(seed):
    rng = np.random.default_rng(seed)
    T = _symmetric(rng)
    lam, vec = np.linalg.eigh(T)
    res = relax_level(np.eye(4), [], None, T)
    assert res.value == pytest.approx(-lam[-1], abs=1e-8)
    assert res.rank == 1
    assert abs(res.q @ vec[:, -1]) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_disk_and_moment_relaxations_on_the_plane_are_exact_without_rows(seed):
    rng = np.random.default_rng(seed)
    V, T = _plane(rng), _symmetric(rng)
    top = np.linalg.eigvalsh(V.T @ T @ V)[-1]
    for degree in (0, *MOMENT_DEGREES):
        res = relax_level(V, [], None, T, moments=degree)
        assert res.value == pytest.approx(-top, abs=1e-7), degree


@pytest.mark.parametrize("seed", range(8))
def test_relaxations_with_held_rows_bound_the_sampled_optimum_and_nest(seed):
    rng = np.random.default_rng(seed)
    V, T = _plane(rng), _symmetric(rng)
    keep_out = Requirement.keep_out(_unit(rng), _unit(rng), 1.0).form()
    power = Requirement.power(_unit(rng), _unit(rng), 0.0).form()
    theta = np.linspace(-np.pi, np.pi, 200_001)
    q = V @ np.stack([np.cos(theta / 2), np.sin(theta / 2)])
    k, p = (np.einsum("in,ij,jn->n", q, M, q) for M in (keep_out, power))
    at = rng.integers(theta.size)  # an attitude that meets both rows, by construction
    rows = [Row(keep_out, -np.inf, k[at] + 0.05), Row(power, p[at] - 0.05, np.inf)]
    held = (k <= rows[0].ub) & (p >= rows[1].lb)
    best = np.min(-np.einsum("in,ij,jn->n", q[:, held], T, q[:, held]))
    values = [relax_level(V, rows, None, T, moments=d).value for d in (0, *MOMENT_DEGREES)]
    assert all(v is not None for v in values)
    assert max(values) <= best + 1e-9  # a lower bound, never above the optimum
    assert values[0] <= values[1] + 1e-7 and values[1] <= values[2] + 1e-7  # tighter in turn


def test_a_current_requirement_the_plane_meets_has_bound_zero_and_one_it_misses_does_not():
    rng = np.random.default_rng(3)
    V = _plane(rng)
    power = Requirement.power(_unit(rng), _unit(rng), 0.0).form()
    theta = np.linspace(-np.pi, np.pi, 200_001)
    q = V @ np.stack([np.cos(theta / 2), np.sin(theta / 2)])
    reach = np.einsum("in,ij,jn->n", q, power, q)
    met = relax_level(V, [], Row(power, 0.5 * (reach.min() + reach.max()), np.inf))
    assert met.value == pytest.approx(0.0, abs=1e-8)
    missed = relax_level(V, [], Row(power, reach.max() + 0.1, np.inf))  # the least violation
    assert missed.value == pytest.approx(0.1, abs=1e-6)
