"""Section 3, thruster alignment: the frame D of paper Eq. (7) and the circle RN(psi) of Eq. (6).

`DN` is the smallest rotation of the current attitude `BN` that puts the body axis h1 on the
inertial direction hR1. Eq. (7) computes its axis as a normalised cross product and its angle
by arccos, which loses up to half the digits near parallel and anti-parallel; here the cosine
and sine of the angle are h1 . hR1 and |h1 x hR1| (normalised together: no trigonometric call,
accurate at every angle) and the axis is made exactly perpendicular to h1, so the rotated h1
lands on hR1 to rounding at every angle.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from analytic.frames import prv_cos_sin_to_dcm, prv_to_dcm
from analytic.vectors import cross, dot, norm, tmatvec


def safe_unit(v: np.ndarray, fallback: Callable[[], np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """v / |v| without overflow or underflow, and a mask of zero vectors (replaced by the
    vectors that `fallback()` returns, computed only when some v is zero)."""
    scale = np.max(np.abs(v), axis=-1, keepdims=True)
    zero = scale[..., 0] == 0.0
    w = v / np.where(scale == 0.0, 1.0, scale)
    w = w / np.sqrt(np.maximum(dot(w, w), 1e-300))[..., None]
    return (np.where(zero[..., None], fallback(), w) if zero.any() else w), zero


def perpendicular(u: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector u (..., 3), continuous almost everywhere."""
    k = np.argmin(np.abs(u), axis=-1)
    axis = np.eye(3)[k]
    w = cross(u, axis)
    return w / norm(w)[..., None]


def vector_angle(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Angle (rad, [0, pi]) between unit vectors x and y, accurate at every angle."""
    return np.arctan2(norm(cross(x, y)), dot(x, y))


def align_frame(BN: np.ndarray, h1_B: np.ndarray, hR1_N: np.ndarray,
                miss: np.ndarray | float = 0.0) -> np.ndarray:
    """[DN] (..., 3, 3) of paper Eq. (7): BN rotated by the smallest angle so DN^T h1_B = hR1_N.

    `h1_B` body unit vector, `hR1_N` inertial unit vector. When h1 and hR1 are exactly
    anti-parallel the axis is any perpendicular (`perpendicular(h1_N)`). With `miss` (rad) the
    rotation about the same axis stops `miss` short of hR1 (past BN's h1 if `miss` is larger
    than their angle): the attitude nearest BN whose h1 is `miss` from hR1.
    """
    h1_N = tmatvec(BN, h1_B)
    n_N = cross(h1_N, hR1_N)
    sin_t, cos_t = norm(n_N), dot(h1_N, hR1_N)
    f = 1.0 / np.sqrt(cos_t * cos_t + sin_t * sin_t)
    # the axis: n_N made exactly perpendicular to h1_N (rounding leaves it slightly off when h1
    # and hR1 are nearly parallel), then normalised once
    e_N, _ = safe_unit(n_N - dot(n_N, h1_N)[..., None] * h1_N, lambda: perpendicular(h1_N))
    c, s = cos_t * f, sin_t * f
    if np.any(miss != 0.0):  # the angle t - miss
        cm, sm = np.cos(miss), np.sin(miss)
        c, s = c * cm + s * sm, s * cm - c * sm
    return BN @ prv_cos_sin_to_dcm(e_N, c, s)


def aligned_attitude(DN: np.ndarray, h1_B: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """[RN] = PRV(h1_B, psi) [DN] (paper Eqs. 6, 9, 10): the aligned attitude at angle psi (rad)."""
    return prv_to_dcm(h1_B, psi) @ DN


def alignment_error(RN: np.ndarray, h1_B: np.ndarray, hR1_N: np.ndarray) -> np.ndarray:
    """Angle (rad) between h1 carried to N by RN and hR1_N, by atan2 (accurate near 0 and pi)."""
    return vector_angle(tmatvec(RN, h1_B), hR1_N)
