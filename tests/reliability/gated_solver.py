"""A candidate solver whose batches wait for the test's permission: the analytic solver, but
each `solve` call first claims a token from a gate folder the test controls.

A campaign of `--solver gated_solver:GatedAnalytic` cannot finish before the test hands out
one token per chunk (or opens the gate), so a kill test kills a campaign that is running by
construction, not by timing. The gate folder is named by the environment variable GATE_ENV
(inherited by pool and Dask workers); the module must be importable there (PYTHONPATH).

Gate layout: `tokens/` (one file per chunk allowed), `claimed/` (a token moves here, by an
atomic rename, when a batch takes it), `waiting/PID` (present while process PID waits),
`open` (every batch runs without a token).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from comparisons.solvers.analytic import AnalyticSolver

GATE_ENV = "XCHECK_TEST_GATE"
SPEC = "gated_solver:GatedAnalytic"
WAIT_LIMIT = 600.0
"""Seconds a batch waits for a token before failing (an abandoned worker must end)."""
POLL = 0.005


class Gate:
    """The test's side of a gate folder."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        for sub in ("tokens", "claimed", "waiting"):
            (folder / sub).mkdir(parents=True, exist_ok=True)
        self.issued = len(list((folder / "tokens").iterdir())) + self.claimed()

    def allow(self, n: int) -> None:
        """Let `n` more batches run."""
        for _ in range(n):
            (self.folder / "tokens" / f"{self.issued:06d}").touch()
            self.issued += 1

    def open(self) -> None:
        """Let every batch run from now on."""
        (self.folder / "open").touch()

    def claimed(self) -> int:
        """Batches that have taken a token so far."""
        return len(list((self.folder / "claimed").iterdir()))

    def waiting(self) -> set[int]:
        """PIDs of the processes whose batch is waiting for a token now."""
        return {int(p.name) for p in (self.folder / "waiting").iterdir()}

    def env(self) -> dict[str, str]:
        """Environment of a CLI process using this gate (the module importable, the gate set)."""
        here = str(Path(__file__).resolve().parent)
        path = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH")) if p)
        return {**os.environ, "PYTHONPATH": path, GATE_ENV: str(self.folder)}


def _take_token(folder: Path) -> bool:
    if (folder / "open").exists():
        return True
    for token in sorted((folder / "tokens").iterdir()):
        try:
            token.rename(folder / "claimed" / token.name)
        except FileNotFoundError:  # another process took it first
            continue
        return True
    return False


def wait_for_token() -> None:
    """Block until this batch may run: a token taken or the gate open."""
    folder = Path(os.environ[GATE_ENV])
    marker = folder / "waiting" / str(os.getpid())
    marker.touch()
    try:
        deadline = time.monotonic() + WAIT_LIMIT
        while not _take_token(folder):
            if time.monotonic() > deadline:
                raise TimeoutError(f"no token in {folder} after {WAIT_LIMIT} s")
            time.sleep(POLL)
    finally:
        marker.unlink(missing_ok=True)


class GatedAnalytic(AnalyticSolver):
    """The analytic solver, each batch behind the gate."""

    name = SPEC

    def solve(self, scenarios):
        wait_for_token()
        return super().solve(scenarios)
