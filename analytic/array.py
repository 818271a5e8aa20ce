"""Section 5: the solar-array reference angle, paper Eqs. (39), (40), (42), (43).

The array angle alpha (rad) turns the zero direction b about the drive axis a (right-handed):
the array normal is n(alpha) = cos(alpha) b + sin(alpha) (a x b).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

from analytic.arcs import wrap
from analytic.vectors import cross, dot, norm

PARALLEL_TOL = 1e-12
"""|s x a| below this (unit vectors) means the Sun lies along the drive axis: b_R undefined."""


class ArrayFlag(IntEnum):
    """Outcome of the array reference."""

    OK = 0
    SUN_ALONG_AXIS = 1
    """s parallel to a: Eq. (39) is 0/0 and every alpha is equivalent; alpha is held."""
    SIGMA_BELOW_GAMMA = 2
    """The desired Sun angle sigma is below the achievable gamma: Eq. (43) is undefined; the
    best angle (epsilon = 0) is returned."""



def array_reference(
    a_B: np.ndarray, b_B: np.ndarray, s_R: np.ndarray, alpha_current: np.ndarray,
    sigma: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(alpha, b_R, epsilon, flag): the array angle (rad, [-pi, pi)) for the Sun s_R in R.

    Eq. (39): b_R = the unit component of s perpendicular to a; alpha = the signed angle from
    b to b_R about a (Eq. 40 gives only its magnitude). With a desired Sun angle sigma (rad) on
    the array, Eqs. (42, 43): alpha +- epsilon, cos(sigma) = cos(gamma) cos(epsilon), taking
    the branch nearer `alpha_current` (wrapped). a_B, b_B unit and perpendicular.
    """
    s_perp = s_R - dot(a_B, s_R)[..., None] * a_B
    cos_gamma = norm(s_perp)
    along = cos_gamma <= PARALLEL_TOL
    b_R = s_perp / np.where(along, 1.0, cos_gamma)[..., None]
    alpha = np.arctan2(dot(a_B, cross(b_B, b_R)), dot(b_B, b_R))
    flag = np.where(along, ArrayFlag.SUN_ALONG_AXIS, ArrayFlag.OK).astype(np.int8)
    eps = np.zeros_like(alpha)
    if sigma is not None:
        ratio = np.cos(sigma) / np.where(along, 1.0, cos_gamma)
        below = ~along & (ratio > 1.0 + 1e-12)
        eps = np.where(along, 0.0, np.arccos(np.clip(ratio, -1.0, 1.0)))
        d_plus = np.abs(wrap(alpha + eps - alpha_current))
        d_minus = np.abs(wrap(alpha - eps - alpha_current))
        eps = np.where(d_minus < d_plus, -eps, eps)
        flag = np.where(below, ArrayFlag.SIGMA_BELOW_GAMMA, flag).astype(np.int8)
    alpha = np.where(along, wrap(alpha_current), wrap(alpha + eps))
    return alpha, b_R, eps, flag
