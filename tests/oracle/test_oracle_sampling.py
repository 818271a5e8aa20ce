"""The sampling check against arcs known in closed form and against its own definition.

With h1_B = hR1_N = z and [BN] = I the oracle's circle is RN(psi') = PRV(z, psi'), so
x . RN x = cos psi' and y . RN x = -sin psi': the arcs of bands and cones on them are exact.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import oracle
from oracle import Problem, Requirement
from oracle.attitude import prv

R = Requirement
X, Y, Z = np.eye(3)
ALIGN_Z = R.align(Z, Z)
PI = np.pi


def arcs_close(got, expected, tol=1e-12) -> bool:
    return len(got) == len(expected) and all(
        abs(a - c) < tol and abs(b - d) < tol for (a, b), (c, d) in zip(got, expected, strict=True))


@pytest.mark.parametrize("K", [0.0, 0.2, 0.7, 1.0])
def test_power_band_arcs(K):
    s = oracle.sample(Problem([ALIGN_Z, R.power(X, X, K)], np.eye(3)))
    assert np.allclose(s.R0, np.eye(3))
    w = np.arccos(K)
    expected = [(-PI + w, -w), (w, PI - w)] if K < 1 else [(-PI, PI)]
    assert arcs_close(s.arcs[1], expected)
    assert s.optimum[1] == 0.0


@pytest.mark.parametrize("theta", [0.0, 0.4, 2.5, PI])
def test_cone_arcs_wrap_around(theta):
    keep_out = oracle.sample(Problem([ALIGN_Z, R.keep_out(X, X, theta)], np.eye(3)))
    keep_in = oracle.sample(Problem([ALIGN_Z, R.keep_in(X, X, theta)], np.eye(3)))
    # cos psi <= cos theta: [theta, 2 pi - theta], a single arc through +-pi.
    out = [(-PI, PI)] if theta == 0 else [(theta, 2 * PI - theta)]
    if theta == PI:
        out = [(-PI, -PI)]
    assert arcs_close(keep_out.arcs[1], out)
    inside = [(-PI, PI)] if theta == PI else [(-theta, theta)]
    assert arcs_close(keep_in.arcs[1], inside)


def test_levels_intersect_lexicographically():
    reqs = [ALIGN_Z, R.power(X, X, 0.5), R.keep_out(Y, X, np.arccos(-0.3))]
    s = oracle.sample(Problem(reqs, np.eye(3)))
    w = np.arccos(0.5)
    # -sin psi <= -0.3 keeps psi in [asin 0.3, pi - asin 0.3]: only the positive power arc.
    assert arcs_close(s.arcs[2], [(w, PI - w)])
    assert len(s.psi_tie) == 1 and abs(s.psi_tie[0] - w) < 1e-12


@pytest.mark.parametrize(("b", "d", "K"), [(0.3, 0.5, 0.0), (0.2, 0.3, 0.4)])
def test_infeasible_level_is_its_minimiser(b, d, K):
    a, sun = (np.array([np.sin(x), 0, np.cos(x)]) for x in (b, d))
    s = oracle.sample(Problem([ALIGN_Z, R.power(a, sun, K), R.keep_out(X, -X, 0.4)],
                              np.eye(3)))
    assert abs(s.optimum[1] - (np.cos(b + d) - K)) < 1e-12
    assert arcs_close(s.arcs[1], [(-PI, -PI)])        # psi' = pi, as lo in [-pi, pi)
    assert abs(s.optimum[2] - (1 - np.cos(0.4))) < 1e-12


def test_constant_cosine_keeps_the_whole_circle():
    sun = np.array([np.sin(0.5), 0, np.cos(0.5)])
    s = oracle.sample(Problem([ALIGN_Z, R.power(Z, sun, 0.2)], prv(Z, 0.9)))
    assert arcs_close(s.arcs[1], [(-PI, PI)])
    assert abs(s.optimum[1] - (np.cos(0.5) - 0.2)) < 1e-12
    assert abs(s.psi_tie[0]) < 1e-9


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


vec = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > .2)


@settings(max_examples=40, deadline=None)
@given(vec, vec, vec, vec, vec, vec, st.floats(0, 1), st.floats(0, PI), vec)
def test_arcs_are_exact_and_nested(h, hr, a, s_, u, v, K, theta, axis):
    reqs = [R.align(h, hr), R.power(a, s_, K), R.keep_out(u, v, theta)]
    p = Problem(reqs, prv(unit(axis), 1.0))
    s = oracle.sample(p)
    assert np.allclose(s.R0 @ p.requirements[0].v_N, p.requirements[0].u_B, atol=1e-12)

    def cos(req, psi):
        return req.cosine(prv(s.axis_B, psi) @ s.R0)

    for k in (1, 2):
        req = p.requirements[k]
        for lo, hi in s.arcs[k]:
            assert -PI <= lo < PI and lo <= hi <= lo + 2 * PI
            if s.optimum[k] > 0:
                # An infeasible level keeps its minimisers only (the whole circle if constant).
                for x in (lo, 0.5 * (lo + hi), hi):
                    assert abs(req.violation(prv(s.axis_B, x) @ s.R0) - s.optimum[k]) < 1e-12
                continue
            mid = cos(req, 0.5 * (lo + hi))
            assert req.lo - 1e-12 <= mid <= req.hi + 1e-12
            for end, outward in ((lo, -1.0), (hi, 1.0)):
                c = cos(req, end)
                assert req.lo - 1e-12 <= c <= req.hi + 1e-12
                # Either the arc continues into an earlier level's boundary, or the bound
                # binds: then the root is accurate to 1e-12 rad.
                on_bound = min(abs(c - req.lo), abs(c - req.hi))
                slope = abs(req.cosine(prv(s.axis_B, end + 1e-7 * outward) @ s.R0) - c) / 1e-7
                prior = any(abs(np.remainder(end - e + PI, 2 * PI) - PI) < 1e-11
                            for arc in s.arcs[k - 1] for e in arc)
                assert prior or on_bound <= 1e-12 * max(slope, 1.0) + 1e-15
        # Nested: the middle of every arc lies in an arc of the previous level.
        for lo, hi in s.arcs[k]:
            m = 0.5 * (lo + hi)
            assert any(np.remainder(m - a0, 2 * PI) <= b0 - a0 + 1e-12
                       for a0, b0 in s.arcs[k - 1])


def test_psi_inverts_the_circle_and_results_serialise():
    p = Problem([R.align(X, unit([1, 2, 3])), R.power(Y, Z, 0.1)], prv(unit([3, 1, 2]), 2.0))
    s = oracle.sample(p)
    for psi in (-3.0, -0.5, 0.0, 1.2, 3.1):
        assert abs(s.psi(prv(s.axis_B, psi) @ s.R0) - psi) < 1e-12
    d = json.loads(json.dumps(s.to_dict()))
    assert len(d["arcs"]) == 2
    assert "level 1" in str(s)
