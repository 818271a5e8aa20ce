"""The closed-form solver of the paper (analytic/) as a harness Solver.

Scenarios are grouped by priority order and array inputs (with or without an array, with or
without a desired Sun angle sigma), stacked into arrays, and each group goes to
`analytic.reference` in one vectorised call. Scenarios the closed forms do not cover come back
`unsupported` (orders other than align-first or power-align-first, and analytic's
`supported` mask). `spaces` holds one arc list per requirement other than the alignment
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


def _case_names(ref: Any, i: int) -> list[str]:
    """Per requirement, the name of the branch it fell into (analytic.CASE_NAMES)."""
    codes = np.asarray(ref.case).reshape(-1, len(ref.kinds))[i]
    return [analytic.CASE_NAMES.get(int(c), str(int(c))) for c in codes]


def _item(x: Any, i: int) -> Any:
    a = np.asarray(x)
    return a[i] if a.ndim else a


def _arc_lists(arcset: Any) -> list[list[tuple[float, float]]]:
    """ArcSet.to_list for every scenario of a flat batch, reading the arrays once."""
    lo, length, valid = (np.asarray(x).reshape(-1, np.shape(x)[-1]) for x in arcset.arcs())
    return [sorted((float(a), float(a + b)) for a, b, v in zip(*row, strict=True) if v)
            for row in zip(lo, length, valid, strict=True)]


def _solution(ref: Any, i: int, seconds: float, spaces: list[Any]) -> Solution:
    if not bool(_item(ref.supported, i)):
        return Solution("unsupported", message="analytic does not cover this case",
                        seconds=seconds)
    extra: dict[str, Any] = {
        "case": _case_names(ref, i),
        "DN": np.asarray(_item(ref.DN, i)).tolist(),
        "conflict": np.asarray(_item(ref.conflict, i)).tolist(),
    }
    if ref.gamma is not None:
        extra["gamma"] = float(_item(ref.gamma, i))
    return Solution(
        "ok",
        RN=np.asarray(_item(ref.RN, i), dtype=float),
        alpha=None if ref.alpha is None else float(_item(ref.alpha, i)),
        psi=float(_item(ref.psi, i)),
        spaces=[level[i] for level in spaces],
        seconds=seconds,
        extra=extra,
    )


def _converted(err: analytic.InputError) -> InputError:
    return InputError(f"analytic.{err.field}", err.problem)


class AnalyticSolver:
    """The paper's closed form, vectorised (analytic.reference once per group of scenarios)."""

    name = "analytic"

    def supports(self, scenario: Scenario) -> bool:
        """One alignment, first or right after a first power requirement (analytic.reference)."""
        order = scenario.order
        return order.count("align") == 1 and (order[0] == "align" or order[:2] == ("power",
                                                                                  "align"))

    def _solve_group(self, batch: list[Scenario]) -> list[Solution]:
        start = time.perf_counter()
        BN = np.array([s.BN for s in batch])
        ref = analytic.reference(BN, _requirements(batch), array=_array(batch))
        spaces = [_arc_lists(arcset) for arcset in ref.spaces]
        seconds = (time.perf_counter() - start) / len(batch)
        return [_solution(ref, i, seconds, spaces) for i in range(len(batch))]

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
