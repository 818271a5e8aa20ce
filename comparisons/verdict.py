"""Verdicts: a candidate solver's answer judged against the truth (the certified oracle).

Outcomes (`OUTCOMES`):

- `agree`: equal violation vectors within tolerance and the same attitude (within
  `attitude_rad`), and, when the candidate gives an array angle, the array sees the Sun at
  the target angle (within `alpha_rad`).
- `worse`: the candidate's violation vector is lexicographically worse; `level` is the first
  requirement that decides (index into the scenario's requirements, or `len(requirements)`
  for the array angle) and `amount` how much worse there (cosine units; radians for the
  alignment and the array).
- `tie`: equal violations, different attitudes, and the shared tie-break (least slew from
  the current attitude) cannot separate them; else the farther one loses at level
  `tie-break` (see `_tie_break`). The slews are in `details`.
- `trade`: the answers part first at a level k within tolerance and the other one wins at a
  later level i beyond it, and the truth re-solved holding the candidate's own values at
  levels 0..i-1 reaches the candidate's value at i: the candidate gave `amount` at level k
  (`level`, `level_name`) to gain `details["gained"]` at `details["gained_level_name"]`
  (the tie-break: rad of slew). Neither solver failed; the candidate spent its tolerance.
  When it is the truth that gave at k, the candidate is judged against the re-solved truth
  instead (`details["parted_at"]`, `details["violations_resolved"]`).
- `truth_uncertified`: the oracle failed, is not certified, or the candidate beats it (a
  candidate better than the truth, also with its own earlier values held, means the truth
  failed).
- `solver_error`: the candidate failed or returned something that is not an attitude.
- `unsupported`: the candidate cannot express the scenario's priority order.

Tolerances come from `Scenario.tolerances` (defaults in comparisons.scenario.Tolerances):

- `violation` = 1e-8: absolute, on each violation `max(0, lo - c, c - hi)` (cosine units),
  widened at a level after an ill-conditioned one by what rounding there leaves open
  (`conditioning_tolerances`; the tolerance model of docs/architecture.md).
- `alignment_rad` = 1e-7: on the alignment residual angle (the align level compares angles,
  since 1 - c is quadratic in the angle).
- `attitude_rad` = 1e-6: attitudes closer than this are the same (agree, not tie).
- `alpha_rad` = 1e-6: array Sun angle against its target.
- `psi_rad` = 1e-6: arc sets (Hausdorff distance, measure of the symmetric difference), on
  top of the sampling oracle's own resolution.
- `tangency` = 1e-3: an arc boundary where |dc/dpsi| is below this is ill-conditioned (near
  tangency a cosine error e moves it by about sqrt(e)); such levels are judged by the extrema.
- `extremum` = 1e-7: critical cosine values (min and max of c over the aligned circle, whose
  absolute values are the paper's critical K of Eq. 31) against `oracle.extrema`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from comparisons import frames, metrics
from comparisons.errors import InputError
from comparisons.scenario import Scenario, dump
from comparisons.solvers import Solution

OUTCOMES: tuple[str, ...] = (
    "agree",
    "worse",
    "tie",
    "trade",
    "truth_uncertified",
    "solver_error",
    "unsupported",
)


ROUNDING = 1e-14
"""Violations closer than this are equal to rounding (cosines of unit vectors, ~64 eps)."""


@dataclass
class Verdict:
    """The judgement of one candidate on one scenario (see the module docstring)."""

    outcome: str
    scenario: str
    reason: str = ""
    level: int | None = None
    level_name: str = ""
    amount: float | None = None
    details: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "outcome": self.outcome,
            "scenario": self.scenario,
            "reason": self.reason,
            "level": self.level,
            "level_name": self.level_name,
            "amount": self.amount,
            "details": _jsonable(self.details),
        }

    def __str__(self) -> str:
        where = f" at {self.level_name}" if self.level_name else ""
        by = f" by {self.amount:.3g}" if self.amount is not None else ""
        why = f": {' '.join(self.reason.split())}" if self.reason else ""
        return f"{self.scenario}: {self.outcome}{where}{by}{why}"


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return repr(x)
    return x


def _uncertified(truth: Solution) -> str:
    """Which levels of the truth's evidence (`extra["levels"]`, as the oracle's) lack a
    certificate."""
    levels = truth.extra.get("levels")
    if not isinstance(levels, list):
        return "truth not certified"
    bad = [f"{lv.get('index')}:{lv.get('kind')} (gap {lv.get('gap')}, {lv.get('status')})"
           for lv in levels if isinstance(lv, dict) and not lv.get("certified", True)]
    return "truth not certified at " + ", ".join(bad) if bad else "truth not certified"


def _level_name(scenario: Scenario, level: int) -> str:
    if level >= len(scenario.requirements):
        return "array"
    r = scenario.requirements[level]
    return f"{level}:{r.kind}" + (f" {r.name}" if r.name else "")


def _comparable(scenario: Scenario, m: dict[str, Any]) -> tuple[list[float], list[float]]:
    """Per level the quantity compared and its tolerance: angle for align, else violation."""
    tol = scenario.tolerances
    values, tols = [], []
    for d in m["requirements"]:
        if d["kind"] == "align":
            values.append(d["angle_rad"])
            tols.append(tol.alignment_rad)
        else:
            values.append(d["violation"])
            tols.append(tol.violation)
    return values, tols


def solution_metrics(scenario: Scenario, s: Solution) -> dict[str, Any] | None:
    """metrics.evaluate of the solution's attitude and array angle; None if it gave no
    attitude or one that is not a rotation."""
    if s.status != "ok" or s.RN is None:
        return None
    try:
        return metrics.evaluate(scenario, s.RN, s.alpha)
    except InputError:
        return None


def judge(scenario: Scenario, candidate: Solution, truth: Solution) -> Verdict:
    """Judge the candidate's attitude (and array angle) against the truth's."""
    return judge_metrics(scenario, candidate, truth, solution_metrics(scenario, candidate),
                         solution_metrics(scenario, truth))


def judge_metrics(scenario: Scenario, candidate: Solution, truth: Solution,
                  m_c: dict[str, Any] | None, m_t: dict[str, Any] | None,
                  resolve: bool = True) -> Verdict:
    """judge, given the solution_metrics of the candidate (m_c) and of the truth (m_t), for a
    caller that reports them too (computed once). resolve: re-solve the truth holding the
    candidate's values where the two answers trade between levels (`trade`)."""
    name = scenario.name
    if candidate.status == "unsupported":
        return Verdict("unsupported", name, candidate.message or "order not supported")
    if m_c is None:
        why = candidate.message or "no valid attitude returned"
        return Verdict("solver_error", name, why)
    if m_t is None or not truth.certified:
        why = truth.message or ("truth failed" if m_t is None else _uncertified(truth))
        return Verdict("truth_uncertified", name, why, details={"candidate": m_c})
    v_c, tols = _comparable(scenario, m_c)
    v_t, _ = _comparable(scenario, m_t)
    tols = conditioning_tolerances(scenario, tols)
    details: dict[str, Any] = {
        "violations_candidate": m_c["violations"],
        "violations_truth": m_t["violations"],
        "distance_rad": metrics.attitude_distance(candidate.RN, truth.RN),
        "slew_candidate_rad": m_c["slew_rad"],
        "slew_truth_rad": m_t["slew_rad"],
    }
    sign, i, amount = metrics.lexicographic_compare(v_c, v_t, tols)
    if sign != 0 and resolve and _parted_before(v_c, v_t, i, sign) is not None:
        return _trade(scenario, candidate, truth, m_c, v_c, v_t, tols, i, details)
    if sign > 0:
        return Verdict("worse", name, "violation larger than the truth's", i,
                       _level_name(scenario, i), amount, details)  # type: ignore[arg-type]
    if sign < 0:
        return Verdict("truth_uncertified", name,
                       f"candidate better than the truth by {-amount:.3g}: the truth failed",
                       i, _level_name(scenario, i), amount, details)  # type: ignore[arg-type]
    if "array_error_rad" in m_c:
        err = m_c["array_error_rad"]
        details["array_error_rad"] = err
        if abs(err) > scenario.tolerances.alpha_rad:
            n = len(scenario.requirements)
            return Verdict("worse", name, "array Sun angle off its target", n, "array",
                           abs(err), details)
    if details["distance_rad"] <= scenario.tolerances.attitude_rad:
        return Verdict("agree", name, details=details)
    return _tie_break(scenario, candidate, truth, m_c, m_t, details, resolve)


