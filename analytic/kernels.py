"""Compiled per-scenario kernels (numba) over flat batches, on numba's threads from
PARALLEL_MIN scenarios (prange, blocks of BLOCK scenarios) and in the calling thread below
(the same source compiled twice: `solve_aligned_serial`, `Threaded`), each compiled when
first called, once per machine (cache=True). Angles in rad; sets are intervals (start, stop)
of [-pi, pi] as in ArcSet.

One implementation: `sinusoid` (coefficients.sinusoid), `solution_space` (Algorithms 2 and 3
via choice.solution_space, hence power_space and keepout_space), `intersection`
(ArcSet.intersection), `closest_to` (Eq. 38, choice.closest_to), `compact` (arcs.from_counts),
`dcm_defects` (inputs.dcm) and `unit3` (inputs.unit_vectors) are the only implementations of those;
so is `surface.on_surface` (erratum 12's surface, in its own module), which both paths call.

Why a second path exists for the whole problem: `solve_aligned` solves both closed-form orders
(the alignment first, then any sequence of power, keep-in and keep-out; or power, then the
alignment, then the rest; optional array; paper Sections 3 to 5) scenario by scenario, for up
to MAX_LEVELS requirements, and `reference.reference` sends every such call to it. The numpy
path (reference._solve with arcs and choice) is the readable statement of the method, serves
more than MAX_LEVELS requirements, and is what the kernel is tested against. The kernel follows
it step for step (same formulas, tolerances, interval order and tie rules) and differs only by
rounding: it takes a tiny alignment error or incidence as its quotient (`small_atan2`), and
checks the inputs itself (reference._solve_compiled). tests/analytic/test_kernels.py checks
that the two agree on 1e5 random scenarios of each order and on the edge-case library, up to
rounding-conditioned geometry. `solve_aligned_serial` is the same source compiled without
threads, for batches below PARALLEL_MIN, and `solve_one` takes one scenario to it packed in
a few arrays (tests/analytic/test_reference.py: a scenario alone and inside a large batch
give the same bits).

Over 500 lines: numba inlines every helper into the one parallel loop, so the kernel, its
helpers and the tolerances copied from the numpy path stay in one module.
"""

from __future__ import annotations

import math
import types

import numpy as np
from numba import njit, prange
from numba.core.dispatcher import Dispatcher

from analytic import surface

PI = math.pi
TWO_PI = 2.0 * math.pi
PSI_TOL = 1e-12  # arcs.PSI_TOL
VIOLATION_TIE = 1e-12  # choice.VIOLATION_TIE
NEAR_TIE = 1e-15  # choice.NEAR_TIE
PARALLEL_TOL = 1e-12  # array.PARALLEL_TOL
RELAXED_TIE = 1e-12  # reference.RELAXED_TIE
BLOCK = 512
"""Scenarios per parallel task (one workspace allocation per block)."""
MAX_LEVELS = 8
"""Requirements (the alignment included) that solve_aligned takes: its requirement inputs are
tuples of this fixed length, so that it is compiled once for every count up to it."""

@njit(cache=True, inline="always")
def wrap(x: float) -> float:
    """x wrapped to [-pi, pi) (arcs.wrap)."""
    w = x - TWO_PI * math.floor((x + PI) * (1.0 / TWO_PI))
    if w >= PI:
        return w - TWO_PI
    if w < -PI:
        return w + TWO_PI
    return w


@njit(cache=True, inline="always")
def small_atan2(y: float, x: float) -> float:
    """atan2(y, x) for y >= 0, as the quotient y / x where that is below 1e-8: atan2 is
    (y / x)(1 - (y / x)^2 / 3 ...), so there the quotient is exact to rounding, and a libm call
    is saved (the alignment error and the incidence at full power are almost always there)."""
    return y / x if y < 1e-8 * x else math.atan2(y, x)


@njit(cache=True, inline="always")
def _acos_clipped(x: float) -> float:
    """arccos(clip(x, -1, 1)); the clipped ends without a libm call (acos(-1) = pi exactly)."""
    if x <= -1.0:
        return PI
    if x >= 1.0:
        return 0.0
    return math.acos(x)


@njit(cache=True, inline="always")
def half_widths(m: float, r: float, lo: float, hi: float) -> tuple:
    """(a1, a2, ok): lo <= m + r cos(x) <= hi  <=>  ok, a2 <= |x| <= a1 (arcs.band_half_widths)."""
    if r > 0:
        x_lo, x_hi = (lo - m) / r, (hi - m) / r
    else:
        x_lo = -2.0 if lo <= m else 2.0
        x_hi = 2.0 if m <= hi else -2.0
    a1 = _acos_clipped(x_lo)
    a2 = a1 if x_hi == x_lo else _acos_clipped(x_hi)  # lo = hi: power with K = 0
    return a1, a2, (x_lo <= 1.0) and (x_hi >= -1.0) and (a2 <= a1)


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def band(a1: float, a2: float, ok: bool, psi0: float, st: np.ndarray, sp: np.ndarray,
         ost: np.ndarray, osp: np.ndarray) -> int:
    """The band a2 <= |psi - psi0| <= a1 (`half_widths`) as up to 4 raw intervals in st, sp
    (arcs.band); ost, osp: scratch of 2."""
    if not ok:
        return 0
    width = a1 - a2
    if a2 == 0.0:
        k, j = _cut(psi0 - a1, 2.0 * a1, st, sp, 0, ost, osp, 0)
    else:
        k, j = _cut(psi0 + a2, width, st, sp, 0, ost, osp, 0)
        k, j = _cut(psi0 - a1, width, st, sp, k, ost, osp, j)
    for i in range(j):
        st[k + i], sp[k + i] = ost[i], osp[i]
    return k + j


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def contains(st: np.ndarray, sp: np.ndarray, n: int, psi: float) -> bool:
    """Membership of psi with PSI_TOL slack (ArcSet.contains)."""
    x = wrap(psi)
    for i in range(n):
        if st[i] - PSI_TOL <= x <= sp[i] + PSI_TOL:
            return True
        if min(abs(wrap(x - st[i])), abs(wrap(x - sp[i]))) <= PSI_TOL:
            return True
    return False


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def violation_of(c: float, lo: float, hi: float) -> float:
    """max(0, lo - c, c - hi) (choice.violation)."""
    return max(0.0, max(lo - c, c - hi))


@njit(cache=True, inline="always")
def points(x: np.ndarray, n: int, ost: np.ndarray, osp: np.ndarray) -> int:
    """Zero-length arcs at x[:n] (wrapped; sorted in place), merged within PSI_TOL
    (ArcSet.points)."""
    for i in range(1, n):
        key, j = x[i], i - 1
        while j >= 0 and x[j] > key:
            x[j + 1] = x[j]
            j -= 1
        x[j + 1] = key
    k, lo, reach = 0, x[0], x[0]
    for i in range(1, n):
        if x[i] > reach + PSI_TOL:
            ost[k], osp[k] = lo, reach
            k += 1
            lo = x[i]
        reach = max(reach, x[i])
    ost[k], osp[k] = lo, reach
    return k + 1


