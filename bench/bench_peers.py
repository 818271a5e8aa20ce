"""Time the two-vector peers per scenario beside the analytic solver, in one run.

    .venv/bin/python bench/bench_peers.py [N]

For N random two-vector scenarios (comparisons.peers.random_two_vector), each solver's
`solve` on the whole list, best of REPEATS, as microseconds per scenario and as a ratio to
the analytic solver's `solve` on the same list measured in the same run. Orekit's JVM start
(once per process) is timed on its own, before the per-call figures. A solver whose package
is missing is reported as such.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from common import best_of

from comparisons import peers
from comparisons.solvers import registry

REPEATS = 3
"""Each figure is the best of this many runs (the machine is shared)."""

SOLVERS = ("analytic", "orekit", "basilisk-twobody", "wahba-baseline",
           "wahba-baseline:weight=inf")
"""The baseline first: every ratio is to it."""


def jvm_start_seconds() -> float | None:
    """Seconds to start the JVM and load Orekit's classes here (None if not installed)."""
    from comparisons.solvers import orekit

    if orekit.available():
        return None
    start = time.perf_counter()
    orekit.start_jvm()
    return time.perf_counter() - start


def per_scenario(n: int) -> dict[str, float | None]:
    """Best seconds per scenario of each of SOLVERS' solve on n scenarios (None: unavailable)."""
    scenarios = peers.random_two_vector(n)
    out: dict[str, float | None] = {}
    for name in SOLVERS:
        solver = registry.get(name)
        if not solver.supports(scenarios[0]):
            out[name] = None
            continue
        solver.solve(scenarios[:2])  # warm: imports, first JIT of the JVM's paths
        out[name] = best_of(lambda s=solver: s.solve(scenarios), REPEATS) / n
    return out


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    jvm = jvm_start_seconds()
    print(f"Orekit JVM start: {'not installed' if jvm is None else f'{jvm:.2f} s'}")
    times = per_scenario(n)
    base = times["analytic"]
    print(f"{'solver':28s} {'us/scenario':>12s} {'x analytic':>11s}   (N = {n})")
    for name, seconds in times.items():
        if seconds is None:
            print(f"{name:28s} {'unavailable':>12s}")
        else:
            print(f"{name:28s} {seconds * 1e6:12.1f} {seconds / base:11.2f}")


if __name__ == "__main__":
    main()
