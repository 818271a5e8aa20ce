"""The sampling check: the circle of aligned attitudes evaluated from the full DCM.

With the top requirement an alignment u_B = [RN] v_N, the oracle picks its own aligned
attitude R0 (the smallest rotation of [BN] that aligns, by quaternion composition) and walks
the circle RN(psi') = PRV(u_B, psi') @ R0 (contract convention). Every requirement's cosine is
u_B . RN(psi') v_N from the full DCM, on a dense grid. Every cosine on the circle is a sinusoid
of psi', so its derivative has two zeros half a turn apart, which the grid always brackets:
they are refined first (brentq on the derivative of the DCM) and added to the samples, and
between consecutive samples the cosine is then monotone, so every crossing of a bound is
bracketed and refined (brentq) too. Arc ends are accurate to XTOL; an arc or a gap is found
whenever the cosine in double precision crosses the bound, however narrow (at an extremum a
cosine excess e opens a gap of 2 sqrt(2 e / r), r the amplitude: 6.05e-6 rad for e = 1e-12,
r = 0.219, and 1e-9 rad for e = 2.7e-20 r, below the rounding of a cosine). Levels are
lexicographic: each level's set lies within the previous one; if a level is infeasible there,
its set is the minimiser(s) of its violation (zero-length arcs).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from oracle.attitude import aligned_quaternion, dcm_from_quaternion, tilde
from oracle.errors import InputError
from oracle.problem import Problem, Requirement, violation
from oracle.results import plain

GRID = 4096
XTOL = 1e-13
"""brentq absolute tolerance on psi' (rad)."""
COS_EPS = 1e-13
"""Cosine tolerance: a boundary point within it of a bound is feasible; an interval whose cosine
varies less is constant; minimisers within it of the best value are tied."""

Interval = tuple[float, float]


@dataclass
class Sampling:
    """Feasible arcs of the circle RN(psi') = PRV(axis_B, psi') @ R0 per level.

    R0: [R0 N], the aligned attitude at psi' = 0; axis_B: the aligned body axis u_B;
    arcs: per requirement, the set after that level as [(lo, lo + length), ...] (rad, lo in
    [-pi, pi), length in [0, 2 pi]); optimum: per requirement, the sampled optimal violation;
    psi_tie: psi' of the attitude(s) nearest [BN] in the last set; RN: the first of them;
    resolution: accuracy of every arc end (rad, 2 XTOL): no arc or gap that the cosines cross
    into in double precision is missed, however narrow.
    """

    R0: np.ndarray
    axis_B: np.ndarray
    arcs: list[list[Interval]]
    optimum: list[float]
    psi_tie: list[float]
    RN: np.ndarray
    resolution: float = 2 * XTOL

    def psi(self, RN: np.ndarray) -> float:
        """psi' (rad) of an aligned attitude [RN] on this circle."""
        P = RN @ self.R0.T
        w = np.array([P[2, 1] - P[1, 2], P[0, 2] - P[2, 0], P[1, 0] - P[0, 1]])
        return float(np.arctan2(-0.5 * self.axis_B @ w, 0.5 * (np.trace(P) - 1.0)))

    def to_dict(self) -> dict:
        """JSON-serialisable copy."""
        return plain({"R0": self.R0, "axis_B": self.axis_B, "arcs": self.arcs,
                       "optimum": self.optimum, "psi_tie": self.psi_tie, "RN": self.RN,
                       "resolution": self.resolution})

    def __str__(self) -> str:
        lines = [f"oracle sampling (psi' on the oracle's own circle, rad; ends to "
                 f"{self.resolution:.1e} rad)"]
        for k, (arcs, v) in enumerate(zip(self.arcs, self.optimum, strict=True)):
            shown = ", ".join(f"[{a:+.12f}, {b:+.12f}]" for a, b in arcs)
            lines.append(f"  level {k}: optimum {v:.3e}, arcs {shown}")
        lines.append(f"  tie-break psi' = {self.psi_tie}")
        return "\n".join(lines)


