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
  (`level`, `level_name`) to gain `details["gained"]` at `details["gainedlevel_name"]`
  (the tie-break: rad of slew). Neither solver failed; the candidate spent its tolerance.
  When it is the truth that gave at k, the candidate is judged against the re-solved truth
  instead (`details["parted_at"]`, `details["violations_resolved"]`).
- `truth_uncertified`: the oracle failed, is not certified, or the candidate beats it (a
  candidate better than the truth, also with its own earlier values held, means the truth
  failed). A truth whose only uncertified levels are `ill_conditioned` (known to their
  figure, `level_figure`) still judges, those levels' tolerances widened by it, and an
  `ill_conditioned` tie-break widens the tie-break's margin (`tie_break_figure`).
- `solver_error`: the candidate failed or returned something that is not an attitude, or a
  compared metric that is not a number (`not_finite`: NaN fails closed, it is never equal).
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

from comparisons import metrics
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
    bad = [f"{lv.get('index')}:{lv.get('kind')} (gap {lv.get('gap')}, {lv.get('status')}"
           + (f": {lv['note']}" if lv.get("note") else "") + ")"
           for lv in levels if isinstance(lv, dict) and not lv.get("certified", True)]
    return "truth not certified at " + ", ".join(bad) if bad else "truth not certified"


def truth_figures(truth: Solution) -> list[float] | None:
    """Per level, the cosine by which the truth's value may lie from the exact optimum
    (`level_figure`; at most 1e-10 for a certified level), when the truth is certified or
    every level it leaves uncertified is only `ill_conditioned` (known to that figure); None
    when the truth is not usable."""
    levels = truth.extra.get("levels")
    if not isinstance(levels, list):
        return [] if truth.certified else None
    if not truth.certified and any(
            not lv.get("certified", True) and lv.get("status") != "ill_conditioned"
            for lv in levels if isinstance(lv, dict)):
        return None
    return [level_figure(lv) if isinstance(lv, dict) else 0.0 for lv in levels]


def level_figure(level: dict[str, Any]) -> float:
    """How far (cosine units) the exact optimum of one level of the truth's evidence may lie
    from its value: its rounding gain, and for an `ill_conditioned` level that neither its
    bound nor the held set's ends certified, its bound's open gap too (its exact optimum lies
    in [bound, value + rounding])."""
    rounding = level.get("rounding")
    figure = float(rounding) if _finite(rounding) else 0.0
    gap = level.get("gap")
    if (level.get("status") == "ill_conditioned" and level.get("certificate") != "held-set ends"
            and _finite(gap)):
        figure = max(figure, float(gap))
    return figure


def level_name(scenario: Scenario, level: int) -> str:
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