@njit(cache=True, inline="always")
def least_violating(st: np.ndarray, sp: np.ndarray, n: int, m: float, r: float, psi0: float,
                    lo: float, hi: float, ost: np.ndarray, osp: np.ndarray, cand: np.ndarray,
                    v: np.ndarray) -> int:
    """Candidates least outside [lo, hi], within NEAR_TIE (choice.least_violating); cand, v:
    scratch of 2 n + 2."""
    k = 0
    for i in range(n):
        cand[k] = st[i]
        k += 1
    for i in range(n):
        cand[k] = sp[i]
        k += 1
    ends = k
    for e in (psi0, psi0 + PI):
        if contains(st, sp, n, e):
            cand[k] = e
            k += 1
    best = np.inf
    for i in range(k):
        # at the extrema psi0 and psi0 + pi the cosine is 1 and -1 exactly (libm's too)
        c = math.cos(cand[i] - psi0) if i < ends else (1.0 if cand[i] == psi0 else -1.0)
        v[i] = violation_of(m + r * c, lo, hi)
        best = min(best, v[i])
    slack = best + NEAR_TIE
    j = 0
    for i in range(k):
        if v[i] <= slack:
            cand[j] = wrap(cand[i])
            j += 1
    return points(cand, j, ost, osp)


@njit(cache=True, inline="always")
def refine(st: np.ndarray, sp: np.ndarray, n: int, m: float, r: float, psi0: float, lo: float,
           hi: float, widths: tuple, ost: np.ndarray, osp: np.ndarray, w0: np.ndarray,
           w1: np.ndarray, w2: np.ndarray, w3: np.ndarray) -> tuple:
    """One priority level: (count of the new set in ost, osp; conflict) (choice.refine);
    widths = half_widths(m, r, lo, hi); w0, w1: scratch of >= 2 n + 2, w2, w3: of 2."""
    if 2.0 * r <= VIOLATION_TIE:
        for i in range(n):
            ost[i], osp[i] = st[i], sp[i]
        return n, violation_of(m, lo, hi) > VIOLATION_TIE
    nb = band(widths[0], widths[1], widths[2], psi0, w0, w1, w2, w3)
    k = intersect(st, sp, n, w0, w1, nb, ost, osp)
    if k > 0:
        return k, False
    return least_violating(st, sp, n, m, r, psi0, lo, hi, ost, osp, w0, w1), True


CIRCLE, CONSTANT = 7, 8
"""reference.Case codes of the two cases whose band does not depend on psi0 (the largest)."""


@njit(cache=True)
def shape_case(r: float, widths: tuple) -> int:
    """Case code of the band alone, widths = half_widths(m, r, lo, hi) (reference._shape_case,
    values of reference.Case)."""
    a1, a2, ok = widths
    joined = a2 == 0 or a1 == PI
    if 2.0 * r <= VIOLATION_TIE:
        return CONSTANT
    if not ok:
        return 2
    if a2 == 0 and a1 == PI:
        return CIRCLE
    if a1 == a2:
        return 3 if joined else 4
    return 5 if joined else 6


@njit(cache=True, inline="always")
def _v(a: np.ndarray, s: int) -> tuple:
    """Row s of a (N, 3)."""
    return a[s, 0], a[s, 1], a[s, 2]


@njit(cache=True, inline="always")
def _matrix_row(a: np.ndarray, s: int, i: int) -> tuple:
    """Row i of the matrix a[s], a (N, 3, 3)."""
    return a[s, i, 0], a[s, i, 1], a[s, i, 2]


@njit(cache=True)
def _dot(x: tuple, y: tuple) -> float:
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


@njit(cache=True)
def _cross(x: tuple, y: tuple) -> tuple:
    return (x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0])


@njit(cache=True)
def _norm(x: tuple) -> float:
    return math.sqrt(_dot(x, x))


@njit(cache=True, inline="always")
def _m9(a: np.ndarray, s: int) -> tuple:
    """a[s] (N, 3, 3) as a row-major 9-tuple (matrices stay in registers in the kernel)."""
    return (a[s, 0, 0], a[s, 0, 1], a[s, 0, 2], a[s, 1, 0], a[s, 1, 1], a[s, 1, 2],
            a[s, 2, 0], a[s, 2, 1], a[s, 2, 2])


@njit(cache=True, inline="always")
def _store9(M: tuple, out: np.ndarray, s: int) -> None:
    """out[s] (N, 3, 3) = the row-major 9-tuple M."""
    for i in range(3):
        for j in range(3):
            out[s, i, j] = M[3 * i + j]


@njit(cache=True, inline="always")
def _mv(M: tuple, x: tuple) -> tuple:
    """M x, M a row-major 9-tuple."""
    return (M[0] * x[0] + M[1] * x[1] + M[2] * x[2],
            M[3] * x[0] + M[4] * x[1] + M[5] * x[2],
            M[6] * x[0] + M[7] * x[1] + M[8] * x[2])


@njit(cache=True, inline="always")
def _mtv(M: tuple, x: tuple) -> tuple:
    """M^T x, M a row-major 9-tuple."""
    return (M[0] * x[0] + M[3] * x[1] + M[6] * x[2],
            M[1] * x[0] + M[4] * x[1] + M[7] * x[2],
            M[2] * x[0] + M[5] * x[1] + M[8] * x[2])


@njit(cache=True, inline="always")
def _mm(A: tuple, B: tuple) -> tuple:
    """A B, row-major 9-tuples."""
    return (A[0] * B[0] + A[1] * B[3] + A[2] * B[6],
            A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
            A[0] * B[2] + A[1] * B[5] + A[2] * B[8],
            A[3] * B[0] + A[4] * B[3] + A[5] * B[6],
            A[3] * B[1] + A[4] * B[4] + A[5] * B[7],
            A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
            A[6] * B[0] + A[7] * B[3] + A[8] * B[6],
            A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
            A[6] * B[2] + A[7] * B[5] + A[8] * B[8])


@njit(cache=True)
def _unit_or_perpendicular(v: tuple, h: tuple) -> tuple:
    """v / |v| overflow-free (`unit3`), or for v = 0 a unit vector perpendicular to unit h
    (alignment.safe_unit with alignment.perpendicular as the fallback)."""
    x, y, z, nonzero = unit3(v[0], v[1], v[2])
    if not nonzero:
        return _perpendicular(h)
    return x, y, z