class _Circle:
    """Cosines and their psi'-derivatives on RN(psi') = PRV(e, psi') @ R0, vectorised."""

    def __init__(self, e: np.ndarray, R0: np.ndarray) -> None:
        self.e, self.R0 = e, R0
        self.E, self.X = np.outer(e, e), tilde(e)

    def dcm(self, psi: np.ndarray) -> np.ndarray:
        c, s = np.cos(psi)[:, None, None], np.sin(psi)[:, None, None]
        return (c * np.eye(3) + (1.0 - c) * self.E - s * self.X) @ self.R0

    def ddcm(self, psi: np.ndarray) -> np.ndarray:
        c, s = np.cos(psi)[:, None, None], np.sin(psi)[:, None, None]
        return (-s * np.eye(3) + s * self.E - c * self.X) @ self.R0

    def value(self, W: np.ndarray, psi: np.ndarray, derivative: bool = False) -> np.ndarray:
        """trace(W^T RN(psi')) (u . RN v for W = u v^T), or its derivative per rad."""
        C = self.ddcm(psi) if derivative else self.dcm(psi)
        return np.einsum("ij,nij->n", W, C)

    def scalar(self, W: np.ndarray, derivative: bool = False):
        return lambda p: float(self.value(W, np.array([p]), derivative)[0])


def _grid_in(a: float, b: float, grid: np.ndarray) -> np.ndarray:
    return np.concatenate([[a], grid[(grid > a) & (grid < b)], [b]])


def _roots(f, pts: np.ndarray, vals: np.ndarray) -> list[float]:
    """All sign changes of f between consecutive sample points, refined by brentq."""
    out = [float(p) for p, v in zip(pts, vals, strict=True) if v == 0.0]
    for i in np.flatnonzero(vals[:-1] * vals[1:] < 0):
        out.append(brentq(f, pts[i], pts[i + 1], xtol=XTOL))
    return out


def _merge(pieces: list[Interval]) -> list[Interval]:
    out: list[list[float]] = []
    for a, b in sorted(pieces):
        if out and a <= out[-1][1] + XTOL:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


def _feasible(circle: _Circle, req: Requirement, sets: list[Interval],
              grid: np.ndarray) -> list[Interval]:
    """Subset of sets where lo <= c <= hi, boundaries refined."""
    W = np.outer(req.u_B, req.v_N)
    c, dc = circle.scalar(W), circle.scalar(W, derivative=True)

    def ok(p: float, eps: float) -> bool:
        v = c(p)
        return req.lo - eps <= v <= req.hi + eps

    pieces: list[Interval] = []
    for a, b in sets:
        pts = _grid_in(a, b, grid) if b > a else np.array([a])
        cs = circle.value(W, pts)
        if b == a or np.ptp(cs) <= COS_EPS:
            if ok(0.5 * (a + b), COS_EPS):
                pieces.append((a, b))
            continue
        # The cosine is monotone between its extrema, so with them among the samples every
        # crossing of a bound is bracketed, however narrow the arc or gap at an extremum.
        extrema = _roots(dc, pts, circle.value(W, pts, derivative=True))
        pts = np.unique(np.concatenate([pts, [t for t in extrema if a < t < b]]))
        cs = circle.value(W, pts)
        breaks = [a, b, *extrema]
        for bound in (req.lo, req.hi):
            if -1.0 < bound < 1.0:
                breaks += _roots(lambda p, bound=bound: c(p) - bound, pts, cs - bound)
        breaks = sorted(set(breaks))
        for t0, t1 in itertools.pairwise(breaks):
            if ok(0.5 * (t0 + t1), 0.0):
                pieces.append((t0, t1))
        pieces += [(t, t) for t in breaks if ok(t, COS_EPS)]
    return _merge(pieces)


