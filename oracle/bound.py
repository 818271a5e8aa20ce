"""The convex bound: each level relaxed over conv(SO(3)).

conv(SO(3)) is exactly { L(Z) : Z 4x4 PSD, trace Z = 1 }, L the linear map taking the
quaternion outer product q q^T to C(q), and every requirement cosine is linear in the DCM, so
q^T M q becomes trace(M Z). A level's relaxation is

    minimise s - trace(T Z)  s.t.  Z PSD, trace Z = 1, s >= 0,
                                   trace(Mc Z) + s >= lo_c, trace(Mc Z) - s <= hi_c,
                                   lb_j <= trace(M_j Z) <= ub_j

whose optimum is a lower bound on the level's NLP optimum over the same held rows. With an
exactly held alignment Z is restricted exactly to the aligned quaternions: Z = V W V^T with V
the 4x2 basis of the eigenvalue-1 eigenspace of the alignment form (q^T M q = 1 on a unit q
exactly when q is in that plane), which keeps the relaxation strictly feasible; W (2x2) ranges
over a disk whose boundary is the circle of aligned attitudes. Where the disk is loose (held
arcs that are not connected), trigonometric moment relaxations of growing degree follow
(`relax_plane`). The reported bound is Clarabel's dual objective, valid by weak duality even
when the primal stops short. Problems are compiled once per structure with cvxpy Parameters
(module cache, rebuilt on first use per process). SCS is the fallback.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from cvxpy import settings as cvxpy_settings

from oracle.nlp import Row

BOUND_CLIP = 2.0
"""|trace(M Z)| <= 1 for every cosine form, so +-2 stands for an infinite bound."""
RANK_TOL = 1e-6
"""Relative eigenvalue below which Z counts as rank one."""
CLARABEL = {"tol_gap_abs": 1e-11, "tol_gap_rel": 1e-11, "tol_feas": 1e-11, "max_iter": 200}
"""Tight enough to resolve gaps of 1e-8."""
MOMENT_DEGREES = (2, 3)
"""Degrees of the plane's moment relaxations, tried in turn while a level is uncertified
(higher is tighter; Clarabel stalls near 1e-8 on their rank-deficient optima)."""
SCS = {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 20000}

_PROBLEMS: dict[tuple[int, int], tuple[cp.Problem, dict]] = {}


@dataclass(frozen=True)
class BoundResult:
    """A relaxation: its optimal value (None if no solver succeeded), solver and status,
    rank of Z, when Z is rank one the recovered unit quaternion q (else None), and spread:
    Z's second eigenvalue relative to its first (on a plane 1 - |y_1|), 0 for an exact rank
    one; two minimisers theta rad apart mixed evenly give about theta^2 / 16."""

    value: float | None
    status: str
    solver: str
    rank: int
    q: np.ndarray | None
    spread: float = 1.0


def _problem(r: int, n_rows: int) -> tuple[cp.Problem, dict]:
    """The PSD relaxation on an r-dimensional subspace with n_rows held rows. Its data are three
    Parameters (cvxpy's per-solve cost grows with their number, not their size): "forms"
    (n_rows + 2, r r), the projected forms T, Mc and M_j as rows over vec(W), and "lo", "hi"
    (n_rows + 1,), the bounds of the current requirement, then of each held row."""
    key = (r, n_rows)
    if key not in _PROBLEMS:
        W = cp.Variable((r, r), PSD=True)
        s = cp.Variable(nonneg=True)
        par = {"forms": cp.Parameter((n_rows + 2, r * r)), "lo": cp.Parameter(n_rows + 1),
               "hi": cp.Parameter(n_rows + 1), "W": W}
        value = par["forms"] @ cp.vec(W, order="C")
        cons = [cp.trace(W) == 1, value[1] + s >= par["lo"][0], value[1] - s <= par["hi"][0]]
        if n_rows:
            cons += [value[2:] >= par["lo"][1:], value[2:] <= par["hi"][1:]]
        prob = cp.Problem(cp.Minimize(s - value[0]), cons)
        _PROBLEMS[key] = (prob, par)
    return _PROBLEMS[key]


def _plane_coefficients(P: np.ndarray) -> tuple[float, float, float]:
    """(a0, a1, a2) with x^T P x = a0 + a1 cos(theta) + a2 sin(theta), x = (cos, sin)(theta/2)."""
    return 0.5 * (P[0, 0] + P[1, 1]), 0.5 * (P[0, 0] - P[1, 1]), 0.5 * (P[0, 1] + P[1, 0])


def _moment_rows(d: int, i: int, m: int) -> np.ndarray:
    """(2, 2d+1): real and imaginary parts of E[f_i z^m] as rows over y = (1, Re y_1..d,
    Im y_1..d), for f_0 = 1, f_1 = cos(theta), f_2 = sin(theta)."""

    def ym(k: int) -> np.ndarray:
        out = np.zeros((2, 2 * d + 1))
        if k == 0:
            out[0, 0] = 1.0
        else:
            out[0, abs(k)] = 1.0
            out[1, d + abs(k)] = np.sign(k)
        return out

    if i == 0:
        return ym(m)
    lo, hi = ym(m - 1), ym(m + 1)
    if i == 1:  # cos(theta) z^m = (z^(m+1) + z^(m-1)) / 2
        return 0.5 * (lo + hi)
    return 0.5 * np.stack([hi[1] - lo[1], lo[0] - hi[0]])  # sin(theta) z^m


def _localising_map(d: int, n: int, i: int) -> np.ndarray:
    """G with vec of the real embedding of E[f_i u u^H] (u = (1, z, .., z^(n-1))) = G y."""
    G = np.zeros((2 * n, 2 * n, 2 * d + 1))
    for j in range(n):
        for k in range(n):
            re, im = _moment_rows(d, i, j - k)
            G[j, k] = G[n + j, n + k] = re
            G[n + j, k], G[j, n + k] = im, -im
    return G.reshape(4 * n * n, 2 * d + 1)


def _row_kind(row: Row) -> str:
    if row.lb == row.ub:
        return "eq"
    return ("lo" if np.isfinite(row.lb) else "") + ("hi" if np.isfinite(row.ub) else "")


def _moment_problem(d: int, kinds: tuple[str, ...]) -> tuple[cp.Problem, dict]:
    """The moment relaxation for held rows of the given kinds ("eq", "lo", "hi", "lohi", "");
    an equality row's localising matrix is zero, one-sided rows get one localising matrix.
    Parameters as in `_problem`, with each form given by its plane coefficients: "coeffs"
    (n_rows + 2, 3) and "lo", "hi" (n_rows + 1,)."""
    key = (-d, *kinds)
    if key in _PROBLEMS:
        return _PROBLEMS[key]
    moments = cp.Variable(2 * d)
    y = cp.hstack([np.ones(1), moments])

    def localising(n: int, b: tuple) -> cp.Expression:
        H = sum(bi * cp.reshape(_localising_map(d, n, i) @ y, (2 * n, 2 * n), order="C")
                for i, bi in enumerate(b))
        return 0.5 * (H + H.T)

    n_rows = len(kinds)
    par = {"coeffs": cp.Parameter((n_rows + 2, 3)), "lo": cp.Parameter(n_rows + 1),
           "hi": cp.Parameter(n_rows + 1), "y1": moments}
    a, lo, hi = par["coeffs"], par["lo"], par["hi"]
    s = cp.Variable(nonneg=True)

    def mean(i: int) -> cp.Expression:  # E[form i]: i = 0 T, 1 the current requirement, 2.. rows
        return a[i, 0] + a[i, 1] * moments[0] + a[i, 2] * moments[d]

    cur = mean(1)
    cons = [localising(d + 1, (1.0,)) >> 0, cur + s >= lo[0], cur - s <= hi[0]]
    for j, kind in enumerate(kinds, start=1):
        a0, a1, a2 = a[j + 1, 0], a[j + 1, 1], a[j + 1, 2]
        if kind == "eq":
            cons.append(localising(d, (a0 - lo[j], a1, a2)) == 0)
        if "lo" in kind:
            cons.append(localising(d, (a0 - lo[j], a1, a2)) >> 0)
        if "hi" in kind:
            cons.append(localising(d, (hi[j] - a0, -a1, -a2)) >> 0)
    prob = cp.Problem(cp.Minimize(s - mean(0)), cons)
    _PROBLEMS[key] = (prob, par)
    return prob, par


def _solve(prob: cp.Problem) -> tuple[str, str, float | None]:
    """Solve; return (status, solver, lower bound). Clarabel's bound is its dual objective
    (weak duality: a lower bound whenever the dual is feasible, even if the primal stopped
    short), via cvxpy's get_problem_data / solve_via_data / unpack_results path; SCS, the
    fallback, gives its primal value."""
    status, solver, value = "not solved", "none", None
    for solver, opts in (("CLARABEL", CLARABEL), ("SCS", SCS)):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the status says it
                if solver == "CLARABEL":
                    data, chain, inverse = prob.get_problem_data(solver)
                    raw = chain.solve_via_data(prob, data, solver_opts=dict(opts))
                    if getattr(inverse[-1], "solver_options", {}) is None:
                        inverse[-1].solver_options = {}  # read by the Clarabel inversion
                    prob.unpack_results(raw, chain, inverse)
                    offset = inverse[-1][cvxpy_settings.OFFSET]
                    value = float(raw.obj_val_dual) + float(offset)
                else:
                    prob.solve(solver=solver, **opts)
                    value = prob.value
            status = str(prob.status)
        except (KeyboardInterrupt, SystemExit):
            raise
        except BaseException as exc:  # Clarabel's Rust panics (pyo3's PanicException,
            # e.g. "Eigval error" on a degenerate cone) are BaseExceptions
            status = f"error: {type(exc).__name__}: {exc}"
            continue
        if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and value is not None:
            return status, solver, float(min(value, prob.value))
    return status, solver, None


def relax_level(
    V: np.ndarray,
    rows: list[Row],
    current: Row | None = None,
    T: np.ndarray | None = None,
    moments: int = 0,
) -> BoundResult:
    """Solve the relaxation of one level on the subspace spanned by the columns of V (4 x r).

    Same meaning of current, T and rows as `oracle.nlp.solve_level`. moments: on a plane
    (r = 2), a degree d > 0 uses the tighter trigonometric moment relaxation (`relax_plane`),
    whose conic solves are less accurate, so it serves as a later attempt. Never raises for a
    failed conic solve: value None and the status say so.
    """
    r = V.shape[1]
    if moments and r == 2:
        return relax_plane(V, rows, current, T, moments)
    prob, par = _problem(r, len(rows))

    def proj(M: np.ndarray) -> np.ndarray:
        P = V.T @ M @ V
        return 0.5 * (P + P.T)

    par["forms"].value = np.stack([proj(M).ravel() for M in _forms(rows, current, T)])
    _set_bounds(par, rows, current)
    status, solver, value = _solve(prob)
    if value is None:
        return BoundResult(None, status, solver, 0, None)
    Z = V @ par["W"].value @ V.T
    lam, vec = np.linalg.eigh(0.5 * (Z + Z.T))
    rank = int(np.sum(lam > RANK_TOL * max(lam[-1], 1e-300)))
    q = vec[:, -1] / np.linalg.norm(vec[:, -1]) if rank == 1 else None
    spread = float(max(lam[-2], 0.0) / max(lam[-1], 1e-300)) if len(lam) > 1 else 0.0
    return BoundResult(value, status, solver, rank, q, spread)


def _forms(rows: list[Row], current: Row | None, T: np.ndarray | None) -> list[np.ndarray]:
    """The 4x4 forms of a level in the Parameters' row order: T, the current requirement's
    (zero where there is none), then each held row's."""
    zero = np.zeros((4, 4))
    return ([T if T is not None else zero, current.M if current is not None else zero]
            + [row.M for row in rows])


def _set_bounds(par: dict, rows: list[Row], current: Row | None) -> None:
    """par["lo"], par["hi"]: the current requirement's bounds (+-BOUND_CLIP without one), then
    each held row's."""
    bounds = [(current.lb, current.ub) if current is not None else (-np.inf, np.inf)]
    lo, hi = np.clip(bounds + [(row.lb, row.ub) for row in rows], -BOUND_CLIP, BOUND_CLIP).T
    par["lo"].value, par["hi"].value = lo, hi


def relax_plane(
    V: np.ndarray,
    rows: list[Row],
    current: Row | None = None,
    T: np.ndarray | None = None,
    degree: int = 2,
) -> BoundResult:
    """The relaxation on a plane of quaternions q = V (cos(theta/2), sin(theta/2)).

    There every form is a0 + a1 cos(theta) + a2 sin(theta), so a level is a problem over
    probability measures on the circle, relaxed to their trigonometric moments y_m = E[z^m]
    (z = exp(i theta), m <= degree): the Toeplitz matrix of the moments is PSD, and so
    is the localising matrix E[f u u^H] (u = (1, z, ..)) of every held row f >= 0. Degree 1
    alone is the PSD-W relaxation (a disk); the localising matrices cut off the disk's points
    that mix separate arcs, so the bound stays tight when the held set is not connected.
    """
    prob, par = _moment_problem(degree, tuple(_row_kind(r) for r in rows))
    par["coeffs"].value = np.array([_plane_coefficients(V.T @ M @ V)
                                    for M in _forms(rows, current, T)])
    _set_bounds(par, rows, current)
    status, solver, value = _solve(prob)
    if value is None:
        return BoundResult(None, status, solver, 0, None)
    c1, s1 = float(par["y1"].value[0]), float(par["y1"].value[degree])
    spread = max(0.0, 1.0 - float(np.hypot(c1, s1)))
    if spread > RANK_TOL:
        return BoundResult(value, status, solver, 2, None, spread)
    half = 0.5 * np.arctan2(s1, c1)
    return BoundResult(value, status, solver, 1,
                       V @ np.array([np.cos(half), np.sin(half)]), spread)


def restrict(V: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Orthonormal basis of the quaternions in span(V) on which the cosine form M equals 1
    (the plane of an alignment); V unchanged if there are none."""
    lam, vec = np.linalg.eigh(V.T @ M @ V)
    keep = lam > 1.0 - 1e-9
    return V @ vec[:, keep] if np.any(keep) else V
