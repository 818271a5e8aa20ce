"""Section 5: Eq. (39) direction, the signed angle (Eq. 40), offsets of Eqs. (42) and (43)."""

from __future__ import annotations

import numpy as np
import pytest

import analytic as an
from analytic.alignment import perpendicular
from analytic.arcs import wrap
from analytic.array import ArrayFlag
from conftest import random_dcms, random_units, unit

ALPHAS = np.linspace(-np.pi, np.pi, 200000, endpoint=False)


def _problem(rng, n, K=0.2):
    BN = random_dcms(rng, n)
    h1, hR1 = random_units(rng, n), random_units(rng, n)
    a, s = random_units(rng, n), random_units(rng, n)
    b = perpendicular(a)
    return BN, [an.Align(h1, hR1), an.Power(a, s, K)], a, b, s


def _sun_cosine(a, b, s_R, alpha):
    """n(alpha) . s with n(alpha) = cos(alpha) b + sin(alpha) a x b."""
    return np.cos(alpha) * (b @ s_R) + np.sin(alpha) * (np.cross(a, b) @ s_R)


def test_signed_angle_points_the_array_at_the_sun_by_sampling(rng):
    n = 40
    BN, reqs, a, b, s = _problem(rng, n)
    ref = an.reference(BN, reqs, an.ArrayGeometry(b, 0.0))
    s_R = np.einsum("nij,nj->ni", ref.RN, s)
    for k in range(n):
        c = _sun_cosine(a[k], b[k], s_R[k], ALPHAS)
        assert abs(wrap(ALPHAS[np.argmax(c)] - ref.alpha[k])) < 1e-4
        # the best Sun angle on the array is the incidence gamma (Eq. 39: b_R . s = cos gamma)
        assert _sun_cosine(a[k], b[k], s_R[k], ref.alpha[k]) == pytest.approx(
            np.cos(ref.gamma[k]), abs=1e-12)
    np.testing.assert_allclose(np.einsum("ni,ni->n", ref.b_R_B, a), 0.0, atol=1e-15)
    assert np.all(ref.array_flag == ArrayFlag.OK)
    # Eq. (40) alone is the magnitude only
    np.testing.assert_allclose(np.abs(ref.alpha), np.arccos(np.einsum("ni,ni->n", b, ref.b_R_B)),
                               atol=1e-7)
    assert (ref.alpha < 0).any() and (ref.alpha > 0).any()


def test_upper_bounded_power_offsets_take_the_nearer_branch(rng):
    n = 60
    BN, reqs, a, b, s = _problem(rng, n, K=0.1)
    current = rng.uniform(-np.pi, np.pi, n)
    sigma = np.full(n, 1.2)
    ref = an.reference(BN, reqs, an.ArrayGeometry(b, current, sigma))
    s_R = np.einsum("nij,nj->ni", ref.RN, s)
    best = an.reference(BN, reqs, an.ArrayGeometry(b, 0.0)).alpha
    for k in range(n):
        # Eq. (42): the Sun angle on the array is sigma
        assert _sun_cosine(a[k], b[k], s_R[k], ref.alpha[k]) == pytest.approx(np.cos(1.2),
                                                                               abs=1e-12)
        # of the two angles achieving sigma (sampled), the returned one is nearer `current`
        c = _sun_cosine(a[k], b[k], s_R[k], ALPHAS)
        hits = ALPHAS[np.abs(c - np.cos(1.2)) < 1e-4]
        near = hits[np.argmin(np.abs(wrap(hits - current[k])))]
        assert abs(wrap(near - ref.alpha[k])) < 1e-3
        assert abs(abs(wrap(ref.alpha[k] - best[k])) - abs(ref.epsilon[k])) < 1e-12


def test_sigma_below_gamma_and_sun_along_axis_are_flagged_never_nan():
    # aligned circle with h1 = z, a = x and the Sun along x: gamma = pi/2 everywhere
    reqs = [an.Align([0, 0, 1], [0, 0, 1]), an.Power([1, 0, 0], [1, 0, 0], 1.0)]
    ref = an.reference(np.eye(3), reqs, an.ArrayGeometry([0, 1, 0], 0.7, 0.3))
    assert ref.array_flag == ArrayFlag.SUN_ALONG_AXIS and ref.alpha == pytest.approx(0.7)
    # gamma = 30 deg achieved (best possible), sigma = 10 deg asked
    s = [np.sin(np.pi / 6), np.cos(np.pi / 6), 0.0]
    reqs = [an.Align([1, 0, 0], [1, 0, 0]), an.Power([1, 0, 0], s, 0.0)]
    ref = an.reference(np.eye(3), reqs, an.ArrayGeometry([0, 0, 1], 0.0, np.deg2rad(10)))
    assert ref.gamma == pytest.approx(np.pi / 6)
    assert ref.array_flag == ArrayFlag.SIGMA_BELOW_GAMMA and ref.epsilon == 0.0
    assert np.isfinite(ref.alpha)


def test_zero_direction_is_reorthogonalised_within_tolerance():
    a = unit(np.array([0.0, 0.0, 1.0]))
    reqs = [an.Align([1, 0, 0], [1, 0, 0]), an.Power(a, [0, 1, 0], 0.0)]
    ref = an.reference(np.eye(3), reqs, an.ArrayGeometry([1, 0, 1e-7], 0.0))
    assert np.isfinite(ref.alpha)


def test_array_flag_is_public_with_the_codes_reference_returns():
    assert an.ArrayFlag is ArrayFlag
    assert (int(an.ArrayFlag.OK), int(an.ArrayFlag.SUN_ALONG_AXIS),
            int(an.ArrayFlag.SIGMA_BELOW_GAMMA)) == (0, 1, 2)