def _argmin(circle: _Circle, fun, dfun_W: np.ndarray, sets: list[Interval],
            grid: np.ndarray) -> tuple[float, list[Interval]]:
    """Minimum of a scalar function of psi' over sets and the set of its minimisers.

    fun(psi_array) -> values; its critical points are those of trace(dfun_W^T RN(psi')).
    """
    d = circle.scalar(dfun_W, derivative=True)
    cands: list[tuple[float, Interval]] = []
    for a, b in sets:
        pts = _grid_in(a, b, grid) if b > a else np.array([a])
        vals = fun(pts)
        if b == a or np.ptp(vals) <= COS_EPS:
            cands.append((float(np.max(vals)), (a, b)))
            continue
        crit = [a, b, *_roots(d, pts, circle.value(dfun_W, pts, derivative=True))]
        cands += [(float(v), (t, t)) for t, v in zip(crit, fun(np.array(crit)), strict=True)]
    best = min(v for v, _ in cands)
    return best, _merge([s for v, s in cands if v <= best + COS_EPS])


def _arcs(sets: list[Interval]) -> list[Interval]:
    """Contract convention: lo in [-pi, pi), hi = lo + length, wrap-around joined."""
    pi = np.pi
    if len(sets) == 1 and sets[0][0] <= -pi + XTOL and sets[0][1] >= pi - XTOL:
        return [(-pi, pi)]
    sets = list(sets)
    if len(sets) > 1 and sets[0][0] <= -pi + XTOL and sets[-1][1] >= pi - XTOL:
        first = sets.pop(0)
        last = sets.pop()
        sets.append((last[0], first[1] + 2 * pi))
    out = [(a - 2 * pi, b - 2 * pi) if a >= pi else (a, b) for a, b in sets]
    return sorted((float(a), float(b)) for a, b in out)


def sample(problem: Problem, *, grid: int = GRID) -> Sampling:
    """Feasible arcs per level and sampled optima on the circle of aligned attitudes.

    problem: its top requirement must be an alignment (else InputError); grid: number of
    samples of psi' over [-pi, pi) before refinement. Angles in rad, cosines dimensionless.

    Examples
    --------
    After +Z_B on +X_N, a drive axis +Y_B at zero incidence to a Sun along +Y_N leaves two
    attitudes a half turn apart (two arcs of zero length on the circle of R0), located to the
    stated resolution:

    >>> import numpy as np
    >>> from oracle import Problem, Requirement, sample
    >>> z = sample(Problem([Requirement.align([0, 0, 1], [1, 0, 0]),
    ...                     Requirement.power([0, 1, 0], [0, 1, 0], K=0.0)], np.eye(3)))
    >>> [(round(lo, 9), round(hi, 9)) for lo, hi in z.arcs[1]]
    [(-1.570796327, -1.570796327), (1.570796327, 1.570796327)]
    >>> z.resolution <= 1e-12
    True
    """
    if not isinstance(problem, Problem):
        raise InputError("problem", f"expected an oracle.Problem, got {type(problem).__name__}")
    if not problem.aligned_first:
        raise InputError("problem", "sampling needs an alignment as the top requirement")
    if not isinstance(grid, int | np.integer) or isinstance(grid, bool) or grid < 16:
        raise InputError("grid", f"must be an integer >= 16, got {grid!r}")
    top = problem.requirements[0]
    R0 = dcm_from_quaternion(aligned_quaternion(top.u_B, top.v_N, problem.BN))
    circle = _Circle(top.u_B, R0)
    psi_grid = np.linspace(-np.pi, np.pi, int(grid), endpoint=False)
    sets: list[Interval] = [(-np.pi, np.pi)]
    arcs, optimum = [_arcs(sets)], [top.violation(R0)]
    for req in problem.requirements[1:]:
        feasible = _feasible(circle, req, sets, psi_grid)
        if feasible:
            sets, best = feasible, 0.0
        else:
            W = np.outer(req.u_B, req.v_N)
            best, sets = _argmin(
                circle, lambda p, W=W, req=req: violation(circle.value(W, p), req.lo, req.hi),
                W, sets, psi_grid)
        arcs.append(_arcs(sets))
        optimum.append(float(best))
    BN = problem.BN
    _, ties = _argmin(circle, lambda p: -circle.value(BN, p), BN, sets, psi_grid)
    psi_tie = [float(a) for a, _ in ties]
    return Sampling(R0, top.u_B.copy(), arcs, optimum, psi_tie,
                    circle.dcm(np.array([psi_tie[0]]))[0])