def _parted_before(v_c: list[float], v_t: list[float], i: int, sign: int) -> int | None:
    """The first level before i where the two answers differ at all, the other way round from
    level i (the candidate better there when it is worse at i, and so on); None if none."""
    for k in range(i):
        if (v_c[k] - v_t[k]) * sign < 0:
            return k
        if v_c[k] != v_t[k]:
            return None
    return None


def resolve_with_candidate(scenario: Scenario, candidate: Solution, truth: Solution,
                           values: list[float], upto: int) -> Solution | None:
    """The truth re-solved with requirements 0..upto-1 held at the candidate's values
    (`values` as `_comparable`'s: angle for align, violation otherwise) and the candidate's
    attitude as the first warm start; None when the truth is not the oracle (no evidence
    `levels` to re-solve with)."""
    if not isinstance(truth.extra.get("levels"), list):
        return None
    from comparisons.solvers.oracle import OracleSolver

    return OracleSolver().solve_held(scenario, [max(0.0, float(x)) for x in values[:upto]],
                                     candidate.RN)


def _trade(scenario: Scenario, candidate: Solution, truth: Solution, m_c: dict[str, Any],
           v_c: list[float], v_t: list[float], tols: list[float], i: int,
           details: dict[str, Any]) -> Verdict:
    """The two answers part first at a level k < i within tolerance and the other one wins at
    level i beyond it: the truth is re-solved holding the candidate's own values at levels
    0..i-1, and the candidate is judged against that (see the module docstring)."""
    name = scenario.name
    k = _parted_before(v_c, v_t, i, 1 if v_c[i] > v_t[i] else -1)
    assert k is not None
    resolved = resolve_with_candidate(scenario, candidate, truth, v_c, i)
    m_r = solution_metrics(scenario, resolved) if resolved is not None else None
    details["parted_at"] = k
    if resolved is None or m_r is None or not resolved.certified:
        why = ("no re-solve: the truth is not the oracle" if resolved is None
               else resolved.message or _uncertified(resolved))
        return Verdict("truth_uncertified", name, f"the answers part at level {k} within "
                       f"tolerance and level {i} decides; the truth held at the candidate's "
                       f"values failed ({why})", i, _level_name(scenario, i), v_c[i] - v_t[i],
                       details)
    v_r, _ = _comparable(scenario, m_r)
    details["violations_resolved"] = m_r["violations"]
    sign, _, amount = metrics.lexicographic_compare(v_c[i:i + 1], v_r[i:i + 1], tols[i:i + 1])
    if sign > 0:
        return Verdict("worse", name, f"violation larger than the truth's even with the "
                       f"candidate's own values held at levels 0..{i - 1}", i,
                       _level_name(scenario, i), amount, details)
    if sign < 0:
        return Verdict("truth_uncertified", name, f"candidate better by {-amount:.3g} than "
                       "the truth holding the candidate's own earlier values: the truth "
                       "failed", i, _level_name(scenario, i), amount, details)
    if v_c[k] > v_t[k]:
        gained = v_t[i] - v_c[i]
        details.update(gained=gained, gained_level=i, gained_level_name=_level_name(scenario, i))
        return Verdict("trade", name, f"the candidate gave {v_c[k] - v_t[k]:.3g} at "
                       f"{_level_name(scenario, k)} (within tolerance) to gain {gained:.3g} "
                       f"at {_level_name(scenario, i)}; the truth holding the candidate's "
                       "values there confirms the gain", k, _level_name(scenario, k),
                       v_c[k] - v_t[k], details)
    # The truth gave at level k and gained at i: judged again against the truth held at the
    # candidate's (better) values.
    verdict = judge_metrics(scenario, candidate, resolved, m_c, m_r, resolve=False)
    verdict.reason = "; ".join(x for x in (verdict.reason, f"the truth gave {v_t[k] - v_c[k]:.3g} "
                               f"at {_level_name(scenario, k)}: judged against it re-solved "
                               "holding the candidate's values") if x)
    verdict.details.update(parted_at=k, violations_resolved=m_r["violations"])
    return verdict


