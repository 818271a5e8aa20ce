"""Benchmark of the harness's analytic adapter (comparisons.solvers.analytic) against the bare
analytic.reference on the same scenarios, at N and 8 N.

Run: .venv/bin/python bench/bench_adapter.py [N]   (default N = 4096: 4096 and 32768 scenarios)
Prints, per size, seconds per scenario of analytic.reference (the baseline, measured in the same
run on the same stacked inputs) and of AnalyticSolver.solve, their ratio, and the growth of the
adapter's cost per scenario from N to 8 N (about 1 when linear, about 8 when quadratic).
Nothing is asserted.
"""

from __future__ import annotations

import sys
import time

import numpy as np

import analytic
from comparisons import generators
from comparisons.solvers.analytic import AnalyticSolver, _array, _requirements


def best_of(fn, repeats: int = 3) -> float:
    """The least wall time of `repeats` calls of fn, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def per_scenario(n: int) -> tuple[float, float]:
    """(analytic.reference, AnalyticSolver.solve) seconds per scenario on n random scenarios."""
    batch = generators.random_scenarios(n, seed=1)
    BN, reqs, array = np.array([s.BN for s in batch]), _requirements(batch), _array(batch)
    bare = best_of(lambda: analytic.reference(BN, reqs, array=array))
    adapter = best_of(lambda: AnalyticSolver().solve(batch))
    return bare / n, adapter / n


def main(argv: list[str]) -> None:
    n = int(argv[0]) if argv else 4096
    rows = [(m, *per_scenario(m)) for m in (n, 8 * n)]
    print(f"{'scenarios':>10} {'reference us':>13} {'adapter us':>11} {'adapter/reference':>18}")
    for m, bare, adapter in rows:
        print(f"{m:>10} {bare * 1e6:>13.2f} {adapter * 1e6:>11.2f} {adapter / bare:>18.1f}")
    growth = rows[1][2] / rows[0][2]
    print(f"adapter cost per scenario, {8 * n} against {n}: x{growth:.2f} (1 linear, 8 quadratic)")


if __name__ == "__main__":
    main(sys.argv[1:])
