"""Campaigns that die: SIGKILLed runner processes, a torn results file, a killed Dask worker,
Ctrl-C, and a pathological scenario whose oracle hits its time cap.

Every resumed campaign must end with exactly the rows of an uninterrupted run of the same
spec (compared per scenario x solver, timings aside): none lost, none duplicated.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from reliability_helpers import ROOT

from comparisons import campaign, cli, generators

TIMINGS = ("seconds", "truth_seconds", "checksum")  # the checksum covers the timings
CAMPAIGN = ["campaign", "--name", "dying", "--random", "24", "--seed", "11", "--chunk-size",
            "2", "--quiet"]
N_ROWS = 24  # 24 scenarios x one candidate (analytic), truth the oracle
FINISHED = (cli.EXIT_OK, cli.EXIT_DISAGREE)
"""Exit codes of a campaign that ran to the end (whatever its verdicts)."""
HANG_GUARD = 300.0
"""Seconds after which a campaign that has not finished counts as hung (not a timing test)."""


def rows_of(path: Path) -> dict[tuple[str, str], dict]:
    """Rows of a results file by (scenario, solver), timings dropped; duplicates fail."""
    out: dict[tuple[str, str], dict] = {}
    for line in path.read_text().splitlines():
        row = {k: v for k, v in json.loads(line).items() if k not in TIMINGS}
        key = (row["scenario"], row["solver"])
        assert key not in out, f"duplicated row {key}"
        out[key] = row
    return out


def line_count(path: Path) -> int:
    return path.read_bytes().count(b"\n") if path.exists() else 0


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory) -> Path:
    """The reference: the same campaign run in one go, in this process."""
    out = tmp_path_factory.mktemp("uninterrupted")
    assert cli.main([*CAMPAIGN, "--workers", "0", "--out", str(out)]) in FINISHED
    return out


@pytest.fixture(scope="module")
def uninterrupted(reference_run) -> dict[tuple[str, str], dict]:
    """The reference rows by (scenario, solver)."""
    rows = rows_of(reference_run / campaign.RESULTS)
    assert len(rows) == N_ROWS
    return rows


def start(out: Path, workers: int, *extra: str) -> subprocess.Popen:
    """The CLI campaign as a process group of its own (its pool workers die with it)."""
    return subprocess.Popen(
        [sys.executable, "-m", "comparisons.cli", *CAMPAIGN, "--workers", str(workers),
         "--out", str(out), *extra],
        cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def wait_for_rows(proc: subprocess.Popen, path: Path, more_than: int) -> None:
    """Poll until the results file has more than `more_than` lines or the process ended."""
    deadline = time.monotonic() + HANG_GUARD
    while line_count(path) <= more_than and proc.poll() is None:
        assert time.monotonic() < deadline, "campaign hung"
        time.sleep(0.01)


def tear_last_line(path: Path, rng: random.Random) -> None:
    """Cut the file inside its last line (a write torn by the kill)."""
    data = path.read_bytes()
    start_of_last = data.rstrip(b"\n").rfind(b"\n") + 1
    cut = rng.randrange(start_of_last + 1, len(data) - 1)
    path.write_bytes(data[:cut])


@pytest.mark.slow
def test_sigkill_at_random_moments_then_resume_equals_uninterrupted(tmp_path, uninterrupted):
    rng = random.Random(20261213)
    results = tmp_path / campaign.RESULTS
    kills, torn, duplicated = 0, 0, 0
    proc = start(tmp_path, workers=0)  # killed while starting up, before any row
    time.sleep(rng.uniform(0.2, 1.0))
    if proc.poll() is None and line_count(results) == 0:
        os.killpg(proc.pid, signal.SIGKILL)
        kills += 1
    proc.wait(timeout=HANG_GUARD)
    for round_ in range(5):
        proc = start(tmp_path, workers=2 if round_ == 2 else 0)
        wait_for_rows(proc, results, line_count(results) + rng.randrange(0, 4))
        time.sleep(rng.uniform(0.0, 0.2))
        if proc.poll() is None and line_count(results) < N_ROWS:
            os.killpg(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait(timeout=HANG_GUARD)
        if round_ == 1:
            tear_last_line(results, rng)
            torn += 1
        if round_ == 3:
            with results.open("ab") as fh:  # a row written twice
                fh.write(results.read_bytes().splitlines(keepends=True)[0])
            duplicated += 1
    assert kills >= 5, "the kills must land while the campaign runs"
    print(f"SIGKILLs survived: {kills}; torn lines: {torn}; duplicated rows: {duplicated}")
    proc = start(tmp_path, workers=0)
    assert proc.wait(timeout=HANG_GUARD) in FINISHED, proc.stderr.read()
    assert rows_of(results) == uninterrupted


def test_finished_file_cut_anywhere_resumes_to_the_same_rows(tmp_path, reference_run,
                                                            uninterrupted):
    out = tmp_path / "run"
    shutil.copytree(reference_run, out)
    results = out / campaign.RESULTS
    full = results.read_bytes()
    rng = random.Random(7)
    for cut in sorted(rng.sample(range(1, len(full) - 1), 3)):
        results.write_bytes(full[:cut])
        assert cli.main([*CAMPAIGN, "--workers", "0", "--out", str(out)]) in FINISHED
        assert rows_of(results) == uninterrupted


@pytest.mark.dask
def test_dask_worker_killed_mid_campaign_still_completes(tmp_path, uninterrupted):
    distributed = pytest.importorskip("distributed")
    results = tmp_path / campaign.RESULTS
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        pids = client.run(os.getpid)
        assert len(set(pids.values())) == 2
        proc = start(tmp_path, 0, "--dask", cluster.scheduler_address)
        wait_for_rows(proc, results, 0)
        assert proc.poll() is None and line_count(results) < N_ROWS
        victim = sorted(pids.values())[0]
        print(f"killed Dask worker {victim} with {line_count(results)} of {N_ROWS} rows written")
        os.kill(victim, signal.SIGKILL)
        assert proc.wait(timeout=HANG_GUARD) in FINISHED, proc.stderr.read()
        client.wait_for_workers(2, timeout=60)
        assert victim not in client.run(os.getpid).values()
    assert rows_of(results) == uninterrupted


@pytest.mark.parametrize("execution", [["--workers", "2"], ["--workers", "0", "--dask", "local:2"]],
                         ids=["pool", "dask-local"])
def test_ctrl_c_stops_a_campaign_and_it_resumes(execution, tmp_path,
                                                uninterrupted):
    """SIGINT to the campaign's whole process group (what Ctrl-C in a terminal sends) once
    rows are written: exit 130 with the resume hint last, no process left; the same command
    then finishes with the uninterrupted rows. (What a worker prints as it stops depends on
    where the signal finds it: IPOPT's warning, numba compiling, a Dask heartbeat meeting
    the closed scheduler; so stderr is printed, not asserted.)"""
    psutil = pytest.importorskip("psutil")
    if "--dask" in execution:
        pytest.importorskip("distributed")
    results = tmp_path / campaign.RESULTS
    proc = subprocess.Popen(
        [sys.executable, "-m", "comparisons.cli", *CAMPAIGN, "--out", str(tmp_path), *execution],
        cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        text=True)
    wait_for_rows(proc, results, 0)
    assert proc.poll() is None, "the campaign ended before the interrupt"
    processes = psutil.Process(proc.pid).children(recursive=True)
    os.killpg(proc.pid, signal.SIGINT)
    err = proc.communicate(timeout=HANG_GUARD)[1]
    print(f"rows before the interrupt: {line_count(results)} of {N_ROWS}; stderr:\n{err}")
    assert proc.returncode == 130, err
    assert "interrupted" in err.splitlines()[-1]
    assert not psutil.wait_procs(processes, timeout=30)[1]  # none left alive
    assert cli.main([*CAMPAIGN, "--workers", "0", "--out", str(tmp_path)]) in FINISHED
    assert rows_of(results) == uninterrupted


@pytest.fixture
def capped_oracle(monkeypatch):
    """The oracle with an IPOPT CPU cap of 1 microsecond per run (solvers rebuilt)."""
    from oracle import nlp

    monkeypatch.setattr(nlp, "MAX_CPU_SECONDS", 1e-6)
    monkeypatch.setattr(nlp, "_SOLVERS", {})
    return nlp


def pathological_rows() -> tuple[list, list[dict]]:
    scenarios = generators.random_scenarios(3, seed=5)
    task = campaign.ChunkTask(0, ("a", "b", "c"), tuple(scenarios), ("analytic",), "oracle")
    return scenarios, campaign.evaluate_chunk(task)


def test_ipopt_at_its_time_cap_becomes_an_uncertified_verdict(capped_oracle):
    from comparisons.solvers.oracle import OracleSolver
    from oracle.lexicographic import DEFAULT_STARTS

    scenarios, rows = pathological_rows()
    # IPOPT's CPU clock is coarse: a run that starts at its optimum may finish inside 1 us,
    # so the cap is asserted on some level of every scenario, not on each level.
    assert [r["verdict"]["outcome"] for r in rows] == ["truth_uncertified"] * 3
    # a scenario whose levels its warm starts already meet needs IPOPT only for the tie-break
    assert all("not certified" in r["verdict"]["reason"]
               or "the truth's tie-break failed" in r["verdict"]["reason"] for r in rows)
    assert any("Maximum_CpuTime_Exceeded" in r["verdict"]["reason"] for r in rows)
    truth = OracleSolver().solve_one(scenarios[1])
    assert truth.status == "ok" and truth.certified is False
    statuses = [level["status"] for level in truth.extra["levels"][1:]]
    assert "Maximum_CpuTime_Exceeded" in statuses
    for level in truth.extra["levels"][1:]:
        # the cost is bounded by its cap: at most the budget (starts + 2) of capped IPOPT runs
        assert level["solves"] <= DEFAULT_STARTS + 2


def test_convex_bound_failing_becomes_an_uncertified_verdict(monkeypatch):
    """Clarabel and SCS stopped after one iteration: no level with a positive optimum can be
    certified (a zero violation needs no bound), and nothing is called a disagreement."""
    from comparisons.solvers.oracle import OracleSolver
    from oracle import bound

    monkeypatch.setattr(bound, "CLARABEL", {**bound.CLARABEL, "max_iter": 1})
    monkeypatch.setattr(bound, "SCS", {**bound.SCS, "max_iters": 1})
    scenarios, rows = pathological_rows()
    assert not any(r["disagreement"] for r in rows)
    for sc, row in zip(scenarios, rows, strict=True):
        truth = OracleSolver().solve_one(sc)
        levels = truth.extra["levels"]
        assert all(lv["bound_status"] != "optimal" for lv in levels[1:])
        positive = [lv for lv in levels if lv["value"] > 1e-6]
        assert all(not lv["certified"] for lv in positive)
        want = "truth_uncertified" if positive else row["verdict"]["outcome"]
        assert row["verdict"]["outcome"] == want
    assert any(r["verdict"]["outcome"] == "truth_uncertified" for r in rows)
