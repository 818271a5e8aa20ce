"""A campaign folder belongs to one campaign and one process at a time: names that are not
plain folder names are refused, a non-empty folder that is not a campaign's is refused,
`--fresh` removes only what the campaign wrote, and a second process on a running campaign's
folder exits 2 naming the holder (a dead holder's lock is taken over)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from comparisons import campaign, cli
from comparisons.errors import InputError
from tests.reliability.reliability_helpers import ROOT

K_SWEEP = ["--k-sweep", "0.2", "0.1", "-0.3", "2", "--truth", "sampling", "--workers", "0",
           "--quiet"]


def rows_without_times(folder: Path) -> list[dict]:
    return [{k: v for k, v in json.loads(line).items() if "seconds" not in k and k != "checksum"}
            for line in (folder / campaign.RESULTS).read_text().splitlines()]


@pytest.mark.parametrize("name", ["..", ".", "", "a/b", "..\\x", "bell\a", "new\nline",
                                  "tab\tname", "lone\udc80surrogate", "n" * 101])
def test_names_that_are_not_plain_folder_names_are_refused(tmp_path, monkeypatch, capsys, name):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("mine")
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "other").write_text("mine too")
    assert cli.main(["campaign", "--name", name, *K_SWEEP, "--fresh"]) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "name" in err
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["keep.txt", "other", "runs"]


def test_a_non_empty_folder_that_is_not_a_campaign_is_refused(tmp_path, capsys):
    (tmp_path / "thesis.tex").write_text("years of work")
    for extra in ([], ["--fresh"]):
        assert cli.main(["campaign", *K_SWEEP, "--out", str(tmp_path), *extra]) == cli.EXIT_INPUT
        assert "not a campaign folder" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["thesis.tex"]


def test_fresh_removes_only_what_the_campaign_wrote(tmp_path):
    out = tmp_path / "out"
    args = ["campaign", *K_SWEEP, "--out", str(out), "--report"]
    assert cli.main(args) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    reference = rows_without_times(out)
    written = {p.relative_to(out) for p in out.rglob("*")}
    mine = [out / "notes.txt", out / "reproducers" / "analytic" / "my-notes.txt",
            out / "data" / "scenario.toml", out / "summary.json.bak"]
    for path in mine:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("the user's")
    assert cli.main([*args, "--fresh"]) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    assert all(p.read_text() == "the user's" for p in mine)
    theirs = {q.relative_to(out) for p in mine for q in (p, *p.parents) if out in q.parents}
    assert {p.relative_to(out) for p in out.rglob("*")} == written | theirs
    assert rows_without_times(out) == reference


def test_a_dead_holders_lock_is_taken_over(tmp_path):
    from tests.comparisons.test_campaign import SPEC, norm_chunk, toy_scenarios

    campaign.prepare_folder(tmp_path)
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import os, signal, sys
        from pathlib import Path
        from comparisons.campaign import store
        with store.campaign_lock(Path({str(tmp_path)!r})):
            print("held", flush=True)
            sys.stdin.readline()
            os.kill(os.getpid(), signal.SIGKILL)
        """)], cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline() == "held\n"
    with pytest.raises(InputError) as err:
        campaign.execute(SPEC, toy_scenarios(4), tmp_path, norm_chunk, workers=0)
    assert f"pid {holder.pid} " in str(err.value)
    holder.stdin.write("die\n")
    holder.stdin.flush()
    assert holder.wait(timeout=60) == -signal.SIGKILL
    rows, complete = campaign.execute(SPEC, toy_scenarios(4), tmp_path, norm_chunk, workers=0)
    assert complete and len(rows) == 4 * 2
    assert f"pid {os.getpid()} " in (tmp_path / campaign.HOLDER).read_text()


BLOCKING_SOLVER = '''
"""Blocks until the file RELEASE exists (the test creates it), then answers as the analytic
solver; announces itself by creating STARTED."""
import os, time
from pathlib import Path
from comparisons.solvers.analytic import AnalyticSolver

def solve(scenarios):
    Path(os.environ["XCHECK_TEST_STARTED"]).touch()
    release = Path(os.environ["XCHECK_TEST_RELEASE"])
    while not release.exists():
        time.sleep(0.01)
    return AnalyticSolver().solve(scenarios)
'''

ROUNDS = int(os.environ.get("XCHECK_LOCK_ROUNDS", "3"))
"""Races per run (each costs two CLI processes; docs/reliability.md gives the 20-round run)."""


def test_two_concurrent_campaigns_on_one_folder_one_runs_the_other_exits_2(tmp_path):
    (tmp_path / "blocking_solver.py").write_text(BLOCKING_SOLVER)
    release = tmp_path / "release"
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{ROOT}",
           "XCHECK_TEST_STARTED": str(tmp_path / "started"), "XCHECK_TEST_RELEASE": str(release)}

    def campaign_process(out: Path) -> subprocess.Popen:
        return subprocess.Popen([sys.executable, "-m", "comparisons.cli", "campaign", *K_SWEEP,
                                 "--solver", "blocking_solver:solve", "--out", str(out)],
                                cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)

    release.touch()
    clean = campaign_process(tmp_path / "clean")
    assert clean.wait(timeout=300) in (0, 1), clean.stderr.read()
    reference = rows_without_times(tmp_path / "clean")
    for i in range(ROUNDS):
        release.unlink()
        out = tmp_path / f"round{i}"
        pair = [campaign_process(out), campaign_process(out)]
        # the loser exits without waiting for the release; the winner blocks in its solver
        finished = {}
        while not finished:
            for p in pair:
                try:
                    finished[p] = p.wait(timeout=0.05)
                except subprocess.TimeoutExpired:
                    pass
        (loser, code), = finished.items()
        winner = pair[1] if loser is pair[0] else pair[0]
        err = loser.stderr.read()
        assert code == cli.EXIT_INPUT, err
        assert err.count("\n") == 1 and f"in use by pid {winner.pid} on " in err
        release.touch()
        assert winner.wait(timeout=300) in (0, 1), winner.stderr.read()
        assert rows_without_times(out) == reference
