"""The sampling oracle (oracle.sample) as a Solver: feasible arcs per level on its own circle.

`oracle.sample` builds the circle `RN(psi') = PRV(h1_B, psi') R0` from an aligned attitude R0
of its choice; the Solution keeps its arcs in psi' (`spaces`, one list per requirement after
the alignment, as the analytic solver's), its tie-break attitude and psi', and `R0` (and a
sampling resolution, if the oracle reports one) in `extra`; comparisons.verdict_spaces.judge_spaces
maps them onto the analytic psi. With `extrema=True` it also asks `oracle.extrema` for the
min and max cosine of every requirement after the alignment, in `extra["extrema"]` (None
for the alignment itself).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

import oracle
from comparisons.scenario import Scenario
from comparisons.solvers import Solution
from comparisons.solvers.oracle import _failed, evidence, oracle_problem


def _arcs(level: Any) -> list[tuple[float, float]]:
    if hasattr(level, "to_list"):
        level = level.to_list()
    return [(float(lo), float(hi)) for lo, hi in level]


def _extremum_pair(result: Any) -> tuple[float, float]:
    if isinstance(result, tuple | list):
        return float(result[0]), float(result[1])
    for lo, hi in (("min", "max"), ("minimum", "maximum"), ("cmin", "cmax")):
        if hasattr(result, lo):
            return float(getattr(result, lo)), float(getattr(result, hi))
    raise TypeError(f"cannot read min and max from {type(result).__name__}")


class SamplingSolver:
    """Dense sampling of the aligned circle (needs the alignment first)."""

    name = "sampling"

    def __init__(self, extrema: bool = False, **options: Any) -> None:
        self.extrema = extrema
        self.options = options

    def supports(self, scenario: Scenario) -> bool:
        """Sampling walks the circle of aligned attitudes: the alignment must come first."""
        return scenario.order[:1] == ("align",)

    def solve_one(self, scenario: Scenario) -> Solution:
        """Sample one scenario; never raises for a scenario (failed Solution instead)."""
        if not self.supports(scenario):
            return Solution("unsupported", message="sampling needs the alignment first")
        start = time.perf_counter()
        try:
            problem = oracle_problem(scenario)
            result = oracle.sample(problem, **self.options)
            extra = evidence(result)
            extra["R0"] = np.asarray(result.R0, dtype=float).tolist()
            resolution = getattr(result, "resolution", None)
            if resolution is not None:
                extra["resolution_rad"] = float(resolution)
            if self.extrema:
                extra["extrema"] = [
                    None if i == 0 else _extremum_pair(oracle.extrema(problem, i))
                    for i in range(len(scenario.requirements))
                ]
            RN = np.asarray(result.RN, dtype=float)
            psi = result.psi(RN)
            spaces = [_arcs(level) for level in result.arcs[1:]]
        except Exception as err:  # the truth failing is recorded, not raised
            return _failed(err, start)
        return Solution(
            "ok",
            RN=RN,
            psi=psi,
            spaces=spaces,
            certified=True,
            seconds=time.perf_counter() - start,
            extra=extra,
        )

    def solve(self, scenarios: list[Scenario]) -> list[Solution]:
        """One Solution per scenario, in order."""
        return [self.solve_one(s) for s in scenarios]