@njit(cache=True)
def _perpendicular(u: tuple) -> tuple:
    """A unit vector perpendicular to unit u (alignment.perpendicular)."""
    a = (abs(u[0]), abs(u[1]), abs(u[2]))
    k = 0 if a[0] <= a[1] and a[0] <= a[2] else (1 if a[1] <= a[2] else 2)
    w = _cross(u, (1.0 if k == 0 else 0.0, 1.0 if k == 1 else 0.0, 1.0 if k == 2 else 0.0))
    n = _norm(w)
    return w[0] / n, w[1] / n, w[2] / n


@njit(cache=True, inline="always")
def prv(e: tuple, c: float, s: float) -> tuple:
    """PRV(e, phi) (paper Eq. 10) from c = cos(phi), s = sin(phi), as a row-major 9-tuple
    (frames.prv_cos_sin_to_dcm)."""
    k = 1.0 - c
    x, y, z = e[0], e[1], e[2]
    kxy, kxz, kyz = k * x * y, k * x * z, k * y * z
    return (c + k * x * x, kxy + s * z, kxz - s * y,
            kxy - s * z, c + k * y * y, kyz + s * x,
            kxz + s * y, kyz - s * x, c + k * z * z)


@njit(cache=True, inline="always")
def align_frame(BN: tuple, h1: tuple, hR1: tuple, miss: float = 0.0) -> tuple:
    """DN of paper Eq. (7) for BN (row-major 9-tuples), by (cos, sin) of the angle from the dot
    and cross products and an exactly perpendicular axis; with `miss` (rad) the turn stops miss
    short of hR1 (alignment.align_frame)."""
    h1_N = _mtv(BN, h1)
    n_N = _cross(h1_N, hR1)
    sn, c = _norm(n_N), _dot(h1_N, hR1)
    f = 1.0 / math.sqrt(c * c + sn * sn)
    nh = _dot(n_N, h1_N)  # the axis: n_N made exactly perpendicular to h1_N, then normalised
    e = _unit_or_perpendicular((n_N[0] - nh * h1_N[0], n_N[1] - nh * h1_N[1],
                                n_N[2] - nh * h1_N[2]), h1_N)
    c, sn = c * f, sn * f
    if miss != 0.0:  # the angle t - miss
        cm, sm = math.cos(miss), math.sin(miss)
        c, sn = c * cm + sn * sm, sn * cm - c * sm
    return _mm(BN, prv(e, c, sn))


@njit(cache=True, inline="always")
def quaternion(R: tuple, q: np.ndarray, sigma: np.ndarray, s: int) -> None:
    """q[s]: scalar-first quaternion, q0 >= 0, of the DCM R (row-major 9-tuple) by Shepperd's
    method (frames.dcm_to_quat), and sigma[s] = q_vec / (1 + q0) its MRP (frames.quat_to_mrp)."""
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = R
    tr = c00 + c11 + c22
    d = (1 + tr, 1 + 2 * c00 - tr, 1 + 2 * c11 - tr, 1 + 2 * c22 - tr)
    u01, u02, u03 = c12 - c21, c20 - c02, c01 - c10
    u23, u13, u12 = c12 + c21, c20 + c02, c01 + c10
    i = 0
    for k in range(1, 4):
        if d[k] > d[i]:
            i = k
    if i == 0:
        w = (d[0], u01, u02, u03)
    elif i == 1:
        w = (u01, d[1], u12, u13)
    elif i == 2:
        w = (u02, u12, d[2], u23)
    else:
        w = (u03, u13, u23, d[3])
    f = (-1.0 if w[0] < 0 else 1.0) / math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
                                                 + w[3] * w[3])
    for k in range(4):
        q[s, k] = w[k] * f
    g = 1.0 / (1.0 + q[s, 0])
    for k in range(3):
        sigma[s, k] = q[s, k + 1] * g


@njit(cache=True, inline="always")
def array_reference(a: tuple, b: tuple, s_R: tuple, alpha_current: float, sigma: float,
                    has_sigma: bool, b_R: np.ndarray, s: int) -> tuple:
    """(alpha, epsilon, flag) of paper Eqs. (39, 40, 42, 43), b_R[s] filled
    (array.array_reference)."""
    sa = _dot(a, s_R)
    s_perp = (s_R[0] - sa * a[0], s_R[1] - sa * a[1], s_R[2] - sa * a[2])
    cos_gamma = _norm(s_perp)
    along = cos_gamma <= PARALLEL_TOL
    f = 1.0 if along else cos_gamma
    g = 1.0 / f
    bR = (s_perp[0] * g, s_perp[1] * g, s_perp[2] * g)
    b_R[s, 0], b_R[s, 1], b_R[s, 2] = bR
    alpha = math.atan2(_dot(a, _cross(b, bR)), _dot(b, bR))
    flag = 1 if along else 0
    eps = 0.0
    if has_sigma:
        ratio = math.cos(sigma) / f  # as array.py: acos is ill-conditioned near ratio 1
        eps = 0.0 if along else math.acos(min(max(ratio, -1.0), 1.0))
        if abs(wrap(alpha - eps - alpha_current)) < abs(wrap(alpha + eps - alpha_current)):
            eps = -eps
        if not along and ratio > 1.0 + 1e-12:
            flag = 2
    alpha = wrap(alpha_current) if along else wrap(alpha + eps)
    return alpha, eps, flag


@njit(cache=True, inline="always")
def finite(x: float) -> bool:
    """x is neither NaN nor infinite (inputs.as_float)."""
    return x - x == 0.0


@njit(cache=True, inline="always")
def unit3(x: float, y: float, z: float) -> tuple:
    """(ux, uy, uz, nonzero): (x, y, z) / |(x, y, z)|, overflow- and underflow-free, or zeros
    for the zero vector (inputs.unit_vectors)."""
    n2 = x * x + y * y + z * z
    if 1e-290 < n2 < 1e290:
        f = 1.0 / math.sqrt(n2)
        return x * f, y * f, z * f, True
    scale = max(abs(x), abs(y), abs(z))
    if scale == 0.0:
        return 0.0, 0.0, 0.0, False
    x, y, z = x / scale, y / scale, z / scale
    f = 1.0 / math.sqrt(x * x + y * y + z * z)
    return x * f, y * f, z * f, True


@njit(cache=True, inline="always")
def _row(a: np.ndarray, s: int) -> int:
    """The row of input a that holds scenario s: s, or 0 when a has one row for every scenario."""
    return s if a.shape[0] > 1 else 0


@njit(cache=True, inline="always")
def _unit_row(a: np.ndarray, s: int, out: np.ndarray, j: int) -> bool:
    """out[j] = the unit vector of the raw vector of scenario s in a (`_row`); False if not
    finite or zero."""
    r = _row(a, s)
    x, y, z = a[r, 0], a[r, 1], a[r, 2]
    if not (finite(x) and finite(y) and finite(z)):
        return False
    out[j, 0], out[j, 1], out[j, 2], nonzero = unit3(x, y, z)
    return nonzero


