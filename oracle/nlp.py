"""One IPOPT level: a quadratically constrained program over the unit quaternion.

Decision variable x = (q, s): q the scalar-first quaternion of [RN] with q.q = 1 as an equality
(every DCM entry is quadratic in q, so every requirement cosine is a quadratic form q^T M q),
and s >= 0 a slack. A level minimises

    s - q^T T q   subject to   q.q = 1,
                               q^T Mc q + s >= lo_c,  q^T Mc q - s <= hi_c   (the current level)
                               lb_j <= q^T M_j q <= ub_j                    (held rows)

so a violation level sets T = 0 (s is the violation of the current requirement) and the
tie-break or an extremum sets s = 0 and T to the form it maximises. The forms and T are
CasADi parameters and all bounds are solver arguments, so one solver is built per number of
held rows, once per process (module cache; nothing in it is pickled).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

MAX_ITER = 300
MAX_CPU_SECONDS = 2.0
IPOPT_TOL = 1e-12
SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")

_SOLVERS: dict[int, ca.Function] = {}


@dataclass(frozen=True)
class Row:
    """A held quadratic row lb <= q^T M q <= ub (infinite bounds allowed)."""

    M: np.ndarray
    lb: float
    ub: float


@dataclass(frozen=True)
class NLPResult:
    """One IPOPT run: unit quaternion q, slack s, return status, iterations, success."""

    q: np.ndarray
    s: float
    status: str
    iterations: int
    success: bool


def _solver(n_rows: int) -> ca.Function:
    if n_rows not in _SOLVERS:
        x = ca.SX.sym("x", 5)
        q, s = x[:4], x[4]
        p = ca.SX.sym("p", 16 * (2 + n_rows))
        forms = [ca.reshape(p[16 * i:16 * (i + 1)], 4, 4) for i in range(2 + n_rows)]
        quad = [ca.mtimes([q.T, M, q]) for M in forms]
        g = ca.vertcat(ca.dot(q, q), quad[1] + s, quad[1] - s, *quad[2:])
        options = {"print_time": False, "error_on_fail": False,
                   "ipopt": {"print_level": 0, "sb": "yes", "tol": IPOPT_TOL,
                             "acceptable_tol": 1e-9, "max_iter": MAX_ITER,
                             # Fewer iterations and stalls than the monotone default here.
                             "mu_strategy": "adaptive",
                             "max_cpu_time": MAX_CPU_SECONDS,
                             # Held bounds are exact; IPOPT's default relaxation (1e-8) is
                             # larger than the accuracy the levels need.
                             "bound_relax_factor": 0.0}}
        _SOLVERS[n_rows] = ca.nlpsol(f"oracle_level_{n_rows}", "ipopt",
                                     {"x": x, "p": p, "f": s - quad[0], "g": g}, options)
    return _SOLVERS[n_rows]


def solve_level(
    q0: np.ndarray,
    rows: list[Row],
    current: Row | None = None,
    T: np.ndarray | None = None,
) -> NLPResult:
    """Run IPOPT from quaternion q0 on one level; never raises for a failed solve.

    current: the requirement whose violation s is minimised (None: s = 0, a pure T level);
    T: the 4x4 form maximised (None: zero); rows: the held constraints.
    """
    solver = _solver(len(rows))
    zero = np.zeros((4, 4))
    Mc = current.M if current is not None else zero
    p = np.concatenate([(T if T is not None else zero).ravel(), Mc.ravel()]
                       + [r.M.ravel() for r in rows])
    lo_c, hi_c = (current.lb, current.ub) if current is not None else (-np.inf, np.inf)
    s_max = np.inf if current is not None else 0.0
    q0 = np.asarray(q0, dtype=float) / np.linalg.norm(q0)
    x0 = np.concatenate([q0, [0.0]])
    if current is not None:
        c0 = q0 @ Mc @ q0
        x0[4] = max(lo_c - c0, c0 - hi_c, 0.0) + 1e-3
    try:
        out = solver(x0=x0, p=p, lbx=[-np.inf] * 4 + [0.0], ubx=[np.inf] * 4 + [s_max],
                     lbg=[1.0, lo_c, -np.inf] + [r.lb for r in rows],
                     ubg=[1.0, np.inf, hi_c] + [r.ub for r in rows])
        stats = solver.stats()
        x = np.asarray(out["x"], dtype=float).ravel()
        status, iters = str(stats.get("return_status", "unknown")), int(stats.get("iter_count", 0))
    except RuntimeError as exc:  # CasADi reports evaluation failures this way
        return NLPResult(q0, float("inf"), f"error: {exc}", 0, False)
    q = x[:4]
    norm = np.linalg.norm(q)
    if not np.all(np.isfinite(x)) or norm < 0.5:
        return NLPResult(q0, float("inf"), status, iters, False)
    return NLPResult(q / norm, float(x[4]), status, iters, status in SUCCESS)
