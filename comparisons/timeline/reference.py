"""Reference along the timeline (`analytic_timeline`), vectorised over the steps:

1. `analytic.reference` at every step with the base attitude gives the feasible set of every
   level (arcs of psi on the step's circle RN = PRV(h1_B, psi) DN, docs/architecture.md).
2. Branch policy (continuity): at step k the reference is the point of the last level's set
   nearest the previous reference RN[k-1] (RN[-1] = the base attitude). This is the
   contract's tie-break with the previous reference as the current attitude, so the oracle
   and Basilisk, given that attitude, face the same problem. Equidistant candidates are a
   `tie` event (the first component in psi order is taken).
3. `analytic.reference` again at every step with BN = RN[k] gives the outputs at the chosen
   attitude (incidence, margins, cases, array angle). psi is reported on the circle of the
   base attitude and the array angle alpha unwrapped (continuous across +-pi); with a desired
   Sun angle sigma the +-epsilon branch of Eq. (43) nearer the previous alpha is kept.

Events (`Event.kind`): `split` / `merge` (the number of components of the last level's set
goes up / down), `tie`, `branch_switch` (at some level with two or more components, a lower
priority moved the reference off the component that continues the previous one; `level`
names it), `jump` (step slew above the slew threshold, rad) and `array_jump` (array angle
step above the threshold, e.g. the Sun crossing the drive axis).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

import analytic
from comparisons import metrics
from comparisons.timeline.model import (
    Event,
    Headings,
    Timeline,
    TimelineReference,
    circle_angle,
    solve_steps,
)
from comparisons.timeline.rates import acceleration, active, default_fd_step, exact_rate, fd_omega

TIE_TOL = 1e-9
"""Candidate distances (rad of psi) within this are a tie."""
END_TOL = 1e-9
"""psi (rad) within this of an arc end counts as on the end."""
SUN_ALONG_AXIS_FLAG = 1
"""analytic's array flag for the Sun along the drive axis (alpha undefined, held)."""


def _components(arcs: tuple[np.ndarray, ...], k: int) -> list[tuple[float, float]]:
    """Components (lo, length) (rad) of scenario k of ArcSet.arcs(), in psi order."""
    lo, length, valid = (x[k] for x in arcs)
    return [(float(a), float(b)) for a, b, v in zip(lo, length, valid, strict=True) if v]


def _arc_gap(x: float, lo: float, length: float) -> tuple[float, float]:
    """(distance from x to the arc, nearest point of the arc) on the circle (rad)."""
    d = (x - lo) % (2.0 * math.pi)
    if d <= length + END_TOL:
        return 0.0, x
    after, before = d - length, 2.0 * math.pi - d
    return (after, lo + length) if after <= before else (before, lo)


def _nearest(x: float, comps: list[tuple[float, float]]) -> tuple[int, float, list[float]]:
    """(component index, nearest point, distances) of x to the components."""
    gaps = [_arc_gap(x, lo, ln) for lo, ln in comps]
    d = [g[0] for g in gaps]
    j = int(np.argmin(d))
    return j, gaps[j][1], d


def _choose(tl: Timeline, ref1: Any, H: Headings, BN0: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Event]]:
    """The continuity branch policy: (psi, RN, components, events) step by step."""
    n = len(tl.t)
    full = [(-math.pi, 2.0 * math.pi)]
    psi, RN = np.empty(n), np.empty((n, 3, 3))
    ncomp = np.empty(n, int)
    events: list[Event] = []
    prev = BN0
    arcs = [S.arcs() for S in ref1.spaces]
    for k in range(n):
        x = float(circle_angle(H.h1_B[k], ref1.DN[k], prev))
        spaces = [_components(a, k) for a in arcs] or [full]
        last = spaces[-1] or full
        j, p, d = _nearest(x, last)
        ncomp[k] = len(last)
        if len(last) > 1 and sorted(d)[1] - d[j] <= TIE_TOL:
            events.append(Event(float(tl.t[k]), k, "tie", len(spaces), d[j],
                                f"{len(last)} components equidistant from the previous "
                                "reference; the first in psi order is kept"))
        psi[k] = p
        RN[k] = analytic.frames.prv_to_dcm(H.h1_B[k], p) @ ref1.DN[k]
        for level, comps in enumerate(spaces[:-1] if k else [], start=1):
            if len(comps) < 2:
                continue
            cont, _, dc = _nearest(x, comps)
            here = _nearest(p, comps)[0]
            if here != cont and dc[here] - dc[cont] > TIE_TOL:
                events.append(Event(float(tl.t[k]), k, "branch_switch", level, dc[here],
                                    f"level {level} ({tl.base.requirements[level].kind}) "
                                    f"left its branch: a lower priority chose another"))
        if k and ncomp[k] != ncomp[k - 1]:
            kind = "split" if ncomp[k] > ncomp[k - 1] else "merge"
            events.append(Event(float(tl.t[k]), k, kind, len(spaces), float(ncomp[k]),
                                f"last-level set: {ncomp[k - 1]} -> {ncomp[k]} components"))
        prev = RN[k]
    return psi, RN, ncomp, events


