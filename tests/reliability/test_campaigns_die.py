"""Campaigns that die: SIGKILLed runner processes, a torn results file, a killed Dask worker,
Ctrl-C, and a pathological scenario whose oracle hits its time cap.

Every resumed campaign must end with exactly the rows of an uninterrupted run of the same
spec (compared per scenario x solver, timings aside): none lost, none duplicated.

The kills are event-driven: the candidate is `gated_solver.GatedAnalytic`, whose every chunk
waits for a token the test hands out, so a campaign cannot finish before the test lets it
and each kill lands on a running campaign by construction. The test waits (bounded) for an
event (a token taken, the results file grown by whole chunks, a worker waiting), never for
a fixed time.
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
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import pytest
from gated_solver import GATE_ENV, SPEC, Gate
from reliability_helpers import ROOT

from comparisons import campaign, cli, generators

TIMINGS = ("seconds", "truth_seconds", "checksum")  # the checksum covers the timings
CHUNK = 2
N_ROWS = 24  # 24 scenarios x one candidate (the gated analytic solver), truth the oracle
N_CHUNKS = N_ROWS // CHUNK
CAMPAIGN = ["campaign", "--name", "dying", "--random", str(N_ROWS), "--seed", "11",
            "--chunk-size", str(CHUNK), "--solver", SPEC, "--quiet"]
FINISHED = (cli.EXIT_OK, cli.EXIT_DISAGREE)
"""Exit codes of a campaign that ran to the end (whatever its verdicts)."""
HANG_GUARD = 300.0
"""Seconds after which an awaited event counts as never coming (a failure, not a timing)."""


def rows_of(path: Path) -> dict[tuple[str, str], dict]:
    """Rows of a results file by (scenario, solver), timings dropped; duplicates fail."""
    out: dict[tuple[str, str], dict] = {}
    for line in path.read_text().splitlines():
        row = {k: v for k, v in json.loads(line).items() if k not in TIMINGS}
        key = (row["scenario"], row["solver"])
        assert key not in out, f"duplicated row {key}"
        out[key] = row
    return out


def done_chunks(path: Path) -> int:
    """Chunks with all their rows in the results file (lines that do not parse are ignored)."""
    scenarios: dict[int, set[str]] = defaultdict(set)
    for line in path.read_bytes().splitlines() if path.exists() else []:
        try:
            row = json.loads(line)
            scenarios[row["chunk"]].add(row["scenario"])
        except (ValueError, KeyError, TypeError):
            continue
    return sum(len(s) == CHUNK for s in scenarios.values())


@pytest.fixture
def gate(tmp_path):
    """A closed gate; opened at teardown so no abandoned worker waits for a token."""
    g = Gate(tmp_path / "gate")
    yield g
    g.open()


@pytest.fixture
def open_gate(gate, monkeypatch) -> Gate:
    """An open gate for campaigns run in this process (cli.main)."""
    gate.open()
    monkeypatch.setenv(GATE_ENV, str(gate.folder))
    return gate


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory) -> Path:
    """The reference: the same campaign run in one go, in this process."""
    out = tmp_path_factory.mktemp("uninterrupted")
    gate = Gate(out.parent / (out.name + "-gate"))
    gate.open()
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(GATE_ENV, str(gate.folder))
        assert cli.main([*CAMPAIGN, "--workers", "0", "--out", str(out)]) in FINISHED
    return out


@pytest.fixture(scope="module")
def uninterrupted(reference_run) -> dict[tuple[str, str], dict]:
    """The reference rows by (scenario, solver)."""
    rows = rows_of(reference_run / campaign.RESULTS)
    assert len(rows) == N_ROWS
    return rows


def default_sigint() -> None:
    """In the child before exec: SIGINT to its default, so that Python raises
    KeyboardInterrupt for it even when the test runs with SIGINT ignored (a background job
    of a non-interactive shell, nohup in CI), which the child would otherwise inherit."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(out: Path, gate: Gate, *execution: str) -> subprocess.Popen:
    """The CLI campaign as a process group of its own (its pool workers die with it)."""
    return subprocess.Popen(
        [sys.executable, "-m", "comparisons.cli", *CAMPAIGN, "--out", str(out), *execution],
        cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        text=True, env=gate.env(), preexec_fn=default_sigint)


