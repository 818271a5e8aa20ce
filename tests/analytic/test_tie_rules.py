"""The tie rules at exact ties, in both paths: two least-violating points of equal violation
are both kept (choice.NEAR_TIE), the point nearest the current attitude among equidistant ones
is the smaller angle (ArcSet.nearest, kernels.nearest), and Eq. (38)'s nearest point of one
set to another (choice.closest_to) against a brute force over both sets.

The tie geometry: h1 = hR1 = z_B and BN = I, so DN = I and the circle is PRV(z, psi); a
keep-in cone about x (u_B = v_N = x) has the cosine cos(psi) there, exactly symmetric about
psi = 0. Held at theta1 it leaves the arc [-theta1, theta1]; a keep-out cone with the same
vectors at theta2 > theta1 then misses that arc, and its least violation cos(theta1) -
cos(theta2) is attained at both ends at once.
"""

from __future__ import annotations

import numpy as np
import pytest

import analytic as an
from analytic.arcs import ArcSet
from analytic.choice import closest_to
from analytic.reference import _reference

X, Z = [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]


def _symmetric_tie(theta1: float, theta2: float) -> list:
    return [an.Align(Z, Z), an.KeepIn(X, X, theta1), an.KeepOut(X, X, theta2)]


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("theta1,theta2", [(1.0, 2.0), (0.4, 0.5), (2.5, 3.0)])
def test_both_ends_of_equal_least_violation_are_kept_and_the_smaller_angle_is_taken(
        compiled: bool, theta1: float, theta2: float) -> None:
    ref = _reference(np.eye(3), _symmetric_tie(theta1, theta2), None, compiled=compiled)
    # the keep-in level holds on the arc |psi| <= theta1; the keep-out level cannot, and its
    # least violation (closed form) is reached at psi = -theta1 and psi = +theta1 alike
    np.testing.assert_allclose(ref.spaces[0].to_list(), [(-theta1, theta1)], atol=1e-12)
    np.testing.assert_allclose(ref.spaces[1].to_list(), [(-theta1, -theta1), (theta1, theta1)],
                               atol=1e-12)
    assert ref.violation.tolist() == pytest.approx(
        [0.0, 0.0, np.cos(theta1) - np.cos(theta2)], abs=1e-15)
    assert bool(ref.conflict[2]) and not ref.conflict[1]
    # both ends are equally near the current attitude (psi = 0): the smaller angle
    assert float(ref.psi) == pytest.approx(-theta1, abs=1e-12)
    RN = an.frames.prv_to_dcm(np.array(Z), -theta1)
    np.testing.assert_allclose(ref.RN, RN, atol=1e-12)


def test_equidistant_points_give_the_smaller_angle_across_the_cut() -> None:
    two = ArcSet.points(np.array([-1.0, 1.0]))
    assert float(two.nearest(np.array(0.0))) == -1.0
    across = ArcSet.points(np.array([np.pi - 0.5, -np.pi + 0.5]))
    assert float(across.nearest(np.array(np.pi))) == pytest.approx(-np.pi + 0.5, abs=1e-15)
    arcs = ArcSet.from_arcs(np.array([-2.0, 1.0]), np.array([1.0, 1.0]), np.array([True, True]))
    assert float(arcs.nearest(np.array(0.0))) == -1.0  # the ends -1 and 1 tie


def test_eq38_point_is_in_the_first_set_and_nearest_the_second(rng) -> None:
    # against a brute force: the least distance to Theta over Psi's ends and a fine sampling
    # of Psi's arcs (ArcSet.distance to Theta's exact arcs)
    grid = np.linspace(-np.pi, np.pi, 4001)
    for _ in range(40):
        Psi = ArcSet.from_arcs(rng.uniform(-np.pi, np.pi, 2),
                               rng.uniform(0.0, 1.0, 2) * (rng.random(2) < 0.7), np.ones(2, bool))
        Theta = ArcSet.from_arcs(rng.uniform(-np.pi, np.pi, 2), rng.uniform(0.0, 1.5, 2),
                                 rng.random(2) < 0.8)
        psi = closest_to(Psi, Theta)
        assert bool(Psi.contains(psi[None])[0]), (Psi, Theta, psi)
        if Theta.is_empty():  # nothing to be near: an end of Psi is taken
            continue
        points = np.concatenate([grid[Psi.contains(grid)], np.ravel(Psi.to_list())])
        brute = Theta.distance(points).min()
        assert Theta.distance(psi[None])[0] <= brute + 1e-12, (Psi, Theta, psi)


@pytest.mark.parametrize("compiled", [True, False])
def test_both_ends_of_equal_least_violation_outside_two_arcs(compiled: bool) -> None:
    # the mirror: a keep-out cone leaves |psi| >= 1 (two arcs through pi), a keep-in cone
    # |psi| <= 0.5 then misses them, least violated at psi = -1 and +1 alike
    reqs = [an.Align(Z, Z), an.KeepOut(X, X, 1.0), an.KeepIn(X, X, 0.5)]
    ref = _reference(np.eye(3), reqs, None, compiled=compiled)
    np.testing.assert_allclose(ref.spaces[1].to_list(), [(-1.0, -1.0), (1.0, 1.0)], atol=1e-12)
    assert ref.violation.tolist() == pytest.approx([0.0, 0.0, np.cos(0.5) - np.cos(1.0)],
                                                   abs=1e-15)
    assert abs(float(ref.psi)) == pytest.approx(1.0, abs=1e-12)  # ends equal to rounding


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("h1,axis", [([0.6, 0.64, 0.48], 2), ([0.48, 0.6, 0.64], 0),
                                     ([0.64, 0.48, 0.6], 1)])
def test_exactly_anti_parallel_turns_half_a_turn_about_the_documented_perpendicular(
        compiled: bool, h1: list, axis: int) -> None:
    # h1 on -hR1 exactly: every half turn about an axis perpendicular to h1 aligns, and all of
    # them are equally near BN (trace -1); the one taken is about perpendicular(h1_N), the unit
    # cross product with the coordinate axis of h1's smallest component
    h1 = np.array(h1)
    ref = _reference(np.eye(3), [an.Align(h1, -h1)], None, compiled=compiled)
    e = np.cross(h1, np.eye(3)[axis])
    e /= np.linalg.norm(e)
    np.testing.assert_allclose(ref.RN, 2.0 * np.outer(e, e) - np.eye(3), atol=1e-15)
    assert float(ref.alignment_error) <= 1e-15


def test_eq38_of_a_large_batch_is_each_scenario_alone(rng) -> None:
    # more scenarios than one block of the compiled loop: each answer as if solved alone
    n = 1100
    Psi = ArcSet.from_arcs(rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(0.0, 1.0, (n, 2)),
                           np.ones((n, 2), bool))
    Theta = ArcSet.from_arcs(rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(0.0, 1.0, (n, 2)),
                             np.ones((n, 2), bool))
    batch = closest_to(Psi, Theta)
    for i in (0, 511, 512, 1023, 1024, 1099):
        one = closest_to(Psi.take(np.array([i])), Theta.take(np.array([i])))
        assert batch[i] == one[0], i