def _array_policy(ref2: Any, alpha0: float) -> np.ndarray:
    """Array angle with continuity: Eq. (43)'s +-epsilon nearer the previous angle, unwrapped;
    held where the Sun is along the drive axis (alpha undefined)."""
    eps = np.abs(ref2.epsilon)
    centre = ref2.alpha - ref2.epsilon
    out = np.empty(len(centre))
    prev = alpha0
    for k in range(len(centre)):
        if ref2.array_flag[k] == SUN_ALONG_AXIS_FLAG:
            out[k] = prev
        else:
            cands = np.array([centre[k] + eps[k], centre[k] - eps[k]])
            c = cands + 2.0 * np.pi * np.round((prev - cands) / (2.0 * np.pi))
            out[k] = c[np.argmin(np.abs(c - prev))]
        prev = out[k]
    return out


def analytic_timeline(tl: Timeline, fd_step: float | None = None) -> TimelineReference:
    """The analytic reference along the timeline with the continuity branch policy, events,
    exact rate and order-4 acceleration (fd_step s, default 1% of the smallest sample step)."""
    h = default_fd_step(tl) if fd_step is None else fd_step
    H = tl.headings()
    n = len(tl.t)
    BN0 = tl.base.BN
    ref1 = solve_steps(tl, np.broadcast_to(BN0, (n, 3, 3)), H)
    psi, RN, ncomp, events = _choose(tl, ref1, H, BN0)
    ref2 = solve_steps(tl, RN, H)
    code, level = active(ref2, tl)
    omega, exact = exact_rate(RN, H, tl, code, level)
    slew = np.array([metrics.attitude_distance(a, b)
                     for a, b in zip(RN, np.concatenate([BN0[None], RN[:-1]]), strict=True)])
    alpha = None
    if ref2.alpha is not None:
        alpha = _array_policy(ref2, tl.base.array.angle)
    events += _jump_events(tl, slew, alpha)
    events.sort(key=lambda e: (e.step, e.kind))
    out = TimelineReference(tl, RN, ref2.sigma_RN, np.unwrap(psi), alpha, ref2.gamma,
                            ref2.cosine, ref2.violation, ref2.margin, ref2.case, ncomp, code,
                            level, slew, omega, exact, acceleration(tl, RN, code, level, h),
                            events, H, h)
    if not exact.all():
        fd = fd_omega(tl, out, h, 4, np.flatnonzero(~exact))
        out.omega_RN_N[~exact] = fd
    return out


def _jump_events(tl: Timeline, slew: np.ndarray, alpha: np.ndarray | None) -> list[Event]:
    out = [Event(float(tl.t[k]), int(k), "jump", None, float(slew[k]),
                 f"reference slews {slew[k]:.4g} rad in one step (threshold "
                 f"{tl.slew_threshold:g})") for k in np.flatnonzero(slew > tl.slew_threshold)
           if k > 0]
    if alpha is not None:
        da = np.abs(np.diff(alpha))
        out += [Event(float(tl.t[k + 1]), int(k + 1), "array_jump", None, float(da[k]),
                      f"array angle moves {da[k]:.4g} rad in one step")
                for k in np.flatnonzero(da > tl.slew_threshold)]
    return out
