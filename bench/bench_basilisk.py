"""Time Basilisk's oneAxisSolarArrayPoint through its Python API, one scenario per call.

    .venv/bin/python bench/bench_basilisk.py [N]

Prints microseconds per scenario for: the bare `UpdateState` (inputs unchanged), one scenario
(set h1Hat_B, hHat_N, a1Hat_B, write the navigation message, `UpdateState`, read sigma_RN),
the same with a `Reset` per scenario, and `BasiliskSolver.solve`; each as a ratio to the bare
call measured in the same run. `basilisk_rate(n)` is the one-scenario figure as scenarios per
second, for the analytic benchmark to measure Basilisk in its own run.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable

import numpy as np
from common import best_of


def random_problems(n: int, seed: int = 0) -> list[tuple[list[float], ...]]:
    """n random (h1_B, hR_N, a1_B, s_B, sigma_BN) as Python lists, unit vectors where due."""
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(4, n, 3))
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    sigma = rng.uniform(-0.5, 0.5, size=(n, 3))
    return [
        tuple(x.tolist() for x in (v[0, i], v[1, i], v[2, i], v[3, i], sigma[i])) for i in range(n)
    ]


class _Driver:
    """One oneAxisSolarArrayPoint with a stand-alone navigation message."""

    def __init__(self) -> None:
        from Basilisk.architecture import messaging
        from Basilisk.fswAlgorithms import oneAxisSolarArrayPoint

        self.nav = messaging.NavAttMsgPayload()
        self.nav_msg = messaging.NavAttMsg().write(self.nav)
        self.module = oneAxisSolarArrayPoint.oneAxisSolarArrayPoint()
        self.module.attNavInMsg.subscribeTo(self.nav_msg)
        self.module.h1Hat_B, self.module.hHat_N = [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]
        self.module.a1Hat_B = [0.0, 1.0, 0.0]
        self.module.SelfInit()  # before Reset: Reset without it crashes the interpreter
        self.module.Reset(0)
        self.module.UpdateState(0)  # the output message exists before anything reads it

    def scenario(self, problem: tuple[list[float], ...], t_ns: int, reset: bool) -> list[float]:
        h1_B, hR_N, a1_B, s_B, sigma_BN = problem
        m = self.module
        m.h1Hat_B, m.hHat_N, m.a1Hat_B = h1_B, hR_N, a1_B
        self.nav.sigma_BN, self.nav.vehSunPntBdy = sigma_BN, s_B
        self.nav_msg.write(self.nav)
        if reset:
            m.Reset(0)
        m.UpdateState(t_ns)
        return m.attRefOutMsg.read().sigma_RN


REPEATS = 3
"""Each figure is the best of this many runs (the machine is shared)."""


def _seconds(run: Callable[[], object]) -> float:
    return best_of(run, REPEATS)


def time_bare(n: int) -> float:
    """Seconds per bare UpdateState (same inputs, increasing time stamps)."""
    d = _Driver()
    update = d.module.UpdateState
    return _seconds(lambda: [update(i) for i in range(1, n + 1)]) / n


def time_scenarios(n: int, reset: bool = False, seed: int = 0) -> float:
    """Seconds per scenario: inputs written, UpdateState, sigma_RN read (time stamps 1 ns apart
    so the finite-difference rates stay finite without a Reset)."""
    d = _Driver()
    loop = list(enumerate(random_problems(n, seed), start=1))
    return _seconds(lambda: [d.scenario(p, i, reset) for i, p in loop]) / n


def time_update_new_inputs(n: int, seed: int = 0) -> float:
    """Seconds per UpdateState alone on new inputs each call: every call timed on its own with
    perf_counter_ns, less the cost of an empty timed region; best of REPEATS."""
    d = _Driver()
    problems = random_problems(n, seed)
    clock, update = time.perf_counter_ns, d.module.UpdateState
    best = math.inf
    for _ in range(REPEATS):
        total = empty = 0
        for i, (h1_B, hR_N, a1_B, s_B, sigma_BN) in enumerate(problems, start=1):
            d.module.h1Hat_B, d.module.hHat_N, d.module.a1Hat_B = h1_B, hR_N, a1_B
            d.nav.sigma_BN, d.nav.vehSunPntBdy = sigma_BN, s_B
            d.nav_msg.write(d.nav)
            t0 = clock()
            update(i)
            t1 = clock()
            t2 = clock()
            total += t1 - t0
            empty += t2 - t1
        best = min(best, (total - empty) * 1e-9 / n)
    return best


def time_solver(n: int, seed: int = 0) -> float:
    """Seconds per scenario through BasiliskSolver.solve (Scenario in, Solution out)."""
    from comparisons.scenario import Requirement, Scenario
    from comparisons.solvers.basilisk import BasiliskSolver

    scenarios = []
    for i, (h1_B, hR_N, a1_B, s_N, sigma_BN) in enumerate(random_problems(n, seed)):
        reqs = (Requirement("align", h1_B, hR_N), Requirement("power", a1_B, s_N))
        scenarios.append(Scenario(f"bench-{i}", tuple(sigma_BN), reqs))
    solver = BasiliskSolver()
    return _seconds(lambda: solver.solve(scenarios)) / n


def cycle_seconds(problems: list[tuple[list[float], ...]], reset: bool = True) -> list[float]:
    """Seconds of each of Basilisk's module cycles through Python, one per problem: inputs
    written, Reset (with `reset`), UpdateState, sigma_RN read; each call timed on its own."""
    d = _Driver()
    clock, out = time.perf_counter, []
    for i, p in enumerate(problems, start=1):
        t0 = clock()
        d.scenario(p, i, reset)
        out.append(clock() - t0)
    return out


def basilisk_rate(n: int) -> float:
    """Scenarios per second of oneAxisSolarArrayPoint driven through its Python API (one
    scenario: inputs written, UpdateState, sigma_RN read), measured now on n scenarios."""
    return 1.0 / time_scenarios(n)


def main(argv: list[str]) -> int:
    n = int(argv[1]) if len(argv) > 1 else 100_000
    bare = time_bare(n)
    cycle = time_scenarios(n)
    rows = [
        ("bare UpdateState", bare),
        ("UpdateState alone, new inputs each call", time_update_new_inputs(n)),
        ("one scenario (write, UpdateState, read)", cycle),
        ("one scenario with Reset", time_scenarios(n, reset=True)),
        ("BasiliskSolver.solve", time_solver(min(n, 20_000))),
    ]
    print(f"oneAxisSolarArrayPoint, {n} scenarios (solver row: {min(n, 20_000)})")
    print(f"{'':42s} {'us/scenario':>12s} {'ratio to bare':>14s} {'scenarios/s':>12s}")
    for label, seconds in rows:
        print(f"{label:42s} {seconds * 1e6:12.2f} {seconds / bare:14.2f} {1 / seconds:12.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
