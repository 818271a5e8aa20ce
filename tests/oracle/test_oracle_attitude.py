"""Attitude algebra against independent definitions: scipy's Rotation, Schaub's MRP DCM,
the principal-rotation formula, and the defining identity of the cosine forms."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from oracle.attitude import (
    aligned_quaternion,
    attitude_distance,
    compose,
    cosine_form,
    dcm_from_quaternion,
    mrp_from_quaternion,
    prv,
    prv_derivative,
    quaternion_from_dcm,
    super_fibonacci,
)

finite = st.floats(-1.0, 1.0, allow_nan=False)
quats = st.lists(finite, min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1)
vecs = st.lists(finite, min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1)


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


@settings(max_examples=200, deadline=None)
@given(quats)
def test_dcm_matches_scipy_scalar_last_transpose(q):
    q = unit(q)
    # scipy is scalar-last and its as_matrix() is BN^T (contract).
    scipy_BN = Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix().T
    assert np.allclose(dcm_from_quaternion(q), scipy_BN, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(quats)
def test_quaternion_dcm_round_trip(q):
    q = unit(q)
    back = quaternion_from_dcm(dcm_from_quaternion(q))
    assert back[0] >= 0
    assert np.allclose(back, q if q[0] >= 0 else -q, atol=1e-12) or abs(q[0]) < 1e-12


@settings(max_examples=200, deadline=None)
@given(quats)
def test_mrp_matches_schaub_dcm_and_is_the_short_set(q):
    q = unit(q)
    sigma = mrp_from_quaternion(q)
    s2 = sigma @ sigma
    X = np.array([[0, -sigma[2], sigma[1]], [sigma[2], 0, -sigma[0]], [-sigma[1], sigma[0], 0]])
    C = np.eye(3) + (8 * X @ X - 4 * (1 - s2) * X) / (1 + s2) ** 2
    assert s2 <= 1 + 1e-12
    assert np.allclose(C, dcm_from_quaternion(q), atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(quats, quats)
def test_composition_is_dcm_product(a, b):
    a, b = unit(a), unit(b)
    assert np.allclose(dcm_from_quaternion(compose(a, b)),
                       dcm_from_quaternion(a) @ dcm_from_quaternion(b), atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(vecs, st.floats(-7.0, 7.0))
def test_prv_is_the_passive_rotation_and_its_derivative(e, psi):
    e = unit(e)
    q = np.concatenate([[np.cos(psi / 2)], np.sin(psi / 2) * e])
    assert np.allclose(prv(e, psi), dcm_from_quaternion(q), atol=1e-12)
    assert np.allclose(prv(e, psi) @ e, e, atol=1e-12)
    h = 1e-6
    numeric = (prv(e, psi + h) - prv(e, psi - h)) / (2 * h)
    assert np.allclose(prv_derivative(e, psi), numeric, atol=1e-8)


@settings(max_examples=200, deadline=None)
@given(quats, vecs, vecs)
def test_cosine_form_is_the_requirement_cosine(q, u, v):
    q, u, v = unit(q), unit(u), unit(v)
    C = dcm_from_quaternion(q)
    assert abs(q @ cosine_form(np.outer(u, v)) @ q - u @ C @ v) < 1e-12
    BN = dcm_from_quaternion(unit(np.roll(q, 1)))
    assert abs(q @ cosine_form(BN) @ q - np.trace(C @ BN.T)) < 1e-12


@settings(max_examples=200, deadline=None)
@given(vecs, vecs, quats)
def test_aligned_quaternion_aligns_with_the_smallest_rotation(u, v, qb):
    u, v = unit(u), unit(v)
    BN = dcm_from_quaternion(unit(qb))
    q = aligned_quaternion(u, v, BN)
    RN = dcm_from_quaternion(q)
    assert np.allclose(RN @ v, u, atol=1e-10)
    # The smallest rotation that aligns turns by exactly the angle between BN v and u.
    w = BN @ v
    expected = np.arctan2(np.linalg.norm(np.cross(w, u)), w @ u)
    assert abs(attitude_distance(q, quaternion_from_dcm(BN)) - expected) < 1e-7


def test_antiparallel_alignment_turns_by_pi():
    u = np.array([0.0, 0.0, 1.0])
    q = aligned_quaternion(u, -u, np.eye(3))
    assert np.allclose(dcm_from_quaternion(q) @ -u, u, atol=1e-12)
    assert abs(attitude_distance(q, np.array([1.0, 0, 0, 0])) - np.pi) < 1e-12


def test_super_fibonacci_covers_so3_evenly():
    qs = super_fibonacci(256)
    assert np.allclose(np.linalg.norm(qs, axis=1), 1.0)
    rng = np.random.default_rng(3)
    probes = rng.normal(size=(2000, 4))
    probes /= np.linalg.norm(probes, axis=1, keepdims=True)
    nearest = np.max(np.abs(probes @ qs.T), axis=1)
    covering = 2 * np.arccos(np.clip(nearest.min(), -1, 1))
    # 256 rotations: a random set of that size leaves holes near 1 rad; an even one well under.
    assert covering < 0.75
    gram = np.abs(qs @ qs.T) - 2 * np.eye(256)
    assert 2 * np.arccos(gram.max()) > 0.05


def test_attitude_distance_is_exact_near_zero_and_sign_blind():
    q = unit([0.3, -0.2, 0.5, 0.7])
    turn = np.array([np.cos(5e-11), np.sin(5e-11), 0.0, 0.0])
    assert abs(attitude_distance(q, compose(turn, q)) - 1e-10) < 1e-16
    assert attitude_distance(q, -q) == 0.0


def test_nearly_antiparallel_alignment_is_exact():
    u = np.array([0.0, 0.0, 1.0])
    for eps in (1e-7, 1e-10, 1e-14, 0.0):
        w = unit([0.0, eps, -1.0])
        BN = dcm_from_quaternion(unit([0.0, 0.0, 1.0, eps]))
        q = aligned_quaternion(u, BN.T @ w, BN)
        assert np.allclose(dcm_from_quaternion(q) @ (BN.T @ w), u, atol=1e-15)