def _finite(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def not_finite(m: dict[str, Any]) -> list[str]:
    """The metrics a verdict compares (each level's violation and angle, the slew, the array
    error) that are not finite numbers: a verdict fails closed on them, NaN is never equal."""
    bad = [f"{i}:{d.get('kind')} {key}" for i, d in enumerate(m["requirements"])
           for key in ("violation", "angle_rad") if not _finite(d.get(key))]
    return bad + [key for key in ("slew_rad", "array_error_rad")
                  if key in m and not _finite(m[key])]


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
    """Judge the candidate's attitude (and array angle) against the truth's.

    Examples
    --------
    The analytic reference of the built-in cruise scenario against the certified oracle, and
    an attitude that misses the alignment by 1e-3 rad (worse at the alignment, the first
    level, by that angle):

    >>> from comparisons import frames, scenario
    >>> from comparisons.solvers import Solution, registry
    >>> sc = scenario.builtin("psyche-cruise")
    >>> (analytic,) = registry.get("analytic").solve([sc])
    >>> (truth,) = registry.get("oracle").solve([sc])
    >>> judge(sc, analytic, truth).outcome
    'agree'
    >>> off = Solution("ok", RN=frames.prv([1.0, 0.0, 0.0], 1e-3) @ analytic.RN)
    >>> v = judge(sc, off, truth)
    >>> v.outcome, v.level_name, round(v.amount, 9)
    ('worse', '0:align thrust', 0.001)
    """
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
    if not_finite(m_c):
        return Verdict("solver_error", name, "not a number: " + ", ".join(not_finite(m_c)),
                       details={"candidate": m_c})
    figures = truth_figures(truth)
    if m_t is None or figures is None:
        why = truth.message or ("truth failed" if m_t is None else _uncertified(truth))
        return Verdict("truth_uncertified", name, why, details={"candidate": m_c})
    if not_finite(m_t):
        return Verdict("truth_uncertified", name, "truth not a number: "
                       + ", ".join(not_finite(m_t)), details={"candidate": m_c})
    v_c, tols = _comparable(scenario, m_c)
    v_t, _ = _comparable(scenario, m_t)
    tols = conditioning_tolerances(scenario, tols)
    # an ill-conditioned level of the truth is known to its figure only: a candidate within
    # it is not worse there (the exact optimum may lie that far above the truth's value)
    tols = [t + (f if r.kind != "align" else 0.0) for t, f, r in
            zip(tols, figures + [0.0] * (len(tols) - len(figures)), scenario.requirements,
                strict=False)]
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
                       level_name(scenario, i), amount, details)  # type: ignore[arg-type]
    if sign < 0:
        return Verdict("truth_uncertified", name,
                       f"candidate better than the truth by {-amount:.3g}: the truth failed",
                       i, level_name(scenario, i), amount, details)  # type: ignore[arg-type]
    if "array_error_rad" in m_c:
        err = m_c["array_error_rad"]
        details["array_error_rad"] = err
        if not abs(err) <= scenario.tolerances.alpha_rad:
            n = len(scenario.requirements)
            return Verdict("worse", name, "array Sun angle off its target", n, "array",
                           abs(err), details)
    if not _finite(details["distance_rad"]):
        return Verdict("solver_error", name, "attitude distance not a number",
                       details=details)
    if details["distance_rad"] <= scenario.tolerances.attitude_rad:
        return Verdict("agree", name, details=details)
    return _tie_break(scenario, candidate, truth, m_c, m_t, details, resolve)


