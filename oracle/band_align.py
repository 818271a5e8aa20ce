"""A band first, then an alignment: the least alignment error and its attitude in closed form.

With a band lo <= a_B . [RN] s_N <= hi held exactly (its optimum zero) and an alignment u_B =
[RN] v_N next, the body direction w = [RN] v_N decides what the band can reach: [RN] s_N lies
on the circle of angle delta = angle(s, v) about w, on which a . [RN] s takes every value in
[cos(min(alpha + delta, 2 pi - alpha - delta)), cos(|alpha - delta|)], alpha = angle(a, w)
(the spherical triangle inequality). That range meets [lo, hi] exactly for alpha in one
interval A = [max(0, acos(hi) - delta, delta - acos(lo)), min(pi, 2 pi - delta - acos(hi),
delta + acos(lo))], and angle(u, w) >= |alpha - angle(a, u)| with equality on the great circle
through a and u: the least alignment error is rho* = the distance from angle(a, u) to A. At
rho* > 0 the optimum is unique (for a, u and s, v not parallel): w on that great circle at
alpha* (the nearer end of A) and [RN] s in the plane of a and w at the end of its range that
touches the band. The 1 - c of such an optimum is below the rounding of a cosine whenever
rho* < 1.5e-8 rad, so a numerical solve cannot certify it in cosine units; this closed form is
exact to rounding in angle.
"""

from __future__ import annotations

import math

import numpy as np

from oracle.attitude import angle_between
from oracle.problem import Requirement

PARALLEL = 1e-6
"""Vectors within this angle (rad) of parallel leave the optimum's rotation undefined."""


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x)


def least_alignment_error(band: Requirement, align: Requirement
                          ) -> tuple[float, np.ndarray] | None:
    """(rho* rad, [RN]*): the least angle(u, [RN] v) over the attitudes meeting the band, and
    the unique attitude attaining it; None where the closed form does not decide one
    (the band unreachable, rho* = 0, or parallel vectors)."""
    a, s, u, v = band.u_B, band.v_N, align.u_B, align.v_N
    delta, alpha_u = angle_between(s, v), angle_between(a, u)
    if min(delta, math.pi - delta, alpha_u, math.pi - alpha_u) < PARALLEL:
        return None
    top, bottom = math.acos(min(1.0, band.hi)), math.acos(max(-1.0, band.lo))
    lo = max(0.0, top - delta, delta - bottom)
    hi = min(math.pi, 2.0 * math.pi - delta - top, delta + bottom)
    if lo > hi or lo <= alpha_u <= hi:
        return None
    alpha = lo if alpha_u < lo else hi
    if min(alpha, math.pi - alpha) < PARALLEL:
        return None
    e = _unit(u - (u @ a) * a)  # in the plane of a and u, perpendicular to a
    w = math.cos(alpha) * a + math.sin(alpha) * e
    # [RN] s at angle alpha + delta (the range's least cosine) or alpha - delta (its greatest)
    # from a, whichever meets the band
    ends = [(abs(_excess(math.cos(phi), band.lo, band.hi)), phi)
            for phi in (alpha + delta, alpha - delta)]
    _, phi = min(ends)
    s_B = math.cos(phi) * a + math.sin(phi) * e
    b2, n2 = _unit(np.cross(w, s_B)), _unit(np.cross(v, s))
    RN = np.column_stack([w, b2, np.cross(w, b2)]) @ np.column_stack([v, n2, np.cross(v, n2)]).T
    return abs(alpha - alpha_u), RN


def _excess(c: float, lo: float, hi: float) -> float:
    return max(0.0, lo - c, c - hi)
