"""Priorities on the circle: the lexicographic refinement, paper Eq. (38), and the tie-break.

Every requirement after the alignment is `c(psi) = m + r cos(psi - psi0)` with bounds
`lo <= c <= hi`. Level by level, the feasible set becomes `S ∩ {lo <= c <= hi}` when that is
non-empty, and otherwise the minimisers over S of the violation `max(0, lo - c, c - hi)`
(attained at arc ends or at the interior extrema psi0, psi0 + pi). After the last level the
reference is the point of S nearest the current attitude (largest trace(RN BN^T)).
"""

from __future__ import annotations

import numpy as np

from analytic import kernels
from analytic.arcs import PI, ArcSet, band, from_counts
from analytic.vectors import dot, matvec

VIOLATION_TIE = 1e-12
"""A requirement whose cosine varies by at most this on the circle (2 r <= VIOLATION_TIE) is
constant: it leaves the feasible set as it is."""
NEAR_TIE = 1e-15
"""Candidate minimisers (arc ends, interior extrema) whose violation (cosine) is within NEAR_TIE
of the least are all kept: rounding-level ties, e.g. the two ends of a symmetric arc."""


def violation(c: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """max(0, lo - c, c - hi): how far the cosine c lies outside [lo, hi]."""
    return np.maximum(0.0, np.maximum(lo - c, c - hi))


def least_violating(S: ArcSet, m: np.ndarray, r: np.ndarray, psi0: np.ndarray,
                    lo: np.ndarray, hi: np.ndarray) -> ArcSet:
    """The points of S (...) where m + r cos(psi - psi0) is least outside [lo, hi] (rad): the
    candidates (ends of S's arcs, extrema psi0, psi0 + pi inside S) within NEAR_TIE of the least
    violation. With r > 0 the violation has isolated minimisers on S, so the set is points; a
    band of half-width NEAR_TIE about an interior extremum would be ~sqrt(2 NEAR_TIE / r) rad
    wide, all rounding noise, and the tie-break would move the attitude off the minimiser.
    """
    ext = np.stack([psi0, psi0 + PI], -1)
    cand = np.concatenate([S.start, S.stop, ext], -1)
    ok = np.concatenate([S.valid, S.valid, S.contains(ext)], -1)
    v = violation(m[..., None] + r[..., None] * np.cos(cand - psi0[..., None]),
                  lo[..., None], hi[..., None])
    slack = np.where(ok, v, np.inf).min(axis=-1, keepdims=True) + NEAR_TIE
    return ArcSet.points(cand, ok & (v <= slack))


def refine(S: ArcSet, m: np.ndarray, r: np.ndarray, psi0: np.ndarray, lo: np.ndarray,
           hi: np.ndarray) -> tuple[ArcSet, np.ndarray]:
    """One priority level: (new feasible set, conflict mask where S ∩ band was empty).

    A requirement constant to VIOLATION_TIE on the circle (2 r <= VIOLATION_TIE) keeps S and
    conflicts where its violation exceeds VIOLATION_TIE. Flat batches (N,) only (the
    conflicting scenarios are solved as a subset).
    """
    flat = 2.0 * r <= VIOLATION_TIE
    B = band(m, r, psi0, lo, hi, raw=True)
    T = B.compact() if S.is_circle() else S.intersection(B)
    empty = T.is_empty()
    conflict = np.where(flat, violation(m, lo, hi) > VIOLATION_TIE, empty)
    T = T.where(~flat, S)
    i = np.flatnonzero(empty & ~flat)
    if i.size == 0:
        return T, conflict
    P = least_violating(S.take(i), m[i], r[i], psi0[i], lo[i], hi[i])
    return T.put(i, P), conflict


def solution_space(m: np.ndarray, r: np.ndarray, psi0: np.ndarray, lo: np.ndarray,
                   hi: np.ndarray) -> ArcSet:
    """{lo <= m + r cos(psi - psi0) <= hi} on the whole circle, else its least-violating points
    (`refine` from the circle, by the compiled kernel analytic.kernels.solution_space)."""
    shape = np.shape(m)
    flat = [np.ascontiguousarray(np.ravel(x), dtype=np.float64)
            for x in np.broadcast_arrays(m, r, psi0, lo, hi)]
    N = flat[0].size
    start, stop, count = np.empty((N, 4)), np.empty((N, 4)), np.empty(N, np.int64)
    kernels.solution_space(*flat, start, stop, count)
    return from_counts(start, stop, count).reshape(shape)


def closest_to(Psi: ArcSet, Theta: ArcSet) -> np.ndarray:
    """Paper Eq. (38): the psi in Psi (rad) nearest (circular distance) to the set Theta.

    Ties: the first candidate among Psi's interval ends, then points nearest Theta's ends
    (compiled: analytic.kernels.closest_to).
    """
    shape = np.broadcast_shapes(Psi.shape, Theta.shape)

    def flat(x: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(np.broadcast_to(x, shape + x.shape[-1:]).reshape(
            -1, x.shape[-1]))

    out = np.empty(int(np.prod(shape)))
    kernels.closest_to(flat(Psi.start), flat(Psi.stop), flat(Psi.valid), flat(Theta.start),
                       flat(Theta.stop), flat(Theta.valid), out)
    return out.reshape(shape)


def nearest_psi(h1_B: np.ndarray, DN: np.ndarray, BN: np.ndarray) -> np.ndarray:
    """psi (rad) maximising trace(PRV(h1_B, psi) DN BN^T): the aligned attitude nearest BN.

    trace(PRV(h, psi) M) = h.Mh + (tr M - h.Mh) cos(psi) - w sin(psi), w = tr([h~] M).
    """
    M = DN @ np.swapaxes(BN, -1, -2)
    hMh = dot(h1_B, matvec(M, h1_B))
    tr = np.trace(M, axis1=-2, axis2=-1)
    w = (h1_B[..., 0] * (M[..., 1, 2] - M[..., 2, 1]) + h1_B[..., 1] * (M[..., 2, 0] - M[..., 0, 2])
         + h1_B[..., 2] * (M[..., 0, 1] - M[..., 1, 0]))
    return np.arctan2(-w, tr - hMh)
