"""comparisons.frames against scipy's Rotation (scalar-last, as_matrix() = BN^T)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from comparisons import frames

seeds = st.integers(0, 2**31 - 1)


def scipy_rotation(seed: int) -> Rotation:
    return Rotation.random(random_state=seed)


@settings(max_examples=200, deadline=None)
@given(seeds)
def test_conversions_match_scipy_both_ways(seed: int) -> None:
    rot = scipy_rotation(seed)
    BN = rot.as_matrix().T
    x, y, z, w = rot.as_quat()
    q = np.array([w, x, y, z]) * (1 if w >= 0 else -1)
    np.testing.assert_allclose(frames.quat_to_dcm(q), BN, atol=1e-14)
    np.testing.assert_allclose(frames.dcm_to_quat(BN), q, atol=1e-12)
    sigma = frames.dcm_to_mrp(BN)
    assert np.linalg.norm(sigma) <= 1.0 + 1e-15
    np.testing.assert_allclose(frames.mrp_to_dcm(sigma), BN, atol=1e-13)
    np.testing.assert_allclose(Rotation.from_mrp(sigma).as_matrix().T, BN, atol=1e-13)


def test_dcm_to_quat_near_half_turn_uses_the_large_component() -> None:
    for axis in np.eye(3):
        rot = Rotation.from_rotvec((math.pi - 1e-9) * axis)
        q = frames.dcm_to_quat(rot.as_matrix().T)
        np.testing.assert_allclose(abs(q[1:]), abs(axis), atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(seeds, st.floats(-math.pi, math.pi))
def test_prv_is_the_passive_rotation(seed: int, psi: float) -> None:
    e = Rotation.random(random_state=seed).apply([1.0, 0.0, 0.0])
    # passive by psi = transpose of scipy's active rotation by psi
    expected = Rotation.from_rotvec(psi * e).as_matrix().T
    np.testing.assert_allclose(frames.prv(e, psi), expected, atol=1e-14)
    assert abs(frames.angle_about(frames.prv(e, psi), e) - psi) < 1e-12
    assert abs(frames.rotation_angle(frames.prv(e, psi)) - abs(psi)) < 1e-12


def test_rotation_angle_is_accurate_for_tiny_angles() -> None:
    e = np.array([0.0, 0.6, 0.8])
    for angle in (1e-15, 1e-12, 1e-8):
        assert abs(frames.rotation_angle(frames.prv(e, angle)) - angle) <= 1e-3 * angle


def test_mrp_shadow_same_attitude() -> None:
    sigma = np.array([1.5, -0.3, 0.2])
    shadow = frames.mrp_shadow(sigma)
    assert np.linalg.norm(shadow) < 1.0
    np.testing.assert_allclose(frames.mrp_to_dcm(shadow), frames.mrp_to_dcm(sigma), atol=1e-14)


def test_vector_angle_exact_near_parallel() -> None:
    u = np.array([1.0, 0.0, 0.0])
    for angle in (1e-15, 1e-9, math.pi - 1e-9):
        w = np.array([math.cos(angle), math.sin(angle), 0.0])
        assert abs(frames.vector_angle(u, w) - angle) <= 1e-6 * angle
