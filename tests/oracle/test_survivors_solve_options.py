"""oracle.solve's documented options and levels against independent figures: no multistart
at all (starts = 0) is allowed and still certifies a problem its warm starts and bound settle;
a start_RN is a warm start only; without the tie-break the local optima are the last level's;
the top-priority alignment is the trivial level; the tie-break level's value is
1 - (q . q_BN)^2 = sin^2(theta / 2), theta the slew from [BN] (by scipy), a value above its
bound is never called inconsistent, and a gap above cert_tol is uncertified and says so (off the
aligned circle, whose ends certify by themselves); a
held alignment limit is the octagon circumscribing its cone; two exact alignments held, or an
alignment and an exact anti-alignment, fix the attitude, which certifies or pins every later
level; an exact anti-alignment first is held in its regular form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import oracle
from oracle import Problem, Requirement
from oracle.attitude import (
    angle_between,
    attitude_distance,
    dcm_from_quaternion,
    prv,
    quaternion_from_dcm,
)
from oracle.lexicographic import BOUND_TOL

X, Y, Z = np.eye(3)
BN = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix().T
# the thrust axis z on inertial x, then a drive axis y kept within 0.1 of the Sun's plane
PROBLEM = Problem([Requirement.align(Z, X), Requirement.power(Y, np.array([0.6, 0.0, 0.8]),
                                                              K=0.1)], BN)


def slew(RN: np.ndarray) -> float:
    return float(Rotation.from_matrix(RN.T @ BN).magnitude())


def test_no_multistart_is_a_valid_option_and_changes_no_answer() -> None:
    default, bare = oracle.solve(PROBLEM), oracle.solve(PROBLEM, starts=0)
    assert bare.certified and bare.tie_break_certified
    assert attitude_distance(bare.q_RN, default.q_RN) < 1e-9
    top = default.levels[0]  # the top alignment: the smallest rotation, its trivial bound 0
    assert top.status == "trivial" and top.bound == 0.0 and top.gap == top.value


def test_a_start_attitude_is_only_a_warm_start() -> None:
    default = oracle.solve(PROBLEM)
    started = oracle.solve(PROBLEM, start_RN=prv(Z, 1.0))
    assert started.certified and attitude_distance(started.q_RN, default.q_RN) < 1e-9
    with pytest.raises(oracle.InputError) as info:
        oracle.solve(PROBLEM, held=3)  # not a sequence
    assert info.value.field == "held"


def test_the_tie_break_value_is_the_slew_measure_of_the_answer() -> None:
    sol = oracle.solve(PROBLEM)
    tie = sol.tie_break
    assert tie.certified and "uncertified" not in tie.note
    assert tie.gap >= -BOUND_TOL and tie.status != "inconsistent"
    assert "inconsistent" not in tie.note
    assert tie.value == pytest.approx(math.sin(0.5 * slew(sol.RN)) ** 2, abs=1e-12)
    assert tie.violation == pytest.approx(tie.value, abs=1e-12) and tie.hold_excess <= 1e-12


def test_a_tie_break_gap_above_cert_tol_is_uncertified_and_says_so() -> None:
    # the power requirement alone: its held set is not the aligned circle, whose ends would
    # certify the tie-break whatever the bound's gap
    power_only = Problem([PROBLEM.requirements[1]], BN)
    sol = oracle.solve(power_only, cert_tol=0.0, starts=0)  # no gap certifies but zero
    tie = sol.tie_break
    assert tie.gap > 0.0 and not tie.certified and not sol.tie_break_certified
    assert "uncertified" in tie.note
    assert sol.certified  # the requirement level: zero gap (the power level is met)
    assert oracle.solve(power_only).tie_break_certified  # the default cert_tol covers the gap


@pytest.mark.parametrize("reqs", [
    [Requirement.align(Z, X)],
    [Requirement.align(Z, X), Requirement.keep_out(Y, Z, 1.0)],
])
def test_without_the_tie_break_the_local_optima_are_the_last_levels(reqs) -> None:
    sol = oracle.solve(Problem(reqs, BN), tie_break=False)
    assert sol.tie_break is None and sol.local_optima
    for q in sol.local_optima:
        RN = dcm_from_quaternion(q)
        assert angle_between(Z, RN @ X) < 1e-9  # every optimum keeps the first level
        assert Problem(reqs, BN).violations(RN)[-1] <= sol.levels[-1].value + 1e-12


def test_a_held_alignment_limit_is_an_octagon_about_its_cone() -> None:
    """held: an alignment limit (rad) is held within the octagon circumscribing that cone, out
    to limit / cos(pi / 8); the level's value is the cosine form of that outer angle."""
    limit = 1e-3
    sol = oracle.solve(PROBLEM, held=[limit])
    outer = limit / math.cos(math.pi / 8)
    assert sol.levels[0].status == "held"
    assert sol.levels[0].value == pytest.approx(1.0 - math.cos(outer), rel=1e-9)
    # the rows hold to HOLD_SLACK = 1e-13 in cosine, about 1e-13 / sin(outer) = 1e-10 rad
    assert angle_between(Z, sol.RN @ X) <= outer + 1e-10


def test_two_exact_alignments_held_certify_every_later_level() -> None:
    problem = Problem([Requirement.align(Z, X), Requirement.align(X, Y),
                       Requirement.keep_out(Y, Z, 1.0)], BN)
    sol = oracle.solve(problem, held=[0.0, 0.0])
    assert sol.certified and sol.tie_break_certified
    assert [lv.value for lv in sol.levels[:2]] == [0.0, 0.0]  # held exactly: no error at all
    assert angle_between(Z, sol.RN @ X) < 1e-12 and angle_between(X, sol.RN @ Y) < 1e-12


def test_an_exact_anti_alignment_after_the_alignment_pins_the_later_levels() -> None:
    # z on z, then x kept out of a cone of pi about x: x on -x, the half turn about z
    problem = Problem([Requirement.align(Z, Z), Requirement.keep_out(X, X, math.pi),
                       Requirement.keep_in(Y, Y, 0.5)], prv(Z, 0.7))
    sol = oracle.solve(problem)
    assert sol.certified and sol.levels[2].status == "pinned"
    assert sol.tie_break.status == "pinned" and sol.tie_break.kind == "tie_break"
    assert attitude_distance(sol.q_RN, quaternion_from_dcm(prv(Z, math.pi))) < 1e-12


def test_an_exact_anti_alignment_first_is_held_in_the_regular_form() -> None:
    """x kept out of a cone of pi about x (x on -x, optimum 0) first: it is held exactly by
    the regular rows of -x (whose gradients do not vanish there), the power level is met by
    the held level's optimum projected onto its band (no solve), and the tie-break over the
    attitudes left certifies."""
    problem = Problem([Requirement.keep_out(X, X, math.pi), PROBLEM.requirements[1]], BN)
    sol = oracle.solve(problem)
    anti, power = sol.levels
    assert anti.value == 0.0 and sol.violations[0] <= 1e-15
    assert power.status == "warm start met" and power.solves == 0 and power.value == 0.0
    tie = sol.tie_break
    assert tie.certified and tie.status != "inconsistent"
