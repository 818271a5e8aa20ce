"""Hostile user solvers (`module:function`) cannot take a campaign down: 25 of them (raise,
NaN, wrong shapes, wrong types, mutated inputs, sys.exit, os._exit, a segfault, a hang, a huge
message, garbage on stdout) in one campaign with a good solver: the campaign finishes, every
hostile scenario has a `solver_error` row naming its cause, every good row is kept. Solver
names and options never reach the file system raw; a solver that does not import is refused
before the first chunk."""

from __future__ import annotations

import json
import os

import pytest

from comparisons import campaign, cli

HOSTILE = '''
import ctypes, math, os, sys, time
import numpy as np
from comparisons.solvers import Solution
from comparisons.solvers.analytic import AnalyticSolver

def good(sc):
    return AnalyticSolver().solve(sc)

def _edit(sc, **fields):
    out = AnalyticSolver().solve(sc)
    for s in out:
        for k, v in fields.items():
            setattr(s, k, v)
    return out

def raises(sc): raise RuntimeError("boom")
def raises_base(sc): raise BaseException("base boom")
def nan_alpha(sc): return _edit(sc, alpha=float("nan"))
def inf_alpha(sc): return _edit(sc, alpha=float("inf"))
def nan_rn(sc): return _edit(sc, RN=np.full((3, 3), np.nan))
def rn_string(sc): return _edit(sc, RN="identity")
def rn_ragged(sc): return _edit(sc, RN=[[1, 0, 0], [0, 1], [0, 0, 1]])
def rn_2x2(sc): return _edit(sc, RN=np.eye(2))
def rn_none_ok(sc): return _edit(sc, RN=None)
def alpha_string(sc): return _edit(sc, alpha="0.5")
def seconds_slow(sc): return _edit(sc, seconds="slow")
def message_object(sc): return _edit(sc, message=object())
def status_bad(sc): return _edit(sc, status="great")
def spaces_text(sc): return _edit(sc, spaces="all of them")
def extra_not_dict(sc): return _edit(sc, extra=["x"])
def too_few(sc): return AnalyticSolver().solve(sc)[:-1]
def not_solutions(sc): return [{"status": "ok"} for _ in sc]
def returns_none(sc): return None
def mutates(sc):
    for s in sc:
        object.__setattr__(s, "requirements", ())
    raise ValueError("mutated its inputs")
def exits_0(sc): sys.exit(0)
def hard_exit(sc): os._exit(7)
def segfault(sc): ctypes.string_at(0)
def hang(sc):
    while True:
        time.sleep(1)
def huge_message(sc): return _edit(sc, status="failed", RN=None, message="x" * 20_000_000)
def garbage_stdout(sc):
    os.write(1, bytes(range(256)) * 1000)
    os.write(2, b"\\xff\\xfe garbage on stderr\\n" * 1000)
    raise ValueError("after the garbage")
'''

CAUSES = {
    "raises": "RuntimeError: boom", "raises_base": "BaseException: base boom",
    "nan_alpha": "alpha is nan", "inf_alpha": "alpha is inf", "nan_rn": "RN is not a finite",
    "rn_string": "RN is a str", "rn_ragged": "RN is not a 3 x 3 matrix of numbers",
    "rn_2x2": "shape (2, 2)", "rn_none_ok": "RN is a NoneType", "alpha_string": "alpha is a str",
    "seconds_slow": "seconds is a str", "message_object": "message is a object",
    "status_bad": "status 'great'", "spaces_text": "malformed Solution",
    "extra_not_dict": "extra is not a JSON object", "too_few": "returned 1 items, not 2",
    "not_solutions": "returned a dict, not a Solution", "returns_none": "TypeError",
    "mutates": "mutated its inputs", "exits_0": "SystemExit: 0",
    "hard_exit": "exited with code 7", "segfault": "killed by SIGSEGV",
    "hang": "exceeded the time limit of 10 s", "huge_message": "more)",
    "garbage_stdout": "after the garbage",
}


@pytest.fixture
def hostile_module(tmp_path, monkeypatch):
    (tmp_path / "hostile_solvers.py").write_text(HOSTILE)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("XCHECK_SOLVER_TIMEOUT", "10")
    return "hostile_solvers"


POOL_SUBSET = ("exits_0", "hard_exit", "segfault", "rn_string")
"""The hostile solvers also run on the process pool (each pool worker starts one child per
user solver: the whole set costs minutes there)."""


DASK_SET = ("raises", "nan_alpha", "hang", "hard_exit")
"""The hostile solvers also run on a `local:2` Dask cluster: an exception, a NaN answer, a hang
past `--solver-timeout` and `os._exit` (the Dask worker's own process must survive it)."""


def campaign_argv(out, workers: int, solvers: list[str], *execution: str) -> list[str]:
    argv = ["campaign", "--k-sweep", "0.2", "0.1", "-0.3", "2", "--truth", "sampling",
            "--quiet", "--workers", str(workers), "--out", str(out), "--solver-timeout", "10",
            *execution]
    for s in solvers:
        argv += ["--solver", s]
    return argv


def stored_rows(out) -> dict[tuple[str, str], dict]:
    """The rows by (scenario, solver), timings (and the checksum covering them) left out."""
    rows, clean = campaign.read_results(out / campaign.RESULTS)
    assert clean
    drop = ("seconds", "truth_seconds", "checksum")
    return {(r["scenario"], r["solver"]): {k: v for k, v in r.items() if k not in drop}
            for r in rows}


