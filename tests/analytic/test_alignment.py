"""Eq. (7): the smallest rotation putting h1 on hR1, exact at every angle (residual by atan2)."""

from __future__ import annotations

import numpy as np

from analytic import frames
from analytic.alignment import align_frame, aligned_attitude, alignment_error, vector_angle
from analytic.choice import nearest_psi
from conftest import prv_scipy, random_dcms, random_units, unit


def _tilted(u: np.ndarray, w: np.ndarray, angle: float) -> np.ndarray:
    """u turned by `angle` towards the perpendicular component of w."""
    p = unit(w - (w @ u) * u)
    return np.cos(angle) * u + np.sin(angle) * p


OFFSETS = [0.0, 1e-15, 3e-15, 1e-14, 1e-13, 1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6,
           1e-5, 1e-4, 1e-3]


def test_residual_at_parallel_and_antiparallel_and_near_them(rng):
    BN = random_dcms(rng, 40)
    h1_B = random_units(rng, 40)
    worst = 0.0
    for k in range(40):
        h1_N = BN[k].T @ h1_B[k]
        w = rng.normal(size=3)
        for sign in (1.0, -1.0):
            for off in OFFSETS:
                hR1_N = _tilted(sign * h1_N, w, off)
                DN = align_frame(BN[k], h1_B[k], hR1_N)
                worst = max(worst, float(alignment_error(DN, h1_B[k], hR1_N)))
    assert worst <= 1e-12


def test_exact_axis_vectors_antiparallel():
    for axis in np.eye(3):
        DN = align_frame(np.eye(3), axis, -axis)
        assert alignment_error(DN, axis, -axis) <= 1e-15
        np.testing.assert_allclose(DN @ DN.T, np.eye(3), atol=1e-15)


def test_dn_is_the_smallest_rotation(rng):
    BN = random_dcms(rng, 500)
    h1_B, hR1_N = random_units(rng, 500), random_units(rng, 500)
    DN = align_frame(BN, h1_B, hR1_N)
    h1_N = np.einsum("nji,nj->ni", BN, h1_B)
    _, phi = frames.dcm_to_prv(DN @ np.swapaxes(BN, 1, 2))
    np.testing.assert_allclose(phi, vector_angle(h1_N, hR1_N), atol=1e-12)
    assert np.all(alignment_error(DN, h1_B, hR1_N) <= 1e-12)
    # nearest aligned attitude to BN is DN itself: psi_near = 0
    np.testing.assert_allclose(nearest_psi(h1_B, DN, BN), 0.0, atol=1e-12)


def test_whole_circle_stays_aligned_and_matches_scipy(rng):
    BN = random_dcms(rng, 50)
    h1_B, hR1_N = random_units(rng, 50), random_units(rng, 50)
    DN = align_frame(BN, h1_B, hR1_N)
    psi = rng.uniform(-np.pi, np.pi, 50)
    RN = aligned_attitude(DN, h1_B, psi)
    assert np.all(alignment_error(RN, h1_B, hR1_N) <= 1e-12)
    np.testing.assert_allclose(RN, prv_scipy(h1_B, psi) @ DN, atol=1e-14)


def test_nearest_psi_maximises_the_trace_by_sampling(rng):
    BN = random_dcms(rng, 20)
    h1_B, hR1_N = random_units(rng, 20), random_units(rng, 20)
    # a base on the circle that is not the nearest one: nearest_psi must find the offset
    DN = aligned_attitude(align_frame(BN, h1_B, hR1_N), h1_B, rng.uniform(-3, 3, 20))
    best = nearest_psi(h1_B, DN, BN)
    grid = np.linspace(-np.pi, np.pi, 20001)
    for k in range(20):
        RN = prv_scipy(np.broadcast_to(h1_B[k], (*grid.shape, 3)), grid) @ DN[k]
        tr = np.einsum("mij,ij->m", RN, BN[k])
        assert abs(np.angle(np.exp(1j * (grid[np.argmax(tr)] - best[k])))) < 1e-3
