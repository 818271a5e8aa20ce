"""Extrema of a cosine over the aligned attitudes: closed-form cone geometry and dense grids."""

from __future__ import annotations

import json

import numpy as np
import pytest

import oracle
from oracle import Problem, Requirement
from oracle.attitude import dcm_from_quaternion, prv

R = Requirement
X, Y, Z = np.eye(3)


def tilted(angle: float) -> np.ndarray:
    return np.array([np.sin(angle), 0.0, np.cos(angle)])


@pytest.mark.parametrize(("b", "d"), [(0.3, 0.5), (1.2, 2.0), (0.0, 0.7), (np.pi / 2, 0.2)])
def test_extrema_are_the_cone_angles(b, d):
    # a at angle b from the aligned axis, s at angle d from it: a . s ranges over
    # [cos(b + d), cos(b - d)] as the spacecraft turns about the axis.
    p = Problem([R.align(Z, Z), R.power(tilted(b), tilted(d), 0.1)], prv(tilted(0.3), 0.4))
    e = oracle.extrema(p, 1)
    assert abs(e.minimum - np.cos(b + d)) < 1e-10
    assert abs(e.maximum - np.cos(b - d)) < 1e-10
    assert e.certified
    assert e.bound_min <= e.minimum + 1e-9 and e.bound_max >= e.maximum - 1e-9
    for q in (e.q_min, e.q_max):
        assert np.allclose(dcm_from_quaternion(q) @ Z, Z, atol=1e-10)


def test_extrema_match_a_dense_grid_on_random_geometry():
    rng = np.random.default_rng(5)
    for _ in range(6):
        u = rng.normal(size=(5, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        reqs = [R.align(u[0], u[1]), R.keep_out(u[2], u[3], 1.0), R.keep_in(u[4], u[2], 0.5)]
        p = Problem(reqs, dcm_from_quaternion(rng.normal(size=4)))
        s = oracle.sample(p)
        psi = np.linspace(-np.pi, np.pi, 200001)
        e_ = s.axis_B
        tilde = np.array([[0, -e_[2], e_[1]], [e_[2], 0, -e_[0]], [-e_[1], e_[0], 0]])
        c_, s_ = np.cos(psi)[:, None, None], np.sin(psi)[:, None, None]
        RN = (c_ * np.eye(3) + (1 - c_) * np.outer(e_, e_) - s_ * tilde) @ s.R0  # PRV @ R0
        for k in (1, 2):
            e = oracle.extrema(p, k)
            fine = np.einsum("i,nij,j->n", reqs[k].u_B, RN, reqs[k].v_N)
            # Grid spacing 3e-5 rad: the grid's extrema are within 1e-9 of the true ones.
            assert e.minimum <= fine.min() + 1e-12 and e.maximum >= fine.max() - 1e-12
            assert e.minimum >= fine.min() - 1e-9 and e.maximum <= fine.max() + 1e-9
            assert e.certified


def test_extrema_print_and_serialise():
    p = Problem([R.align(Z, X), R.keep_out(Y, Z, 0.5)], np.eye(3))
    e = oracle.extrema(p, 1)
    assert "extrema of requirement 1" in str(e)
    assert json.loads(json.dumps(e.to_dict()))["index"] == 1
