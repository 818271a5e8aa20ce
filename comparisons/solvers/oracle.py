"""The numerical truth (oracle/: IPOPT over the full attitude with a convex bound) as a Solver.

Each scenario becomes an `oracle.Problem` (its requirements in priority order and the current
attitude BN) and is solved on its own. `certified` is the oracle's own evidence flag (solver
status, residuals, convex-bound gap); the evidence is kept in `extra`. The oracle's
InputError is converted to the harness's form; any other failure is a `failed` Solution.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

import oracle
from comparisons.errors import InputError
from comparisons.scenario import Requirement, Scenario
from comparisons.solvers import Solution


def oracle_requirement(r: Requirement) -> Any:
    """The oracle's form of one requirement (unit vectors, K, theta in rad)."""
    u, v = np.asarray(r.body_B), np.asarray(r.inertial_N)
    if r.kind == "align":
        return oracle.Requirement.align(u, v)
    if r.kind == "power":
        return oracle.Requirement.power(u, v, r.K)
    if r.kind == "keep_in":
        return oracle.Requirement.keep_in(u, v, r.theta)
    return oracle.Requirement.keep_out(u, v, r.theta)


def oracle_problem(scenario: Scenario) -> Any:
    """The scenario as an oracle.Problem, converting oracle's InputError to the harness's."""
    try:
        return oracle.Problem([oracle_requirement(r) for r in scenario.requirements],
                              scenario.BN)
    except oracle.InputError as err:
        raise InputError(f"oracle.{err.field}", err.problem) from None


def evidence(result: Any) -> dict[str, Any]:
    """The JSON-serialisable evidence of an oracle result (its to_dict(), else its fields)."""
    if hasattr(result, "to_dict"):
        data = result.to_dict()
    elif hasattr(result, "__dataclass_fields__"):
        data = {k: getattr(result, k) for k in result.__dataclass_fields__}
    else:
        data = {}
    return {k: v for k, v in data.items() if k != "RN"}


def _failed(err: Exception, start: float) -> Solution:
    if isinstance(err, oracle.InputError | InputError):
        field = err.field if isinstance(err, InputError) else f"oracle.{err.field}"
        return Solution("failed", message=f"{field}: {err.problem}",
                        seconds=time.perf_counter() - start)
    return Solution("failed", message=f"{type(err).__name__}: {err}",
                    seconds=time.perf_counter() - start)


class OracleSolver:
    """IPOPT lexicographic NLP with the convex bound (oracle.solve), per scenario."""

    name = "oracle"

    def __init__(self, **options: Any) -> None:
        self.options = options

    def supports(self, scenario: Scenario) -> bool:
        """The oracle takes any priority order."""
        return True

    def solve_one(self, scenario: Scenario, **options: Any) -> Solution:
        """Solve one scenario (options: oracle.solve's, over the solver's own); never raises
        for a scenario (failed Solution instead)."""
        start = time.perf_counter()
        try:
            result = oracle.solve(oracle_problem(scenario), **{**self.options, **options})
            RN = np.asarray(result.RN, dtype=float)
        except Exception as err:  # the truth failing is recorded, not raised
            return _failed(err, start)
        return Solution(
            "ok",
            RN=RN,
            certified=bool(getattr(result, "certified", False)),
            message=str(getattr(result, "message", "")),
            seconds=time.perf_counter() - start,
            extra=evidence(result),
        )

    def solve_held(self, scenario: Scenario, held: list[float],
                   start_RN: np.ndarray | None = None) -> Solution:
        """The truth re-solved with the first len(held) requirements held at given limits
        (an alignment's an angle in rad, others a violation; oracle.solve's `held`), from
        start_RN first: what the later levels reach given another solver's earlier values."""
        return self.solve_one(scenario, held=list(held), start_RN=start_RN)

    def solve(self, scenarios: list[Scenario]) -> list[Solution]:
        """One Solution per scenario, in order."""
        return [self.solve_one(s) for s in scenarios]
