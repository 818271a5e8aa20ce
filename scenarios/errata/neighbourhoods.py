"""Errata 2, 7 and 11 across the ulp neighbourhood of their singular geometry.

Each component of one input vector moved by +-1 and +-2 ulp, one at a time; the printed form
(analytic.published) evaluated there: erratum 2, whether Algorithm 1 still loses the root at
pi (A is exactly 0 at the scenario); erratum 7, whether Eq. (39) is still NaN with the Sun on
the drive axis; erratum 11, the alignment residual of Eq. (7) near exactly anti-parallel.
Prints the figures of docs/errata.md, "Across ulp neighbourhoods".
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np

import analytic as an
from analytic import published

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tests" / "analytic"))
from test_errata import _nudged, coefficients, load, unit  # noqa: E402


def neighbours(v: np.ndarray) -> Iterator[np.ndarray]:
    """v with one component moved by +-1 or +-2 ulp."""
    for i in range(3):
        for k in (1, -1, 2, -2):
            yield _nudged(v, k, i)


def erratum_2() -> str:
    """Algorithm 1 at the neighbours of the scenario's Sun and heading."""
    BN, reqs, _ = load("alg1-a-zero-lost-root")
    rows = []
    for j in (0, 1):
        for v in neighbours(reqs[j].v_N):
            changed = list(reqs)
            changed[j] = replace(reqs[j], v_N=v)
            A, B, C = coefficients(BN, changed, 1)
            with np.errstate(over="ignore"):
                roots = published.optimal_pra(A, B, C)
            rows.append((A, min(abs(abs(p) - np.pi) for p in roots) < 1e-6))
    kept = sum(r[1] for r in rows)
    zero = sum(r[0] == 0.0 for r in rows)
    return (f"erratum 2: {len(rows)} neighbours, A exactly 0 in {zero}; the printed roots "
            f"include pi in {kept}, lose it in {len(rows) - kept}")


def erratum_7() -> str:
    """Eq. (39) at the neighbours of the reference's Sun direction."""
    BN, reqs, array = load("eq39-sun-along-drive-axis")
    ip = [r.kind for r in reqs].index("power")
    s_R = an.reference(BN, reqs, array).RN @ unit(reqs[ip].v_N)
    a = unit(reqs[ip].u_B)
    with np.errstate(invalid="ignore", divide="ignore"):
        b = [published.b_R_eq39(a, x) for x in neighbours(s_R)]
    nan = sum(bool(np.isnan(x).any()) for x in b)
    return f"erratum 7: {len(b)} neighbours of s_R; the printed b_R is NaN in {nan}"


def erratum_11() -> str:
    """Eq. (7) at the neighbours of exactly anti-parallel."""
    h1 = unit([0.3, -0.5, 0.8])
    miss = []
    for v in neighbours(-h1):
        h1_N = published.dn_eq7(np.eye(3), h1, v).T @ h1
        v = unit(v)
        miss.append(np.arctan2(np.linalg.norm(np.cross(h1_N, v)), h1_N @ v))
    with np.errstate(invalid="ignore", divide="ignore"):
        exact = bool(np.isnan(published.dn_eq7(np.eye(3), h1, -h1)).all())
    return (f"erratum 11: exactly anti-parallel NaN: {exact}; {len(miss)} neighbours of -h1: "
            f"the printed rotation misses hR1 by {min(miss):.2g} to {max(miss):.2g} rad")


if __name__ == "__main__":
    for line in (erratum_2(), erratum_7(), erratum_11()):
        print(line)
