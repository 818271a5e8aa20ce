"""Compiled per-scenario kernels (numba) for the paper's hot path, run in parallel over batches.

Why a second path exists: the numpy implementation (arcs, choice, alignment, reference) is the
general, readable one and serves every supported order and every public ArcSet operation, but
its per-operation overhead caps it near 1e5 scenarios/s. These kernels compute the same
quantities, scenario by scenario, for the alignment-first order (align, then any sequence of
power, keep-in, keep-out, optional array; paper Sections 3 to 5) and for a single level's
solution space (Algorithms 2 and 3). They follow the numpy path operation for operation (same
formulas, tolerances, interval order and tie rules; tests/analytic/test_kernels.py checks the
two agree to 1e-12 in attitude and exactly in cases and flags on random scenarios and the edge
case library). Angles in rad; sets are intervals (start, stop) of [-pi, pi], as in ArcSet.
Compiled once per machine (cache=True).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

PI = math.pi
TWO_PI = 2.0 * math.pi
PSI_TOL = 1e-12  # arcs.PSI_TOL
VIOLATION_TIE = 1e-12  # choice.VIOLATION_TIE
NEAR_TIE = 1e-15  # choice.NEAR_TIE
PARALLEL_TOL = 1e-12  # array.PARALLEL_TOL
BLOCK = 512
"""Scenarios per parallel task (one workspace allocation per block)."""

KIND_ALIGN, KIND_POWER, KIND_KEEP = 0, 1, 2


@njit(cache=True)
def wrap(x: float) -> float:
    """x wrapped to [-pi, pi) (arcs.wrap)."""
    w = x - TWO_PI * math.floor((x + PI) * (1.0 / TWO_PI))
    if w >= PI:
        return w - TWO_PI
    if w < -PI:
        return w + TWO_PI
    return w


@njit(cache=True)
def half_widths(m: float, r: float, lo: float, hi: float) -> tuple:
    """(a1, a2, ok): lo <= m + r cos(x) <= hi  <=>  ok, a2 <= |x| <= a1 (arcs.band_half_widths)."""
    if r > 0:
        x_lo, x_hi = (lo - m) / r, (hi - m) / r
    else:
        x_lo = -2.0 if lo <= m else 2.0
        x_hi = 2.0 if m <= hi else -2.0
    a1 = math.acos(min(max(x_lo, -1.0), 1.0))
    a2 = math.acos(min(max(x_hi, -1.0), 1.0))
    return a1, a2, (x_lo <= 1.0) and (x_hi >= -1.0) and (a2 <= a1)


@njit(cache=True)
def _cut(lo: float, length: float, st: np.ndarray, sp: np.ndarray, k: int,
         over_st: np.ndarray, over_sp: np.ndarray, j: int) -> tuple:
    """Arc [lo, lo + length] as an interval at st[k] and, if it passes pi, one at over[j]."""
    length = min(max(length, 0.0), TWO_PI)
    if length >= TWO_PI:
        st[k], sp[k] = -PI, PI
        return k + 1, j
    lo = wrap(lo)
    end = lo + length
    st[k], sp[k] = lo, min(end, PI)
    if end > PI:
        over_st[j], over_sp[j] = -PI, end - TWO_PI
        j += 1
    return k + 1, j


@njit(cache=True)
def band(m: float, r: float, psi0: float, lo: float, hi: float, st: np.ndarray,
         sp: np.ndarray) -> int:
    """{lo <= m + r cos(psi - psi0) <= hi} as up to 4 raw intervals in st, sp (arcs.band)."""
    a1, a2, ok = half_widths(m, r, lo, hi)
    if not ok:
        return 0
    width = a1 - a2
    one = a2 == 0.0
    ost, osp = np.empty(2), np.empty(2)
    if one:
        k, j = _cut(psi0 - a1, 2.0 * a1, st, sp, 0, ost, osp, 0)
    else:
        k, j = _cut(psi0 + a2, width, st, sp, 0, ost, osp, 0)
        k, j = _cut(psi0 - a1, width, st, sp, k, ost, osp, j)
    for i in range(j):
        st[k + i], sp[k + i] = ost[i], osp[i]
    return k + j


@njit(cache=True)
def intersect(st: np.ndarray, sp: np.ndarray, n: int, bst: np.ndarray, bsp: np.ndarray,
              nb: int, ost: np.ndarray, osp: np.ndarray) -> int:
    """Pairwise interval intersection (ArcSet.intersection); returns the count."""
    k = 0
    for i in range(n):
        for j in range(nb):
            s = max(st[i], bst[j])
            e = min(sp[i], bsp[j])
            if s <= e + PSI_TOL:
                ost[k], osp[k] = s, max(e, s)
                k += 1
    return k


@njit(cache=True)
def contains(st: np.ndarray, sp: np.ndarray, n: int, psi: float) -> bool:
    """Membership of psi with PSI_TOL slack (ArcSet.contains)."""
    x = wrap(psi)
    for i in range(n):
        if st[i] - PSI_TOL <= x <= sp[i] + PSI_TOL:
            return True
        if min(abs(wrap(x - st[i])), abs(wrap(x - sp[i]))) <= PSI_TOL:
            return True
    return False


@njit(cache=True)
def nearest(st: np.ndarray, sp: np.ndarray, n: int, psi: float) -> float:
    """The point of the set nearest psi, smaller angle on ties; psi if empty (ArcSet.nearest)."""
    x = wrap(psi)
    if n == 0:
        return x
    best_d, best = np.inf, np.inf
    for i in range(n):
        ds, de = abs(wrap(x - st[i])), abs(wrap(x - sp[i]))
        if st[i] - PSI_TOL <= x <= sp[i] + PSI_TOL:
            d, c = 0.0, x
        else:
            d, c = min(ds, de), wrap(st[i] if ds <= de else sp[i])
        if d < best_d or (d == best_d and c < best):
            best_d, best = d, c
    return best


@njit(cache=True)
def violation(c: float, lo: float, hi: float) -> float:
    """max(0, lo - c, c - hi) (choice.violation)."""
    return max(0.0, max(lo - c, c - hi))


@njit(cache=True)
def points(x: np.ndarray, n: int, ost: np.ndarray, osp: np.ndarray) -> int:
    """Zero-length arcs at x[:n] (wrapped), sorted and merged within PSI_TOL (ArcSet.points)."""
    v = np.sort(x[:n])
    k, lo, reach = 0, v[0], v[0]
    for i in range(1, n):
        if v[i] > reach + PSI_TOL:
            ost[k], osp[k] = lo, reach
            k += 1
            lo = v[i]
        reach = max(reach, v[i])
    ost[k], osp[k] = lo, reach
    return k + 1


@njit(cache=True)
def least_violating(st: np.ndarray, sp: np.ndarray, n: int, m: float, r: float, psi0: float,
                    lo: float, hi: float, ost: np.ndarray, osp: np.ndarray) -> int:
    """Candidates least outside [lo, hi], within NEAR_TIE (choice.least_violating)."""
    cand = np.empty(2 * n + 2)
    v = np.empty(2 * n + 2)
    k = 0
    for i in range(n):
        cand[k] = st[i]
        k += 1
    for i in range(n):
        cand[k] = sp[i]
        k += 1
    for e in (psi0, psi0 + PI):
        if contains(st, sp, n, e):
            cand[k] = e
            k += 1
    best = np.inf
    for i in range(k):
        v[i] = violation(m + r * math.cos(cand[i] - psi0), lo, hi)
        best = min(best, v[i])
    slack = best + NEAR_TIE
    j = 0
    for i in range(k):
        if v[i] <= slack:
            cand[j] = wrap(cand[i])
            j += 1
    return points(cand, j, ost, osp)


@njit(cache=True)
def refine(st: np.ndarray, sp: np.ndarray, n: int, m: float, r: float, psi0: float, lo: float,
           hi: float, ost: np.ndarray, osp: np.ndarray) -> tuple:
    """One priority level: (count of the new set in ost, osp; conflict) (choice.refine)."""
    if 2.0 * r <= VIOLATION_TIE:
        ost[:n], osp[:n] = st[:n], sp[:n]
        return n, violation(m, lo, hi) > VIOLATION_TIE
    bst, bsp = np.empty(4), np.empty(4)
    nb = band(m, r, psi0, lo, hi, bst, bsp)
    k = intersect(st, sp, n, bst, bsp, nb, ost, osp)
    if k > 0:
        return k, False
    return least_violating(st, sp, n, m, r, psi0, lo, hi, ost, osp), True


@njit(cache=True)
def shape_case(m: float, r: float, lo: float, hi: float) -> int:
    """Case code of the band alone (reference._shape_case, values of reference.Case)."""
    a1, a2, ok = half_widths(m, r, lo, hi)
    joined = a2 == 0 or a1 == PI
    if 2.0 * r <= VIOLATION_TIE:
        return 8
    if not ok:
        return 2
    if a2 == 0 and a1 == PI:
        return 7
    if a1 == a2:
        return 3 if joined else 4
    return 5 if joined else 6


@njit(cache=True)
def _unit_into(v: np.ndarray, out: np.ndarray, fallback: np.ndarray) -> None:
    """out = v / |v| overflow-free, or fallback for v = 0 (alignment.safe_unit)."""
    scale = max(abs(v[0]), abs(v[1]), abs(v[2]))
    if scale == 0.0:
        out[:] = fallback
        return
    w0, w1, w2 = v[0] / scale, v[1] / scale, v[2] / scale
    s = math.sqrt(max(w0 * w0 + w1 * w1 + w2 * w2, 1e-300))
    out[0], out[1], out[2] = w0 / s, w1 / s, w2 / s


@njit(cache=True)
def _perpendicular(u: np.ndarray, out: np.ndarray) -> None:
    """A unit vector perpendicular to unit u (alignment.perpendicular)."""
    k = np.argmin(np.abs(u))
    ax = np.zeros(3)
    ax[k] = 1.0
    w = np.cross(u, ax)
    out[:] = w / math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])


@njit(cache=True)
def prv(e: np.ndarray, phi: float, out: np.ndarray) -> None:
    """PRV(e, phi) (paper Eq. 10) into out (frames.prv_to_dcm)."""
    c, s = math.cos(phi), math.sin(phi)
    k = 1.0 - c
    x, y, z = e[0], e[1], e[2]
    out[0, 0], out[1, 1], out[2, 2] = c + k * x * x, c + k * y * y, c + k * z * z
    kxy, kxz, kyz = k * x * y, k * x * z, k * y * z
    out[0, 1], out[1, 0] = kxy + s * z, kxy - s * z
    out[0, 2], out[2, 0] = kxz - s * y, kxz + s * y
    out[1, 2], out[2, 1] = kyz + s * x, kyz - s * x


@njit(cache=True)
def _matmul(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]


@njit(cache=True)
def _dot(x: np.ndarray, y: np.ndarray) -> float:
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


@njit(cache=True)
def _norm(x: np.ndarray) -> float:
    return math.sqrt(_dot(x, x))


@njit(cache=True)
def align_frame(BN: np.ndarray, h1: np.ndarray, hR1: np.ndarray, DN: np.ndarray) -> None:
    """[DN] of paper Eq. (7), by atan2 and an exactly perpendicular axis (alignment.align_frame)."""
    h1_N = BN.T @ h1
    n_N = np.cross(h1_N, hR1)
    phi = math.atan2(_norm(n_N), _dot(h1_N, hR1))
    perp, e = np.empty(3), np.empty(3)
    _perpendicular(h1_N, perp)
    _unit_into(n_N, e, perp)
    _unit_into(e - _dot(e, h1_N) * h1_N, e, perp)
    P = np.empty((3, 3))
    prv(e, phi, P)
    _matmul(BN, P, DN)


@njit(cache=True)
def nearest_psi(h: np.ndarray, DN: np.ndarray, BN: np.ndarray) -> float:
    """psi maximising trace(PRV(h, psi) DN BN^T) (choice.nearest_psi)."""
    M = np.empty((3, 3))
    _matmul(DN, BN.T.copy(), M)
    hMh = _dot(h, M @ h)
    tr = M[0, 0] + M[1, 1] + M[2, 2]
    w = (h[0] * (M[1, 2] - M[2, 1]) + h[1] * (M[2, 0] - M[0, 2]) + h[2] * (M[0, 1] - M[1, 0]))
    return math.atan2(-w, tr - hMh)


@njit(cache=True)
def quaternion(C: np.ndarray, q: np.ndarray) -> None:
    """Scalar-first quaternion, q0 >= 0, of the DCM C by Shepperd's method (frames.dcm_to_quat)."""
    tr = C[0, 0] + C[1, 1] + C[2, 2]
    d = (1 + tr, 1 + 2 * C[0, 0] - tr, 1 + 2 * C[1, 1] - tr, 1 + 2 * C[2, 2] - tr)
    u01, u02, u03 = C[1, 2] - C[2, 1], C[2, 0] - C[0, 2], C[0, 1] - C[1, 0]
    u23, u13, u12 = C[1, 2] + C[2, 1], C[2, 0] + C[0, 2], C[0, 1] + C[1, 0]
    i = np.argmax(np.array(d))
    if i == 0:
        q[0], q[1], q[2], q[3] = d[0], u01, u02, u03
    elif i == 1:
        q[0], q[1], q[2], q[3] = u01, d[1], u12, u13
    elif i == 2:
        q[0], q[1], q[2], q[3] = u02, u12, d[2], u23
    else:
        q[0], q[1], q[2], q[3] = u03, u13, u23, d[3]
    q /= 2.0 * math.sqrt(d[i])
    if q[0] < 0:
        q *= -1.0
    q /= math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])


