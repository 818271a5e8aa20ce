"""The convex bound: each level relaxed over conv(SO(3)).

conv(SO(3)) is exactly { L(Z) : Z 4x4 PSD, trace Z = 1 }, L the linear map taking the
quaternion outer product q q^T to C(q), and every requirement cosine is linear in the DCM, so
q^T M q becomes trace(M Z). A level's relaxation is

    minimise s - trace(T Z)  s.t.  Z PSD, trace Z = 1, 0 <= s <= s_max,
                                   trace(Mc Z) + s >= lo_c, trace(Mc Z) - s <= hi_c,
                                   lb_j <= trace(M_j Z) <= ub_j

whose optimum is a lower bound on the level's NLP optimum over the same held rows. With a
top-priority alignment Z is restricted exactly to the aligned quaternions: Z = V W V^T with V
the 4x2 basis of the eigenvalue-1 eigenspace of the alignment form (q^T M q = 1 on a unit q
exactly when q is in that plane), which keeps the relaxation strictly feasible. Problems are
compiled once per (dimension, number of rows) with cvxpy Parameters (module cache, rebuilt on
first use per process). Clarabel first with tight tolerances, SCS as the fallback.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from oracle.nlp import Row

BOUND_CLIP = 2.0
"""|trace(M Z)| <= 1 for every cosine form, so +-2 stands for an infinite bound."""
RANK_TOL = 1e-6
"""Relative eigenvalue below which Z counts as rank one."""
CLARABEL = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "max_iter": 200}
SCS = {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 20000}

_PROBLEMS: dict[tuple[int, int], tuple[cp.Problem, dict]] = {}


@dataclass(frozen=True)
class BoundResult:
    """A relaxation: its optimal value (None if no solver succeeded), solver and status,
    rank of Z and, when Z is rank one, the recovered unit quaternion q (else None)."""

    value: float | None
    status: str
    solver: str
    rank: int
    q: np.ndarray | None


def _problem(r: int, n_rows: int) -> tuple[cp.Problem, dict]:
    key = (r, n_rows)
    if key not in _PROBLEMS:
        W = cp.Variable((r, r), PSD=True)
        s = cp.Variable(nonneg=True)
        par = {"T": cp.Parameter((r, r), symmetric=True),
               "Mc": cp.Parameter((r, r), symmetric=True),
               "lo": cp.Parameter(), "hi": cp.Parameter(), "s_max": cp.Parameter(nonneg=True),
               "M": [cp.Parameter((r, r), symmetric=True) for _ in range(n_rows)],
               "lb": [cp.Parameter() for _ in range(n_rows)],
               "ub": [cp.Parameter() for _ in range(n_rows)], "W": W}
        cur = cp.sum(cp.multiply(par["Mc"], W))
        cons = [cp.trace(W) == 1, s <= par["s_max"], cur + s >= par["lo"], cur - s <= par["hi"]]
        for M, lb, ub in zip(par["M"], par["lb"], par["ub"], strict=True):
            row = cp.sum(cp.multiply(M, W))
            cons += [row >= lb, row <= ub]
        prob = cp.Problem(cp.Minimize(s - cp.sum(cp.multiply(par["T"], W))), cons)
        _PROBLEMS[key] = (prob, par)
    return _PROBLEMS[key]


def _clip(x: float) -> float:
    return float(np.clip(x, -BOUND_CLIP, BOUND_CLIP))


def relax_level(
    V: np.ndarray,
    rows: list[Row],
    current: Row | None = None,
    T: np.ndarray | None = None,
) -> BoundResult:
    """Solve the relaxation of one level on the subspace spanned by the columns of V (4 x r).

    Same meaning of current, T and rows as `oracle.nlp.solve_level`. Never raises for a failed
    conic solve: value None and the status say so.
    """
    r = V.shape[1]
    prob, par = _problem(r, len(rows))

    def proj(M: np.ndarray) -> np.ndarray:
        P = V.T @ M @ V
        return 0.5 * (P + P.T)

    zero = np.zeros((4, 4))
    par["T"].value = proj(T if T is not None else zero)
    par["Mc"].value = proj(current.M if current is not None else zero)
    par["lo"].value = _clip(current.lb) if current is not None else -BOUND_CLIP
    par["hi"].value = _clip(current.ub) if current is not None else BOUND_CLIP
    par["s_max"].value = BOUND_CLIP if current is not None else 0.0
    for row, M, lb, ub in zip(rows, par["M"], par["lb"], par["ub"], strict=True):
        M.value, lb.value, ub.value = proj(row.M), _clip(row.lb), _clip(row.ub)
    status, solver = "not solved", "none"
    for solver, opts in (("CLARABEL", CLARABEL), ("SCS", SCS)):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the status says it
                prob.solve(solver=solver, **opts)
            status = str(prob.status)
        except (cp.error.SolverError, ArithmeticError, ValueError) as exc:
            status = f"error: {exc}"
            continue
        if status == cp.OPTIMAL:
            break
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or prob.value is None:
        return BoundResult(None, status, solver, 0, None)
    Z = V @ par["W"].value @ V.T
    lam, vec = np.linalg.eigh(0.5 * (Z + Z.T))
    rank = int(np.sum(lam > RANK_TOL * max(lam[-1], 1e-300)))
    q = vec[:, -1] / np.linalg.norm(vec[:, -1]) if rank == 1 else None
    return BoundResult(float(prob.value), status, solver, rank, q)


def restrict(V: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Orthonormal basis of the quaternions in span(V) on which the cosine form M equals 1
    (the plane of an alignment); V unchanged if there are none."""
    lam, vec = np.linalg.eigh(V.T @ M @ V)
    keep = lam > 1.0 - 1e-9
    return V @ vec[:, keep] if np.any(keep) else V
