"""The xcheck command end to end: help, usage errors, solve, campaigns (resumed, on Dask),
figures, experiments, regression, exit codes 0/1/2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from comparisons import cli, frames, scenario

ROOT = Path(__file__).resolve().parents[2]
XCHECK = [sys.executable, "-m", "comparisons.cli"]
COMMANDS = ("run", "solve", "campaign", "figures", "experiment", "regress")


def xcheck(*argv: str, cwd: Path | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([*XCHECK, *argv], capture_output=True, text=True, cwd=cwd or ROOT,
                          timeout=timeout)


def test_help_lists_every_command(capsys):
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in COMMANDS:
        assert command in out
    assert "Exit codes" in out


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help(command, capsys):
    assert cli.main([command, "--help"]) == 0
    assert "usage: xcheck " + command in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["frobnicate"],
        ["campaign", "--random", "x"],
        ["campaign", "--chunk-size", "0", "--random", "2"],
        ["figures", "--which", "3"],
        ["campaign", "--workers", "-1", "--random", "2"],
    ],
)
def test_usage_errors_exit_2_with_one_line(argv, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0] and "Traceback" not in err[0]


def test_campaign_without_scenarios_is_bad_input(capsys, tmp_path):
    assert cli.main(["campaign", "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "scenarios" in err[0]


def test_solve_of_a_missing_or_broken_file_exits_2(tmp_path):
    broken = tmp_path / "broken.toml"
    broken.write_text('name = "x"\n[attitude]\nsigma_BN = [0.1, 0.2]\n')
    for path in (tmp_path / "missing.toml", broken):
        done = xcheck("solve", str(path))
        assert done.returncode == 2, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in done.stderr