@njit(cache=True)
def array_reference(a: np.ndarray, b: np.ndarray, s_R: np.ndarray, alpha_current: float,
                    sigma: float, has_sigma: bool, b_R: np.ndarray) -> tuple:
    """(alpha, epsilon, flag) of paper Eqs. (39, 40, 42, 43), b_R filled (array.array_reference)."""
    s_perp = s_R - _dot(a, s_R) * a
    cos_gamma = _norm(s_perp)
    along = cos_gamma <= PARALLEL_TOL
    b_R[:] = s_perp / (1.0 if along else cos_gamma)
    alpha = math.atan2(_dot(a, np.cross(b, b_R)), _dot(b, b_R))
    flag = 1 if along else 0
    eps = 0.0
    if has_sigma:
        ratio = math.cos(sigma) / (1.0 if along else cos_gamma)
        eps = 0.0 if along else math.acos(min(max(ratio, -1.0), 1.0))
        if abs(wrap(alpha - eps - alpha_current)) < abs(wrap(alpha + eps - alpha_current)):
            eps = -eps
        if not along and ratio > 1.0 + 1e-12:
            flag = 2
    alpha = wrap(alpha_current) if along else wrap(alpha + eps)
    return alpha, eps, flag


@njit(parallel=True, cache=True)
def solve_aligned(BN, U, V, LO, HI, kinds, ip, has_array, b, alpha_c, sigma, has_sigma, cap,
                  RN, DN, psi, q, cosine, viol, case, conflict, align_err, gamma, alpha, b_R,
                  eps, flag, sp_start, sp_stop, sp_count):
    """The alignment-first problem for a flat batch (N,): requirement 0 is the alignment;
    U, V (L, N, 3), LO, HI (L, N); ip: index of the first power requirement (-1: none).
    Fills the outputs (see reference.Reference); sets level j (1..L-1) in sp_*[j - 1]."""
    N, L = BN.shape[0], U.shape[0]
    for blk in prange((N + BLOCK - 1) // BLOCK):
        st, sp = np.empty(cap), np.empty(cap)
        nst, nsp = np.empty(cap), np.empty(cap)
        P = np.empty((3, 3))
        for s in range(blk * BLOCK, min(N, (blk + 1) * BLOCK)):
            h1 = U[0, s]
            align_frame(BN[s], h1, V[0, s], DN[s])
            st[0], sp[0] = -PI, PI
            n = 1
            for j in range(1, L):
                v_D = DN[s] @ V[j, s]
                u = U[j, s]
                mm = _dot(u, h1) * _dot(v_D, h1)
                p = _dot(u, v_D) - mm
                qq = _dot(h1, np.cross(u, v_D))
                r, psi0 = math.hypot(p, qq), math.atan2(qq, p)
                case[s, j] = shape_case(mm, r, LO[j, s], HI[j, s])
                n, conflict[s, j] = refine(st, sp, n, mm, r, psi0, LO[j, s], HI[j, s], nst, nsp)
                st[:n], sp[:n] = nst[:n], nsp[:n]
                sp_start[j - 1, s, :n], sp_stop[j - 1, s, :n] = st[:n], sp[:n]
                sp_count[j - 1, s] = n
            case[s, 0], conflict[s, 0] = 0, False
            psi[s] = nearest(st, sp, n, nearest_psi(h1, DN[s], BN[s]))
            prv(h1, psi[s], P)
            _matmul(P, DN[s], RN[s])
            for j in range(L):
                c = _dot(U[j, s], RN[s] @ V[j, s])
                cosine[s, j] = c
                viol[s, j] = violation(c, LO[j, s], HI[j, s])
            h1_N = RN[s].T @ h1
            align_err[s] = math.atan2(_norm(np.cross(h1_N, V[0, s])), _dot(h1_N, V[0, s]))
            quaternion(RN[s], q[s])
            if ip >= 0:
                a = U[ip, s]
                s_R = RN[s] @ V[ip, s]
                gamma[s] = math.atan2(abs(_dot(a, s_R)), _norm(np.cross(a, s_R)))
                if has_array:
                    alpha[s], eps[s], flag[s] = array_reference(a, b[s], s_R, alpha_c[s],
                                                                sigma[s], has_sigma, b_R[s])


@njit(parallel=True, cache=True)
def solution_space(m, r, psi0, lo, hi, start, stop, count):
    """{lo <= m + r cos(psi - psi0) <= hi} on the whole circle, else its least-violating points,
    for a flat batch (N,) into start, stop (N, 4) and count (choice.solution_space)."""
    N = m.shape[0]
    for blk in prange((N + BLOCK - 1) // BLOCK):
        st, sp = np.empty(1), np.empty(1)
        st[0], sp[0] = -PI, PI
        for s in range(blk * BLOCK, min(N, (blk + 1) * BLOCK)):
            count[s], _ = refine(st, sp, 1, m[s], r[s], psi0[s], lo[s], hi[s], start[s], stop[s])