@njit(cache=True, inline="always")
def dcm_defect(C: np.ndarray, s: int) -> tuple:
    """(largest |C C^T - I| entry, determinant) of C[s] (inputs.dcm); (inf, 0) if not finite."""
    for i in range(3):
        for j in range(3):
            if not finite(C[s, i, j]):
                return np.inf, 0.0
    e = 0.0
    for i in range(3):
        for j in range(3):
            g = C[s, i, 0] * C[s, j, 0] + C[s, i, 1] * C[s, j, 1] + C[s, i, 2] * C[s, j, 2]
            e = max(e, abs(g - (1.0 if i == j else 0.0)))
    return e, _dot(_matrix_row(C, s, 0), _cross(_matrix_row(C, s, 1),
                                                _matrix_row(C, s, 2)))


ALIGN, POWER, KEEP_IN, KEEP_OUT = 0, 1, 2, 3
"""Requirement codes of solve_aligned's `kind` (reference.KIND_CODES)."""


@njit(cache=True, inline="always")
def bounds(kind: int, x: float) -> tuple:
    """(lo, hi, valid) of the cosine for requirement code `kind` with parameter x: K in [0, 1]
    (power), theta in [0, pi] rad (cones); the alignment has none (reference._bounds)."""
    if kind == ALIGN:
        return 1.0, 1.0, True
    if kind == POWER:
        return -x, x, finite(x) and 0.0 <= x <= 1.0
    valid = finite(x) and 0.0 <= x <= PI
    if kind == KEEP_IN:
        return math.cos(x), 2.0, valid
    return -2.0, math.cos(x), valid


ALIGNED, ALIGN_RELAXED = 0, 1
"""reference.Case codes of the alignment's level: exact, or relaxed by a power level first."""


@njit(cache=True, inline="always")
def tilt(R: tuple, a: tuple, s_N: tuple, K: float) -> tuple:
    """R turned by gamma - arcsin(K) about sign(a . s_R) a x s_R made exactly perpendicular to
    a, s_R = R s_N: the least tilt away from the aligned attitude that holds the power level
    |a . s_R| <= K first (reference._tilt; row-major 9-tuples, unit a and s_N)."""
    s_R = _mv(R, s_N)
    sa = _dot(a, s_R)
    c = _cross(a, s_R)
    sign = -1.0 if sa < 0.0 else 1.0
    ca = _dot(c, a)
    n = _unit_or_perpendicular((sign * (c[0] - ca * a[0]), sign * (c[1] - ca * a[1]),
                                sign * (c[2] - ca * a[2])), a)
    phi = max(small_atan2(abs(sa), _norm(c)) - math.asin(K), 0.0)
    return _mm(prv(n, math.cos(phi), -math.sin(phi)), R)


@njit(cache=True, inline="always")
def _transpose(M: tuple) -> tuple:
    return (M[0], M[3], M[6], M[1], M[4], M[7], M[2], M[5], M[8])


@njit(cache=True, inline="always")
def _trace_rt(R: tuple, BN: tuple) -> float:
    """trace(R BN^T), row-major 9-tuples."""
    return sum([R[i] * BN[i] for i in range(9)])


@njit(cache=True, inline="always")
def _nearest_psi(h: tuple, D: tuple, BN: tuple) -> float:
    """psi maximising trace(PRV(h, psi) D BN^T) (choice.nearest_psi)."""
    M = _mm(D, _transpose(BN))
    hMh = _dot(h, _mv(M, h))
    w = h[0] * (M[5] - M[7]) + h[1] * (M[6] - M[2]) + h[2] * (M[1] - M[3])
    return math.atan2(-w, M[0] + M[4] + M[8] - hMh)


@njit(cache=True, inline="always")
def _alignment_error(R: tuple, h1: tuple, hR1: tuple) -> float:
    h1_N = _mtv(R, h1)
    return small_atan2(_norm(_cross(h1_N, hR1)), _dot(h1_N, hR1))


@njit(cache=True, inline="always")
def circle_terms(u: tuple, v_D: tuple, h: tuple) -> tuple:
    """(m, p, q, r) of u . PRV(h, psi) v_D = m + p cos(psi) + q sin(psi), r = hypot(p, q)
    (coefficients.circle_coefficients)."""
    mm = _dot(u, h) * _dot(v_D, h)
    p = _dot(u, v_D) - mm
    qq = _dot(h, _cross(u, v_D))
    return mm, p, qq, math.sqrt(p * p + qq * qq)


@njit(cache=True)
def circle_set(e: tuple, P: tuple, u_B: np.ndarray, v_N: np.ndarray, lo: np.ndarray,
               hi: np.ndarray, skip: int, st: np.ndarray, sp: np.ndarray, nst: np.ndarray,
               nsp: np.ndarray, w0: np.ndarray, w1: np.ndarray, w2: np.ndarray,
               w3: np.ndarray) -> tuple:
    """(start, stop, count) of the set every level but `skip` leaves, refined in order on the
    circle PRV(e, psi) P (reference._levels); st to w3: solve_aligned's scratch (the set is in
    two of them)."""
    st[0], sp[0] = -PI, PI
    n = 1
    for j in range(lo.shape[0]):
        if j == skip:
            continue
        mm, p, qq, r = circle_terms(_v(u_B, j), _mv(P, _v(v_N, j)), e)
        widths = half_widths(mm, r, lo[j], hi[j])
        psi0 = 0.0 if shape_case(r, widths) >= CIRCLE else math.atan2(qq, p)
        n, _ = refine(st, sp, n, mm, r, psi0, lo[j], hi[j], widths, nst, nsp, w0, w1, w2, w3)
        st, nst, sp, nsp = nst, st, nsp, sp
    return st, sp, n


@njit(cache=True)
def _relaxed_key(R: tuple, BN: tuple, h1: tuple, hR1: tuple, u_B: np.ndarray, v_N: np.ndarray,
                 lo: np.ndarray, hi: np.ndarray, out: np.ndarray) -> None:
    """out = (each level's violation, the alignment's (level 1) error, -trace(R BN^T))."""
    L = lo.shape[0]
    for j in range(L):
        out[j] = _alignment_error(R, h1, hR1) if j == 1 else violation_of(
            _dot(_v(u_B, j), _mv(R, _v(v_N, j))), lo[j], hi[j])
    out[L] = -_trace_rt(R, BN)


@njit(cache=True)
def _better(k: np.ndarray, best: np.ndarray) -> bool:
    """k before best: the first level apart by more than RELAXED_TIE, else the slew."""
    for j in range(k.shape[0] - 1):
        if abs(k[j] - best[j]) > RELAXED_TIE:
            return k[j] < best[j]
    return k[-1] < best[-1]