def _circle_sinusoid(scenario: Scenario, r: Any) -> tuple[float, float]:
    """(m, amplitude) of requirement r's cosine m + amp cos(psi - phi) on the aligned circle:
    m = cos(beta) cos(delta), amp = sin(beta) sin(delta) (Eq. 22), frame-free."""
    h1 = np.asarray(scenario.requirements[0].body_B)
    hR1 = np.asarray(scenario.requirements[0].inertial_N)
    u, v = np.asarray(r.body_B), np.asarray(r.inertial_N)
    amp = float(np.linalg.norm(np.cross(u, h1)) * np.linalg.norm(np.cross(v, hR1)))
    return float((u @ h1) * (v @ hR1)), amp


def rounding_spreads(scenario: Scenario) -> list[float]:
    """Per requirement, how far (rad) its level's optimal set on the aligned circle can move
    when its cosine is known to ROUNDING only: ROUNDING / |dc/dpsi| at a bound's crossing,
    at most sqrt(2 ROUNDING / amp) (a tangency or a minimiser at an extremum, and large for a
    nearly flat requirement); 0 for requirements met everywhere on the circle, for the
    alignment and without the alignment first."""
    if scenario.order[:1] != ("align",):
        return [0.0] * len(scenario.requirements)
    out = [0.0]
    for r in scenario.requirements[1:]:
        m, amp = _circle_sinusoid(scenario, r)
        lo, hi = r.bounds
        worst = min(math.pi, math.sqrt(2.0 * ROUNDING / max(amp, 1e-300)))
        if m - amp >= lo and m + amp <= hi:
            out.append(0.0)
        elif all(abs(b) >= 1.0 or not m - amp < b < m + amp for b in (lo, hi)):
            out.append(worst)  # violated everywhere: a minimiser at an extremum
        else:
            slopes = [math.sqrt(amp * amp - (b - m) ** 2) for b in (lo, hi)
                      if abs(b) < 1.0 and m - amp < b < m + amp]
            out.append(min(worst, ROUNDING / max(min(slopes), 1e-300)))
    return out


