"""Starts of the oracle's own on the circle of aligned attitudes: the held set's exact ends.

With the alignment held exactly the attitudes left are q(t) = V (cos(t/2), sin(t/2)), and
every cosine is a sinusoid c(t) = m + r cos(t - phi) there (`oracle.rounding.sinusoid`). The
held set is an intersection of sets {t : lb <= c(t) <= ub}, each bounded by the points where
c meets a bound, t = phi +- acos((bound - m) / r), so a level's objective (itself a sinusoid,
or a violation of one) attains its least value over the held set at one of those ends, at a
stationary point of the objective, or, where a row only touches its bound (a tangency), at
the row's own extremum t = phi or phi + pi. `circle_points` returns all of them: IPOPT's
basins cannot miss them however flat a row is (a row whose cosine varies by 3e-11 has a
gradient IPOPT cannot follow to its end), and they use nothing but the problem.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from oracle.nlp import Row
from oracle.rounding import sinusoid

CONSTANT = 1e-16
"""A form whose amplitude on the circle is at most this is constant there (the held
alignment's own rows): it has no ends."""


def form_points(V: np.ndarray, M: np.ndarray, bounds: Sequence[float]) -> list[float]:
    """t (rad) of the extrema of q(t)^T M q(t) on the circle and of its crossings of every
    finite bound in `bounds` (none for a constant form)."""
    m, a, b = sinusoid(V, M)
    r = math.hypot(a, b)
    if r <= CONSTANT:
        return []
    phi = math.atan2(b, a)
    out = [phi, phi + math.pi]
    for bound in bounds:
        x = (bound - m) / r
        if math.isfinite(x) and -1.0 <= x <= 1.0:
            w = math.acos(x)
            out += [phi + w, phi - w]
    return out


def circle_points(V: np.ndarray, rows: Sequence[Row], forms: Sequence[np.ndarray],
                  current: Row | None = None) -> list[np.ndarray]:
    """Unit quaternions on the plane V (4 x 2) at every end of every held row's set, every
    extremum of those rows and of the objective forms, and every crossing of the current
    requirement's bounds: the points among which a level's optimum over the held set lies
    (see the module docstring)."""
    ts: list[float] = []
    for row in [*rows, *([current] if current is not None else [])]:
        ts += form_points(V, row.M, (row.lb, row.ub))
    for F in forms:
        ts += form_points(V, F, ())
    return [V @ np.array([math.cos(0.5 * t), math.sin(0.5 * t)]) for t in ts]