@njit(cache=True, inline="always")
def candidate_applies(c: int, a_h1: bool, s_hR1: bool) -> bool:
    """Whether flat_relaxed compares candidate c: with exactly one pair parallel only the
    circle that is the set (reference._candidate_applies)."""
    return a_h1 == s_hR1 or (c == 0 and a_h1) or (c == 1 and s_hR1)


@njit(cache=True)
def flat_relaxed(BN: tuple, tilted: tuple, h1: tuple, hR1: tuple, u_B: np.ndarray,
                 v_N: np.ndarray, lo: np.ndarray, hi: np.ndarray, st: np.ndarray,
                 sp: np.ndarray, nst: np.ndarray, nsp: np.ndarray, w0: np.ndarray,
                 w1: np.ndarray, w2: np.ndarray, w3: np.ndarray) -> tuple:
    """The relaxed attitude when the power is constant on the circle (reference._flat_relaxed):
    every level refined on the circles about h1 and about the body's hR1 through the tilt and
    through BN turned until h1 is as far from hR1 as in the tilt; each circle's point nearest
    BN, and on the second two the smallest turn of BN that puts hR1 (about h1) or h1 (about
    hR1) at its nearest place left; with both pairs parallel the optimum over the surface
    (surface.on_surface); the best by level, then slew."""
    L = lo.shape[0]
    near = align_frame(BN, h1, hR1, _alignment_error(tilted, h1, hR1))
    k, k_best = np.empty(L + 1), np.empty(L + 1)
    _relaxed_key(tilted, BN, h1, hR1, u_B, v_N, lo, hi, k_best)
    best = tilted
    a_h1 = _norm(_cross(_v(u_B, 0), h1)) <= surface.PARALLEL
    s_hR1 = _norm(_cross(_v(v_N, 0), hR1)) <= surface.PARALLEL
    for c in range(6):
        if not candidate_applies(c, a_h1, s_hR1):
            continue
        P = tilted if c < 2 else near
        e = h1 if c % 2 == 0 else _mv(P, hR1)
        S_st, S_sp, n = circle_set(e, P, u_B, v_N, lo, hi, 1, st, sp, nst, nsp, w0, w1, w2, w3)
        if c < 4:
            psi = nearest(S_st, S_sp, n, _nearest_psi(e, P, BN))
        elif c == 4:  # hR1's body direction on its circle about h1, nearest BN's
            psi = nearest(S_st, S_sp, n, _peak(circle_terms(_mv(BN, hR1), _mv(P, hR1), e)))
        else:  # h1's inertial direction on its circle about hR1, nearest BN's
            psi = nearest(S_st, S_sp, n, _peak(circle_terms(h1, _mv(P, _mtv(BN, h1)), e)))
        R = _mm(prv(e, math.cos(psi), math.sin(psi)), P)
        if c == 4:
            R = align_frame(BN, _mv(R, hR1), hR1)
        elif c == 5:
            R = align_frame(BN, h1, _mtv(R, h1))
        _relaxed_key(R, BN, h1, hR1, u_B, v_N, lo, hi, k)
        if _better(k, k_best):
            best = R
            k_best[:] = k
    flat, Rs = surface.on_surface(np.array(BN).reshape(3, 3), np.array(tilted).reshape(3, 3),
                                  u_B, v_N, lo, hi, RELAXED_TIE)
    if flat:  # both pairs parallel: the optimum over the whole surface
        R = (Rs[0, 0], Rs[0, 1], Rs[0, 2], Rs[1, 0], Rs[1, 1], Rs[1, 2], Rs[2, 0], Rs[2, 1],
             Rs[2, 2])
        _relaxed_key(R, BN, h1, hR1, u_B, v_N, lo, hi, k)
        if _better(k, k_best):
            best = R
    return best


@njit(cache=True, inline="always")
def _peak(terms: tuple) -> float:
    """psi of the largest m + p cos(psi) + q sin(psi), terms = (m, p, q, r)."""
    return math.atan2(terms[2], terms[1])


