"""Algorithms 1, 2 and Eqs. (17), (19), (23), (31): the published statements and sampling."""

from __future__ import annotations

import numpy as np
import pytest

import analytic as an
from analytic.arcs import wrap
from analytic.power import beta_delta
from conftest import random_dcms, random_units, unit

FIG34 = (0.777, -1.112, -0.826)
FIG5 = (-0.863, -0.216, -0.483)
GRID = np.linspace(-np.pi, np.pi, 20000, endpoint=False) + 1e-5


def f_rational(A, B, C, psi):
    t = np.tan(psi / 2)
    return (A * t**2 + B * t + C) / (1 + t**2)


def test_k0_space_is_the_two_roots_of_eq17_figure_3():
    A, B, C = FIG34
    Psi = an.power_space(A, B, C, 0.0)
    D = B * B - 4 * A * C
    roots = sorted(2 * np.arctan((-B + s * np.sqrt(D)) / (2 * A)) for s in (1, -1))
    got = Psi.to_list()
    assert len(got) == 2 and all(lo == hi for lo, hi in got)
    np.testing.assert_allclose([lo for lo, _ in got], roots, atol=1e-14)
    np.testing.assert_allclose(sorted(an.optimal_pra(A, B, C)), roots, atol=1e-14)


def test_figure_5_critical_k_and_space_shapes():
    K1p, K2p, K1m, K2m = an.critical_k(*FIG5)
    # the coefficients are printed to 3 decimals, hence 1e-3
    assert K1m == pytest.approx(0.454, abs=1e-3) and K2m == pytest.approx(0.891, abs=1e-3)
    # Eq. (32)/(36): products of each pair are -Delta/4
    A, B, C = -np.array(FIG5)
    assert K1m * K2m == pytest.approx(-(B * B - 4 * A * C) / 4, abs=1e-12)
    assert K1p * K2p == pytest.approx(-(B * B - 4 * A * C) / 4, abs=1e-12)
    f = np.abs(f_rational(*FIG5, GRID))
    assert f.min() == pytest.approx(K1m, abs=1e-8) and f.max() == pytest.approx(K2m, abs=1e-8)
    # K < K1-: [psi_min, psi_min] of Eq. (19), up to the near-ties within 1e-12 of min |f|
    below = an.power_space(*FIG5, 0.4)
    psi_min = an.optimal_pra(*FIG5)[0]
    assert below.measure() < 1e-4 and below.contains(np.array([psi_min]))[0]
    for lo, hi in below.to_list():
        assert np.abs(f_rational(*FIG5, np.array([lo, hi]))) == pytest.approx(K1m, abs=2e-12)
    assert an.power_space(*FIG5, 0.6).measure() > 0
    assert an.power_space(*FIG5, 0.9).measure() == pytest.approx(2 * np.pi)


def test_eq19_minimiser_is_the_smaller_of_the_two_critical_points():
    A, B, C = FIG5
    q = (A - C) / B
    cands = [2 * np.arctan(q + s * np.sqrt(1 + q * q)) for s in (1, -1)]
    best = min(cands, key=lambda p: abs(f_rational(A, B, C, p)))
    np.testing.assert_allclose(an.optimal_pra(A, B, C), [best, best], atol=1e-14)


@pytest.mark.parametrize("A,B,C", [FIG34, FIG5, (0.0, 0.8, 0.3), (0.5, 0.0, 0.2),
                                   (-0.4, 0.0, 0.6), (0.3, 0.0, 0.3), (0.0, 0.0, 0.5),
                                   (0.5, 1.0, 0.5), (1e-12, 1.0, 0.5)])
def test_space_against_dense_sampling_for_every_k(A, B, C):
    f = f_rational(A, B, C, GRID)
    for K in np.linspace(0, 1, 41):
        Psi = an.power_space(A, B, C, K)
        truth = np.abs(f) <= K
        if truth.any():
            clear = np.abs(np.abs(f) - K) > 1e-9
            assert np.array_equal(Psi.contains(GRID[None, :])[0][clear], truth[clear])
            assert Psi.measure() == pytest.approx(truth.mean() * 2 * np.pi, abs=2e-3)
        else:  # the least |f|, within sampling resolution
            pts = np.array([lo for lo, _ in Psi.to_list()])
            assert np.all(np.abs(f_rational(A, B, C, pts + 1e-300)) <= np.abs(f).min() + 1e-12)


