"""THE PUBLISHED FORMS, for the errata only: the paper's equations and listings as printed.

Not used by `reference`. Scalar functions reconstructed from the (scrambled) listings of
Algorithms 1 to 3 and Eqs. (17), (22c), (39), (40), (43), kept literal, faults included, so that
tests and docs/errata.md can show each fault next to the corrected solver. Sets are lists of
intervals (lo, hi) of psi (rad); lo > hi is an interval through pi.
"""

from __future__ import annotations

import math

import numpy as np


def eq17_roots(A: float, B: float, C: float) -> tuple[float, float]:
    """Eq. (17): psi = 2 arctan((-B +- sqrt(B^2 - 4AC)) / (2A)) (rad)."""
    d = math.sqrt(B * B - 4 * A * C)
    return 2 * math.atan((-B + d) / (2 * A)), 2 * math.atan((-B - d) / (2 * A))


def optimal_pra(A: float, B: float, C: float) -> tuple[float, ...]:
    """Algorithm 1 as printed: the candidate PRA(s) (rad). Its A = 0 branch returns one angle.

    The Delta < 0, B = 0 branch is lost in the extracted text; reconstructed as the smaller of
    f(0) = C and f(pi) = A.
    """
    delta = B * B - 4 * A * C
    if A == 0:
        return (math.pi,) if B == 0 else (-2 * math.atan(C / B),)
    if delta < 0:
        if B == 0:
            return (0.0,) if abs(C) < abs(A) else (math.pi,)
        q = (A - C) / B
        t1, t2 = q + math.sqrt(1 + q * q), q - math.sqrt(1 + q * q)
        f1 = abs(A * t1 * t1 + B * t1 + C) / (1 + t1 * t1)
        f2 = abs(A * t2 * t2 + B * t2 + C) / (1 + t2 * t2)
        return (2 * math.atan(t1 if f1 < f2 else t2),)
    return eq17_roots(A, B, C)


def keepout_space(D: float, E: float, F: float, Q: float) -> list[tuple[float, float]]:
    """Algorithm 3 as printed (Delta_KO with D^2; theta_min = optimalPRA(D, E, F))."""
    theta_min = optimal_pra(D, E, F)[0]
    delta_ko = D * D - 4 * (D - Q) * (F - Q)
    if D == Q:
        if E == 0:
            return [(-math.pi, math.pi)] if F >= Q else [(theta_min, theta_min)]
        x = 2 * math.atan((Q - F) / E)
        return [(x, math.pi)] if E > 0 else [(-math.pi, x)]
    if delta_ko < 0:
        return [(-math.pi, math.pi)] if D > Q else [(theta_min, theta_min)]
    s = math.sqrt(delta_ko)
    th1 = 2 * math.atan((-E - s) / (2 * (D - Q)))
    th2 = 2 * math.atan((-E + s) / (2 * (D - Q)))
    return [(-math.pi, th1), (th2, math.pi)] if D > Q else [(th2, th1)]


def section3_choice(candidates: tuple[float, ...], g: list[float], Q: float) -> float:
    """Section 3: the candidate with g >= Q (Q = cos theta), else the one with the larger g."""
    ok = [c for c, gi in zip(candidates, g, strict=True) if gi >= Q]
    return ok[0] if ok else candidates[int(np.argmax(g))]


def gamma_eq22c(a: np.ndarray, s: np.ndarray) -> float:
    """Eq. (22c): gamma = arccos(a . s) (rad)."""
    return float(np.arccos(np.clip(np.dot(a, s), -1, 1)))


def b_R_eq39(a: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Eq. (39): b_R = (s - (a . s) a) / sqrt(1 - (a . s)^2)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return (s - np.dot(a, s) * a) / np.sqrt(1 - np.dot(a, s) ** 2)


def alpha_eq40(b: np.ndarray, b_R: np.ndarray) -> float:
    """Eq. (40): alpha_R = arccos(b . b_R) (rad)."""
    with np.errstate(invalid="ignore"):
        return float(np.arccos(np.dot(b, b_R)))


def epsilon_eq43(sigma: float, gamma: float) -> float:
    """Eq. (43): epsilon = arccos(cos(sigma) / cos(gamma)) (rad)."""
    with np.errstate(invalid="ignore"):
        return float(np.arccos(np.cos(sigma) / np.cos(gamma)))


def power_space(A: float, B: float, C: float, K: float) -> list[tuple[float, float]] | None:
    """Algorithm 2 as extracted (branch order of the text); None where it takes sqrt(< 0).

    Only the branches the errata rely on are kept: Delta > 0 with K > A, and Delta <= 0.
    """
    if A < 0:
        A, B, C = -A, -B, -C
    delta = B * B - 4 * A * C
    dp = B * B - 4 * (A + K) * (C + K)
    dm = B * B - 4 * (A - K) * (C - K)

    def psi(sign: float, d: float, den: float) -> float:
        return 2 * math.atan((-B + sign * math.sqrt(d)) / den)

    if delta > 0:
        if K <= A:
            raise NotImplementedError("K <= A branches of the extracted listing are not kept")
        if dp >= 0 and dm >= 0:
            return [(psi(-1, dm, 2 * (A - K)), psi(-1, dp, 2 * (A + K))),
                    (psi(1, dp, 2 * (A + K)), psi(1, dm, 2 * (A - K)))]
        if dp < 0 and dm >= 0:
            return [(psi(-1, dm, 2 * (A - K)), psi(1, dm, 2 * (A - K)))]
        return []
    if K < A:
        if dm < 0:
            p = optimal_pra(A, B, C)[0]
            return [(p, p)]
        return [(psi(-1, dm, 2 * (A - K)), psi(1, dm, 2 * (A - K)))]
    if K == A:
        return [(-math.pi, 2 * math.atan((A - C) / B))]
    if dm < 0:
        return None
    return [(-math.pi, psi(1, dm, 2 * (A - K))), (psi(-1, dm, 2 * (A - K)), math.pi)]


def dn_eq7(BN: np.ndarray, h1_B: np.ndarray, hR1_N: np.ndarray) -> np.ndarray:
    """Eq. (7): [DN] from e = h1 x hR1 / |h1 x hR1| and phi = arccos(h1 . hR1) (N frame)."""
    h1_N = BN.T @ h1_B
    c = np.cross(h1_N, hR1_N)
    with np.errstate(invalid="ignore", divide="ignore"):
        e = c / np.linalg.norm(c)
    phi = np.arccos(np.clip(h1_N @ hR1_N, -1.0, 1.0))
    cp, sp = np.cos(phi), np.sin(phi)
    ex = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
    return BN @ (cp * np.eye(3) + (1 - cp) * np.outer(e, e) - sp * ex)