@njit(parallel=True, cache=True)
def solve_aligned(BN, U, V, PAR, kind, ia, ip, has_array, b, alpha_c, sigma, has_sigma, cap, tol,
                  diagnostics, RN, DN, psi, q_RN, sigma_RN, cosine, violation, margin, case,
                  conflict, alignment_error, gamma, alpha, b_R_B, epsilon, array_flag, sp_start,
                  sp_stop, sp_valid, sp_count, bad):
    """The alignment-first (ia = 0) or power-first (ia = 1: power, align, ...) problem for a
    flat batch (N,) of raw inputs, validated here.

    N = len(RN) scenarios; every input has one row per scenario, or one row when it is the
    same for every scenario (`_row`): BN (N or 1, 3, 3). Requirement ia is the alignment; L =
    len(kind) requirements, at most MAX_LEVELS. U, V, PAR: tuples of MAX_LEVELS arrays, entry
    j < L the raw vectors u_B, v_N (any finite non-zero length; (N or 1, 3)) and the K or theta
    ((N or 1, 1)) of requirement j (entries from L on are not read). kind (L,) codes (ALIGN,
    ...); ip: index of the first power requirement (-1: none); b (N or 1, 3), alpha_c, sigma
    (N or 1,): raw array inputs (read only with has_array, has_sigma); tol: (largest
    |BN BN^T - I| entry, largest |a . b|) accepted. Fills the outputs (see
    reference.Reference); the i-th requirement other than the alignment (i = 0, 1, ...) goes
    to sp_*[i]: its first min(count, k) intervals (k = sp_start.shape[-1], the rest zero)
    and its count. An input that fails its check sets bad[block, field] (field 0 BN;
    1 + 3 j + (0, 1, 2) for u_B, v_N, K/theta of requirement j; 1 + 3 L + (0, 1, 2) for b_B,
    alpha_current, sigma) and leaves the scenario unsolved. Without diagnostics, DN and sp_*
    are not written, nor gamma without power, nor the array outputs without an array (they
    may then be empty)."""
    N, L = RN.shape[0], kind.shape[0]
    k_out = sp_start.shape[-1]
    for blk in prange((N + BLOCK - 1) // BLOCK):
        ws = np.empty(8 * cap + 8 + 8 * L + 3)  # one allocation: one scenario feels thirteen
        st, sp, nst, nsp = ws[:cap], ws[cap:2 * cap], ws[2 * cap:3 * cap], ws[3 * cap:4 * cap]
        w0, w1 = ws[4 * cap:6 * cap + 2], ws[6 * cap + 2:8 * cap + 4]
        w2, w3 = ws[8 * cap + 4:8 * cap + 6], ws[8 * cap + 6:8 * cap + 8]
        wl = 8 * cap + 8  # the level inputs
        u_B, v_N = ws[wl:wl + 3 * L].reshape((L, 3)), ws[wl + 3 * L:wl + 6 * L].reshape((L, 3))
        lo, hi = ws[wl + 6 * L:wl + 7 * L], ws[wl + 7 * L:wl + 8 * L]
        b_B = ws[wl + 8 * L:].reshape((1, 3))
        for s in range(blk * BLOCK, min(N, (blk + 1) * BLOCK)):
            err, det = dcm_defect(BN, _row(BN, s))
            good = err <= tol[0] and det >= 0.0
            if not good:
                bad[blk, 0] = 1
            for j in range(L):
                ok_u, ok_v = _unit_row(U[j], s, u_B, j), _unit_row(V[j], s, v_N, j)
                lo[j], hi[j], ok_p = bounds(kind[j], PAR[j][_row(PAR[j], s), 0])
                for f, ok in enumerate((ok_u, ok_v, ok_p)):
                    if not ok:
                        bad[blk, 1 + 3 * j + f] = 1
                good = good and ok_u and ok_v and ok_p
            if has_array:
                ok_b = _unit_row(b, s, b_B, 0)
                if ok_b and ip >= 0 and good:
                    a = _v(u_B, ip)
                    ab = _dot(a, _v(b_B, 0))
                    ok_b = abs(ab) <= tol[1]
                    b_B[0, 0], b_B[0, 1], b_B[0, 2], _ = unit3(
                        b_B[0, 0] - ab * a[0], b_B[0, 1] - ab * a[1], b_B[0, 2] - ab * a[2])
                alpha_s, sigma_s = alpha_c[_row(alpha_c, s)], sigma[_row(sigma, s)]
                ok_a = finite(alpha_s)
                ok_s = not has_sigma or (finite(sigma_s) and 0.0 <= sigma_s <= 0.5 * PI)
                for f, ok in enumerate((ok_b, ok_a, ok_s)):
                    if not ok:
                        bad[blk, 1 + 3 * L + f] = 1
                good = good and ok_b and ok_a and ok_s
            if not good:
                continue
            h1 = _v(u_B, ia)
            hR1 = _v(v_N, ia)
            D = align_frame(_m9(BN, _row(BN, s)), h1, hR1)
            if diagnostics:
                _store9(D, DN, s)
            st[0], sp[0] = -PI, PI
            n = 1
            for j in range(L):
                if j == ia:
                    continue
                mm, p, qq, r = circle_terms(_v(u_B, j), _mv(D, _v(v_N, j)), h1)
                widths = half_widths(mm, r, lo[j], hi[j])
                case[s, j] = shape_case(r, widths)
                # the phase psi0 matters to neither the whole circle nor a constant level
                psi0 = 0.0 if case[s, j] >= CIRCLE else math.atan2(qq, p)
                n, conflict[s, j] = refine(st, sp, n, mm, r, psi0, lo[j], hi[j], widths, nst,
                                           nsp, w0, w1, w2, w3)
                st, nst, sp, nsp = nst, st, nsp, sp
                if diagnostics:
                    at = j - 1 if j > ia else j  # the level's place among the solution spaces
                    for i in range(k_out):
                        inside = i < n
                        sp_start[at, s, i] = st[i] if inside else 0.0
                        sp_stop[at, s, i] = sp[i] if inside else 0.0
                        sp_valid[at, s, i] = inside
                    sp_count[at, s] = n
            case[s, ia], conflict[s, ia] = ALIGNED, False
            psi[s] = nearest(st, sp, n, 0.0)  # psi = 0: the aligned attitude nearest BN
            R = D if psi[s] == 0.0 else _mm(prv(h1, math.cos(psi[s]), math.sin(psi[s])), D)
            if ia == 1 and conflict[s, 0]:  # power first, and its band misses the circle
                Rt = tilt(R, _v(u_B, 0), _v(v_N, 0), hi[0])
                if case[s, 0] == CONSTANT:
                    Rt = flat_relaxed(_m9(BN, _row(BN, s)), Rt, h1, hR1, u_B, v_N, lo, hi, st,
                                      sp, nst, nsp, w0, w1, w2, w3)
                R = Rt
                case[s, 1] = ALIGN_RELAXED
            _store9(R, RN, s)
            for j in range(L):
                c = _dot(_v(u_B, j), _mv(R, _v(v_N, j)))
                cosine[s, j] = c
                violation[s, j] = violation_of(c, lo[j], hi[j])
                margin[s, j] = min(c - lo[j], hi[j] - c)
            h1_N = _mtv(R, h1)
            sn, c = _norm(_cross(h1_N, hR1)), _dot(h1_N, hR1)
            alignment_error[s] = small_atan2(sn, c)
            quaternion(R, q_RN, sigma_RN, s)
            if ip >= 0:
                a = _v(u_B, ip)
                s_R = _mv(R, _v(v_N, ip))
                gamma[s] = small_atan2(abs(_dot(a, s_R)), _norm(_cross(a, s_R)))
                if has_array:
                    alpha[s], epsilon[s], array_flag[s] = array_reference(
                        a, _v(b_B, 0), s_R, alpha_s, sigma_s, has_sigma, b_R_B, s)


OUTPUTS = ("RN", "DN", "psi", "q_RN", "sigma_RN", "cosine", "violation", "margin", "case",
           "conflict", "alignment_error", "gamma", "alpha", "b_R_B", "epsilon", "array_flag",
           "sp_start", "sp_stop", "sp_valid", "sp_count", "bad")
"""The arrays that solve_aligned fills, by name, in the order of its last parameters (the
first sixteen are reference.Reference fields)."""


def _takes_arrays(f: types.FunctionType) -> bool:
    """Whether a helper has an array parameter (its annotations are strings here)."""
    return any(a == "np.ndarray" for a in f.__annotations__.values())


def _copy(f: types.FunctionType, name: str, namespace: dict) -> types.FunctionType:
    """The function f with the globals `namespace`, named `name` (numba names its cache files
    after the function and keys them by bytecode, not by the options it compiles with, so one
    name for two compiles would let each load the other's code)."""
    g = types.FunctionType(f.__code__, namespace, name, f.__defaults__, f.__closure__)
    g.__qualname__, g.__doc__ = name, f.__doc__
    return g


def _one_thread_namespace() -> dict:
    """The module's globals with every helper compiled again from its source under the name
    `<helper>_serial`: those taking arrays (a call would pass and reference-count each) still
    inlined at the IR level, the scalar and tuple ones as calls, which LLVM inlines where it
    chooses. The one-thread `solve_aligned` compiled there is what a first run waits for: 40 %
    less compile for 18 % more kernel time (docs/performance.md, Start-up); the threaded
    kernel keeps every helper inlined."""
    namespace: dict = {}
    for key, value in globals().items():
        if isinstance(value, Dispatcher) and not value.targetoptions.get("parallel"):
            f = value.py_func
            inline = value.targetoptions.get("inline") == "always" and _takes_arrays(f)
            value = njit(cache=True, inline="always" if inline else "never")(
                _copy(f, f"{f.__name__}_serial", namespace))
        namespace[key] = value
    return namespace


def _serial(kernel: object, name: str, namespace: dict | None = None) -> object:
    """The Python source of `kernel` compiled again without threads (prange runs as range), under
    its own name, with the globals `namespace` (None: the module's)."""
    f = kernel.py_func
    g = _copy(f, name, f.__globals__ if namespace is None else namespace)
    g.__doc__ = f"{kernel.__name__} in one thread (same source)."
    return njit(cache=True)(g)


solve_aligned_serial = _serial(solve_aligned, "solve_aligned_serial", _one_thread_namespace())
"""solve_aligned in the calling thread, its helpers from `_one_thread_namespace`: the same
results bit for bit, without waking the thread pool, for batches below PARALLEL_MIN."""

PARALLEL_MIN = 1 << 17
"""Scenarios from which a batch runs on numba's threads (solve_aligned); smaller ones run in
the calling thread (solve_aligned_serial). numba compiles each on its first call (then loads
it from the cache), and the parallel compile costs more CPU than anything else in a first run
(docs/performance.md), so a run that never solves this many at once (`xcheck run`: chunks of
8, figures of 181 x 181) never pays it; below it two threads would save under 40 ms a call."""

ONE_CODES = 7
"""solve_one's `codes` before the requirement kinds: L, ia, ip, has_array, has_sigma,
diagnostics, k (intervals kept per solution space)."""
ONE_FLOATS = ("RN", "DN", "q_RN", "sigma_RN", "b_R_B", "psi", "alignment_error", "gamma",
              "alpha", "epsilon", "cosine", "violation", "margin", "sp_start", "sp_stop")
"""solve_one's float64 outputs, in their order in its buffer `f` (`one_layout`)."""


@njit(cache=True)
def one_layout(L: int, k: int) -> np.ndarray:
    """Offsets in solve_one's `f` of the ONE_FLOATS of one scenario of L requirements and
    solution spaces of k intervals (9, 9, 4, 3, 3, five 1, three L, two (L - 1) k values),
    then its length."""
    sizes = np.array([9, 9, 4, 3, 3, 1, 1, 1, 1, 1, L, L, L, (L - 1) * k, (L - 1) * k])
    at = np.zeros(sizes.size + 1, np.int64)
    for i in range(sizes.size):
        at[i + 1] = at[i] + sizes[i]
    return at


@njit(cache=True)
def _level_rows(x: np.ndarray, at: np.ndarray, shift: int, width: int) -> tuple:
    """The MAX_LEVELS (1, width) views x[a:a + width], a = at[j] + shift (solve_aligned's U, V
    or PAR)."""
    a0, a1, a2, a3 = at[0] + shift, at[1] + shift, at[2] + shift, at[3] + shift
    a4, a5, a6, a7 = at[4] + shift, at[5] + shift, at[6] + shift, at[7] + shift
    return (x[a0:a0 + width].reshape((1, width)), x[a1:a1 + width].reshape((1, width)),
            x[a2:a2 + width].reshape((1, width)), x[a3:a3 + width].reshape((1, width)),
            x[a4:a4 + width].reshape((1, width)), x[a5:a5 + width].reshape((1, width)),
            x[a6:a6 + width].reshape((1, width)), x[a7:a7 + width].reshape((1, width)))


@njit(cache=True)
def solve_one(x, codes, f, i8, b, n):
    """solve_aligned_serial on one scenario, its inputs and outputs packed in six arrays.

    x (float64): BN (9, row-major), then per requirement j < L its u_B, v_N (3 each) and K or
    theta (1), then b_B (3), alpha_current, sigma, tol (2) and the hold tolerance
    (reference.HOLD_TOL). codes (int64): the ONE_CODES integers, the L kind codes, then the
    offsets `one_layout(L, k)`. Outputs: f (float64) the ONE_FLOATS at those offsets; i8
    (int8): case (L), array_flag (1); b (bool): conflict (L), holds (L: violation <= the hold
    tolerance), sp_valid ((L - 1) k); n (int64): sp_count (L - 1). Each as solve_aligned
    writes it for a batch of one (DN, gamma, the array outputs and the spaces only when it
    writes them). Returns the first input field it rejects (solve_aligned's flag column), -1
    for none.

    Six arrays instead of solve_aligned's 36 parameters (tuples of MAX_LEVELS arrays, 21
    outputs) save numba's conversion of each array at the call: most of a lone scenario's
    kernel time (bench_analytic.py --one)."""
    L, ia, ip, k = codes[0], codes[1], codes[2], codes[6]
    has_array, has_sigma, diagnostics = codes[3] != 0, codes[4] != 0, codes[5] != 0
    kind = codes[ONE_CODES:ONE_CODES + L]
    o = codes[ONE_CODES + L:]
    at = np.zeros(MAX_LEVELS, np.int64)  # entries from L on are never read: row 0 serves
    for j in range(L):
        at[j] = 9 + 7 * j
    tail = 9 + 7 * L
    bad = np.zeros((1, 4 + 3 * L), np.int8)
    solve_aligned_serial(
        x[0:9].reshape((1, 3, 3)), _level_rows(x, at, 0, 3), _level_rows(x, at, 3, 3),
        _level_rows(x, at, 6, 1), kind, ia, ip, has_array, x[tail:tail + 3].reshape((1, 3)),
        x[tail + 3:tail + 4], x[tail + 4:tail + 5], has_sigma, 8 + 6 * L, x[tail + 5:tail + 7],
        diagnostics, f[o[0]:o[1]].reshape((1, 3, 3)), f[o[1]:o[2]].reshape((1, 3, 3)),
        f[o[5]:o[6]], f[o[2]:o[3]].reshape((1, 4)), f[o[3]:o[4]].reshape((1, 3)),
        f[o[10]:o[11]].reshape((1, L)), f[o[11]:o[12]].reshape((1, L)),
        f[o[12]:o[13]].reshape((1, L)), i8[0:L].reshape((1, L)), b[0:L].reshape((1, L)),
        f[o[6]:o[7]], f[o[7]:o[8]], f[o[8]:o[9]], f[o[4]:o[5]].reshape((1, 3)), f[o[9]:o[10]],
        i8[L:L + 1], f[o[13]:o[14]].reshape((L - 1, 1, k)), f[o[14]:o[15]].reshape((L - 1, 1, k)),
        b[2 * L:2 * L + (L - 1) * k].reshape((L - 1, 1, k)), n[0:L - 1].reshape((L - 1, 1)), bad)
    for field in range(bad.shape[1]):
        if bad[0, field]:
            return field
    hold = x[tail + 7]
    for j in range(L):
        b[L + j] = f[o[11] + j] <= hold
    return -1


@njit(parallel=True, cache=True)
def sinusoid(A, B, C, m, r, psi0):
    """m = (A + C)/2, r = hypot(A - C, B)/2, psi0 = atan2(B, C - A) over a flat batch (N,)
    into m, r, psi0 (coefficients.sinusoid)."""
    for s in prange(A.shape[0]):
        m[s] = 0.5 * (A[s] + C[s])
        r[s] = 0.5 * math.hypot(A[s] - C[s], B[s])
        psi0[s] = math.atan2(B[s], C[s] - A[s])


@njit(parallel=True, cache=True)
def solution_space(m, r, psi0, lo, hi, start, stop, count):
    """{lo <= m + r cos(psi - psi0) <= hi} on the whole circle, else its least-violating points,
    for a flat batch (N,) into start, stop (N, 4) and count (choice.solution_space)."""
    N = m.shape[0]
    for blk in prange((N + BLOCK - 1) // BLOCK):
        st, sp = np.empty(1), np.empty(1)
        w0, w1, w2, w3 = np.empty(4), np.empty(4), np.empty(2), np.empty(2)
        st[0], sp[0] = -PI, PI
        for s in range(blk * BLOCK, min(N, (blk + 1) * BLOCK)):
            widths = half_widths(m[s], r[s], lo[s], hi[s])
            count[s], _ = refine(st, sp, 1, m[s], r[s], psi0[s], lo[s], hi[s], widths, start[s],
                                 stop[s], w0, w1, w2, w3)


@njit(parallel=True, cache=True)
def dcm_defects(C):
    """(largest |C C^T - I| entry, smallest determinant) over a flat batch (N, 3, 3)."""
    N = C.shape[0]
    err = np.zeros(N)
    det = np.zeros(N)
    for s in prange(N):
        err[s], det[s] = dcm_defect(C, s)
    return err.max(), det.min()


@njit(cache=True, inline="always")
def distance(st: np.ndarray, sp: np.ndarray, n: int, psi: float) -> float:
    """Circular distance from psi to the set; inf if empty (ArcSet.distance)."""
    x = wrap(psi)
    d = np.inf
    for i in range(n):
        if st[i] - PSI_TOL <= x <= sp[i] + PSI_TOL:
            return 0.0
        d = min(d, abs(wrap(x - st[i])), abs(wrap(x - sp[i])))
    return d


@njit(parallel=True, cache=True)
def closest_to(p_start, p_stop, p_valid, t_start, t_stop, t_valid, out):
    """Paper Eq. (38) for a flat batch: the psi of Psi nearest to Theta; the first candidate
    among Psi's interval ends, then Psi's points nearest Theta's ends (choice.closest_to)."""
    N, kp, kt = p_start.shape[0], p_start.shape[1], t_start.shape[1]
    for blk in prange((N + BLOCK - 1) // BLOCK):
        ps, pe = np.empty(kp), np.empty(kp)
        ts, te = np.empty(kt), np.empty(kt)
        for s in range(blk * BLOCK, min(N, (blk + 1) * BLOCK)):
            n_p, n_t = 0, 0
            for i in range(kp):
                if p_valid[s, i]:
                    ps[n_p], pe[n_p] = p_start[s, i], p_stop[s, i]
                    n_p += 1
            for i in range(kt):
                if t_valid[s, i]:
                    ts[n_t], te[n_t] = t_start[s, i], t_stop[s, i]
                    n_t += 1
            best_d, best = np.inf, p_start[s, 0]
            for k in range(2 * n_p + 2 * n_t):
                if k < n_p:
                    c = ps[k]
                elif k < 2 * n_p:
                    c = pe[k - n_p]
                elif k < 2 * n_p + n_t:
                    c = nearest(ps, pe, n_p, ts[k - 2 * n_p])
                else:
                    c = nearest(ps, pe, n_p, te[k - 2 * n_p - n_t])
                d = distance(ts, te, n_t, c)
                if d < best_d:
                    best_d, best = d, c
            out[s] = best


@njit(parallel=True, cache=True)
def intersection(a_start, a_stop, a_valid, b_start, b_stop, b_valid, start, stop, count):
    """Scenario-wise set intersection for a flat batch (ArcSet.intersection): the pairwise
    overlaps, in (i, j) order, into start, stop (N, ka kb) and count."""
    N, ka, kb = a_start.shape[0], a_start.shape[1], b_start.shape[1]
    for s in prange(N):
        k = 0
        for i in range(ka):
            if not a_valid[s, i]:
                continue
            for j in range(kb):
                if not b_valid[s, j]:
                    continue
                lo = max(a_start[s, i], b_start[s, j])
                hi = min(a_stop[s, i], b_stop[s, j])
                if lo <= hi + PSI_TOL:
                    start[s, k], stop[s, k] = lo, max(hi, lo)
                    k += 1
        count[s] = k


@njit(parallel=True, cache=True)
def compact(start, stop, count, out_start, out_stop, out_valid):
    """The first count[s] intervals of row s of start, stop (N, >= k) into out_* (N, k), the
    rest zero and not valid (arcs.from_counts)."""
    k = out_start.shape[1]
    for s in prange(start.shape[0]):
        for i in range(k):
            inside = i < count[s]
            out_start[s, i] = start[s, i] if inside else 0.0
            out_stop[s, i] = stop[s, i] if inside else 0.0
            out_valid[s, i] = inside


@njit(parallel=True, cache=True)
def unit_rows(a, out):
    """out = a / |a| row by row (N, 3), overflow- and underflow-free (inputs.unit_vectors);
    returns how many rows are zero (left zero in out)."""
    zero = 0
    for s in prange(a.shape[0]):
        out[s, 0], out[s, 1], out[s, 2], nonzero = unit3(a[s, 0], a[s, 1], a[s, 2])
        if not nonzero:
            zero += 1
    return zero


class Threaded:
    """A kernel over a flat batch, compiled from one source twice, each when first called: on
    numba's threads (`parallel`) for batches of PARALLEL_MIN rows or more (the first
    argument's length), in the calling thread (`serial`, as `_serial`) below. Called as the
    kernel is; the parallel compile of solution_space alone costs about 12 s of CPU."""

    def __init__(self, kernel: object) -> None:
        self.parallel = kernel
        self.serial = _serial(kernel, f"{kernel.__name__}_serial")
        self.__doc__ = kernel.__doc__

    def __call__(self, *args: object) -> object:
        """The kernel on args, on threads from PARALLEL_MIN rows."""
        return (self.serial if len(args[0]) < PARALLEL_MIN else self.parallel)(*args)


sinusoid, solution_space, dcm_defects, closest_to, intersection, compact, unit_rows = (
    Threaded(k) for k in (sinusoid, solution_space, dcm_defects, closest_to, intersection,
                          compact, unit_rows))
