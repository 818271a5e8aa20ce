"""Trades: answers that part at one level within tolerance and differ beyond it at a later
one (`verdict._trade`) or at the tie-break (`verdict._tie_trade`). Every field of the verdict
against figures computed here from the geometry: violations from each level's sinusoid in
closed form, slews by scipy.

The tie-break scenario: the alignment, then a keep-in cone met only on a narrow arc
|psi - 1| <= a of the aligned circle (a = 2e-3 rad, the cosine's slope at the arc's ends
r sin(a) = 1e-3). The truth is the arc's end nearer the current attitude (psi = 0 on this
circle); the candidate stands D = 5e-6 rad beyond it, outside the cone by about
1e-3 D = 5e-9 (within the 1e-8 tolerance) and nearer by several times the 1e-6 attitude
tolerance."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from comparisons import generators, verdict
from comparisons.solvers import Solution

M, R, PSI0, A = 0.2, 0.5, 1.0, 2e-3
LO = M + R * math.cos(A)  # the cone's cos(theta): met where cos(psi - PSI0) >= cos(A)
D = 5e-6
CONE = generators.requirement_on_circle("keep_in", M, R * math.cos(PSI0), R * math.sin(PSI0),
                                        theta=math.acos(LO), name="band")
SC = generators.aligned_scenario("tie-trade", [CONE])


def on_circle(psi: float) -> np.ndarray:
    return generators.on_aligned_circle(SC.BN, psi)


def slew(RN: np.ndarray) -> float:
    return float(Rotation.from_matrix(RN.T @ SC.BN).magnitude())


END = PSI0 - A  # the arc's end nearer psi = 0
CANDIDATE = END - D
SPENT = LO - (M + R * math.cos(CANDIDATE - PSI0))  # the candidate's violation of the cone


def test_the_construction() -> None:
    assert 4e-9 < SPENT < 1e-8 and slew(on_circle(END)) - slew(on_circle(CANDIDATE)) > 3e-6
    c = np.asarray(CONE.body_B) @ on_circle(END) @ np.asarray(CONE.inertial_N)
    assert c == pytest.approx(LO, abs=1e-14)


def stated_gain(reason: str) -> float:
    """The slew gain (rad) the reason states ("... to be <gain> rad nearer ...")."""
    return float(re.search(r"to be (\S+) rad nearer", reason).group(1))


def test_a_candidate_nearer_by_spending_a_level_is_a_trade_confirmed_by_the_held_truth() -> None:
    from comparisons.solvers.oracle import OracleSolver

    truth = OracleSolver().solve_one(SC)
    assert truth.certified and slew(truth.RN) == pytest.approx(slew(on_circle(END)), abs=1e-9)
    candidate = Solution("ok", RN=on_circle(CANDIDATE))
    v = verdict.judge(SC, candidate, truth)
    gain = slew(truth.RN) - slew(candidate.RN)
    assert v.outcome == "trade", v
    assert v.scenario == SC.name and v.level == 1 and v.level_name == "1:keep_in band"
    assert v.amount == pytest.approx(SPENT, rel=1e-3)
    assert v.details["gained"] == pytest.approx(gain, rel=1e-3)
    assert v.details["gainedlevel_name"] == "tie-break"
    assert v.details["slew_resolved_rad"] <= slew(candidate.RN) + SC.tolerances.attitude_rad
    assert stated_gain(v.reason) == pytest.approx(gain, rel=1e-2)


def test_without_a_truth_to_hold_the_nearer_candidate_says_the_tie_break_failed() -> None:
    # a truth with no evidence levels cannot be re-solved holding the candidate's values
    truth = Solution("ok", RN=on_circle(END), certified=True)
    candidate = Solution("ok", RN=on_circle(CANDIDATE))
    v = verdict.judge(SC, candidate, truth)
    assert v.outcome == "truth_uncertified", v
    assert v.scenario == SC.name and v.level == 2 and v.level_name == "tie-break"
    assert v.amount == pytest.approx(slew(candidate.RN) - slew(truth.RN), rel=1e-3)
    assert v.amount < -SC.tolerances.attitude_rad


# The alignment, a keep-in band met only on an arc of 4e-6 rad about psi = 0 (its cosine
# 0.2 + 0.5 cos(psi) >= 0.7 - 1e-12), then a keep-out 0.6 sin(psi) <= -0.3 violated on the
# whole circle: the exact answer is the arc's end at negative psi.
BAND_IN = generators.requirement_on_circle("keep_in", 0.2, 0.5, 0.0,
                                           theta=math.acos(0.7 - 1e-12))
BAND_OUT = generators.requirement_on_circle("keep_out", 0.0, 0.0, 0.6, theta=math.acos(-0.3))
BAND = generators.aligned_scenario("band", [BAND_IN, BAND_OUT])
BAND_END = math.acos((0.5 - 1e-12) / 0.5)  # the arc is |psi| <= BAND_END


def test_a_candidate_worse_than_the_truth_held_at_its_own_values_is_worse() -> None:
    """The truth spends 5e-9 of the band (within tolerance) to gain at the keep-out; the
    candidate holds the band exactly but stands at the arc's wrong end. Held at the
    candidate's own band value, the truth is the arc's other end, better at the keep-out by
    0.6 (sin(BAND_END) - sin(-BAND_END))."""
    spent = -math.acos((0.5 - 1e-12 - 5e-9) / 0.5)
    truth = Solution("ok", RN=on_circle(spent), certified=True, extra={"levels": []})
    candidate = Solution("ok", RN=on_circle(BAND_END))
    v = verdict.judge(BAND, candidate, truth)
    assert v.outcome == "worse", v
    assert v.scenario == BAND.name and v.level == 2 and v.level_name == "2:keep_out"
    assert v.amount == pytest.approx(1.2 * math.sin(BAND_END), rel=1e-4)
    assert v.details["parted_at"] == 1
    assert v.details["violations_resolved"][2] == pytest.approx(
        0.3 - 0.6 * math.sin(BAND_END), abs=1e-9)
    assert "0..1" in v.reason  # the levels held at the candidate's values


SPENT_END = -math.acos((0.5 - 1e-12 - 5e-9) / 0.5)  # the band's end spent by 5e-9
SPENT_GAIN = 0.6 * (math.sin(-BAND_END) - math.sin(SPENT_END))  # keep-out gained there


def test_a_candidate_that_spends_the_band_to_gain_at_the_keep_out_is_a_trade() -> None:
    truth = Solution("ok", RN=on_circle(-BAND_END), certified=True, extra={"levels": []})
    v = verdict.judge(BAND, Solution("ok", RN=on_circle(SPENT_END)), truth)
    assert v.outcome == "trade", v
    assert v.scenario == BAND.name and v.level == 1 and v.level_name == "1:keep_in"
    assert v.amount == pytest.approx(5e-9, rel=1e-3)
    assert v.details["gained"] == pytest.approx(SPENT_GAIN, rel=1e-3)
    assert v.details["gained_level"] == 2 and v.details["gainedlevel_name"] == "2:keep_out"
    assert "1:keep_in" in v.reason and "2:keep_out" in v.reason  # what was given, and gained


def test_a_parting_answer_without_a_truth_to_hold_is_not_judged() -> None:
    truth = Solution("ok", RN=on_circle(-BAND_END), certified=True)  # no evidence levels
    v = verdict.judge(BAND, Solution("ok", RN=on_circle(SPENT_END)), truth)
    assert v.outcome == "truth_uncertified" and v.scenario == BAND.name
    assert v.level == 2 and v.level_name == "2:keep_out"
    assert v.amount == pytest.approx(-SPENT_GAIN, rel=1e-3)
    assert v.details["parted_at"] == 1 and "no re-solve" in v.reason