def conditioning_tolerances(scenario: Scenario, tols: list[float]) -> list[float]:
    """The tolerances of `_comparable` widened, at each level after the alignment, by what its
    cosine can change (amplitude x spread) while the sets of the levels above move by their
    `rounding_spreads`: a later level cannot separate two answers that rounding at an
    ill-conditioned earlier level already leaves apart."""
    spreads = rounding_spreads(scenario)
    out = list(tols)
    for i in range(1, len(out)):
        above = max(spreads[:i])
        if above > 0.0:
            out[i] += _circle_sinusoid(scenario, scenario.requirements[i])[1] * above
    return out


def _tie_break(scenario: Scenario, candidate: Solution, truth: Solution, m_c: dict[str, Any],
               m_t: dict[str, Any], details: dict[str, Any], resolve: bool = True) -> Verdict:
    """Equal violations, different attitudes: the shared tie-break (least slew) decides.

    One side wins only if it is nearer the current attitude by more than `attitude_rad` plus
    the largest of `rounding_spreads` (how far rounding alone moves the levels' sets) while at least
    as good at every level to rounding (ROUNDING, below the truth's HOLD_SLACK: a truth that
    is nearer only by spending part of a level proves nothing); the truth wins only with its
    tie-break certified. A candidate nearer by spending part of a level (by more than
    ROUNDING, within tolerance) traded: `trade`, when the truth re-solved holding the
    candidate's values gets as near. A candidate with `extra["honours_tie_break"] = False`
    (it declares another rule) gets a plain tie.
    """
    tol = scenario.tolerances
    name = scenario.name
    level = len(scenario.requirements) + (1 if scenario.array is not None else 0)
    excess = m_c["slew_rad"] - m_t["slew_rad"]
    spread = max(rounding_spreads(scenario))
    details["slew_excess_rad"] = excess
    details["rounding_spread_rad"] = spread
    margin = tol.attitude_rad + spread

    def no_worse(a: dict[str, Any], b: dict[str, Any]) -> bool:
        return all(x <= y + ROUNDING for x, y in zip(a["violations"], b["violations"], strict=True))

    tie_certified = truth.extra.get("tie_break_certified", True)
    if candidate.extra.get("honours_tie_break", True):
        if excess > margin and no_worse(m_t, m_c):
            if tie_certified is False:
                return Verdict("tie", name, "the truth is nearer the current attitude, but its "
                               "tie-break is uncertified", details=details)
            return Verdict("worse", name, "equal violations, but the truth is nearer the "
                           "current attitude", level, "tie-break", excess, details)
        if -excess > margin and no_worse(m_c, m_t):
            return Verdict("truth_uncertified", name, "candidate nearer the current attitude "
                           "than the truth: the truth's tie-break failed", level, "tie-break",
                           excess, details)
        if -excess > margin and resolve:
            return _tie_trade(scenario, candidate, truth, m_c, m_t, excess, details)
    return Verdict("tie", name, "different attitude, equal violations", details=details)


