"""`xcheck experiment --wahba`: weighted least squares against priorities, per weight ratio."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from comparisons import experiment, peers
from comparisons.solvers import wahba

ROOT = Path(__file__).resolve().parents[2]
RATIOS = (1.0, 1e2, 1e4, 1e6, math.inf)


@pytest.fixture(scope="module")
def study() -> dict:
    return experiment.weight_experiment(5, seed=3, ratios=RATIOS)


def test_primary_error_per_ratio_is_the_closed_form(study: dict) -> None:
    # the largest alignment error of the weighted answers against the two-observation closed
    # form tan x = sin r / (w + cos r), an independent truth of the weighted optimum
    scenarios = peers.random_two_vector(5, seed=3)
    for row in study["rows"][:-1]:
        expected = max(wahba.primary_error(s, row["weight_ratio"]) for s in scenarios)
        assert row["primary_error_max_rad"] == pytest.approx(expected, rel=1e-6)


def test_finite_weights_break_the_primary_and_the_infinite_weight_agrees(study: dict) -> None:
    finite, infinite = study["rows"][:-1], study["rows"][-1]
    for row in finite[:3]:  # primary errors of 1e-4 rad and more: beyond alignment_rad
        assert row["counts"] == {"worse:0:align primary": 5}
    errors = [row["primary_error_max_rad"] for row in finite]
    assert errors == sorted(errors, reverse=True)
    assert infinite["counts"] == {"agree": 5}


def test_the_command_writes_the_table_and_the_plot(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-m", "comparisons.cli", "experiment", "--wahba",
                          "--random", "3", "--out", str(tmp_path)], cwd=ROOT,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert "| weight ratio |" in out.stdout
    result = json.loads((tmp_path / "weights.json").read_text())
    assert [r["weight_ratio"] for r in result["rows"]][-1] == "inf"
    assert (tmp_path / "weights.png").stat().st_size > 10_000
