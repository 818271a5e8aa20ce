"""Regression baseline: the diff is readable and complete; the committed verdicts still hold."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from comparisons import regress, schemas
from comparisons.campaign import CampaignSpec, Source
from comparisons.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
SPEC = CampaignSpec("t", (Source("edge_cases"),), ("analytic",))


def row(sid, solver, outcome, level=None):
    return {"scenario": sid, "solver": solver, "verdict": {"outcome": outcome, "level": level}}


def test_table_labels_carry_the_level():
    table = regress.verdict_table([row("a", "x", "agree"), row("a", "y", "worse", 2)])
    assert table == {"a": {"x": "agree", "y": "worse@2"}}


def test_diff_names_every_change_and_nothing_else():
    old = {"a": {"x": "agree", "y": "agree"}, "b": {"x": "tie"}}
    new = {"a": {"x": "agree", "y": "worse@1"}, "c": {"x": "agree"}}
    assert regress.diff(old, new) == [
        "a [y]: agree -> worse@1",
        "b [x]: tie -> (absent)",
        "c [x]: (absent) -> agree",
    ]
    assert regress.diff(old, old) == []


def test_baseline_round_trip_and_spec_guard(tmp_path):
    table = {"s1": {"analytic": "agree"}, "s0": {"analytic": "worse@1"}}
    path = regress.save_baseline(table, SPEC, tmp_path)
    assert json.loads(path.read_text())["verdicts"] == table
    rows = [row("s0", "analytic", "worse", 1), row("s1", "analytic", "tie")]
    assert regress.compare(rows, SPEC, tmp_path) == ["s1 [analytic]: agree -> tie"]
    other = CampaignSpec("u", SPEC.sources, SPEC.solvers)
    assert "another campaign spec" in regress.compare(rows, other, tmp_path)[0]


def test_missing_or_broken_baseline_is_an_input_error(tmp_path):
    with pytest.raises(InputError) as err:
        regress.load_baseline(tmp_path)
    assert err.value.field == "baseline"
    (tmp_path / regress.BASELINE_FILE).write_text("{not json")
    with pytest.raises(InputError):
        regress.load_baseline(tmp_path)


def metric_rows(alignment: float, slew: float) -> list[dict]:
    return [{"scenario": "s0", "solver": "analytic", "verdict": {"outcome": "agree"},
             "metrics": {"alignment_rad": alignment, "slew_rad": slew}}]


@pytest.mark.parametrize("metric", ["alignment_rad", "slew_rad"])
def test_a_metric_drift_above_its_threshold_fails_and_one_below_passes(tmp_path, metric):
    rows = metric_rows(2e-16, 1.25)
    regress.save_baseline(regress.verdict_table(rows), SPEC, tmp_path, regress.metric_table(rows))
    atol, rtol = regress.THRESHOLDS[metric]
    old = rows[0]["metrics"][metric]
    limit = atol + rtol * abs(old)
    for factor, drifts in ((0.5, False), (2.0, True)):
        moved = metric_rows(2e-16, 1.25)
        moved[0]["metrics"][metric] = old + factor * limit
        changes, drift = regress.compare_all(moved, SPEC, tmp_path)
        assert changes == []
        if drifts:
            assert len(drift) == 1 and drift[0].startswith(f"s0 [analytic] {metric}: ")
            assert f"threshold {atol:g} + {rtol:g} x |old|" in drift[0]
        else:
            assert drift == []


def test_a_metric_that_appears_or_disappears_is_a_drift(tmp_path):
    rows = metric_rows(2e-16, 1.25)
    regress.save_baseline(regress.verdict_table(rows), SPEC, tmp_path, regress.metric_table(rows))
    del rows[0]["metrics"]["slew_rad"]
    rows[0]["metrics"]["keep_margin_rad"] = 0.5
    _, drift = regress.compare_all(rows, SPEC, tmp_path)
    assert drift == ["s0 [analytic] keep_margin_rad: (absent) -> 0.5",
                     "s0 [analytic] slew_rad: 1.25 -> (absent)"]


def test_regress_json_names_each_change_and_drift_and_fits_its_schema(tmp_path):
    """One verdict changed, one metric moved by twice its threshold, one within it, one gone:
    the JSON lists exactly the change and the two drifts, with the values as stored."""
    rows = [*metric_rows(2e-16, 1.25), {"scenario": "s1", "solver": "analytic",
                                         "verdict": {"outcome": "agree"}, "metrics": {}}]
    rows[0]["metrics"]["incidence_rad"] = 0.5
    regress.save_baseline(regress.verdict_table(rows), SPEC, tmp_path, regress.metric_table(rows))

    def limit(metric, old):
        atol, rtol = regress.THRESHOLDS[metric]
        return atol + rtol * abs(old)

    moved = metric_rows(2e-16, 1.25 + 2 * limit("slew_rad", 1.25))
    del moved[0]["metrics"]["alignment_rad"]
    moved[0]["metrics"]["incidence_rad"] = 0.5 + 0.5 * limit("incidence_rad", 0.5)
    moved.append({"scenario": "s1", "solver": "analytic", "verdict": {"outcome": "worse",
                                                                      "level": 2}, "metrics": {}})
    found = regress.comparison(moved, SPEC, tmp_path)
    doc = json.loads(json.dumps(regress.output(found, tmp_path / "run", tmp_path, 1),
                                allow_nan=False))
    schemas.validate("regress-output", doc)
    assert doc["schema_version"] == schemas.SCHEMA_VERSION and doc["code"]["attref-xcheck"]
    assert (doc["exit_code"], doc["updated"], doc["spec_matches"]) == (1, False, True)
    assert doc["verdicts_changed"] == [{"scenario": "s1", "solver": "analytic",
                                        "baseline": "agree", "current": "worse@2"}]
    assert [(d["metric"], d["baseline"], d["current"]) for d in doc["metrics_drifted"]] == [
        ("alignment_rad", 2e-16, None), ("slew_rad", 1.25, moved[0]["metrics"]["slew_rad"])]
    assert (doc["metrics_drifted"][1]["atol"], doc["metrics_drifted"][1]["rtol"]) == \
        regress.THRESHOLDS["slew_rad"]
    other = regress.comparison(moved, CampaignSpec("u", SPEC.sources, SPEC.solvers), tmp_path)
    assert not other["spec_matches"] and not other["verdicts_changed"]
    schemas.validate("regress-output", regress.output(other, tmp_path, tmp_path, 1))
    with pytest.raises(InputError):  # exit 0 with a change listed is not a valid document
        schemas.validate("regress-output", {**doc, "exit_code": 0})


def test_every_metric_of_a_campaign_row_has_a_stated_threshold(regression):
    _, out = regression
    rows = [json.loads(x) for x in (out / "results.jsonl").read_text().splitlines()]
    names = {m for per in regress.metric_table(rows).values() for v in per.values() for m in v}
    assert names and names <= set(regress.THRESHOLDS)


@pytest.fixture(scope="module")
def regression(tmp_path_factory):
    """`xcheck regress --json` against the committed baseline, run once for this module."""
    out = tmp_path_factory.mktemp("regression")
    done = subprocess.run(
        [sys.executable, "-m", "comparisons.cli", "regress", "--quiet", "--json", "--out",
         str(out)], capture_output=True, text=True, cwd=ROOT, timeout=600,
    )
    return done, out


def test_solver_verdicts_match_the_committed_baseline(regression):
    done, out = regression
    assert done.returncode == 0, (
        "verdicts changed; if deliberate, run `xcheck regress --update`:\n" + done.stderr
    )
    assert "0 verdicts changed, 0 metrics drifted" in done.stderr
    doc = json.loads(done.stdout)  # the JSON alone on stdout
    schemas.validate("regress-output", doc)
    assert (doc["exit_code"], doc["spec_matches"], doc["verdicts_changed"],
            doc["metrics_drifted"]) == (0, True, [], [])
    assert doc["directory"] == str(out) and doc["baseline"] == str(regress.BASELINE)


def test_a_changed_verdict_shows_as_one_readable_line(regression, tmp_path):
    _, out = regression
    rows = [json.loads(x) for x in (out / "results.jsonl").read_text().splitlines()]
    table = regress.verdict_table(rows)
    sid = sorted(table)[0]
    table[sid]["analytic"] = "worse@1" if table[sid]["analytic"] != "worse@1" else "agree"
    regress.save_baseline(table, regress.REGRESSION_SPEC, tmp_path)
    changes = regress.compare(rows, regress.REGRESSION_SPEC, tmp_path)
    assert len(changes) == 1 and changes[0].startswith(f"{sid} [analytic]: ")


def test_regress_refuses_to_clear_a_folder_that_is_not_a_campaign(tmp_path):
    (tmp_path / "precious.txt").write_text("keep me")
    with pytest.raises(InputError) as err:
        regress.run(tmp_path)
    assert err.value.field == "out" and (tmp_path / "precious.txt").exists()
