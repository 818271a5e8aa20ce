"""What rounding at an earlier level leaves open: each level's rounding gain on the circle.

With the alignment held exactly the attitudes left are the quaternions q(t) = V (cos(t/2),
sin(t/2)) (V a 4 x 2 orthonormal basis, t the rotation angle about the aligned axis, rad), on
which every requirement's cosine q^T M q is a sinusoid c(t) = m + a cos(t) + b sin(t) (paper
Eqs. 10-13). A level held at its optimum v is held by a cosine inequality, which the final
attitude t_f meets to its hold excess e plus the rounding of a cosine (COSINE_ROUNDING): where
that row is active at t_f, the exact set's end may lie anywhere on the component about t_f of
{t : |c(t) - c(t_f)| <= e + 2 COSINE_ROUNDING} (e / |c'| at a crossing, sqrt(2 e / r) at a
tangency, the whole circle for a requirement flatter than e). A pin at the exact extremum of a
level's cosine is located to COSINE_ROUNDING / r (r = |(a, b)|). A later level can then be
worse at the exact lexicographic answer than at t_f by at most its violation's rise over
[t_f - s, t_f + s], s the largest spread above it: its rounding gain, by how much its value
may lie below the exact optimum. A certified level's rounding gain is at most ROUNDING_GAIN.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from oracle.polish import POLISH_TOL
from oracle.problem import Requirement
from oracle.results import Level

COSINE_ROUNDING = POLISH_TOL
"""How well a cosine q^T M q of unit vectors is known at a polished attitude (a few ulps)."""
ROUNDING_GAIN = 1e-10
"""Largest rounding gain (cosine units) of a certified level: a level whose value may lie
further below the exact lexicographic optimum is `ill_conditioned`, never certified."""

Sinusoid = tuple[float, float, float]


def sinusoid(V: np.ndarray, M: np.ndarray) -> Sinusoid:
    """(m, a, b) with q(t)^T M q(t) = m + a cos(t) + b sin(t) on q(t) = V (cos(t/2), sin(t/2))."""
    P = V.T @ M @ V
    return (float(0.5 * (P[0, 0] + P[1, 1])), float(0.5 * (P[0, 0] - P[1, 1])),
            float(0.5 * (P[0, 1] + P[1, 0])))


def angle_on(V: np.ndarray, q: np.ndarray) -> float:
    """t (rad) of a quaternion q on the circle q(t) = V (cos(t/2), sin(t/2))."""
    y = V.T @ q
    return float(2.0 * math.atan2(y[1], y[0]))


def value(s: Sinusoid, t: float) -> float:
    """c(t) = m + a cos(t) + b sin(t)."""
    return s[0] + s[1] * math.cos(t) + s[2] * math.sin(t)


def cosine_range(s: Sinusoid, t: float, spread: float) -> tuple[float, float]:
    """Least and greatest c over [t - spread, t + spread] (the whole circle from pi on)."""
    m, a, b = s
    r = math.hypot(a, b)
    if spread >= math.pi:
        return m - r, m + r
    phi = math.atan2(b, a)  # c = m + r cos(t - phi): extrema at phi + k pi
    pts = [t - spread, t + spread]
    for k in (0.0, 1.0):
        x = t + math.remainder(phi + k * math.pi - t, 2.0 * math.pi)
        if abs(x - t) <= spread:
            pts.append(x)
    cs = [value(s, x) for x in pts]
    return min(cs), max(cs)


def spread_of(s: Sinusoid, t: float, e: float) -> float:
    """Largest |t' - t| (rad) on the component about t of {t' : |c(t') - c(t)| <= e}."""
    _, a, b = s
    r = math.hypot(a, b)
    if 2.0 * r <= e:
        return math.pi
    w = abs(math.remainder(t - math.atan2(b, a), 2.0 * math.pi))  # in [0, pi]
    w0 = math.acos(min(1.0, math.cos(w) + e / r))
    w1 = math.acos(max(-1.0, math.cos(w) - e / r))
    if w0 == 0.0 and w1 == math.pi:
        return math.pi
    if w0 == 0.0:  # the component holds the top: it runs from -w1 to w1
        return min(math.pi, w + w1)
    if w1 == math.pi:  # it holds the bottom: from w0 to 2 pi - w0
        return min(math.pi, 2.0 * math.pi - w0 - w)
    return max(w - w0, w1 - w)


def violation_rise(lo: float, hi: float, s: Sinusoid, t: float, spread: float) -> float:
    """How much larger the violation max(0, lo - c, c - hi) gets on [t - spread, t + spread]
    than at t (0 without a spread)."""
    if spread <= 0.0:
        return 0.0
    c = value(s, t)
    cmin, cmax = cosine_range(s, t, spread)
    return max(0.0, lo - cmin, cmax - hi) - max(0.0, lo - c, c - hi)


def row_spread(lo: float, hi: float, s: Sinusoid, t: float, excess: float) -> float:
    """The spread a level held as lo <= c <= hi leaves at t: its rounding neighbourhood
    (`spread_of`, e = excess + 2 COSINE_ROUNDING) where a bound is active, within e of c(t);
    0 where t is inside the held set by more (bounds beyond +-1 never bind), and 0 for a row
    constant on the circle to rounding (amplitude at most COSINE_ROUNDING: its set is all of
    the circle or none of it, and then its violation is the same everywhere)."""
    if math.hypot(s[1], s[2]) <= COSINE_ROUNDING:
        return 0.0
    e = max(0.0, excess) + 2.0 * COSINE_ROUNDING
    c = value(s, t)
    active = (lo > -1.0 and c <= lo + e) or (hi < 1.0 and c >= hi - e)
    return spread_of(s, t, e) if active else 0.0


def pin_spread(s: Sinusoid) -> float:
    """How well an exact extremum of c is located (rad): COSINE_ROUNDING / r."""
    r = math.hypot(s[1], s[2])
    return min(math.pi, COSINE_ROUNDING / r) if r > 0.0 else math.pi


def check_levels(V: np.ndarray, q: np.ndarray, reqs: Sequence[Requirement],
                 levels: Sequence[Level], tie: Level | None, q_BN: np.ndarray,
                 pin_level: int | None, hold_tol: float) -> None:
    """Each level's `rounding` gain at the final attitude q on the circle of V, `levels` in
    priority order without the alignment held exactly that makes the circle (the first
    requirement, or the second after a power level); a certified level whose gain exceeds
    ROUNDING_GAIN becomes `ill_conditioned`, uncertified, its note naming the level whose
    rounding opens it and the figures. Levels after a pin were evaluated, not optimised: they
    add no spread."""
    t = angle_on(V, q)
    spread, source = 0.0, 0
    for lv in levels:
        req = reqs[lv.index]
        s = sinusoid(V, req.form())
        lv.rounding = violation_rise(req.lo, req.hi, s, t, spread)
        _judge(lv, spread, source)
        if pin_level is not None and lv.index > pin_level:
            continue
        if lv.index == pin_level:
            own = pin_spread(s)
        else:
            slack = lv.value + hold_tol if lv.value > 0.0 else 0.0
            own = row_spread(req.lo - slack, req.hi + slack, s, t, lv.hold_excess)
        if own > spread:
            spread, source = own, lv.index
    if tie is not None:
        s = sinusoid(V, np.outer(q_BN, q_BN))
        tie.rounding = value(s, t) - cosine_range(s, t, spread)[0] if spread > 0.0 else 0.0
        _judge(tie, spread, source)


def _judge(lv: Level, spread: float, source: int) -> None:
    """A level gaining more than ROUNDING_GAIN says so in its note; a certified one becomes
    `ill_conditioned` (an uncertified one keeps its status: the note explains it)."""
    if lv.rounding <= ROUNDING_GAIN:
        return
    if lv.certified:
        lv.certified, lv.status = False, "ill_conditioned"
    lv.note = "; ".join(x for x in (lv.note, (
        f"ill-conditioned: rounding at level {source} leaves {spread:.3g} rad of freedom, "
        f"over which this level's value may lie up to {lv.rounding:.3g} below the exact "
        "optimum")) if x)