def _tie_trade(scenario: Scenario, candidate: Solution, truth: Solution, m_c: dict[str, Any],
               m_t: dict[str, Any], excess: float, details: dict[str, Any]) -> Verdict:
    """The candidate is nearer the current attitude but worse at some level by more than
    ROUNDING (within tolerance): a trade if the truth, re-solved holding the candidate's
    values at every level, gets as near; else the truth's tie-break failed."""
    name = scenario.name
    v_c, _ = _comparable(scenario, m_c)
    resolved = resolve_with_candidate(scenario, candidate, truth, v_c, len(v_c))
    m_r = solution_metrics(scenario, resolved) if resolved is not None else None
    gaps = [c - t for c, t in zip(m_c["violations"], m_t["violations"], strict=True)]
    k = int(np.argmax(gaps))
    if m_r is not None and m_r["slew_rad"] <= m_c["slew_rad"] + scenario.tolerances.attitude_rad:
        details.update(gained=-excess, gained_level_name="tie-break",
                       slew_resolved_rad=m_r["slew_rad"])
        return Verdict("trade", name, f"the candidate gave {gaps[k]:.3g} at "
                       f"{_level_name(scenario, k)} (within tolerance) to be {-excess:.3g} rad "
                       "nearer the current attitude; the truth holding the candidate's values "
                       "is as near", k, _level_name(scenario, k), gaps[k], details)
    return Verdict("truth_uncertified", name, "candidate nearer the current attitude than the "
                   "truth, even with the candidate's values held: the truth's tie-break failed",
                   len(scenario.requirements), "tie-break", excess, details)


# --------------------------------------------------------------------------------- spaces