def wait_until(event: Callable[[], bool], proc: subprocess.Popen, what: str) -> None:
    """Poll until `event()` holds; fail, naming it, if the campaign ends first or it never
    comes within HANG_GUARD seconds."""
    deadline = time.monotonic() + HANG_GUARD
    while not event():
        if proc.poll() is not None:
            pytest.fail(f"the campaign exited ({proc.returncode}) before {what}: "
                        f"{proc.stderr.read()}")
        if time.monotonic() > deadline:
            pytest.fail(f"no {what} within {HANG_GUARD} s")
        time.sleep(0.005)


def sigkill(proc: subprocess.Popen) -> None:
    """SIGKILL the campaign's process group; it must still have been running."""
    assert proc.poll() is None, f"the campaign ended before the kill: {proc.stderr.read()}"
    os.killpg(proc.pid, signal.SIGKILL)
    assert proc.wait(timeout=HANG_GUARD) == -signal.SIGKILL


def tear_last_line(path: Path, rng: random.Random) -> None:
    """Cut the file inside its last line (a write torn by the kill)."""
    data = path.read_bytes()
    start_of_last = data.rstrip(b"\n").rfind(b"\n") + 1
    cut = rng.randrange(start_of_last + 1, len(data) - 1)
    path.write_bytes(data[:cut])


@pytest.mark.slow
def test_sigkill_at_random_moments_then_resume_equals_uninterrupted(tmp_path, gate,
                                                                    uninterrupted):
    """Killed at once (starting up), while its first chunk waits, then five times after
    1-2 more chunks (at random: as the last allowed chunk starts, or once its rows are
    written), once on a pool of 2; a torn last line and a duplicated row in between. At
    most 10 of the 12 chunks are allowed before the end, so every kill finds it running."""
    rng = random.Random(20261213)
    out = tmp_path / "out"
    results = out / campaign.RESULTS
    sigkill(start(out, gate, "--workers", "0"))
    proc = start(out, gate, "--workers", "0")
    wait_until(lambda: bool(gate.waiting()), proc, "the first chunk waiting")
    sigkill(proc)
    kills, torn, duplicated = 2, 0, 0
    for round_ in range(5):
        before, claimed, allowed = done_chunks(results), gate.claimed(), rng.randint(1, 2)
        assert before + allowed < N_CHUNKS
        proc = start(out, gate, "--workers", "2" if round_ == 2 else "0")
        gate.allow(allowed)
        if rng.random() < 0.5:
            wait_until(lambda: gate.claimed() == claimed + allowed, proc,  # noqa: B023
                       f"{allowed} chunk(s) started")
        else:
            wait_until(lambda: done_chunks(results) >= before + allowed, proc,  # noqa: B023
                       f"{allowed} more chunk(s) written")
        sigkill(proc)
        kills += 1
        if round_ == 1:
            tear_last_line(results, rng)
            torn += 1
        if round_ == 3:
            with results.open("ab") as fh:  # a row written twice
                fh.write(results.read_bytes().splitlines(keepends=True)[0])
            duplicated += 1
    print(f"SIGKILLs survived: {kills}; torn lines: {torn}; duplicated rows: {duplicated}; "
          f"chunks complete before the last run: {done_chunks(results)} of {N_CHUNKS}")
    gate.open()
    proc = start(out, gate, "--workers", "0")
    assert proc.wait(timeout=HANG_GUARD) in FINISHED, proc.stderr.read()
    assert rows_of(results) == uninterrupted


