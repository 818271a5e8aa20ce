"""Power first with both pairs parallel (erratum 12): the lexicographic optimum on the surface.

With the drive axis a along +-h1 and the Sun s along +-hR1, the attitudes of least alignment
error that hold the power level first are the surface {R : a . R s = a . R0 s}, R0 the tilt
(`reference._tilt`): a torus, R(alpha, beta) = PRV(a, alpha) R0 PRV(s, beta) (paper Eq. 10;
a turn about a in the body and about s in the inertial frame keep a . R s). On it every later
requirement's cosine and the slew's trace(R BN^T) are the bilinear forms

    f(alpha, beta) = w(alpha)^T M w(beta),   w(t) = (1, cos t, sin t),

(`forms`), and the lexicographic optimum (each level's least violation in order, then the
point nearest BN) is among finitely many points of the torus: the critical points of a form
(an extremum of a level over the set, or the nearest point inside it), the critical points of
a form along a boundary curve f_j = lo_j or hi_j of another (Lagrange: f_t h_u = f_u h_t), and
the crossings of two boundary curves. For fixed t a form is the sinusoid m + p cos(u) + q sin(u)
in the other angle, so each curve is u = atan2(q, p) +- arccos((b - m) / r) and the extrema in
u are atan2(q, p) (+ pi): every candidate is a sign change of a smooth function of one angle
along one branch, found by sampling SAMPLES + 1 angles and bisection to rounding, in both
parametrisations (alpha first and beta first, so that a branch's fold in one is regular in the
other). `surface_optimum` returns the best candidate by the levels' violations (ties within
`tie`) and then the slew; `reference._flat_relaxed` and `kernels.flat_relaxed` compare it with
their other candidates. One implementation, compiled, called by both paths.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

PI = math.pi
SAMPLES = 512
"""Angles sampled per branch before bisection (a sign change is bracketed to 2 pi / SAMPLES)."""
FLAT = 1e-12
"""A form whose amplitude in the second angle is at most this has no usable branch there."""
PARALLEL = 1e-13
"""|a x h1| and |s x hR1| at most this: the set is the surface (the alignment error varies on
it by less than the tie of the relaxed levels, reference.RELAXED_TIE)."""


@njit(cache=True)
def _part(e: np.ndarray, x: np.ndarray, i: int, sign: float) -> np.ndarray:
    """Component i of x in w(t) for a turn PRV(e, t): (e.x) e, x - (e.x) e, sign e x x."""
    d = e[0] * x[0] + e[1] * x[1] + e[2] * x[2]
    if i == 0:
        return d * e
    if i == 1:
        return x - d * e
    return sign * np.array([e[1] * x[2] - e[2] * x[1], e[2] * x[0] - e[0] * x[2],
                            e[0] * x[1] - e[1] * x[0]])


@njit(cache=True)
def _basis(e: np.ndarray, i: int, sign: float) -> np.ndarray:
    """Term i of PRV(e, t) = e e^T + cos(t) (I - e e^T) - sin(t) [e x], times sign for i = 2."""
    out = np.empty((3, 3))
    for k in range(3):
        x = np.zeros(3)
        x[k] = 1.0
        out[:, k] = _part(e, x, i, sign)
    return out


@njit(cache=True)
def _prv(e: np.ndarray, t: float) -> np.ndarray:
    """PRV(e, t) (paper Eq. 10) as the sum of its three terms (`_basis`)."""
    return _basis(e, 0, -1.0) + math.cos(t) * _basis(e, 1, -1.0) + math.sin(t) * _basis(e, 2, -1.0)


@njit(cache=True)
def forms(R0: np.ndarray, BN: np.ndarray, a: np.ndarray, s: np.ndarray, u_B: np.ndarray,
          v_N: np.ndarray) -> np.ndarray:
    """(n + 1, 3, 3): the forms of u_B[j] . R v_N[j] (j < n) and of trace(R BN^T) (last) on
    R(alpha, beta) = PRV(a, alpha) R0 PRV(s, beta); unit a (body), s (inertial)."""
    n = u_B.shape[0]
    out = np.zeros((n + 1, 3, 3))
    for i in range(3):
        Ei = _basis(a, i, -1.0)
        for k in range(3):
            W = _basis(s, k, -1.0) @ np.ascontiguousarray(BN.T) @ Ei  # trace(Ei R0 Gk BN^T)
            out[n, i, k] = np.sum(R0 * W.T)
            for j in range(n):
                right = R0 @ _part(s, v_N[j], k, -1.0)
                out[j, i, k] = np.sum(_part(a, u_B[j], i, 1.0) * right)
    return out


@njit(cache=True)
def _row(M: np.ndarray, t: float, d: int) -> tuple:
    """(m, p, q) of w(t)^T M (d = 0) or of its t-derivative (d = 1)."""
    c, s = math.cos(t), math.sin(t)
    w0, w1, w2 = (1.0, c, s) if d == 0 else (0.0, -s, c)
    return (w0 * M[0, 0] + w1 * M[1, 0] + w2 * M[2, 0],
            w0 * M[0, 1] + w1 * M[1, 1] + w2 * M[2, 1],
            w0 * M[0, 2] + w1 * M[1, 2] + w2 * M[2, 2])


@njit(cache=True)
def _grad(M: np.ndarray, t: float, u: float) -> tuple:
    """(f, df/dt, df/du) of w(t)^T M w(u)."""
    m, p, q = _row(M, t, 0)
    mt, pt, qt = _row(M, t, 1)
    c, s = math.cos(u), math.sin(u)
    return m + p * c + q * s, mt + pt * c + qt * s, q * c - p * s


@njit(cache=True)
def _branch(M: np.ndarray, b: float, kind: int, t: float) -> tuple:
    """(exists, u) on branch `kind` at t: the largest (0) or least (1) value of the form in u,
    or the curve form = b (2: +arccos, 3: -arccos)."""
    m, p, q = _row(M, t, 0)
    r = math.sqrt(p * p + q * q)
    if r <= FLAT:
        return False, 0.0
    phi = math.atan2(q, p)
    if kind < 2:
        return True, phi + PI * kind
    c = (b - m) / r
    if c > 1.0 or c < -1.0:
        return False, 0.0
    return True, phi + (math.acos(c) if kind == 2 else -math.acos(c))


@njit(cache=True)
def _target(mode: int, M: np.ndarray, b: float, H: np.ndarray, bh: float, kind: int,
            t: float) -> tuple:
    """(exists, g, u): the function whose sign changes along M's branch are candidates.
    mode 0: dM/dt (M's critical points); 1: H_t M_u - H_u M_t (H's critical points on the
    curve M = b); 2: H - bh (the crossings of the curves M = b and H = bh)."""
    ok, u = _branch(M, b, kind, t)
    if not ok:
        return False, 0.0, u
    _, ft, fu = _grad(M, t, u)
    if mode == 0:
        return True, ft, u
    h, ht, hu = _grad(H, t, u)
    if mode == 1:
        return True, ht * fu - hu * ft, u
    return True, h - bh, u


@njit(cache=True)
def _key(F: np.ndarray, lo: np.ndarray, hi: np.ndarray, alpha: float, beta: float,
         out: np.ndarray) -> None:
    """out = (each level's violation, -trace(R BN^T)) at R(alpha, beta)."""
    n = lo.shape[0]
    for j in range(n + 1):
        f = _grad(F[j], alpha, beta)[0]
        out[j] = -f if j == n else max(lo[j] - f, f - hi[j], 0.0)


@njit(cache=True)
def _consider(F, lo, hi, tie, t, u, swap, k, best, at):
    """Keep (alpha, beta) = (t, u) (or (u, t) with swap) in `at` if its key beats `best`."""
    alpha, beta = (u, t) if swap else (t, u)
    _key(F, lo, hi, alpha, beta, k)
    n = lo.shape[0]
    better = k[n] < best[n]
    for j in range(n):
        if abs(k[j] - best[j]) > tie:
            better = k[j] < best[j]
            break
    if better:
        best[:] = k
        at[0], at[1] = alpha, beta


@njit(cache=True)
def _scan(mode, M, b, H, bh, kind, swap, F, lo, hi, tie, k, best, at):
    """Every sign change (and exact zero) of `_target` along one branch, bisected, and every
    end of the branch (a fold: the two arccos branches meet), as candidates."""
    step = 2.0 * PI / SAMPLES
    ok0, g0, _ = _target(mode, M, b, H, bh, kind, -PI)
    t0 = -PI
    for i in range(1, SAMPLES + 1):
        t1 = -PI + i * step
        ok1, g1, u1 = _target(mode, M, b, H, bh, kind, t1)
        if ok1 and g1 == 0.0:
            _consider(F, lo, hi, tie, t1, u1, swap, k, best, at)
        if ok0 and ok1 and g0 * g1 < 0.0:
            a, c, ga = t0, t1, g0
            for _ in range(80):
                mid = 0.5 * (a + c)
                if mid == a or mid == c:
                    break
                okm, gm, _ = _target(mode, M, b, H, bh, kind, mid)
                if not okm:
                    break
                if (gm < 0.0) == (ga < 0.0):
                    a, ga = mid, gm
                else:
                    c = mid
            for x in (a, c):
                okx, _, ux = _target(mode, M, b, H, bh, kind, x)
                if okx:
                    _consider(F, lo, hi, tie, x, ux, swap, k, best, at)
        elif ok0 != ok1 and kind >= 2:  # a fold between t0 and t1: bisect on existence
            a, c = (t0, t1) if ok0 else (t1, t0)
            for _ in range(80):
                mid = 0.5 * (a + c)
                if mid == a or mid == c:
                    break
                if _target(mode, M, b, H, bh, kind, mid)[0]:
                    a = mid
                else:
                    c = mid
            _, _, ua = _target(mode, M, b, H, bh, kind, a)
            _consider(F, lo, hi, tie, a, ua, swap, k, best, at)
        ok0, g0, t0 = ok1, g1, t1


@njit(cache=True)
def surface_optimum(F: np.ndarray, lo: np.ndarray, hi: np.ndarray, tie: float) -> tuple:
    """(alpha, beta) of the best candidate on the torus (module doc): F = `forms` (n levels
    then the trace), lo, hi (n,) the levels' bounds (a bound outside (-1, 1) has no curve)."""
    n = lo.shape[0]
    k, best = np.empty(n + 1), np.empty(n + 1)
    at = np.zeros(2)
    _key(F, lo, hi, 0.0, 0.0, best)
    for swap in (False, True):
        G = np.empty_like(F)
        for j in range(n + 1):
            if swap:
                G[j] = F[j].T
            else:
                G[j] = F[j]
        for j in range(n + 1):
            for kind in (0, 1):
                _scan(0, G[j], 0.0, G[j], 0.0, kind, swap, F, lo, hi, tie, k, best, at)
        for j in range(n):
            for b in (lo[j], hi[j]):
                if not -1.0 < b < 1.0:
                    continue
                for kind in (2, 3):
                    for h in range(n + 1):
                        if h != j:
                            _scan(1, G[j], b, G[h], 0.0, kind, swap, F, lo, hi, tie, k,
                                  best, at)
                    for h in range(n):
                        for bh in (lo[h], hi[h]):
                            if h != j and -1.0 < bh < 1.0:
                                _scan(2, G[j], b, G[h], bh, kind, swap, F, lo, hi, tie, k,
                                      best, at)
    return at[0], at[1]


@njit(cache=True)
def on_surface(BN: np.ndarray, R0: np.ndarray, u_B: np.ndarray, v_N: np.ndarray,
               lo: np.ndarray, hi: np.ndarray, tie: float) -> tuple:
    """(whether the set is the surface, its best attitude): power first (u_B[0] = a, v_N[0] =
    s), the alignment second (u_B[1] = h1, v_N[1] = hR1), then the levels 2, ...; R0 the tilt
    (it holds power with the least alignment error), BN the current attitude (3 x 3)."""
    a, s, h1, hR1 = u_B[0], v_N[0], u_B[1], v_N[1]
    if (np.linalg.norm(np.cross(a, h1)) > PARALLEL
            or np.linalg.norm(np.cross(s, hR1)) > PARALLEL):
        return False, R0
    F = forms(R0, BN, a, s, u_B[2:], v_N[2:])
    alpha, beta = surface_optimum(F, lo[2:], hi[2:], tie)
    return True, _prv(a, alpha) @ R0 @ _prv(s, beta)