def sinusoid(u_B: np.ndarray, w_D: np.ndarray, e_B: np.ndarray) -> tuple[float, float, float]:
    """(m, p, q) with u . PRV(e, psi) w = m + p cos(psi) + q sin(psi) (paper Eqs. 10-13).

    u_B: body vector; w_D: the inertial vector in D components (DN v_N); e_B: the unit
    rotation axis (h1). With e = h1: m = (u.e)(w.e), p = u.w - m, q = -u.(e x w); the
    paper's Eq. 13 coefficients are A = m - p, B = 2 q, C = m + p.
    """
    u, w, e = (np.asarray(x, dtype=float) for x in (u_B, w_D, e_B))
    m = float((u @ e) * (w @ e))
    return m, float(u @ w) - m, float(-(u @ np.cross(e, w)))


def circle_frame(scenario: Scenario, candidate: Solution) -> np.ndarray:
    """The candidate's D frame: `extra["DN"]` if given, else from RN = PRV(h1, psi) DN."""
    if "DN" in candidate.extra:
        return np.asarray(candidate.extra["DN"], dtype=float)
    if candidate.RN is None or candidate.psi is None:
        raise InputError("candidate", "needs RN and psi to define its circle")
    h1 = np.asarray(scenario.requirements[0].body_B)
    return frames.prv(h1, candidate.psi).T @ np.asarray(candidate.RN)


def psi_offset(scenario: Scenario, DN: np.ndarray, R0: np.ndarray) -> float:
    """phi with psi = psi' + phi: the angle of R0 DN^T about h1 (docs/architecture.md), rad."""
    h1 = np.asarray(scenario.requirements[0].body_B)
    return frames.angle_about(np.asarray(R0) @ DN.T, h1)


def _own_ends(arcs: metrics.Arcs, inherited: metrics.Arcs) -> tuple[list[float], bool]:
    """The arc ends (rad) that are this level's own, not the level above's; and whether any
    end is the level above's."""
    above = [x for arc in inherited for x in arc]
    ends = [x for arc in arcs for x in arc if arc[1] - arc[0] < 2 * math.pi]
    own = [x for x in ends if all(abs(math.remainder(x - y, 2 * math.pi)) > 1e-9 for y in above)]
    return own, len(own) < len(ends)


def _slope_min(mpq: tuple[float, float, float], arcs: metrics.Arcs,
               inherited: metrics.Arcs) -> float:
    """Least |dc/dpsi| over the arc ends that are this level's own (not the level above's)."""
    _, p, q = mpq
    own, _ = _own_ends(arcs, inherited)
    return min((abs(-p * math.sin(x) + q * math.cos(x)) for x in own), default=math.inf)


TIE_SAMPLES = 65
"""Points per arc (ends included) at which `_optimal_within` evaluates a level's violation."""


def _arc_points(arcs: metrics.Arcs) -> np.ndarray:
    """TIE_SAMPLES evenly spaced psi (rad) on each arc, ends included (one point if closed)."""
    pts = [np.linspace(lo, hi, TIE_SAMPLES if hi > lo else 1) for lo, hi in arcs]
    return np.concatenate(pts) if pts else np.empty(0)


def _violation_on_circle(r: Any, mpq: tuple[float, float, float], psi: np.ndarray
                         ) -> np.ndarray:
    """Violation of requirement r at psi (rad) from its cosine m + p cos + q sin (cosine
    units; 1 - c for an alignment)."""
    m, p, q = mpq
    c = m + p * np.cos(psi) + q * np.sin(psi)
    if r.kind == "align":
        return 1.0 - c
    lo, hi = r.bounds
    return np.maximum(0.0, np.maximum(lo - c, c - hi))


def _optimal_within(scenario: Scenario, sinusoids: list[tuple[float, float, float]],
                    sets: tuple[metrics.Arcs, metrics.Arcs], level: int) -> float:
    """The largest excess, over levels 1..level, of a violation at a point of either arc set
    (the two sets of one level, same psi) over that level's best value on both: every point
    of both sets is equally optimal within the violation tolerance when this is below it."""
    psi = np.concatenate([_arc_points(a) for a in sets])
    excess = 0.0
    for j in range(1, level + 1):
        v = _violation_on_circle(scenario.requirements[j], sinusoids[j - 1], psi)
        excess = max(excess, float(v.max() - v.min()))
    return excess


