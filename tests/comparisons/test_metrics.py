"""Metrics against independent truth: scipy rotations, constructed geometry, dense sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from comparisons import frames, metrics
from comparisons.errors import InputError
from comparisons.scenario import ArrayGeometry, Requirement, Scenario

TWO_PI = 2 * math.pi


def scenario(reqs, array=None) -> Scenario:
    return Scenario("m", (0.1, 0.2, -0.3), tuple(reqs), array=array)


def test_cosines_and_violations_match_scipy() -> None:
    rot = Rotation.random(random_state=3)
    RN = rot.as_matrix().T
    reqs = [
        Requirement("align", (0, 0, 1), (0.6, 0.8, 0)),
        Requirement("power", (0, 1, 0), (1, 0, 0), K=0.1),
        Requirement("keep_in", (1, 0, 0), (0, 0, 1), theta=0.4),
        Requirement("keep_out", (1, 1, 0), (0, 1, 1), theta=2.0),
    ]
    m = metrics.evaluate(scenario(reqs), RN)
    for r, d in zip(reqs, m["requirements"], strict=True):
        c = float(np.dot(r.body_B, rot.inv().apply(r.inertial_N)))
        assert d["cosine"] == pytest.approx(c, abs=1e-14)
        lo, hi = r.bounds
        expected = 1 - c if r.kind == "align" else max(0.0, lo - c, c - hi)
        assert d["violation"] == pytest.approx(expected, abs=1e-14)
        assert d["angle_rad"] == pytest.approx(math.acos(c), abs=1e-7)
    assert m["violations"] == [d["violation"] for d in m["requirements"]]
    assert m["slew_rad"] == pytest.approx(
        (Rotation.from_matrix(RN.T) * Rotation.from_mrp([0.1, 0.2, -0.3]).inv()).magnitude(),
        abs=1e-12)


def test_signed_margins_and_incidence() -> None:
    # RN = identity: body and inertial components coincide
    u = (1.0, 0.0, 0.0)
    at50 = (math.cos(math.radians(50)), math.sin(math.radians(50)), 0.0)
    reqs = [
        Requirement("keep_out", u, at50, theta=math.radians(30)),
        Requirement("keep_in", u, at50, theta=math.radians(30)),
        Requirement("power", u, at50, K=math.sin(math.radians(45))),
    ]
    m = metrics.evaluate(scenario(reqs), np.eye(3))
    out, keep_in, power = m["requirements"]
    assert out["margin_rad"] == pytest.approx(math.radians(20))
    assert keep_in["margin_rad"] == pytest.approx(math.radians(-20))
    assert keep_in["violation"] == pytest.approx(math.cos(math.radians(30)) - out["cosine"])
    # |a . s| = cos 50 deg = sin 40 deg: incidence 40 deg, 5 deg inside a 45 deg bound
    assert power["incidence_rad"] == pytest.approx(math.radians(40))
    assert power["margin_rad"] == pytest.approx(math.radians(5))
    assert m["incidence_rad"] == power["incidence_rad"]
    assert m["alignment_rad"] is None


@pytest.mark.parametrize("eps", [1e-15, 1e-12, 1e-9, 1e-6, 1e-3])
def test_alignment_residual_is_accurate_for_tiny_errors(eps: float) -> None:
    h1 = np.array([0.0, 0.0, 1.0])
    RN = frames.prv(np.array([1.0, 0.0, 0.0]), eps)  # tilts h1 away from hR1 = h1 by eps
    m = metrics.evaluate(scenario([Requirement("align", tuple(h1), tuple(h1))]), RN)
    assert m["alignment_rad"] == pytest.approx(eps, rel=1e-6)
    assert m["requirements"][0]["margin_rad"] == pytest.approx(-eps, rel=1e-6)


def test_array_sun_angle_for_the_best_array_angle() -> None:
    a, b = (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)
    g = 0.3  # Sun 0.3 rad out of the plane normal to a, in the plane of b and a
    s = (math.cos(g), math.sin(g), 0.0)
    sc = scenario([Requirement("power", a, s, K=0.5)], ArrayGeometry(b))
    m = metrics.evaluate(sc, np.eye(3), alpha=0.0)
    assert m["array_sun_angle_rad"] == pytest.approx(g)
    assert m["array_error_rad"] == pytest.approx(0.0, abs=1e-15)
    # a quarter turn puts the normal on a x b = -z, perpendicular to s
    m = metrics.evaluate(sc, np.eye(3), alpha=math.pi / 2)
    assert m["array_sun_angle_rad"] == pytest.approx(math.pi / 2)
    sc = scenario([Requirement("power", a, s, K=0.5)], ArrayGeometry(b, sigma=0.5))
    assert metrics.evaluate(sc, np.eye(3), alpha=0.0)["array_error_rad"] == pytest.approx(g - 0.5)


def test_array_normal_is_right_handed_about_a() -> None:
    sc = scenario([Requirement("power", (0, 0, 1), (1, 0, 0))], ArrayGeometry((1, 0, 0)))
    n = metrics.array_normal_B(sc, math.pi / 2)
    np.testing.assert_allclose(n, [0.0, 1.0, 0.0], atol=1e-15)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(0, 2**31 - 1))
def test_attitude_distance_matches_scipy(s1: int, s2: int) -> None:
    r1, r2 = Rotation.random(random_state=s1), Rotation.random(random_state=s2)
    d = metrics.attitude_distance(r1.as_matrix().T, r2.as_matrix().T)
    assert d == pytest.approx((r1 * r2.inv()).magnitude(), abs=1e-10)


def test_attitude_distance_rejects_non_rotations() -> None:
    with pytest.raises(InputError) as info:
        metrics.attitude_distance(np.eye(3) * 2, np.eye(3))
    assert info.value.field == "R1"
    with pytest.raises(InputError):
        metrics.evaluate(scenario([Requirement("align", (0, 0, 1), (0, 0, 1))]), np.full((3, 3),
                                                                                         np.nan))


def test_lexicographic_compare() -> None:
    assert metrics.lexicographic_compare([0, 1e-3], [0, 0], 1e-6) == (1, 1, 1e-3)
    assert metrics.lexicographic_compare([0, 1], [1e-3, 0], 1e-6)[:2] == (-1, 0)
    assert metrics.lexicographic_compare([1e-9, 0], [0, 1e-9], 1e-6) == (0, None, 0.0)


# ------------------------------------------------------------------------ arcs


def test_arc_examples() -> None:
    assert metrics.symmetric_difference_measure([(0, 1)], [(0.5, 1.5)]) == pytest.approx(1.0)
    assert metrics.hausdorff_circle([(0, 1)], [(0.5, 1.5)]) == pytest.approx(0.5)
    # the same arc written across the wrap in two ways
    assert metrics.symmetric_difference_measure([(3.0, 3.5)], [(3 - TWO_PI, 3.5 - TWO_PI)]) == \
        pytest.approx(0.0, abs=1e-12)
    assert metrics.hausdorff_circle([(3.0, 3.5)], [(-3.2, -2.7)]) == pytest.approx(0.0832, abs=1e-4)
    assert metrics.hausdorff_circle([(-math.pi, math.pi)], []) == math.inf
    assert metrics.hausdorff_circle([], []) == 0.0
    assert metrics.symmetric_difference_measure([(-math.pi, math.pi)], []) == \
        pytest.approx(TWO_PI)
    # points: distance between two single attitudes, the short way round
    assert metrics.hausdorff_circle([(3.0, 3.0)], [(-3.0, -3.0)]) == pytest.approx(TWO_PI - 6)
    # a full circle against a half: the farthest point of the full circle is pi/2 away
    assert metrics.hausdorff_circle([(-math.pi, math.pi)], [(0, math.pi)]) == \
        pytest.approx(math.pi / 2)
    assert metrics.measure([(0, 1), (0.5, 2), (-3, -2.5)]) == pytest.approx(2.5)


def test_bad_arcs() -> None:
    for arcs in ([(1.0, 0.0)], [(0.0, 7.0)], [(0.0, math.nan)], [(0.0,)], ["ab"]):
        with pytest.raises(InputError):
            metrics.measure(arcs)


@st.composite
def arc_sets(draw):
    n = draw(st.integers(0, 3))
    return [(lo, lo + length) for lo, length in draw(st.lists(
        st.tuples(st.floats(-math.pi, math.pi - 1e-9), st.floats(0.0, TWO_PI)),
        min_size=n, max_size=n))]


def membership(arcs, x):
    inside = np.zeros_like(x, dtype=bool)
    for lo, hi in arcs:
        inside |= np.mod(x - lo, TWO_PI) <= hi - lo
    return inside


GRID = np.linspace(-math.pi, math.pi, 200_001)[:-1]
DX = GRID[1] - GRID[0]


@settings(max_examples=60, deadline=None)
@given(arc_sets(), arc_sets())
def test_symmetric_difference_against_dense_sampling(a1, a2) -> None:
    sampled = np.count_nonzero(membership(a1, GRID) ^ membership(a2, GRID)) * DX
    n_ends = 2 * (len(a1) + len(a2))
    assert metrics.symmetric_difference_measure(a1, a2) == pytest.approx(sampled,
                                                                         abs=(n_ends + 1) * DX)


COARSE = np.linspace(-math.pi, math.pi, 3001)[:-1]


def brute_hausdorff(a1, a2) -> float:
    ends = [math.remainder(x, TWO_PI) for arc in a1 + a2 for x in arc]
    x = np.concatenate([COARSE, ends])
    in1, in2 = membership(a1, x), membership(a2, x)
    if not in1.any() and not in2.any():
        return 0.0
    if not in1.any() or not in2.any():
        return math.inf
    d = np.abs(np.remainder(x[:, None] - x[None, :] + math.pi, TWO_PI) - math.pi)
    return float(max(d[np.ix_(in1, in2)].min(axis=1).max(), d[np.ix_(in2, in1)].min(axis=1).max()))


@settings(max_examples=40, deadline=None)
@given(arc_sets(), arc_sets())
def test_hausdorff_against_brute_force(a1, a2) -> None:
    h = metrics.hausdorff_circle(a1, a2)
    truth = brute_hausdorff(a1, a2)
    assert h == pytest.approx(truth, abs=1.01 * (COARSE[1] - COARSE[0]))


def test_desired_sun_angle_below_gamma_targets_gamma() -> None:
    a, b = (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)
    g = 0.3
    s = (math.cos(g), math.sin(g), 0.0)
    sc = scenario([Requirement("power", a, s, K=0.5)], ArrayGeometry(b, sigma=0.1))
    m = metrics.evaluate(sc, np.eye(3), alpha=0.0)
    assert m["array_error_rad"] == pytest.approx(0.0, abs=1e-15)


def test_lexicographic_compare_per_level_tolerances() -> None:
    assert metrics.lexicographic_compare([1e-5, 1.0], [0.0, 0.0], [1e-4, 1e-6]) == (1, 1, 1.0)
    assert metrics.lexicographic_compare([1e-5, 1.0], [0.0, 0.0], [1e-6, 1e-6])[:2] == (1, 0)


def test_lexicographic_compare_fails_closed_on_nan() -> None:
    nan = math.nan
    assert metrics.lexicographic_compare([0.0, nan], [0.0, 0.0], 1e-8)[:2] == (1, 1)
    assert metrics.lexicographic_compare([nan, 0.0], [nan, 0.0], 1e-8)[:2] == (1, 0)
    assert metrics.lexicographic_compare([0.0, 0.0], [0.0, nan], 1e-8)[:2] == (-1, 1)
    assert metrics.lexicographic_compare([0.0], [0.0], [nan])[0] != 0
