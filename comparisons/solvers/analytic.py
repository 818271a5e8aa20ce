"""The closed-form solver of the paper (analytic/) as a harness Solver.

Scenarios are grouped by priority order and array inputs (with or without an array, with or
without a desired Sun angle sigma), stacked into arrays, and each group goes to
`analytic.reference` in one vectorised call. Scenarios the closed forms do not cover come back
`unsupported` (the orders for which `analytic.supports` is False: other than align-first or
power-align-first). `spaces` holds one arc list per requirement other than the alignment
(analytic's psi); `extra` has the branch names per requirement (`case`), the Eq. 7 frame `DN`
and the Eq. 38 `conflict` flags. If a batch raises analytic's InputError, its
scenarios are retried one by one so that one bad case fails alone, with the error converted
to the harness's form in the message.
"""

from __future__ import annotations

import time
from collections import defaultdict
from typing import Any

import numpy as np

import analytic
from comparisons.errors import InputError
from comparisons.scenario import Scenario
from comparisons.solvers import Solution

_KIND_CLASS = {"align": "Align", "power": "Power", "keep_in": "KeepIn", "keep_out": "KeepOut"}


def _group_key(s: Scenario) -> tuple[Any, ...]:
    has_sigma = s.array is not None and s.array.sigma is not None
    return (s.order, s.array is not None, has_sigma)


def _requirements(batch: list[Scenario]) -> list[Any]:
    """analytic requirement objects, one per priority level, each field stacked over batch."""
    out = []
    for j, kind in enumerate(batch[0].order):
        u = np.array([s.requirements[j].body_B for s in batch])
        v = np.array([s.requirements[j].inertial_N for s in batch])
        cls = getattr(analytic, _KIND_CLASS[kind])
        if kind == "align":
            out.append(cls(u, v))
        elif kind == "power":
            out.append(cls(u, v, np.array([s.requirements[j].K for s in batch])))
        else:
            out.append(cls(u, v, np.array([s.requirements[j].theta for s in batch])))
    return out


def _array(batch: list[Scenario]) -> Any:
    if batch[0].array is None:
        return None
    b = np.array([s.array.zero_B for s in batch])  # type: ignore[union-attr]
    angle = np.array([s.array.angle for s in batch])  # type: ignore[union-attr]
    sigma = None
    if batch[0].array.sigma is not None:  # type: ignore[union-attr]
        sigma = np.array([s.array.sigma for s in batch])  # type: ignore[union-attr]
    return analytic.ArrayGeometry(b, angle, sigma)


def _arc_lists(arcset: Any) -> list[list[tuple[float, float]]]:
    """ArcSet.to_list for every scenario of a flat batch, reading the arrays once (to_list(i)
    per scenario reads all of them each time: quadratic in the batch)."""
    lo, length, valid = (np.asarray(x).reshape(-1, np.shape(x)[-1]).tolist()
                         for x in arcset.arcs())
    return [sorted((a, a + b) for a, b, v in zip(*row, strict=True) if v)
            for row in zip(lo, length, valid, strict=True)]


def _solutions(ref: Any, n: int, seconds: float) -> list[Solution]:
    """One Solution per scenario of a flat batch of n, each field of `ref` read once."""
    spaces = [_arc_lists(arcset) for arcset in ref.spaces]
    cases = [[analytic.CASE_NAMES.get(c, str(c)) for c in row]
             for row in np.asarray(ref.case).reshape(n, -1).tolist()]
    DN = np.asarray(ref.DN).reshape(n, 3, 3).tolist()
    conflict = np.asarray(ref.conflict).reshape(n, -1).tolist()
    RN = np.asarray(ref.RN, dtype=float).reshape(n, 3, 3)
    psi = np.asarray(ref.psi, dtype=float).reshape(n).tolist()
    alpha = [None] * n if ref.alpha is None else np.asarray(ref.alpha).reshape(n).tolist()
    gamma = [None] * n if ref.gamma is None else np.asarray(ref.gamma).reshape(n).tolist()
    out = []
    for i in range(n):
        extra: dict[str, Any] = {"case": cases[i], "DN": DN[i], "conflict": conflict[i]}
        if gamma[i] is not None:
            extra["gamma"] = gamma[i]
        out.append(Solution("ok", RN=RN[i], alpha=alpha[i], psi=psi[i],
                            spaces=[level[i] for level in spaces], seconds=seconds,
                            extra=extra))
    return out


def _converted(err: analytic.InputError) -> InputError:
    return InputError(f"analytic.{err.field}", err.problem)


class AnalyticSolver:
    """The paper's closed form, vectorised (analytic.reference once per group of scenarios)."""

    name = "analytic"

    def supports(self, scenario: Scenario) -> bool:
        """One alignment, first or right after a first power requirement (analytic.supports)."""
        return analytic.supports(scenario.order)

    def _solve_group(self, batch: list[Scenario]) -> list[Solution]:
        start = time.perf_counter()
        BN = np.array([s.BN for s in batch])
        ref = analytic.reference(BN, _requirements(batch), array=_array(batch))
        return _solutions(ref, len(batch), (time.perf_counter() - start) / len(batch))

    def _solve_one(self, scenario: Scenario) -> Solution:
        try:
            return self._solve_group([scenario])[0]
        except analytic.InputError as err:
            return Solution("failed", message=str(_converted(err)))
        except Exception as err:  # a fault of the candidate is a finding, not a crash
            return Solution("failed", message=f"{type(err).__name__}: {err}")

    def solve(self, scenarios: list[Scenario]) -> list[Solution]:
        """One Solution per scenario, in order."""
        for i, s in enumerate(scenarios):
            if not isinstance(s, Scenario):
                raise InputError(f"scenarios[{i}]", f"expected a Scenario, got {type(s).__name__}")
        out: list[Solution | None] = [None] * len(scenarios)
        groups: dict[tuple[Any, ...], list[int]] = defaultdict(list)
        for i, s in enumerate(scenarios):
            if self.supports(s):
                groups[_group_key(s)].append(i)
            else:
                out[i] = Solution("unsupported", message=f"no closed form for the order {s.order}")
        for idx in groups.values():
            batch = [scenarios[i] for i in idx]
            try:
                solved = self._solve_group(batch)
            except Exception:
                solved = [self._solve_one(s) for s in batch]
            for i, sol in zip(idx, solved, strict=True):
                out[i] = sol
        return out  # type: ignore[return-value]
