"""A Dask worker that joins a campaign's cluster after the first chunk is checked as the first
ones are: a worker that cannot import the campaign's solver stops the campaign with exit 2, in
one line naming it, and never yields `solver_error` rows (which a resume would keep).

A real local cluster: the scheduler and a first worker that imports the gated solver
(tests/reliability/gated_solver.py: each chunk waits for a token the test hands out), then,
once a chunk is written and the first worker waits at the gate, a second worker started as a
process of its own in another folder and without the test folder on its path. The chunks
still queued at the scheduler go to it. Event-driven throughout."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from gated_solver import GATE_ENV, SPEC, Gate
from reliability_helpers import ROOT, wait_until

from comparisons import campaign

HANG_GUARD = 300.0
"""Seconds after which an awaited event counts as never coming (a failure, not a timing)."""
CHUNKS = 8


def rows_of(out) -> list[dict]:
    return campaign.read_results(out / campaign.RESULTS)[0]


@pytest.mark.dask
def test_a_worker_that_joins_mid_campaign_without_the_solver_stops_it_with_exit_2(
        tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    from comparisons.campaign import executors

    gate = Gate(tmp_path / "gate")
    monkeypatch.setenv(GATE_ENV, str(gate.folder))  # the first worker starts from this process
    out = tmp_path / "out"
    late_env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", GATE_ENV)}
    (tmp_path / "elsewhere").mkdir()
    late = proc = None
    with executors.local_cluster(1) as cluster, distributed.Client(cluster) as client:
        first = set(client.scheduler_info()["workers"])
        try:
            proc = subprocess.Popen(
                [sys.executable, "-m", "comparisons.cli", "campaign", "--random", str(CHUNKS),
                 "--seed", "11", "--chunk-size", "1", "--solver", SPEC, "--quiet", "--out",
                 str(out), "--dask", cluster.scheduler_address],
                cwd=ROOT, env=gate.env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                text=True)
            gate.allow(1)
            wait_until(lambda: proc.poll() is not None or (rows_of(out) and gate.waiting()),
                       "chunk written with the first worker waiting at the gate", HANG_GUARD)
            assert proc.poll() is None, proc.stderr.read()
            late = subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", cluster.scheduler_address,
                 "--nthreads", "1", "--no-nanny", "--no-dashboard", "--name", "late"],
                cwd=tmp_path / "elsewhere", env=late_env, stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL)
            wait_until(lambda: len(client.scheduler_info()["workers"]) == 2,
                       "second worker joining", HANG_GUARD)
            (joined,) = set(client.scheduler_info()["workers"]) - first
            # the old code gave the late worker's chunks solver_error rows and went on
            wait_until(lambda: proc.poll() is not None or any(
                r["verdict"]["outcome"] == "solver_error" for r in rows_of(out)),
                "end of the campaign or a solver_error row", HANG_GUARD)
            gate.open()
            code = proc.wait(timeout=HANG_GUARD)
            err = proc.stderr.read()
        finally:
            gate.open()  # the first worker's chunk ends, and the cluster can close
            for p in (proc, late):
                if p is not None and p.poll() is None:
                    p.kill()
                    p.wait()
    assert code == 2, err
    assert "Traceback" not in err, err
    last = err.strip().splitlines()[-1]
    assert f"on the Dask worker {joined}:" in last and "'gated_solver'" in last, err
    rows = rows_of(out)
    assert rows and all(r["verdict"]["outcome"] != "solver_error" for r in rows)