def judge_spaces(
    scenario: Scenario,
    candidate: Solution,
    sampled: Solution,
    extrema: list[tuple[float, float] | None] | None = None,
) -> Verdict:
    """Judge the candidate's arcs per level against the sampling oracle's.

    Needs the alignment first. Both circles must hold the alignment (the sampling oracle's
    R0 within `alignment_rad`, else truth_uncertified; the candidate's DN, else worse at
    level 0). The sampling arcs (its own psi', with `extra["R0"]`) are
    mapped onto the candidate's psi. A level whose boundaries are near tangency (|dc/dpsi| <
    `tangency`) is judged by the extrema of its cosine instead (`extrema[i]` = (min, max)
    from `oracle.extrema` for requirement i), and the verdict says so; without extrema such
    a level is judged by its arcs with the tolerance widened by 2 sqrt(2 violation / r), r
    the amplitude of its cosine; a level with ends taken from such a level keeps its widened
    tolerance (a minimiser located to sqrt(violation) carries into every level below).
    Extrema given for a well-conditioned level are checked too.
    Arcs that differ are still equally optimal, a `tie` (`details["ties"]` names the levels),
    when at every point of both sets each level's violation so far is within the violation
    tolerance of its best value there (e.g. a minimiser level whose two candidate points
    differ by rounding: keep-h1-parallel-1e-12).
    """
    name = scenario.name
    tol = scenario.tolerances
    if scenario.order[:1] != ("align",):
        return Verdict("unsupported", name, "solution spaces need the alignment first")
    if candidate.status == "unsupported":
        return Verdict("unsupported", name, candidate.message or "order not supported")
    if candidate.status != "ok" or candidate.spaces is None or candidate.psi is None:
        return Verdict("solver_error", name, candidate.message or "no solution spaces")
    if sampled.status != "ok" or sampled.spaces is None or "R0" not in sampled.extra:
        return Verdict("truth_uncertified", name, sampled.message or "sampling failed")
    DN = circle_frame(scenario, candidate)
    R0 = np.asarray(sampled.extra["R0"], dtype=float)
    top = scenario.requirements[0]
    for label, frame in (("the sampling oracle's R0", R0), ("the candidate's DN", DN)):
        miss = frames.vector_angle(np.asarray(top.body_B), frame @ np.asarray(top.inertial_N))
        if miss > tol.alignment_rad:
            outcome = "truth_uncertified" if frame is R0 else "worse"
            return Verdict(outcome, name, f"{label} misses the alignment by {miss:.3g} rad",
                           0, _level_name(scenario, 0), miss)
    phi = psi_offset(scenario, DN, R0)
    resolution = float(sampled.extra.get("resolution_rad", 0.0))
    space_tol = tol.psi_rad + resolution
    h1 = np.asarray(scenario.requirements[0].body_B)
    levels: list[dict[str, Any]] = []
    worst: tuple[float, int, str] | None = None
    if len(candidate.spaces) != len(sampled.spaces):
        return Verdict("solver_error", name, f"{len(candidate.spaces)} levels of arcs, the "
                       f"sampling oracle has {len(sampled.spaces)}")
    above_c: metrics.Arcs = []
    above_s: metrics.Arcs = []
    above_limit = 0.0
    sinusoids: list[tuple[float, float, float]] = []
    ties: list[int] = []
    for k, (arcs_c, arcs_s) in enumerate(zip(candidate.spaces, sampled.spaces, strict=True)):
        i = k + 1
        r = scenario.requirements[i]
        mapped = [(lo + phi, hi + phi) for lo, hi in arcs_s]
        mpq = sinusoid(np.asarray(r.body_B), DN @ np.asarray(r.inertial_N), h1)
        sinusoids.append(mpq)
        slope = min(_slope_min(mpq, arcs_c, above_c),
                    _slope_min(_shift(mpq, phi), arcs_s, above_s))
        inherits = _own_ends(arcs_c, above_c)[1]
        above_c, above_s = arcs_c, arcs_s
        d: dict[str, Any] = {
            "level": i,
            "hausdorff_rad": metrics.hausdorff_circle(arcs_c, mapped),
            "symmetric_difference_rad": metrics.symmetric_difference_measure(arcs_c, mapped),
            "min_boundary_slope": slope,
            "ill_conditioned": slope < tol.tangency,
        }
        amplitude = math.hypot(mpq[1], mpq[2])
        d["extrema_candidate"] = (mpq[0] - amplitude, mpq[0] + amplitude)
        if extrema is not None and extrema[i] is not None:
            d["extrema_oracle"] = tuple(extrema[i])
            d["extremum_error"] = max(
                abs(a - b) for a, b in zip(d["extrema_candidate"], extrema[i], strict=True)
            )
        levels.append(d)
        # near tangency a cosine error e moves a boundary by up to sqrt(2 e / amplitude)
        loose = 2.0 * math.sqrt(2.0 * tol.violation / max(amplitude, 1e-300))
        limit = space_tol + (loose if d["ill_conditioned"] else 0.0)
        if inherits and above_limit > limit:
            # ends taken from an ill-conditioned level above are as uncertain as there
            limit = d["inherited_limit_rad"] = above_limit
        above_limit = limit
        if d["ill_conditioned"] and "extremum_error" in d:
            d["judged_by"] = "extrema"
            bad = d["extremum_error"] > tol.extremum
            amount, what = d["extremum_error"], "extrema"
        else:
            d["judged_by"] = ("arcs (loose, near tangency)" if d["ill_conditioned"] else
                              "arcs (loose, ends of the level above)"
                              if "inherited_limit_rad" in d else "arcs")
            bad = d.get("extremum_error", 0.0) > tol.extremum
            amount, what = d["hausdorff_rad"], "arcs"
            if d["hausdorff_rad"] > limit and not bad:
                d["tie_excess"] = _optimal_within(scenario, sinusoids, (arcs_c, mapped), i)
                bad = d["tie_excess"] > tol.violation
                if not bad:
                    ties.append(i)
        if bad and (worst is None or amount > worst[0]):
            worst = (amount, i, what)
    details = {"psi_offset_rad": phi, "resolution_rad": resolution, "levels": levels,
               "ties": ties}
    notes = [f"level {d['level']} judged by the {d['judged_by']} (boundary near tangency or "
             "minimiser)" for d in levels if d["ill_conditioned"] or "inherited_limit_rad" in d]
    if worst is not None:
        amount, i, what = worst
        why = f"{what} differ from the sampling oracle's"
        return Verdict("worse", name, "; ".join([why, *notes]), i, _level_name(scenario, i),
                       amount, details)
    if ties:
        why = (f"arcs differ at level(s) {', '.join(map(str, ties))}, every point of both "
               f"equally optimal within the violation tolerance {tol.violation:g}")
        return Verdict("tie", name, "; ".join([why, *notes]), details=details)
    return Verdict("agree", name, "; ".join(notes), details=details)


def _shift(mpq: tuple[float, float, float], phi: float) -> tuple[float, float, float]:
    """The sinusoid in the sampling oracle's psi' = psi - phi."""
    m, p, q = mpq
    c, s = math.cos(phi), math.sin(phi)
    return m, p * c + q * s, q * c - p * s


def write_reproducer(scenario: Scenario, verdict: Verdict, folder: str | Path) -> Path:
    """Write the scenario of a disagreement as `<folder>/<name>.toml`, the verdict in its notes."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in scenario.name) or "case"
    path = folder / f"{safe}.toml"
    notes = "\n".join(x for x in (scenario.notes, f"verdict: {verdict}") if x)
    dump(replace(scenario, notes=notes), path)
    return path