def _parted_before(v_c: list[float], v_t: list[float], i: int, sign: int) -> int | None:
    """The first level before i where the two answers differ by more than ROUNDING, if that
    is the other way round from level i (the candidate better there when it is worse at i,
    and so on); None otherwise. Differences within rounding (alignment angles of 1e-16 rad
    apart) are no parting: they buy nothing."""
    for k in range(i):
        if abs(v_c[k] - v_t[k]) <= ROUNDING:
            continue
        return k if (v_c[k] - v_t[k]) * sign < 0 else None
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
    if resolved is None or m_r is None or truth_figures(resolved) is None:
        why = ("no re-solve: the truth is not the oracle" if resolved is None
               else resolved.message or _uncertified(resolved))
        return Verdict("truth_uncertified", name, f"the answers part at level {k} within "
                       f"tolerance and level {i} decides; the truth held at the candidate's "
                       f"values failed ({why})", i, level_name(scenario, i), v_c[i] - v_t[i],
                       details)
    v_r, _ = _comparable(scenario, m_r)
    details["violations_resolved"] = m_r["violations"]
    sign, _, amount = metrics.lexicographic_compare(v_c[i:i + 1], v_r[i:i + 1], tols[i:i + 1])
    if sign > 0:
        return Verdict("worse", name, f"violation larger than the truth's even with the "
                       f"candidate's own values held at levels 0..{i - 1}", i,
                       level_name(scenario, i), amount, details)
    if sign < 0:
        return Verdict("truth_uncertified", name, f"candidate better by {-amount:.3g} than "
                       "the truth holding the candidate's own earlier values: the truth "
                       "failed", i, level_name(scenario, i), amount, details)
    if v_c[k] > v_t[k]:
        gained = v_t[i] - v_c[i]
        details.update(gained=gained, gained_level=i, gainedlevel_name=level_name(scenario, i))
        return Verdict("trade", name, f"the candidate gave {v_c[k] - v_t[k]:.3g} at "
                       f"{level_name(scenario, k)} (within tolerance) to gain {gained:.3g} "
                       f"at {level_name(scenario, i)}; the truth holding the candidate's "
                       "values there confirms the gain", k, level_name(scenario, k),
                       v_c[k] - v_t[k], details)
    # The truth gave at level k and gained at i: judged again against the truth held at the
    # candidate's (better) values.
    verdict = judge_metrics(scenario, candidate, resolved, m_c, m_r, resolve=False)
    verdict.reason = "; ".join(x for x in (verdict.reason, f"the truth gave {v_t[k] - v_c[k]:.3g} "
                               f"at {level_name(scenario, k)}: judged against it re-solved "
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
    figure = tie_break_figure(truth, m_t["slew_rad"])
    details["tie_break_figure_rad"] = figure
    if not (_finite(excess) and _finite(spread)):
        # fails closed: a slew or a spread that is not a number proves nothing, never a tie
        return Verdict("solver_error" if not _finite(m_c["slew_rad"]) else "truth_uncertified",
                       name, f"tie-break not comparable (slew excess {excess}, spread "
                       f"{spread})", details=details)
    if candidate.extra.get("honours_tie_break", True):
        if excess > margin and no_worse(m_t, m_c):
            if tie_certified is False:
                return Verdict("tie", name, "the truth is nearer the current attitude, but its "
                               "tie-break is uncertified", details=details)
            return Verdict("worse", name, "equal violations, but the truth is nearer the "
                           "current attitude", level, "tie-break", excess, details)
        if margin < -excess <= margin + figure and no_worse(m_c, m_t):
            return Verdict("tie", name, f"the candidate is {-excess:.3g} rad nearer the current "
                           "attitude, within the truth's ill-conditioned tie-break figure "
                           f"({figure:.3g} rad)", details=details)
        if -excess > margin and no_worse(m_c, m_t):
            return Verdict("truth_uncertified", name, "candidate nearer the current attitude "
                           "than the truth: the truth's tie-break failed", level, "tie-break",
                           excess, details)
        if -excess > margin and resolve:
            return _tie_trade(scenario, candidate, truth, m_c, m_t, excess, details)
    return Verdict("tie", name, "different attitude, equal violations", details=details)


def tie_break_figure(truth: Solution, slew_rad: float) -> float:
    """How much nearer (rad) the exact tie-break may lie than the truth's slew `slew_rad` when
    the truth's tie-break is `ill_conditioned`: its figure r (`level_figure`, in
    sin^2(slew / 2), the oracle's units) as an angle, slew - 2 asin(sqrt(sin^2(slew / 2) - r));
    0 otherwise."""
    tie = truth.extra.get("tie_break")
    if not (isinstance(tie, dict) and tie.get("status") == "ill_conditioned"
            and _finite(slew_rad)):
        return 0.0
    value = math.sin(0.5 * slew_rad) ** 2
    return slew_rad - 2.0 * math.asin(math.sqrt(max(0.0, value - level_figure(tie))))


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
        details.update(gained=-excess, gainedlevel_name="tie-break",
                       slew_resolved_rad=m_r["slew_rad"])
        return Verdict("trade", name, f"the candidate gave {gaps[k]:.3g} at "
                       f"{level_name(scenario, k)} (within tolerance) to be {-excess:.3g} rad "
                       "nearer the current attitude; the truth holding the candidate's values "
                       "is as near", k, level_name(scenario, k), gaps[k], details)
    return Verdict("truth_uncertified", name, "candidate nearer the current attitude than the "
                   "truth, even with the candidate's values held: the truth's tie-break failed",
                   len(scenario.requirements), "tie-break", excess, details)


def write_reproducer(scenario: Scenario, verdict: Verdict, folder: str | Path) -> Path:
    """Write the scenario of a disagreement as `<folder>/<name>.toml`, the verdict in its notes."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in scenario.name) or "case"
    path = folder / f"{safe}.toml"
    notes = "\n".join(x for x in (scenario.notes, f"verdict: {verdict}") if x)
    dump(replace(scenario, notes=notes), path)
    return path
