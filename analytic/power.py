"""Sections 3, 4, power: Algorithm 1 (optimal PRA), Algorithm 2 (space Psi), Eqs. (22, 23, 31).

f(psi) = a . RN(psi) s = m + r cos(psi - psi0) on the aligned circle (see coefficients), whose
range is [cos(beta + delta), cos(beta - delta)]. Everything is computed on the sinusoid, which
covers every branch of the published t = tan(psi/2) listings (A = 0, B = 0, Delta = 0, psi = pi).
"""

from __future__ import annotations

import numpy as np

from analytic.alignment import vector_angle
from analytic.arcs import PI, ArcSet, wrap
from analytic.choice import solution_space
from analytic.coefficients import sinusoid
from analytic.inputs import angles, as_float
from analytic.vectors import cross, dot, norm


def _abc(A: object, B: object, C: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return tuple(np.broadcast_arrays(*(as_float(x, n) for x, n in ((A, "A"), (B, "B"),
                                                                   (C, "C")))))


def optimal_pra(A: object, B: object, C: object) -> np.ndarray:
    """Algorithm 1: the principal rotation angles psi (..., 2) (rad) that minimise |f|.

    f = (A t^2 + B t + C)/(1 + t^2), t = tan(psi/2). When f has zeros (Delta = B^2 - 4AC >= 0)
    these are the two roots of Eq. (17) (equal when Delta = 0, one of them pi when A = 0);
    otherwise both entries are the minimiser of |f| of Eq. (19). f constant (A = C, B = 0): 0.

    Examples
    --------
    f = (t^2 - 1)/(1 + t^2) = -cos(psi) is zero at psi = +-pi/2:

    >>> from analytic import optimal_pra
    >>> optimal_pra(1.0, 0.0, -1.0).round(6)
    array([ 1.570796, -1.570796])
    """
    m, r, psi0 = sinusoid(*_abc(A, B, C))
    rs = np.where(r > 0, r, 1.0)
    roots = np.abs(m) <= r
    half = np.arccos(np.clip(-m / rs, -1.0, 1.0))
    far = np.where(m > 0, psi0 + PI, psi0)
    p1 = np.where(roots, psi0 - half, far)
    p2 = np.where(roots, psi0 + half, far)
    const = r == 0
    return wrap(np.stack([np.where(const, 0.0, p1), np.where(const, 0.0, p2)], -1))


def critical_k(A: object, B: object, C: object) -> tuple[np.ndarray, ...]:
    """Eq. (31) after Algorithm 2's sign normalisation A >= 0: (K1+, K2+, K1-, K2-), each pair
    sorted ascending. K-: m -+ r, the extrema of f; K+: -m -+ r, those of -f (m, r as sinusoid).

    Examples
    --------
    f = 0.2 - cos(psi) (A = 1.2, B = 0, C = -0.8) ranges over [-0.8, 1.2]:

    >>> from analytic import critical_k
    >>> [round(float(k), 12) for k in critical_k(1.2, 0.0, -0.8)]
    [-1.2, 0.8, -0.8, 1.2]
    """
    A, B, C = _abc(A, B, C)
    sign = np.where(A < 0, -1.0, 1.0)
    m, r, _ = sinusoid(sign * A, sign * B, sign * C)
    return -m - r, -m + r, m - r, m + r


def power_space(A: object, B: object, C: object, K: object) -> ArcSet:
    """Algorithm 2: Psi = {psi : -K <= f(psi) <= K} (rad), K = sin(gamma) in [0, 1].

    When Psi is empty (K below min |f|) it is the minimiser [psi_min, psi_min] of |f|, as in the
    paper.

    Examples
    --------
    f = -cos(psi): |f| <= 1/2 on two arcs, pi/3 <= |psi| <= 2 pi/3; a batch of two K:

    >>> from analytic import power_space
    >>> power_space(1.0, 0.0, -1.0, 0.5)
    <ArcSet [(-2.0944, -1.0472), (1.0472, 2.0944)]>
    >>> Psi = power_space(1.0, 0.0, -1.0, [0.5, 1.0])
    >>> Psi.shape, Psi.measure().round(6)
    ((2,), array([2.094395, 6.283185]))
    """
    A, B, C, K = np.broadcast_arrays(*_abc(A, B, C), angles(K, "K", 0.0, 1.0))
    m, r, psi0 = sinusoid(A, B, C)
    return solution_space(m, r, psi0, -K, K)


def incidence(a: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Sun incidence gamma = arcsin|a . s| (rad) on an array with drive axis a (unit vectors)."""
    return np.arctan2(np.abs(dot(a, s)),
                      norm(cross(a, s)))


def beta_delta(a_B: np.ndarray, h1_B: np.ndarray, s_N: np.ndarray,
               hR1_N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (22a, 22b): beta = angle(a_B, h1_B), delta = angle(s_N, hR1_N) (rad, by atan2)."""
    return vector_angle(a_B, h1_B), vector_angle(s_N, hR1_N)


def best_incidence(beta: object, delta: object) -> np.ndarray:
    """Eq. (23): the least incidence gamma (rad) on the aligned circle, given beta and delta.

    beta = angle(a, h1), delta = angle(s, hR1) (Eq. 22), both in [0, pi]; gamma is the distance
    of the range [|beta - delta|, min(beta + delta, 2 pi - beta - delta)] of angle(a, s) from
    pi/2, which is Eq. (23)'s four cases written as one maximum.

    Examples
    --------
    The drive axis along h1 (beta = 0) and the Sun 0.3 rad from hR1: gamma = pi/2 - 0.3; a
    drive axis perpendicular to h1 can always be made perpendicular to the Sun:

    >>> import numpy as np
    >>> from analytic import best_incidence
    >>> round(float(best_incidence(0.0, 0.3)), 12), best_incidence(np.pi / 2, [0.0, 0.5])
    (1.270796326795, array([0., 0.]))
    """
    beta = angles(beta, "beta", 0.0, PI)
    delta = angles(delta, "delta", 0.0, PI)
    h = 0.5 * PI
    return np.maximum.reduce([np.zeros(np.broadcast_shapes(beta.shape, delta.shape)),
                              h - beta - delta, delta - beta - h, beta - delta - h,
                              beta + delta - 3.0 * h])
