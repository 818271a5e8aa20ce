"""Adversarial search: the parametrisation reaches singular geometry exactly and down to the
last bit, the objective is the candidate's excess over the truth, and a deliberately broken
candidate's known faults (the printed Eq. 7) are found, replayed and logged resumably."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from comparisons import cli, frames, metrics, search, shrink, variants
from comparisons.errors import InputError
from comparisons.solvers import Solution

HERE = Path(__file__).parent
BROKEN = "broken_eq7:solve"
IDENTITY_FRAMES = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0]  # Shoemake (u1, u2, u3) = (1, 0, 0): q = 1


@pytest.fixture(autouse=True)
def _broken_importable(monkeypatch):
    monkeypatch.syspath_prepend(str(HERE))


def point(**coords):
    x = np.full(search.DIM, 0.3)
    x[17], x[18] = 0.1, 0.4  # free K = 0.4
    x[28:34] = IDENTITY_FRAMES
    for k, v in coords.items():
        x[int(k[1:])] = v
    return x


def angle(u, v):
    return math.atan2(np.linalg.norm(np.cross(u, v)), float(np.dot(u, v)))


def test_pins_hold_exactly_and_offsets_are_the_angles_asked_for():
    s = search.scenario_of(point(x11=0.7, x12=1.0))  # a_B on -h1_B exactly
    align, power = s.requirements
    assert power.body_B == tuple(-c for c in align.body_B)
    for t in (3 / 17, 6 / 17, 12 / 17, 15 / 17):
        s = search.scenario_of(point(x12=t, x15=t))
        align, power = s.requirements
        want = 0.5 * math.pi * 10 ** (-17 * t)
        assert angle(power.body_B, align.body_B) == pytest.approx(want, rel=1e-6, abs=3e-16)
        assert angle(power.inertial_N, align.inertial_N) == pytest.approx(want, rel=1e-6,
                                                                           abs=3e-16)
    # the current attitude's h1 on hR1 to rounding
    s = search.scenario_of(point(x9=1.0))
    h1_N = s.BN.T @ np.array(s.requirements[0].body_B)
    assert angle(h1_N, s.requirements[0].inertial_N) < 1e-15


def test_frames_and_order_and_family_are_what_the_point_says():
    x = point()
    base = search.scenario_of(x)
    x[28:34] = [0.2, 0.7, 0.4, 0.9, 0.1, 0.6]
    turned = search.scenario_of(x)
    # the same physics: an attitude's violations agree in both frames
    RN = frames.prv(np.array([0.0, 0.6, 0.8]), 0.7)
    Q_B, Q_N = search._rotation(x[28:31]), search._rotation(x[31:34])
    again = variants.rotate_scenario(base, Q_B, Q_N, turned.name)
    assert again.BN == pytest.approx(turned.BN, abs=1e-14)
    for r, t in zip(again.requirements, turned.requirements, strict=True):
        assert r.body_B == pytest.approx(t.body_B, abs=1e-15)
        assert r.inertial_N == pytest.approx(t.inertial_N, abs=1e-15)
    assert metrics.evaluate(turned, Q_B @ RN @ Q_N.T)["violations"] == pytest.approx(
        metrics.evaluate(base, RN)["violations"], abs=1e-14)
    assert search.scenario_of(point(x0=0.8)).order == ("power", "align")
    s3 = search.scenario_of(point(x20=0.9, x24=0.7), family="section3")
    assert s3.power.K == 0.0 and s3.order[2] == "keep_in"
    assert s3.requirements[2].inertial_N == tuple(-c for c in s3.power.inertial_N)
    with pytest.raises(InputError):
        search.scenario_of([0.5] * 3)


def test_excess_is_the_first_differing_level_or_no_attitude():
    s = search.scenario_of(point())
    (truth,) = search_solve("analytic", [s])
    assert search.excess(s, truth, truth)[0] == 0.0
    e, outcome, level = search.excess(s, Solution("failed"), truth)
    assert (e, outcome, level) == (shrink.NO_ATTITUDE, "solver_error", None)
    # turning the answer 1e-3 rad off hR1 costs the alignment exactly that
    align = s.requirements[0]
    axis = np.cross(align.body_B, [0.0, 0.0, 1.0])
    off = Solution("ok", frames.prv(axis / np.linalg.norm(axis), 1e-3) @ truth.RN)
    e, outcome, level = search.excess(s, off, truth)
    assert (outcome, level) == ("worse", 0)
    assert e == pytest.approx(1e-3 - metrics.evaluate(s, truth.RN)["alignment_rad"], rel=1e-6)


def search_solve(name, scenarios):
    from comparisons.campaign import solve_safely

    return solve_safely(name, scenarios)


def test_search_finds_the_printed_eq7_faults_and_replays_them(tmp_path):
    config = search.SearchConfig(BROKEN, "analytic", "general", seed=2, population=16)
    result = search.run_search(config, tmp_path / "s", budget_evals=64, workers=0)
    assert len(result.evaluations) == 64
    worst = result.worst()
    assert worst and worst[0]["excess"] >= 1e-4
    # where errata 11 says the printed form fails: h1 nearly (anti)parallel to hR1 in the
    # current attitude
    for e in worst[:3]:
        s = search.scenario_of(e["x"])
        align = next(r for r in s.requirements if r.kind == "align")
        h1_N = s.BN.T @ np.array(align.body_B)
        assert abs(float(h1_N @ np.array(align.inertial_N))) > 1 - 1e-6
    summary = json.loads((tmp_path / "s" / "summary.json").read_text())
    first = tmp_path / "s" / summary["worst"][0]["file"]
    assert first.exists() and (tmp_path / "s" / summary["worst"][0]["shrunk"]).exists()
    assert (tmp_path / "s" / "convergence.png").stat().st_size > 1000
    # the reproducer replays as a campaign against the oracle: a disagreement
    code = cli.main(["campaign", "--scenario", str(first), "--solver", BROKEN, "--workers", "0",
                     "--quiet", "--out", str(tmp_path / "replay")])
    assert code == 1


@pytest.mark.parametrize("method", search.METHODS)
def test_search_is_deterministic_and_resumes_from_its_log(tmp_path, method):
    config = search.SearchConfig(BROKEN, "analytic", "general", seed=5, population=8,
                                 method=method)
    whole = search.run_search(config, tmp_path / "a", budget_evals=24, workers=0)
    search.run_search(config, tmp_path / "b", budget_evals=8, workers=0)
    resumed = search.run_search(config, tmp_path / "b", budget_evals=24, workers=0)
    assert [e["key"] for e in resumed.evaluations] == [e["key"] for e in whole.evaluations]
    assert [e["excess"] for e in resumed.evaluations] == [e["excess"] for e in whole.evaluations]
    lines = (tmp_path / "b" / search.LOG).read_text().splitlines()
    header = json.loads(lines[0])
    assert header["schema_version"] == search.SCHEMA_VERSION and header["code"]["attref-xcheck"]
    assert len(lines) == 1 + 24  # nothing evaluated twice
    other = search.SearchConfig(BROKEN, "analytic", "general", seed=6, population=8,
                                method=method)
    with pytest.raises(InputError):
        search.run_search(other, tmp_path / "b", budget_evals=8, workers=0)
    with pytest.raises(InputError, match="method"):
        search.run_search(search.SearchConfig(BROKEN, "analytic", method="annealing"),
                          tmp_path / "c", budget_evals=8, workers=0)


def test_search_command_needs_a_budget_and_names_bad_input(tmp_path, capsys):
    assert cli.main(["search", "--solver", "analytic", "--out", str(tmp_path)]) == 2
    assert "budget" in capsys.readouterr().err
    assert cli.main(["search", "--solver", "nonsense", "--budget-evals", "4",
                     "--out", str(tmp_path)]) == 2
    assert cli.main(["search", "--solver", "analytic", "--budget-seconds", "-1"]) == 2
