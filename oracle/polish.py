"""Newton polish of an IPOPT answer on its active set: held rows met to rounding, not to 1e-9.

IPOPT meets a held row only to its feasibility tolerance, and a later level can spend that
excess (about 1e-10 in cosine) to gain at its own requirement. Two Newton steps remove it:

- `project`: Gauss-Newton, minimum-norm steps onto the unit quaternion sphere and the held
  rows that are equalities or violated (targets exactly on their bounds), so the answer is
  feasible to rounding (`POLISH_TOL`) while moving as little as possible.
- `stationary`: Newton on the Lagrange system of min q^T F q over the active rows (those
  within `ACTIVE_TOL` of a bound) and q . q = 1, which puts the level's optimum where the
  first-order conditions hold to rounding; kept only when it is feasible and no worse.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from oracle.nlp import Row

POLISH_TOL = 1e-15
"""Row excess (cosine units) at which the projection stops: rounding of q^T M q."""
ACTIVE_TOL = 1e-8
"""A held row within this of a bound is active in the Lagrange system."""
STEPS = 12
"""Newton steps at most (convergence is quadratic; linear, halving, at a degenerate point)."""


def row_excess(q: np.ndarray, rows: list[Row]) -> float:
    """Largest violation of the held rows at unit quaternion q (cosine units)."""
    excess = [max(r.lb - q @ r.M @ q, q @ r.M @ q - r.ub, 0.0) for r in rows]
    return float(max(excess, default=0.0))


def _targets(q: np.ndarray, rows: list[Row], band: float) -> tuple[list[np.ndarray], list[float]]:
    """Forms and target values of the rows that are equalities or within `band` of a bound
    (violated rows count for any band >= 0)."""
    forms, targets = [], []
    for r in rows:
        c = q @ r.M @ q
        if r.lb == r.ub:
            forms.append(r.M)
            targets.append(r.lb)
        elif c > r.ub - band:
            forms.append(r.M)
            targets.append(r.ub)
        elif c < r.lb + band:
            forms.append(r.M)
            targets.append(r.lb)
    return forms, targets


def project(q: np.ndarray, rows: list[Row]) -> np.ndarray:
    """q moved by minimum-norm Gauss-Newton steps onto the unit sphere and its violated or
    equality rows; the least-excess iterate is returned (q itself when nothing is violated)."""
    q = np.asarray(q, dtype=float) / np.linalg.norm(q)
    best, best_excess = q, row_excess(q, rows)
    for _ in range(STEPS):
        if best_excess <= POLISH_TOL:
            break
        forms, targets = _targets(q, rows, 0.0)
        J = np.array([2.0 * M @ q for M in forms] + [2.0 * q])
        r = np.array([q @ M @ q - t for M, t in zip(forms, targets, strict=True)] + [q @ q - 1.0])
        q = q - np.linalg.lstsq(J, r, rcond=None)[0]
        q = q / np.linalg.norm(q)
        excess = row_excess(q, rows)
        if excess < best_excess:
            best, best_excess = q, excess
    return best


def stationary(q: np.ndarray, rows: list[Row], F: np.ndarray) -> np.ndarray | None:
    """Newton on the Lagrange system of min q^T F q s.t. the active rows at their bounds and
    q . q = 1, from q; None if it does not converge to rounding."""
    forms, targets = _targets(q, rows, ACTIVE_TOL)
    G = [*forms, np.eye(4)]
    b = np.array([*targets, 1.0])
    A = np.stack([2.0 * M @ q for M in G], axis=1)
    lam = np.linalg.lstsq(A, 2.0 * F @ q, rcond=None)[0]
    x = np.concatenate([q, lam])
    m = len(G)
    for _ in range(STEPS):
        q, lam = x[:4], x[4:]
        H = F - sum(li * M for li, M in zip(lam, G, strict=True))
        A = np.stack([M @ q for M in G], axis=1)
        res = np.concatenate([H @ q, np.array([q @ M @ q for M in G]) - b])
        if np.max(np.abs(res)) <= POLISH_TOL:
            break
        K = np.zeros((4 + m, 4 + m))
        K[:4, :4], K[:4, 4:], K[4:, :4] = H, -A, 2.0 * A.T
        x = x - np.linalg.lstsq(K, res, rcond=None)[0]
    q = x[:4] / np.linalg.norm(x[:4])
    H = F - sum(li * M for li, M in zip(x[4:], G, strict=True))
    return q if np.all(np.isfinite(q)) and np.max(np.abs(H @ q)) <= 1e-14 else None


def circle_extrema(V: np.ndarray, F: np.ndarray) -> list[np.ndarray]:
    """The two stationary quaternions of q^T F q on the plane q = V (cos(t/2), sin(t/2)),
    where it is a0 + a1 cos(t) + a2 sin(t): t = atan2(a2, a1) and t + pi. Exact however flat
    the form is, where Newton's basins are not."""
    P = V.T @ F @ V
    t = float(np.arctan2(P[0, 1] + P[1, 0], P[0, 0] - P[1, 1]))
    return [V @ np.array([np.cos(h), np.sin(h)]) for h in (0.5 * t, 0.5 * (t + np.pi))]


def polish(q: np.ndarray, rows: list[Row], F: np.ndarray | None = None,
           value: Callable[[np.ndarray], float] | None = None,
           met_rows: list[Row] | None = None, plane: np.ndarray | None = None) -> np.ndarray:
    """q feasible to rounding (`project`), then the best by `value` (default q^T F q) of that,
    the point also projected onto `met_rows` (a requirement's exact rows) and, with an
    objective form F, its `stationary` point and (with the 4 x 2 basis `plane` of the held
    alignment's quaternions) the form's `circle_extrema`, among those that keep the held rows
    as well."""
    q = project(q, rows)
    score = value if value is not None else (lambda x: x @ F @ x) if F is not None else None
    if score is None or (F is None and not met_rows):
        return q
    limit = max(row_excess(q, rows), POLISH_TOL)
    found = [q]
    if met_rows:
        found.append(project(q, rows + met_rows))
    if F is not None:
        s = stationary(q, rows, F)
        if s is not None:
            found.append(project(s, rows))
        if plane is not None:
            found += [project(x, rows) for x in circle_extrema(plane, F)]
    ok = [x for x in found if row_excess(x, rows) <= limit]
    return min(ok, key=score)
