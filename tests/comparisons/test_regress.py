"""Regression baseline: the diff is readable and complete; the committed verdicts still hold."""

from __future__ import annotations

import json

import pytest

from comparisons import regress
from comparisons.campaign import CampaignSpec, Source
from comparisons.errors import InputError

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
