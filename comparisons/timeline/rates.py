"""Rates. `omega_RN` (the rate of R relative to N, dRN/dt = -[omega_R~] RN; N components
reported, as Basilisk's omega_RN_N) is exact: implicit differentiation of the conditions that
hold at the chosen attitude, solved as a 3 x 3 linear system per step (`exact_rate`). The
conditions are the alignment (two equations) and the one that fixes the angle about h1: the
boundary of the first level whose set has the point as an end (c = bound), an interior
extremum of that level's cosine (dc/dpsi = 0, when the level conflicts), or, for a point
inside an arc, the continuity policy itself (omega . h1 = 0: the minimal rotation). At a
tangency (split, merge) that system is singular (the rate is unbounded, square-root
behaviour); there the rate is the order-4 finite difference and `rate_exact` is False.
Finite differences (`fd_omega`) re-solve the analytic reference at t + j h with BN = RN[k]
and the same active condition (`locked_reference`: same branch, same arc end) and use the
central stencils of order 2 (j = +-1) or 4 (j = +-1, +-2) on the DCM. The acceleration
`domega_RN_N` is the order-4 central difference of the exact rate.

Two rules, named in the timeline's outputs: the sampled attitudes follow the branch policy
(each the optimum nearest the previous sample, a finite step), `omega_RN_N` and `domega_RN_N`
the continuous rule at each sampled attitude. In the free regime they differ at first order
in the sample step, by a rotation about h1 (both keep the alignment): `sample_rate` is the
rate the samples follow, `sample_rate_gap` the largest difference.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

import analytic
from comparisons.errors import InputError
from comparisons.timeline.model import (
    Headings,
    Timeline,
    TimelineReference,
    circle_angle,
    dot,
    solve_steps,
)

SINGULAR_TOL = 1e-7
"""|row3 . h1| below this makes the rate system singular (tangency)."""
STENCILS = {2: ((-1, -0.5), (1, 0.5)),
            4: ((-2, 1.0 / 12.0), (-1, -8.0 / 12.0), (1, 8.0 / 12.0), (2, -1.0 / 12.0))}
"""Central finite-difference weights (offset j, weight) of first derivatives, by order."""
ACTIVE_END_TOL = 1e-8
"""psi (rad) of the chosen attitude within this of an arc end: that end fixes it."""
ACTIVE = ("free", "boundary", "extremum")
"""What fixes the angle about h1 at a step (index codes of `TimelineReference.active`)."""


def active(ref: Any, tl: Timeline) -> tuple[np.ndarray, np.ndarray]:
    """(ACTIVE code, level) per scenario of an analytic Reference: what fixes the angle about
    h1 at ref.psi: the first level whose set has it as an arc end (boundary if that level's
    cosine is at a bound, else extremum), or nothing (free, code 0, level -1)."""
    n = ref.psi.shape[0]
    code, level = np.zeros(n, int), np.full(n, -1)
    bounds = [r.bounds for r in tl.base.requirements]
    open_ = np.ones(n, bool)
    for j, S in enumerate(ref.spaces, start=1):
        lo, length, valid = S.arcs()
        ends = np.concatenate([lo, lo + length], -1)
        real = np.concatenate([valid & (length < 2 * np.pi)] * 2, -1)
        off = np.abs(np.angle(np.exp(1j * (ends - ref.psi[:, None]))))
        on_end = open_ & (real & (off <= ACTIVE_END_TOL)).any(-1)
        c = ref.cosine[:, j]
        at_bound = (np.abs(c - bounds[j][0]) <= 1e-9) | (np.abs(c - bounds[j][1]) <= 1e-9)
        code = np.where(on_end, np.where(at_bound, 1, 2), code)
        level = np.where(on_end, j, level)
        open_ &= ~on_end
    return code, level


def exact_rate(RN: np.ndarray, H: Headings, tl: Timeline, code: np.ndarray,
               level: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(omega_RN_N (n, 3) rad/s, exact mask (n,)) at attitudes RN (n, 3, 3) whose angle about
    h1 is fixed as `code`, `level` say (`active`), by implicit differentiation: alignment
    h1_B = RN hR1_N gives (h1 x p) . omega_R = p . (RN dhR1 - dh1) for p perpendicular to h1;
    a boundary c = u . RN v = bound gives (w x u) . omega_R = u . RN dv (w = RN v); an
    extremum h1 . (w x u) = 0 gives ((w . u) h1 - (h1 . w) u) . omega_R = -(dh1 . (w x u) +
    h1 . ((RN dv) x u)); a free point omega_R . h1 = 0. (u of later levels is fixed in B.)"""
    h1 = H.h1_B
    n = len(h1)
    p1 = np.cross(h1, np.where(np.abs(h1[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    p1 /= np.linalg.norm(p1, axis=-1, keepdims=True)
    p2 = np.cross(h1, p1)
    g = np.einsum("nij,nj->ni", RN, H.dhR1_N) - H.dh1_B
    row3, rhs3 = h1.copy(), np.zeros(n)
    for j, r in enumerate(tl.base.requirements[1:], start=1):
        sel = level == j
        if not sel.any():
            continue
        u = np.asarray(r.body_B)
        sign = tl.sun_signs[j]
        v = sign * H.s_N if sign else np.broadcast_to(np.asarray(r.inertial_N), (n, 3))
        w = np.einsum("nij,nj->ni", RN, v)
        Rdv = np.einsum("nij,nj->ni", RN, sign * H.ds_N)
        wxu = np.cross(w, u)
        boundary = (code == 1)[:, None]
        e_row = dot(w, u)[:, None] * h1 - dot(h1, w)[:, None] * u
        e_rhs = -(dot(H.dh1_B, wxu) + dot(h1, np.cross(Rdv, u)))
        row3 = np.where(sel[:, None], np.where(boundary, wxu, e_row), row3)
        rhs3 = np.where(sel, np.where(code == 1, dot(u, Rdv), e_rhs), rhs3)
    A = np.stack([np.cross(h1, p1), np.cross(h1, p2), row3], -2)
    b = np.stack([dot(p1, g), dot(p2, g), rhs3], -1)
    exact = np.abs(dot(row3, h1)) > SINGULAR_TOL
    omega_R = np.linalg.solve(np.where(exact[:, None, None], A, np.eye(3)), b[..., None])[..., 0]
    return np.einsum("nji,nj->ni", RN, omega_R), exact


def _vee_rate(Rdot: np.ndarray, R: np.ndarray) -> np.ndarray:
    """omega_N from dR/dt and R (dR/dt = -[omega_R~] R), antisymmetric part."""
    W = -Rdot @ np.swapaxes(R, -1, -2)
    W = 0.5 * (W - np.swapaxes(W, -1, -2))
    omega_R = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], -1)
    return np.einsum("nji,nj->ni", R, omega_R)


def locked_reference(tl: Timeline, RN: np.ndarray, t: np.ndarray, code: np.ndarray,
                     level: np.ndarray) -> tuple[np.ndarray, Headings]:
    """(RN at times t, headings) near the attitudes RN (n, 3, 3) with the same condition
    fixing the angle about h1 (`active`): the end of the same level's set nearest RN for a
    boundary or extremum, the nearest aligned attitude for a free point. This is the
    reference the continuity policy follows while its active condition does not change,
    forward and backward in time, so its derivative at t is the rate."""
    H = tl.headings(t)
    ref = solve_steps(tl, RN, H)
    psi = circle_angle(H.h1_B, ref.DN, RN)
    for j, S in enumerate(ref.spaces, start=1):
        sel = (level == j) & (code > 0)
        if not sel.any():
            continue
        lo, length, valid = S.arcs()
        ends = np.concatenate([lo, lo + length], -1)
        ok = np.concatenate([valid & (length < 2.0 * np.pi)] * 2, -1)
        off = np.where(ok, np.abs(np.angle(np.exp(1j * (ends - psi[:, None])))), np.inf)
        pick = np.take_along_axis(ends, np.argmin(off, -1)[:, None], -1)[:, 0]
        psi = np.where(sel & ok.any(-1), pick, psi)
    return analytic.frames.prv_to_dcm(H.h1_B, psi) @ ref.DN, H


def fd_omega(tl: Timeline, ref: TimelineReference, h: float, order: int = 4,
             steps: np.ndarray | None = None) -> np.ndarray:
    """omega_RN_N (len(steps), 3) rad/s by the central difference of step h (s) and order 2 or
    4 (STENCILS) of `locked_reference` around the steps (default all)."""
    if order not in STENCILS:
        raise InputError("order", f"finite-difference order must be one of {sorted(STENCILS)}")
    if isinstance(h, bool) or not isinstance(h, int | float) or not math.isfinite(h) or h <= 0:
        raise InputError("fd_step", f"must be a positive number of seconds, got {h!r}")
    k = np.arange(len(ref.t)) if steps is None else np.asarray(steps)
    RN, code, level, t = ref.RN[k], ref.active[k], ref.active_level[k], ref.t[k]
    Rdot = sum(w * locked_reference(tl, RN, t + j * h, code, level)[0]
               for j, w in STENCILS[order]) / h
    return _vee_rate(Rdot, RN)


def acceleration(tl: Timeline, RN: np.ndarray, code: np.ndarray, level: np.ndarray,
                  h: float) -> np.ndarray:
    """domega_RN_N (n, 3) rad/s^2: order-4 central difference of the exact rate."""
    total = np.zeros((len(RN), 3))
    for j, w in STENCILS[4]:
        Rj, Hj = locked_reference(tl, RN, tl.t + j * h, code, level)
        total += w * exact_rate(Rj, Hj, tl, code, level)[0]
    return total / h


def sample_rate(t: np.ndarray, RN: np.ndarray) -> np.ndarray:
    """omega_RN_N (n, 3) rad/s that the sampled attitudes RN (n, 3, 3) follow: the three-point
    derivative of the DCM over neighbouring samples (exact for quadratics, uneven steps
    allowed), NaN at the first and last sample. The samples follow the branch policy, each
    the optimum nearest the previous sample; `exact_rate` is the continuous rule at each of
    them (the smallest rotation when free), so the two differ at first order in the step."""
    out = np.full((len(t), 3), np.nan)
    if len(t) < 3:
        return out
    h1, h2 = np.diff(t)[:-1, None, None], np.diff(t)[1:, None, None]
    Rdot = (-h2 / (h1 * (h1 + h2)) * RN[:-2] + (h2 - h1) / (h1 * h2) * RN[1:-1]
            + h1 / (h2 * (h1 + h2)) * RN[2:])
    out[1:-1] = _vee_rate(Rdot, RN[1:-1])
    return out


def free_steps(ref: TimelineReference) -> list[int]:
    """Steps that are free (ACTIVE code 0) with both neighbours free, an exact rate, and no
    event at or next to them."""
    near = {e.step + d for e in ref.events for d in (-1, 0, 1)}
    free = ref.active == 0
    return [k for k in range(1, len(ref.t) - 1) if free[k - 1] and free[k] and free[k + 1]
            and ref.rate_exact[k] and k not in near]


def sample_rate_gap(ref: TimelineReference) -> tuple[float, float]:
    """(largest |(sample_rate - omega_RN_N) . h1_N| in rad/s, that over |omega_RN_N| there)
    over `free_steps`; (0, 0) without such steps. The component about the thrust axis is where
    the two rules differ (both keep the alignment; first order in the sample step); the
    perpendicular rest is the three-point difference's own error (second order)."""
    steps = free_steps(ref)
    if not steps:
        return 0.0, 0.0
    diff = sample_rate(ref.t, ref.RN)[steps] - ref.omega_RN_N[steps]
    h1_N = np.einsum("nji,nj->ni", ref.RN[steps], ref.headings.h1_B[steps])
    about = np.abs(np.sum(diff * h1_N, -1))
    k = int(np.argmax(about))
    size = float(np.linalg.norm(ref.omega_RN_N[steps[k]]))
    return float(about[k]), float(about[k] / size) if size > 0 else math.inf


def default_fd_step(tl: Timeline) -> float:
    return float(np.min(np.diff(tl.t))) * 1e-2


def rate_convergence(tl: Timeline, ref: TimelineReference, h: float, order: int,
                     halvings: int = 3, steps: np.ndarray | None = None) -> list[float]:
    """Largest |omega_fd - omega_exact| (rad/s) over `steps` for the step h, h/2, ...
    (halvings + 1 values): each should fall by 2**order. Default steps: those with an exact
    rate, not next to an event (where a stencil may straddle a change of active condition)."""
    if steps is None:
        near = {e.step + d for e in ref.events for d in (-1, 0, 1)}
        steps = np.array([k for k in np.flatnonzero(ref.rate_exact) if k not in near], int)
    steps = np.asarray(steps)
    if len(steps) == 0:
        return [0.0] * (halvings + 1)
    out = []
    for i in range(halvings + 1):
        fd = fd_omega(tl, ref, h / 2**i, order, steps)
        out.append(float(np.max(np.linalg.norm(fd - ref.omega_RN_N[steps], axis=-1))))
    return out