def test_optimal_pra_at_singular_branches():
    # A = 0, B != 0: roots t = -C/B and t = infinity (psi = pi, where f = A = 0)
    got = sorted(np.abs(wrap(an.optimal_pra(0.0, 0.8, 0.3))))
    np.testing.assert_allclose(got, sorted([abs(-2 * np.arctan(0.3 / 0.8)), np.pi]), atol=1e-15)
    # A = B = 0: f = C/(1 + t^2) -> 0 only at psi = pi
    np.testing.assert_allclose(np.abs(an.optimal_pra(0.0, 0.0, 0.5)), np.pi, atol=1e-15)
    # B = 0, Delta < 0: the smaller of f(0) = C and f(pi) = A
    np.testing.assert_allclose(np.abs(an.optimal_pra(0.5, 0.0, 0.2)), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.abs(an.optimal_pra(0.2, 0.0, 0.5)), np.pi, atol=1e-15)
    # Delta = 0: one double root
    p = an.optimal_pra(0.5, 1.0, 0.5)
    np.testing.assert_allclose(p, [-np.pi / 2, -np.pi / 2], atol=1e-7)


def test_nesting_in_k(rng):
    A, B, C = rng.uniform(-1, 1, (3, 300))
    probe = np.broadcast_to(GRID[::7], (300, GRID[::7].size))
    prev = None
    for K in np.linspace(0, 1, 11):
        Psi = an.power_space(A, B, C, K)
        if prev is not None:  # every probe and every end of the smaller set stays inside
            assert np.all(Psi.contains(probe)[prev.contains(probe)])
            ends = np.concatenate([prev.start, prev.stop], -1)
            ok = np.concatenate([prev.valid, prev.valid], -1)
            # below K1- both are the near-ties of min |f|, defined to rounding (sqrt-sensitive)
            assert np.all(Psi.distance(ends)[ok] <= 1e-7)
        prev = Psi


def _beta_delta_geometry(beta, delta, rng):
    n = beta.size
    h1_B = np.tile([0.0, 0.0, 1.0], (n, 1))
    az = rng.uniform(0, 2 * np.pi, n)
    a_B = np.stack([np.sin(beta) * np.cos(az), np.sin(beta) * np.sin(az), np.cos(beta)], -1)
    hR1_N = random_units(rng, n)
    w = unit(np.cross(hR1_N, rng.normal(size=(n, 3))))
    s_N = np.cos(delta)[:, None] * hR1_N + np.sin(delta)[:, None] * w
    return random_dcms(rng, n), h1_B, hR1_N, a_B, s_N


def test_best_incidence_closed_form_over_the_whole_square(rng):
    g = np.concatenate([np.linspace(0, np.pi, 61), [np.pi / 2 - 1e-9, np.pi / 2 + 1e-9]])
    beta, delta = (x.ravel() for x in np.meshgrid(g, g))
    BN, h1_B, hR1_N, a_B, s_N = _beta_delta_geometry(beta, delta, rng)
    ref = an.reference(BN, [an.Align(h1_B, hR1_N), an.Power(a_B, s_N, 0.0)])
    np.testing.assert_allclose(ref.gamma, an.best_incidence(beta, delta), atol=1e-9)
    b2, d2 = beta_delta(a_B, h1_B, s_N, hR1_N)
    np.testing.assert_allclose(np.stack([b2, d2]), np.stack([beta, delta]), atol=1e-12)


def test_eq23_cases_as_printed(rng):
    beta, delta = rng.uniform(0, np.pi, (2, 5000))
    h = np.pi / 2
    printed = np.select(
        [(beta <= h) & (delta < h - beta), (beta <= h) & (delta > beta + h),
         (beta > h) & (delta < beta - h), (beta > h) & (delta > 3 * h - beta)],
        [h - beta - delta, -h - beta + delta, -h + beta - delta, beta + delta - 3 * h], 0.0)
    np.testing.assert_allclose(an.best_incidence(beta, delta), printed, atol=1e-15)
    # and both are arcsin of the least |f| over the circle: |f| >= |cos(beta -+ delta)| range
    lo, hi = np.cos(beta + delta), np.cos(beta - delta)
    least = np.where((lo <= 0) & (hi >= 0), 0.0, np.minimum(np.abs(lo), np.abs(hi)))
    np.testing.assert_allclose(np.sin(printed), least, atol=1e-14)
