"""Property-based geometry (hypothesis): alignment, circle identities, set algebra."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import analytic as an
from analytic.alignment import align_frame, alignment_error
from analytic.arcs import ArcSet, wrap
from analytic.coefficients import circle_coefficients
from conftest import prv_scipy

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
vec = st.tuples(finite, finite, finite).filter(lambda v: np.linalg.norm(v) > 1e-6)
quat = st.tuples(finite, finite, finite, finite).filter(lambda v: np.linalg.norm(v) > 1e-6)


def _u(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@settings(max_examples=300, deadline=None)
@given(quat, vec, vec, st.floats(-1e-3, 1e-3), st.booleans())
def test_alignment_exact_for_any_geometry(q, h1, w, tilt, flip):
    BN = an.frames.quat_to_dcm(np.asarray(q, float))
    h1_B = _u(h1)
    h1_N = BN.T @ h1_B
    p = np.cross(h1_N, _u(w))
    if np.linalg.norm(p) < 1e-9:
        return
    hR1 = np.cos(tilt) * h1_N + np.sin(tilt) * _u(p)
    hR1 = -hR1 if flip else hR1
    assert alignment_error(align_frame(BN, h1_B, hR1), h1_B, hR1) <= 1e-12


@settings(max_examples=200, deadline=None)
@given(quat, vec, vec, vec, vec, st.floats(-np.pi, np.pi))
def test_circle_form_equals_the_cosine_at_any_psi(q, h1, hR1, u, v, psi):
    BN = an.frames.quat_to_dcm(np.asarray(q, float))
    h1, hR1, u, v = map(_u, (h1, hR1, u, v))
    DN = align_frame(BN, h1, hR1)
    m, p, qq = circle_coefficients(u, v, h1, DN)
    RN = an.frames.prv_to_dcm(h1, psi) @ DN
    assert abs(m + p * np.cos(psi) + qq * np.sin(psi) - u @ RN @ v) <= 1e-14


arc = st.tuples(st.floats(-10, 10), st.floats(0, 7), st.booleans())


@settings(max_examples=300, deadline=None)
@given(st.lists(arc, min_size=1, max_size=3), st.lists(arc, min_size=1, max_size=3),
       st.floats(-np.pi, np.pi))
def test_set_algebra_membership(a, b, x):
    def mk(arcs):
        lo, ln, ok = (np.array(z) for z in zip(*arcs, strict=True))
        return ArcSet.from_arcs(lo, ln, ok), (lo, ln, ok)

    A, pa = mk(a)
    B, pb = mk(b)

    def truth(p, x):
        lo, ln, ok = p
        return bool((ok & (np.mod(x - lo, 2 * np.pi) <= np.minimum(ln, 2 * np.pi))).any())

    ta, tb = truth(pa, x), truth(pb, x)
    # away from ends, membership is exact
    ends = np.concatenate([pa[0], pa[0] + pa[1], pb[0], pb[0] + pb[1]])
    if np.min(np.abs(wrap(ends - x))) < 1e-9:
        return
    pt = np.array([x])
    assert bool(A.contains(pt)[0]) == ta
    assert bool(A.union(B).contains(pt)[0]) == (ta or tb)
    assert bool(A.intersection(B).contains(pt)[0]) == (ta and tb)
    assert A.intersection(B).measure() <= min(A.measure(), B.measure()) + 1e-12
    assert A.union(B).measure() >= max(A.measure(), B.measure()) - 1e-12


kinds = st.lists(st.sampled_from(["power", "keep_in", "keep_out"]), min_size=1, max_size=3)
GRID = np.linspace(-np.pi, np.pi, 20000, endpoint=False)


@settings(max_examples=60, deadline=None)
@given(quat, vec, vec, kinds, st.lists(st.tuples(vec, vec, st.floats(0, 1)), min_size=3,
                                       max_size=3))
def test_reference_is_lexicographically_optimal_on_the_circle(q, h1, hR1, order, params):
    """Level by level, on a dense sampling of the circle (scipy): no sample of the previous
    level's set beats the reference, and that set's clearly worse samples are left out."""
    BN = an.frames.quat_to_dcm(np.asarray(q, float))
    reqs = [an.Align(_u(h1), _u(hR1))]
    for kind, (u, v, x) in zip(order, params, strict=False):
        if kind == "power":
            reqs.append(an.Power(_u(u), _u(v), x))
        elif kind == "keep_in":
            reqs.append(an.KeepIn(_u(u), _u(v), x * np.pi))
        else:
            reqs.append(an.KeepOut(_u(u), _u(v), x * np.pi))
    ref = an.reference(BN, reqs)
    RN = prv_scipy(np.broadcast_to(_u(h1), (*GRID.shape, 3)), GRID) @ ref.DN
    inside = np.ones(GRID.size, bool)
    for j, req in enumerate(reqs[1:], start=1):
        c = np.einsum("i,mij,j->m", req.u_B, RN, req.v_N)
        if req.kind == "power":
            v = np.maximum(0, np.abs(c) - req.K)
        elif req.kind == "keep_in":
            v = np.maximum(0, np.cos(req.theta) - c)
        else:
            v = np.maximum(0, c - np.cos(req.theta))
        if inside.any():
            assert ref.violation[j] <= v[inside].min() + 1e-9
        now = ref.spaces[j - 1].contains(GRID[None, :])[0]
        assert not (now & ~inside).any()
        assert not (now & (v > ref.violation[j] + 1e-9)).any()
        inside = now
