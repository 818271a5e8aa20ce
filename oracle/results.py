"""Result objects of the oracle: readable when printed, `to_dict()` JSON-serialisable."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def plain(x: object) -> object:
    """numpy scalars and arrays to Python floats and lists, recursively."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [plain(v) for v in x]
    return x


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.3e}"


@dataclass
class Level:
    """One lexicographic level.

    index: requirement index (None for the tie-break); kind: requirement kind or "tie_break";
    value: the level's optimum, the requirement's violation at the level's best attitude
    (tie-break: 1 - (q_RN . q_BN)^2 = sin^2(slew/2), slew the rotation angle from [BN]);
    violation: the same quantity at the final attitude; status: IPOPT return status of the best
    run, or "trivial" (a top alignment, always exactly achievable), "warm start met" (a warm
    start already met the requirement: optimum zero, no solve), "held-set end" (the best
    attitude is one of the held set's exact ends on the aligned circle, `oracle.circle`; the
    first IPOPT run's status instead when no IPOPT run succeeded) or "pinned" (the attitude was
    already unique, see `oracle.lexicographic`); iterations: IPOPT iterations of the best run;
    solves: IPOPT runs spent; residual: largest excess of the best attitude over the held rows
    (cosine units); bound: the convex relaxation's lower bound on value (None if not computed);
    gap: value - bound; certified: -BOUND_TOL <= gap <= cert_tol with value and bound on the
    same held rows, or on the aligned circle the held set's ends (`certificate`) with gap >=
    -BOUND_TOL, and the final attitude within HOLD_SLACK of value (or, for pinned levels,
    the certificate of the level that pinned it); status "inconsistent" when the value lies
    below its own bound by more than BOUND_TOL (never certified; see `note`); bound_status:
    conic solver status; rank: rank of the relaxed Z; optima: distinct local optima found,
    [(value, q_RN), ...] best first; hold_excess: violation - value, by how much the final
    attitude exceeds this level's optimum (at most HOLD_SLACK = 1e-13 when certified);
    ambiguous: two or more minimisers within cert_tol, or a relaxation too close to rank one
    to tell one from two (see `note`; such a level pins only at the exact extremum of its
    cosine on the aligned circle); rounding: by how much the value may lie below the exact
    lexicographic optimum through freedom that rounding at an earlier level opens (cosine
    units, `oracle.rounding`; 0 off the aligned circle); status "ill_conditioned" when that
    exceeds ROUNDING_GAIN = 1e-10 (never certified); certificate: the evidence of an optimised
    level, "bound" (its gap) or "held-set ends" (on the aligned circle, no worse than the best
    of the held set's ends and stationary points, `oracle.circle`: a certificate beside a
    bound solved to optimality that the value is not below), "" otherwise; note: what is
    wrong or ambiguous, in words ("" if nothing).
    """

    index: int | None
    kind: str
    value: float
    violation: float = float("nan")
    status: str = ""
    iterations: int = 0
    solves: int = 0
    residual: float = 0.0
    bound: float | None = None
    gap: float | None = None
    certified: bool = False
    bound_status: str = ""
    rank: int = 0
    optima: list[tuple[float, np.ndarray]] = field(default_factory=list)
    hold_excess: float = float("nan")
    ambiguous: bool = False
    rounding: float = 0.0
    certificate: str = ""
    note: str = ""

    def to_dict(self) -> dict:
        """JSON-serialisable copy (quaternions as lists)."""
        d = {k: getattr(self, k) for k in (
            "index", "kind", "value", "violation", "status", "iterations", "solves", "residual",
            "bound", "gap", "certified", "bound_status", "rank", "hold_excess", "ambiguous",
            "rounding", "certificate", "note")}
        d["optima"] = [{"value": v, "q_RN": q} for v, q in self.optima]
        return plain(d)

    def __str__(self) -> str:
        name = "tie-break" if self.index is None else f"{self.index}:{self.kind}"
        return (f"{name:<12} value {_fmt(self.value)} bound {_fmt(self.bound)} gap "
                f"{_fmt(self.gap)} {'certified' if self.certified else 'UNCERTIFIED'} "
                f"[{self.status}, {self.iterations} it, {self.solves} solves, "
                f"{len(self.optima)} optima, hold excess {_fmt(self.hold_excess)}]"
                + (f" {self.note}" if self.note else ""))


@dataclass
class Solution:
    """The oracle's lexicographic optimum and its evidence.

    levels: one Level per requirement, priority order; tie_break: the final level (None if off);
    RN: reference DCM [RN]; sigma_RN: its MRP (|sigma| <= 1); q_RN: its scalar-first quaternion
    (q0 >= 0); violations: each requirement's violation at RN; certified: every requirement level
    certified (the levels it covers are `certified_levels`; the tie-break is certified on its
    own, `tie_break.certified`, and `tie_break_certified` says it); alignment_residual:
    largest angle (rad) between u_B and [RN] v_N over the held alignments (None without one);
    local_optima: distinct optima of the last solved level.
    """

    levels: list[Level]
    tie_break: Level | None
    RN: np.ndarray
    sigma_RN: np.ndarray
    q_RN: np.ndarray
    violations: np.ndarray
    certified: bool
    alignment_residual: float | None
    local_optima: list[np.ndarray]

    @property
    def certified_levels(self) -> list[str]:
        """The levels `certified` covers, as "index:kind": every requirement level."""
        return [f"{lv.index}:{lv.kind}" for lv in self.levels]

    @property
    def tie_break_certified(self) -> bool | None:
        """The tie-break's own certificate (None without a tie-break)."""
        return None if self.tie_break is None else self.tie_break.certified

    @property
    def solves(self) -> int:
        """IPOPT runs spent on the whole problem."""
        return sum(lv.solves for lv in self.all_levels)

    @property
    def all_levels(self) -> list[Level]:
        """The requirement levels followed by the tie-break, if any."""
        return self.levels + ([self.tie_break] if self.tie_break is not None else [])

    def to_dict(self) -> dict:
        """JSON-serialisable copy."""
        return plain({
            "levels": [lv.to_dict() for lv in self.levels],
            "tie_break": None if self.tie_break is None else self.tie_break.to_dict(),
            "RN": self.RN, "sigma_RN": self.sigma_RN, "q_RN": self.q_RN,
            "violations": self.violations, "certified": self.certified,
            "certified_levels": self.certified_levels,
            "tie_break_certified": self.tie_break_certified,
            "alignment_residual": self.alignment_residual, "local_optima": self.local_optima,
            "solves": self.solves})

    def __str__(self) -> str:
        tie = {None: "", True: ", tie-break certified", False: ", tie-break UNCERTIFIED"}
        head = (f"oracle solution ({'certified' if self.certified else 'UNCERTIFIED'} at "
                f"{', '.join(self.certified_levels)}{tie[self.tie_break_certified]}), "
                f"q_RN = {np.array2string(self.q_RN, precision=9)}, "
                f"alignment residual {_fmt(self.alignment_residual)} rad")
        return "\n".join([head, *(f"  {lv}" for lv in self.all_levels)])
