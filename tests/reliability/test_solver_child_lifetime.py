"""The process of a user's `module:function` solver (solvers.isolated) lives exactly as long as
its parent: killed with SIGKILL, the parent takes it along even while the user's code holds
the GIL in C (where no Python thread of the child can notice anything), and a child that died
between two batches is started afresh for the next one. Event-driven: each step waits for a
file or a process state, under a generous deadline that only bounds a failure."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from reliability_helpers import wait_until

from comparisons.solvers.isolated import IsolatedSolver

DEADLINE = 120.0
"""Seconds after which an awaited event counts as never coming (a failure, not a timing)."""

GIL_HOLDER = '''
import ctypes
import os
from pathlib import Path


def solve(scenarios):
    marker = Path(os.environ["XCHECK_TEST_CHILD_PID"])
    tmp = marker.with_suffix(".tmp")
    tmp.write_text(str(os.getpid()))
    os.replace(tmp, marker)
    ctypes.PyDLL(None).sleep(600)  # C that keeps the GIL: no thread of this process runs
    return []
'''
PARENT = """
from comparisons.solvers.isolated import IsolatedSolver

IsolatedSolver("gil_holder:solve").solve([None])
"""
PID_REPORTER = '''
import os

from comparisons.solvers import Solution


def solve(scenarios):
    return [Solution("unsupported", message=str(os.getpid())) for _ in scenarios]
'''


def state(pid: int) -> str | None:
    """The state letter of process `pid` (R, S, Z, ...), None once it has gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[0]


def parent_of(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc and PR_SET_PDEATHSIG")
def test_a_solver_holding_the_gil_in_c_dies_with_its_killed_parent(tmp_path):
    (tmp_path / "gil_holder.py").write_text(GIL_HOLDER)
    marker = tmp_path / "child.pid"
    path = os.pathsep.join(p for p in (str(tmp_path), os.environ.get("PYTHONPATH")) if p)
    env = {**os.environ, "PYTHONPATH": path, "XCHECK_TEST_CHILD_PID": str(marker)}
    parent = subprocess.Popen([sys.executable, "-c", PARENT], cwd=tmp_path, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    child = None
    try:
        def started() -> bool:
            if parent.poll() is not None:
                pytest.fail(f"the parent exited ({parent.returncode}): {parent.stderr.read()}")
            return marker.exists()

        wait_until(started, "solver call in the child", DEADLINE)
        child = int(marker.read_text())
        assert parent_of(child) == parent.pid
        parent.kill()
        assert parent.wait(timeout=DEADLINE) == -signal.SIGKILL
        # dead: gone, or a zombie until whoever adopted it reaps it
        wait_until(lambda: state(child) in (None, "Z"), "end of the solver's process",
                   DEADLINE)
    finally:
        if parent.poll() is None:
            parent.kill()
        if child is not None and state(child) not in (None, "Z"):
            os.kill(child, signal.SIGKILL)  # the old behaviour: it would sleep on for 600 s


def test_a_child_that_died_between_batches_is_started_again(tmp_path, monkeypatch):
    (tmp_path / "pid_reporter.py").write_text(PID_REPORTER)
    monkeypatch.syspath_prepend(str(tmp_path))
    solver = IsolatedSolver("pid_reporter:solve")
    (first,) = solver.solve([None])
    assert first.status == "unsupported", first.message
    child = int(first.message)
    os.kill(child, signal.SIGKILL)
    # until the child can be waited for (its threads gone too; not reaped here, WNOWAIT)
    wait_until(lambda: os.waitid(os.P_PID, child, os.WEXITED | os.WNOHANG | os.WNOWAIT)
               is not None, "end of the first child", DEADLINE)
    (second,) = solver.solve([None])
    assert second.status == "unsupported", second.message  # not `failed`: a new child answered
    assert second.message != first.message
