"""Every field of a verdict is the figure its branch states, against values computed here from
the geometry (closed forms, scipy slews): the scenario's name, the level and its name, the
amount, the details; and the helpers a verdict is built from (`rounding_spreads` in closed
form for each class of level, `truth_figures`, `level_name`, `write_reproducer`).

The geometry: the alignment, then maximum power (K = 0) whose cosine on the aligned circle is
f = M + P cos(psi) + Q sin(psi) with two roots (as in test_verdict.py, built here on its own).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from comparisons import generators, scenario, verdict
from comparisons.solvers import Solution

M, P, Q = 0.1, -0.5, 0.3
R, PSI0 = math.hypot(P, Q), math.atan2(Q, P)
ROOTS = (PSI0 - math.acos(-M / R), PSI0 + math.acos(-M / R))
S = generators.coefficients_scenario("two-roots", M - P, 2 * Q, M + P, 0.0)


def on_circle(psi: float) -> np.ndarray:
    return generators.on_aligned_circle(S.BN, psi)


def slew(RN: np.ndarray) -> float:
    return float(Rotation.from_matrix(RN.T @ S.BN).magnitude())


def ok(RN: np.ndarray, **kw) -> Solution:
    return Solution("ok", RN=RN, **kw)


NEAR, FAR = sorted((on_circle(x) for x in ROOTS), key=slew)
CROSSING = verdict.ROUNDING / math.sqrt(R * R - M * M)
"""How far rounding moves a root of f: ROUNDING over |df/dpsi| = sqrt(R^2 - M^2) there."""


def test_a_nearer_candidate_than_the_truth_states_its_slew_excess_and_the_spread() -> None:
    v = verdict.judge(S, ok(NEAR), ok(FAR, certified=True))
    excess = slew(NEAR) - slew(FAR)
    assert v.outcome == "truth_uncertified" and v.scenario == S.name
    assert v.level == 2 and v.level_name == "tie-break"
    assert v.amount == pytest.approx(excess, rel=1e-9) and excess < -1e-3
    assert v.details["slew_excess_rad"] == pytest.approx(excess, rel=1e-9)
    assert v.details["rounding_spread_rad"] == pytest.approx(CROSSING, rel=1e-6, abs=0.0)
    for side, RN in (("candidate", NEAR), ("truth", FAR)):
        assert v.details[f"slew_{side}_rad"] == pytest.approx(slew(RN), abs=1e-12)
        assert v.details[f"violations_{side}"] == pytest.approx([0.0, 0.0], abs=1e-12)


def test_a_worse_level_keeps_the_distance_and_both_violation_vectors() -> None:
    off, root = on_circle(ROOTS[0] + 1e-3), on_circle(ROOTS[0])
    v = verdict.judge(S, ok(off), ok(root, certified=True))
    assert v.outcome == "worse" and v.level == 1
    distance = Rotation.from_matrix(off.T @ root).magnitude()
    assert v.details["distance_rad"] == pytest.approx(distance, rel=1e-9)
    psi = ROOTS[0] + 1e-3
    assert v.details["violations_candidate"][1] == pytest.approx(
        abs(M + P * math.cos(psi) + Q * math.sin(psi)), rel=1e-9)
    assert v.details["violations_truth"] == pytest.approx([0.0, 0.0], abs=1e-12)


def test_a_farther_candidate_is_worse_at_the_tie_break_level_by_its_slew_excess() -> None:
    v = verdict.judge(S, ok(FAR), ok(NEAR, certified=True))
    excess = slew(FAR) - slew(NEAR)
    assert v.outcome == "worse" and v.level == len(S.requirements)
    assert v.level_name == "tie-break" and v.amount == pytest.approx(excess, rel=1e-9)
    assert v.details["slew_excess_rad"] == pytest.approx(excess, rel=1e-9)


def test_the_branches_of_the_tie_break_name_their_scenario() -> None:
    uncertified = ok(NEAR, certified=True, extra={"tie_break_certified": False})
    v = verdict.judge(S, ok(FAR), uncertified)
    assert (v.outcome, v.scenario) == ("tie", S.name)
    m = verdict.solution_metrics(S, ok(NEAR))
    slewless = {**m, "slew_rad": math.nan}
    for m_c, m_t, outcome in ((slewless, m, "solver_error"), (m, slewless, "truth_uncertified")):
        v = verdict.judge_metrics(S, ok(NEAR), ok(NEAR, certified=True), m_c, m_t)
        assert (v.outcome, v.scenario) == (outcome, S.name)


def test_a_truth_that_cannot_judge_keeps_the_candidates_metrics() -> None:
    candidate = ok(NEAR)
    failed = verdict.judge(S, candidate, Solution("failed"))
    assert failed.outcome == "truth_uncertified" and "failed" in failed.reason
    m = verdict.solution_metrics(S, ok(NEAR))
    bad = {**m, "requirements": [{**m["requirements"][0], "violation": math.nan},
                                 *m["requirements"][1:]]}
    not_a_number = verdict.judge_metrics(S, candidate, ok(NEAR, certified=True), m, bad)
    assert not_a_number.outcome == "truth_uncertified"
    for v in (failed, not_a_number):
        assert v.details["candidate"]["slew_rad"] == pytest.approx(slew(NEAR), abs=1e-12)


def test_a_candidate_that_is_not_a_number_names_its_metrics_and_keeps_them() -> None:
    m = verdict.solution_metrics(S, ok(NEAR))
    bad = {**m, "requirements": [{**m["requirements"][0], "angle_rad": math.nan},
                                 *m["requirements"][1:]]}
    v = verdict.judge_metrics(S, ok(NEAR), ok(NEAR, certified=True), bad, m)
    assert v.outcome == "solver_error" and "0:align angle_rad" in v.reason
    assert v.details["candidate"]["slew_rad"] == pytest.approx(slew(NEAR), abs=1e-12)


def test_a_candidate_better_than_the_truth_keeps_the_distance() -> None:
    off = on_circle(ROOTS[0] + 0.01)
    v = verdict.judge(S, ok(on_circle(ROOTS[0])), ok(off, certified=True))
    assert v.outcome == "truth_uncertified" and v.level == 1
    distance = Rotation.from_matrix(off.T @ on_circle(ROOTS[0])).magnitude()
    assert v.details["distance_rad"] == pytest.approx(distance, rel=1e-9)


def test_an_uncertified_truth_names_only_its_uncertified_levels_with_their_notes() -> None:
    levels = [{"index": 0, "kind": "align"},  # says nothing against itself: not listed
              {"index": 1, "kind": "power", "certified": False, "gap": 3e-7,
               "status": "Solve_Succeeded", "note": "two minimisers"}]
    v = verdict.judge(S, ok(NEAR), ok(NEAR, certified=False, extra={"levels": levels}))
    assert v.outcome == "truth_uncertified"
    assert "1:power" in v.reason and "two minimisers" in v.reason and "0:align" not in v.reason


def test_truth_figures_are_zero_where_a_level_gives_no_rounding_figure() -> None:
    levels = [{"index": 0, "kind": "align"},
              {"index": 1, "kind": "power", "certified": False, "status": "ill_conditioned",
               "rounding": 2e-9}]
    assert verdict.truth_figures(ok(NEAR, certified=False, extra={"levels": levels})) == \
        [0.0, 2e-9]
    assert verdict.truth_figures(ok(NEAR, certified=True, extra={"levels": levels[:1]})) == [0.0]


def test_rounding_spreads_in_closed_form_for_each_kind_of_level() -> None:
    """Met on the whole circle: 0; crossing a bound with slope s: ROUNDING / s; violated on
    the whole circle (a minimiser at an extremum): sqrt(2 ROUNDING / amplitude)."""
    eps = 1e-5
    met = generators.requirement_on_circle("keep_in", 0.3, 0.1, 0.2, theta=math.acos(0.0))
    power = generators.requirement_on_circle("power", M, P, Q, K=0.0)
    flat = generators.requirement_on_circle("keep_out", 0.8, eps, 0.0, theta=1.0)
    sc = generators.aligned_scenario("spreads", [met, power, flat])
    spreads = verdict.rounding_spreads(sc)
    assert spreads[:3] == [0.0, 0.0, pytest.approx(CROSSING, rel=1e-6, abs=0.0)]
    assert spreads[3] == pytest.approx(math.sqrt(2 * verdict.ROUNDING / eps), rel=1e-6)


def test_the_array_level_is_named_array() -> None:
    assert verdict.level_name(S, len(S.requirements)) == "array"
    assert verdict.level_name(S, 1) == "1:power array"


def test_a_reproducer_makes_its_folder_and_is_named_after_its_scenario(tmp_path) -> None:
    v = verdict.judge(S, ok(FAR), ok(NEAR, certified=True))
    path = verdict.write_reproducer(S, v, tmp_path / "deep" / "er")
    assert path.name == "two-roots.toml"
    back = scenario.load(path)
    assert back.requirements == S.requirements and "tie-break" in back.notes
    again = verdict.write_reproducer(S, v, tmp_path / "deep" / "er")  # the folder exists now
    assert again == path