@pytest.mark.parametrize(("workers", "names"), [(0, tuple(CAUSES)), (2, POOL_SUBSET)])
def test_hostile_solvers_cost_their_rows_never_the_campaign(tmp_path, hostile_module, capsys,
                                                            workers, names):
    assert len(CAUSES) == 25
    solvers = [f"{hostile_module}:good", *(f"{hostile_module}:{n}" for n in names)]
    out = tmp_path / "out"
    assert cli.main(campaign_argv(out, workers, solvers)) == cli.EXIT_DISAGREE
    assert "campaign complete" in capsys.readouterr().out
    rows, clean = campaign.read_results(out / campaign.RESULTS)
    assert clean and len(rows) == 2 * len(solvers)
    by_solver = {}
    for r in rows:
        by_solver.setdefault(r["solver"].split(":")[1], []).append(r)
    assert [r["verdict"]["outcome"] for r in by_solver.pop("good")] == ["agree", "agree"]
    for name, mine in by_solver.items():
        assert len(mine) == 2
        for r in mine:
            assert r["verdict"]["outcome"] == "solver_error", (name, r)
            assert CAUSES[name] in r["message"], (name, r["message"][:200])
            assert len(r["message"]) < 3000
    assert (out / campaign.RESULTS).stat().st_size < 200_000
    paths = [p.relative_to(out) for p in (out / "reproducers").rglob("*")]
    assert paths and not any(":" in str(p) or ".." in p.parts for p in paths)


@pytest.mark.dask
def test_hostile_solvers_on_dask_give_the_rows_of_the_pool(tmp_path, hostile_module, capsys):
    """The same campaign on the process pool and on `--dask local:2`: it completes on both,
    every hostile scenario a `solver_error` row naming its cause, the good rows `agree`, and
    the two runs' rows equal. (Had `os._exit` ended a Dask worker, the scheduler would have
    given its task to the other worker until `KilledWorker` ended the campaign.)"""
    pytest.importorskip("distributed")
    solvers = [f"{hostile_module}:good", *(f"{hostile_module}:{n}" for n in DASK_SET)]
    for execution in ("pool", "dask"):
        argv = campaign_argv(tmp_path / execution, 2 if execution == "pool" else 0, solvers,
                             *(("--dask", "local:2") if execution == "dask" else ()))
        assert cli.main(argv) == cli.EXIT_DISAGREE
        assert "campaign complete" in capsys.readouterr().out
    pool, dask = stored_rows(tmp_path / "pool"), stored_rows(tmp_path / "dask")
    assert len(pool) == 2 * len(solvers)
    for (_, solver), row in dask.items():
        name = solver.split(":")[1]
        if name == "good":
            assert row["verdict"]["outcome"] == "agree", row
        else:
            assert row["verdict"]["outcome"] == "solver_error", (name, row)
            assert CAUSES[name] in row["message"], (name, row["message"][:200])
    assert dask == pool


HOSTILE_NAMES = ["..", ".", "", "../../../../x", "oracle:x=../../../../x", "a:b", "a_b",
                 "a/b", "a\\b", "x" * 300, "nul\0", "é", "mypkg.mod:solve", "analytic/spaces"]


def test_folder_names_made_from_solver_names_are_safe_and_distinct():
    safe = [campaign.path_component(name) for name in HOSTILE_NAMES]
    assert len(set(safe)) == len(safe)
    for name in safe:
        assert name not in ("", ".", "..") and len(name) <= 100
        assert not set(name) & set("/\\:\0") and name.isascii() and name.isprintable()


@pytest.mark.parametrize("execution", [(), ("--dask", "local:2")], ids=["in-process", "dask"])
@pytest.mark.parametrize("spec", ["no_such_module_xyz:solve", "json:no_such_function",
                                  "failing_import_mod:solve"])
def test_a_solver_that_does_not_import_is_refused_before_any_chunk(tmp_path, monkeypatch,
                                                                  capsys, spec, execution):
    (tmp_path / "failing_import_mod.py").write_text("import sys\nsys.exit(3)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "out"
    argv = campaign_argv(out, 0, [spec], *execution)
    assert cli.main(argv) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "solver" in err
    assert not (out / campaign.RESULTS).exists()


@pytest.mark.dask
def test_a_solver_the_dask_workers_cannot_import_is_refused_before_any_chunk(
        tmp_path, monkeypatch, capsys):
    """A cluster given by its address (as a remote one is) whose workers started before the
    solver's folder joined this process's path: the campaign's process can import the solver,
    the workers cannot. Refused in one line naming the worker, exit 2, before any row (it
    used to complete with a `solver_error` row per scenario, which a resume kept)."""
    pytest.importorskip("distributed")
    from comparisons.campaign import executors

    out = tmp_path / "out"
    with executors.local_cluster(1) as cluster:
        (tmp_path / "only_here.py").write_text(HOSTILE)
        monkeypatch.syspath_prepend(str(tmp_path))
        argv = campaign_argv(out, 0, ["only_here:good"], "--dask", cluster.scheduler_address)
        assert cli.main(argv) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert "on the Dask worker tcp://127.0.0.1:" in err and "'only_here'" in err, err
    rows, _ = campaign.read_results(out / campaign.RESULTS)
    assert rows == []


def test_a_user_solver_cannot_change_the_callers_scenarios(tmp_path, hostile_module):
    from comparisons import generators
    from comparisons.solvers import registry

    scenarios = generators.k_sweep(0.2, 0.1, -0.3, [0.0, 0.5])
    before = json.dumps([repr(s) for s in scenarios])
    (failed, _) = registry.get(f"{hostile_module}:mutates").solve(scenarios)
    assert failed.status == "failed" and json.dumps([repr(s) for s in scenarios]) == before
    assert os.environ["XCHECK_SOLVER_TIMEOUT"] == "10"
