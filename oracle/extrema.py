"""Extrema of a requirement's cosine over the aligned attitudes, by IPOPT and by the bound.

These are the numerical optima against which the analytic critical values (the paper's
Eq. 31 K values) are checked. IPOPT maximises or minimises q^T M q with the top alignment held
in its regular form, from a few aligned starts (R0 turned about the aligned axis) and the
multistart set; the bound maximises or minimises trace(M Z) over the exact convex hull of the
aligned quaternions (Z = V W V^T, W 2x2 PSD of trace 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from oracle.attitude import (
    aligned_quaternion,
    compose,
    dcm_from_quaternion,
    super_fibonacci,
)
from oracle.bound import relax_level, restrict
from oracle.errors import InputError
from oracle.lexicographic import alignment_rows
from oracle.nlp import solve_level
from oracle.polish import row_excess
from oracle.problem import Problem
from oracle.results import plain

FEAS_TOL = 1e-9


@dataclass
class Extrema:
    """Min and max of requirement `index`'s cosine u_B . [RN] v_N over the aligned attitudes.

    minimum, maximum: IPOPT's optima (dimensionless cosines); q_min, q_max: their scalar-first
    quaternions q_RN; bound_min, bound_max: the convex bound's values (None if it failed);
    status: IPOPT status of the best min and max runs; certified: both within tol of the bound.
    """

    index: int
    minimum: float
    maximum: float
    q_min: np.ndarray
    q_max: np.ndarray
    bound_min: float | None
    bound_max: float | None
    status: tuple[str, str]
    certified: bool

    def to_dict(self) -> dict:
        """JSON-serialisable copy."""
        return plain({k: getattr(self, k) for k in (
            "index", "minimum", "maximum", "q_min", "q_max", "bound_min", "bound_max",
            "status", "certified")})

    def __str__(self) -> str:
        return (f"extrema of requirement {self.index}: min {self.minimum:.15f} "
                f"(bound {self.bound_min}), max {self.maximum:.15f} (bound {self.bound_max}), "
                f"{'certified' if self.certified else 'UNCERTIFIED'}")


def extrema(problem: Problem, index: int, *, starts: int = 4, tol: float = 1e-8) -> Extrema:
    """Min and max of requirement `index`'s cosine over the attitudes aligned by requirement 0.

    problem: top requirement an alignment (else InputError); index: 1 .. n-1; starts: extra
    super-Fibonacci starts beyond three aligned ones; tol: certification gap (cosine units).

    Examples
    --------
    With +Z_B on +X_N, the cosine of +Y_B on +Y_N spans [-1, 1] over the aligned attitudes
    (the paper's critical K of Eq. 31 are the absolute values of such extrema):

    >>> import numpy as np
    >>> from oracle import Problem, Requirement, extrema
    >>> e = extrema(Problem([Requirement.align([0, 0, 1], [1, 0, 0]),
    ...                      Requirement.keep_in([0, 1, 0], [0, 1, 0], theta=0.5)],
    ...                     np.eye(3)), 1)
    >>> round(e.minimum, 9) + 0.0, round(e.maximum, 9) + 0.0, e.certified
    (-1.0, 1.0, True)
    """
    if not isinstance(problem, Problem):
        raise InputError("problem", f"expected an oracle.Problem, got {type(problem).__name__}")
    if not problem.aligned_first:
        raise InputError("problem", "extrema need an alignment as the top requirement")
    n = len(problem.requirements)
    if not isinstance(index, int | np.integer) or isinstance(index, bool) or not 1 <= index < n:
        raise InputError("index", f"must be an integer in [1, {n - 1}], got {index!r}")
    if not isinstance(starts, int | np.integer) or isinstance(starts, bool) or starts < 0:
        raise InputError("starts", f"must be a non-negative integer, got {starts!r}")
    top, req = problem.requirements[0], problem.requirements[int(index)]
    rows = alignment_rows(top.u_B, top.v_N)
    q0 = aligned_quaternion(top.u_B, top.v_N, problem.BN)
    turns = [np.concatenate([[np.cos(a / 2)], np.sin(a / 2) * top.u_B]) for a in (0.0, 2.1, 4.2)]
    init = [compose(t, q0) for t in turns] + list(super_fibonacci(starts))
    M = req.form()
    V = restrict(np.eye(4), top.form())
    found = {}
    for sign in (-1.0, 1.0):
        runs = [solve_level(q, rows, None, sign * M) for q in init]
        ok = [r for r in runs if r.success and row_excess(r.q, rows) <= FEAS_TOL] or runs
        best = max(ok, key=lambda r: sign * (r.q @ M @ r.q))
        relaxed = relax_level(V, [], None, sign * M)
        bound = None if relaxed.value is None else -sign * relaxed.value
        found[sign] = (req.cosine(dcm_from_quaternion(best.q)), best.q, bound, best.status)
    (cmin, qmin, bmin, smin), (cmax, qmax, bmax, smax) = found[-1.0], found[1.0]
    certified = (bmin is not None and bmax is not None
                 and cmin - bmin <= tol and bmax - cmax <= tol)
    return Extrema(int(index), cmin, cmax, qmin, qmax, bmin, bmax, (smin, smax), certified)