def test_finished_file_cut_anywhere_resumes_to_the_same_rows(tmp_path, reference_run,
                                                            uninterrupted, open_gate):
    out = tmp_path / "run"
    shutil.copytree(reference_run, out)
    results = out / campaign.RESULTS
    full = results.read_bytes()
    rng = random.Random(7)
    for cut in sorted(rng.sample(range(1, len(full) - 1), 3)):
        results.write_bytes(full[:cut])
        assert cli.main([*CAMPAIGN, "--workers", "0", "--out", str(out)]) in FINISHED
        assert rows_of(results) == uninterrupted


def parent_of(pid: int) -> int:
    """The parent process id of `pid` (0 once it has gone)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return 0
    return int(stat.rsplit(")", 1)[1].split()[1])


@pytest.mark.dask
def test_dask_worker_killed_mid_campaign_still_completes(tmp_path, gate, monkeypatch,
                                                         uninterrupted):
    """The Dask worker killed is one whose chunk waits at the gate (its task is lost for
    sure); the gate opens after the kill."""
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "out"
    results = out / campaign.RESULTS
    for key, value in gate.env().items():  # the cluster's workers start from this process
        if key in (GATE_ENV, "PYTHONPATH"):
            monkeypatch.setenv(key, value)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        pids = set(client.run(os.getpid).values())
        assert len(pids) == 2
        proc = start(out, gate, "--workers", "0", "--dask", cluster.scheduler_address)
        gate.allow(1)

        def waiting_workers() -> set[int]:
            # a module:function solver runs in a child process of the worker that called it
            # (solvers.isolated): the worker whose child waits at the gate
            return {parent_of(pid) for pid in gate.waiting()} & pids

        wait_until(lambda: done_chunks(results) >= 1 and bool(waiting_workers()), proc,
                   "a chunk written and a worker waiting")
        victim = min(waiting_workers())
        print(f"killed Dask worker {victim} with {done_chunks(results)} of {N_CHUNKS} chunks "
              "written")
        os.kill(victim, signal.SIGKILL)
        gate.open()
        assert proc.wait(timeout=HANG_GUARD) in FINISHED, proc.stderr.read()
        # the victim is gone (whether its nanny has restarted it yet is Dask's business:
        # under a load average of 20 the restart took over 300 s in 2 of 8 runs)
        assert victim not in client.run(os.getpid).values()
    assert rows_of(results) == uninterrupted


def gate_users(psutil, gate: Gate) -> list:
    """The processes whose environment names this gate (a campaign's, and all it started)."""
    found = []
    for process in psutil.process_iter():
        try:
            if process.environ().get(GATE_ENV) == str(gate.folder):
                found.append(process)
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            continue
    return found


@pytest.mark.parametrize("execution", [["--workers", "2"], ["--workers", "0", "--dask", "local:2"]],
                         ids=["pool", "dask-local"])
def test_ctrl_c_stops_a_campaign_whose_solver_hangs_and_it_resumes(execution, tmp_path, gate,
                                                                   monkeypatch, uninterrupted):
    """SIGINT to the campaign's whole process group (what Ctrl-C in a terminal sends) once a
    chunk is written and both workers' solvers wait at the gate: exit 130 with the resume hint
    last, no process left; the same command then finishes with the uninterrupted rows.

    The gate stays closed until the campaign has exited, and the time limit per scenario is
    longer than the wait for the exit: every chunk running or queued hangs in the user's
    solver, so the campaign can only exit by stopping them (the pool's workers killed, the
    Dask workers closed, and the solvers' own processes with them), never by finishing them.
    (What a worker prints as it stops depends on where the signal finds it: numba compiling,
    a Dask heartbeat meeting the closed scheduler; so stderr is printed, not asserted.)"""
    psutil = pytest.importorskip("psutil")
    if "--dask" in execution:
        pytest.importorskip("distributed")
    out = tmp_path / "out"
    results = out / campaign.RESULTS
    proc = start(out, gate, *execution, "--solver-timeout", str(10 * HANG_GUARD))
    try:
        gate.allow(1)
        wait_until(lambda: done_chunks(results) >= 1 and len(gate.waiting()) == 2, proc,
                   "a chunk written and both workers' solvers waiting")
        processes = psutil.Process(proc.pid).children(recursive=True)
        assert gate.waiting() <= {p.pid for p in processes}  # the solvers' own processes
        os.killpg(proc.pid, signal.SIGINT)
        err = proc.communicate(timeout=HANG_GUARD)[1]
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    print(f"rows before the interrupt: {done_chunks(results)} of {N_CHUNKS} chunks; "
          f"stderr:\n{err}")
    assert proc.returncode == 130, err
    assert "interrupted" in err.splitlines()[-1]
    # none left alive: neither those of the interrupt nor any started after it (a solver's
    # process for a queued chunk), found by the gate in their environment
    assert not psutil.wait_procs([*processes, *gate_users(psutil, gate)], timeout=30)[1]
    assert gate.claimed() == 1  # no chunk ran past the gate
    gate.open()
    monkeypatch.setenv(GATE_ENV, str(gate.folder))
    assert cli.main([*CAMPAIGN, "--workers", "0", "--out", str(out)]) in FINISHED
    assert rows_of(results) == uninterrupted


@pytest.fixture
def capped_oracle(monkeypatch):
    """The oracle with IPOPT allowed no iteration (`max_iter` 0, the solvers rebuilt): every
    run stops at its start with Maximum_Iterations_Exceeded, as no start is a level's optimum
    (the slack starts 1e-3 above the start's violation, oracle.nlp.solve_level). IPOPT's CPU
    cap cannot be made to bite as surely: the CPU time IPOPT reads advances in scheduler
    ticks, so a run shorter than a tick can read 0 s and finish under a cap of 1 us (on a
    loaded host a whole scenario once did, and was judged `agree`)."""
    from oracle import nlp

    monkeypatch.setattr(nlp, "MAX_ITER", 0)
    monkeypatch.setattr(nlp, "_SOLVERS", {})
    return nlp


def pathological_rows() -> tuple[list, list[dict]]:
    scenarios = generators.random_scenarios(3, seed=5)
    task = campaign.ChunkTask(0, ("a", "b", "c"), tuple(scenarios), ("analytic",), "oracle")
    return scenarios, campaign.evaluate_chunk(task)


def test_ipopt_at_its_iteration_cap_becomes_an_uncertified_verdict(capped_oracle):
    """Every level that needed IPOPT reports its cap and is not certified, and its scenario
    is `truth_uncertified`; a scenario whose levels the warm starts meet (only its tie-break
    needs IPOPT) may still be judged by the tie-break's convex bound; nothing is called a
    disagreement; each level's cost stays within its budget of runs."""
    from comparisons.solvers.oracle import OracleSolver
    from oracle.lexicographic import DEFAULT_STARTS

    scenarios, rows = pathological_rows()
    capped_levels = 0
    for scenario, row in zip(scenarios, rows, strict=True):
        truth = OracleSolver().solve_one(scenario)
        assert truth.status == "ok" and not row["disagreement"]
        # the tie-break runs IPOPT unless an earlier level pinned the attitude (no freedom left)
        assert truth.extra["tie_break"]["status"] in {"Maximum_Iterations_Exceeded", "pinned"}
        ran = [level for level in truth.extra["levels"] if level["solves"]]
        for level in ran:
            assert level["status"] == "Maximum_Iterations_Exceeded" and not level["certified"]
            assert level["solves"] <= DEFAULT_STARTS + 2
        if ran:
            assert row["verdict"]["outcome"] == "truth_uncertified"
            assert "Maximum_Iterations_Exceeded" in row["verdict"]["reason"]
        capped_levels += len(ran)
    assert capped_levels  # the chunk's scenarios include one whose levels needed IPOPT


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
