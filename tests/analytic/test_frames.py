"""Attitude conversions, both ways, against each other and against scipy's Rotation."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from analytic import frames
from conftest import prv_scipy, random_dcms, random_units


def test_quaternion_matches_scipy_scalar_last_of_the_transpose(rng):
    BN = random_dcms(rng, 200)
    q = frames.dcm_to_quat(BN)
    xyzw = Rotation.from_matrix(np.swapaxes(BN, 1, 2)).as_quat()
    ref = np.concatenate([xyzw[:, 3:], xyzw[:, :3]], 1)
    ref *= np.sign(ref[:, :1])
    np.testing.assert_allclose(q, ref, atol=1e-14)
    assert np.all(q[:, 0] >= 0)


def test_quaternion_to_dcm_is_the_contract_formula_and_round_trips(rng):
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    C = frames.quat_to_dcm(q)
    q0, v = q[:, 0], q[:, 1:]
    expect = ((q0**2 - (v * v).sum(1))[:, None, None] * np.eye(3)
              + 2 * v[:, :, None] * v[:, None, :] - 2 * q0[:, None, None] * frames.tilde(v))
    np.testing.assert_allclose(C, expect, atol=1e-15)
    back = frames.dcm_to_quat(C)
    np.testing.assert_allclose(np.abs((back * q).sum(1)), 1.0, atol=1e-14)


def test_dcm_to_quat_near_every_shepperd_branch():
    # 180 degree turns about each axis and about a diagonal exercise all four pivots.
    for e in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]):
        e = np.asarray(e, float) / np.linalg.norm(e)
        for phi in (0.0, 1e-9, np.pi - 1e-9, np.pi):
            C = frames.prv_to_dcm(e, phi)
            np.testing.assert_allclose(frames.quat_to_dcm(frames.dcm_to_quat(C)), C, atol=1e-15)


def test_mrp_matches_scipy_and_uses_the_shadow_set(rng):
    BN = random_dcms(rng, 300)
    sigma = frames.dcm_to_mrp(BN)
    assert np.all(np.linalg.norm(sigma, axis=1) <= 1 + 1e-15)
    ref = Rotation.from_matrix(np.swapaxes(BN, 1, 2)).as_mrp()
    ref_norm = np.linalg.norm(ref, axis=1, keepdims=True)
    ref = np.where(ref_norm > 1, -ref / ref_norm**2, ref)
    np.testing.assert_allclose(sigma, ref, atol=1e-13)
    np.testing.assert_allclose(frames.mrp_to_dcm(sigma), BN, atol=1e-14)
    # the shadow set describes the same attitude
    s2 = (sigma**2).sum(1, keepdims=True)
    np.testing.assert_allclose(frames.mrp_to_dcm(-sigma / s2), BN, atol=1e-12)


def test_prv_and_crp_are_the_passive_rotation(rng):
    e = random_units(rng, 100)
    phi = rng.uniform(-3, 3, 100)
    C = frames.prv_to_dcm(e, phi)
    np.testing.assert_allclose(C, prv_scipy(e, phi), atol=1e-15)
    np.testing.assert_allclose(frames.crp_to_dcm(np.tan(phi / 2)[:, None] * e), C, atol=1e-13)
    e2, phi2 = frames.dcm_to_prv(C)
    np.testing.assert_allclose(frames.prv_to_dcm(e2, phi2), C, atol=1e-14)
    np.testing.assert_allclose(phi2, np.abs(phi), atol=1e-13)
    # passive: components of a vector in the rotated frame; e itself is unchanged
    np.testing.assert_allclose(np.einsum("nij,nj->ni", C, e), e, atol=1e-15)


def test_tilde_is_the_cross_product(rng):
    v, w = random_units(rng, 50), random_units(rng, 50)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", frames.tilde(v), w), np.cross(v, w),
                               atol=1e-16)


def test_batch_axes_broadcast(rng):
    BN = random_dcms(rng, 12).reshape(3, 4, 3, 3)
    q = frames.dcm_to_quat(BN)
    assert q.shape == (3, 4, 4)
    np.testing.assert_allclose(frames.quat_to_dcm(q), BN, atol=1e-14)
    assert frames.dcm_to_mrp(np.eye(3)).shape == (3,)
