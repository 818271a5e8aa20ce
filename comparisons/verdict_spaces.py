"""Verdicts on solution spaces: a candidate's arcs of psi, level by level, judged against the
sampling oracle's (rows named `<solver>/spaces` in a campaign).

The circle of aligned attitudes is RN(psi) = PRV(h1_B, psi) DN (docs/architecture.md); the
sampling oracle's arcs, on its own psi' from R0, are mapped onto the candidate's psi with
`psi_offset`. Outcomes and tolerances are those of `comparisons.verdict`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from comparisons import frames, metrics
from comparisons.errors import InputError
from comparisons.scenario import Scenario
from comparisons.solvers import Solution
from comparisons.verdict import Verdict, conditioning_tolerances, level_name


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
                    sets: tuple[metrics.Arcs, metrics.Arcs], level: int) -> list[float]:
    """Per level 1..level, the excess of a violation at a point of either arc set (the two
    sets of one level, same psi) over that level's best value on both: every point of both
    sets is equally optimal when each is within its level's tolerance."""
    psi = np.concatenate([_arc_points(a) for a in sets])
    return [float(np.ptp(_violation_on_circle(scenario.requirements[j], sinusoids[j - 1], psi)))
            for j in range(1, level + 1)]


def _guaranteed_gain(scenario: Scenario, sinusoids: list[tuple[float, float, float]],
                     sets: tuple[metrics.Arcs, metrics.Arcs], level: int) -> float:
    """How much better at `level` every point of the candidate's set (sets[0]) is than every
    point of the truth's (sets[1]): the truth's least violation there less the candidate's
    greatest (negative when the candidate is somewhere worse)."""
    r, mpq = scenario.requirements[level], sinusoids[level - 1]
    v_c, v_t = (_violation_on_circle(r, mpq, _arc_points(a)) for a in sets)
    return float(v_t.min() - v_c.max())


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
    Arcs that differ at a level after levels equal within tolerance, where every point of
    the candidate's set is at least as good as every point of the sampling oracle's, are a
    `trade` (`details["trades"]`): the candidate kept more of a level equal within tolerance.
    Arcs that differ are still equally optimal, a `tie` (`details["ties"]` names the levels),
    when at every point of both sets each level's violation so far is within that level's
    tolerance of its best value there (e.g. a minimiser level whose two candidate points
    differ by rounding: keep-h1-parallel-1e-12). A level's tolerance is the attitude
    verdict's, `verdict.conditioning_tolerances`: after a level that rounding leaves
    ill-conditioned (a requirement flat to 1e-12, a near tangency) a later level cannot
    separate sets that rounding there already leaves apart.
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
                           0, level_name(scenario, 0), miss)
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
    # "equal at a level" as for attitudes: the violation tolerance, widened after a level
    # that rounding leaves ill-conditioned (docs/architecture.md, "Tolerance model")
    tie_tols = conditioning_tolerances(scenario, [tol.violation] * len(scenario.requirements))
    sinusoids: list[tuple[float, float, float]] = []
    ties: list[int] = []
    trades: list[int] = []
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
            bad = not d["extremum_error"] <= tol.extremum  # NaN fails closed
            amount, what = d["extremum_error"], "extrema"
        else:
            d["judged_by"] = ("arcs (loose, near tangency)" if d["ill_conditioned"] else
                              "arcs (loose, ends of the level above)"
                              if "inherited_limit_rad" in d else "arcs")
            bad = not d.get("extremum_error", 0.0) <= tol.extremum
            amount, what = d["hausdorff_rad"], "arcs"
            if not d["hausdorff_rad"] <= limit and not bad:
                excess = _optimal_within(scenario, sinusoids, (arcs_c, mapped), i)
                d["tie_excess"] = max(excess)
                within = [e <= t for e, t in zip(excess, tie_tols[1:], strict=False)]
                if all(within):
                    ties.append(i)
                elif (len(excess) > 1 and all(within[:-1]) and max(excess[:-1]) > 0.0
                      and _guaranteed_gain(
                        scenario, sinusoids, (arcs_c, mapped), i) >= -tie_tols[i]):
                    # equal above within tolerance, and the candidate's set at least as good
                    # here: it kept more of a level that is equal within tolerance (a
                    # requirement flat to 1e-12 kept whole), which buys this level
                    d["gained"] = _guaranteed_gain(scenario, sinusoids, (arcs_c, mapped), i)
                    trades.append(i)
                else:
                    bad = True
        if bad and (worst is None or amount > worst[0]):
            worst = (amount, i, what)
    details = {"psi_offset_rad": phi, "resolution_rad": resolution, "levels": levels,
               "ties": ties, "trades": trades}
    notes = [f"level {d['level']} judged by the {d['judged_by']} (boundary near tangency or "
             "minimiser)" for d in levels if d["ill_conditioned"] or "inherited_limit_rad" in d]
    if worst is not None:
        amount, i, what = worst
        why = f"{what} differ from the sampling oracle's"
        return Verdict("worse", name, "; ".join([why, *notes]), i, level_name(scenario, i),
                       amount, details)
    if trades:
        i = trades[0]
        gained = levels[i - 1]["gained"]
        why = (f"arcs differ at level(s) {', '.join(map(str, trades))}: the levels above are "
               f"equal within tolerance, and here every point of the candidate's set is at "
               f"least as good as the sampling oracle's (by {gained:.3g})")
        return Verdict("trade", name, "; ".join([why, *notes]), i, level_name(scenario, i),
                       gained, details)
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
