"""Attitude conversions of the harness (docs/architecture.md conventions), on one attitude.

DCMs are `[XY]` (maps Y components to X components). MRPs `sigma_BN` take the shadow set with
|sigma| <= 1. Quaternions are scalar first, `q0 = cos(Phi/2)`. Angles in radians.
"""

from __future__ import annotations

import numpy as np


def tilde(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix [v~] with [v~] w = v x w."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def prv(e: np.ndarray, psi: float) -> np.ndarray:
    """Passive principal rotation by psi (rad) about unit axis e (paper Eq. 10, q = tan(psi/2) e).

    PRV(e, psi) = cos(psi) I + (1 - cos(psi)) e e^T - sin(psi) [e~].
    """
    e = np.asarray(e, dtype=float)
    c, s = np.cos(psi), np.sin(psi)
    return c * np.eye(3) + (1.0 - c) * np.outer(e, e) - s * tilde(e)


def mrp_to_dcm(sigma: np.ndarray) -> np.ndarray:
    """MRP sigma_BN to DCM BN (Schaub and Junkins Eq. 3.153)."""
    s = np.asarray(sigma, dtype=float)
    s2 = s @ s
    st = tilde(s)
    return np.eye(3) + (8.0 * st @ st - 4.0 * (1.0 - s2) * st) / (1.0 + s2) ** 2


def quat_to_dcm(q: np.ndarray) -> np.ndarray:
    """Scalar-first unit quaternion q_BN to DCM BN: (q0^2 - |qv|^2) I + 2 qv qv^T - 2 q0 [qv~]."""
    q0, qv = float(q[0]), np.asarray(q[1:], dtype=float)
    return (q0 * q0 - qv @ qv) * np.eye(3) + 2.0 * np.outer(qv, qv) - 2.0 * q0 * tilde(qv)


def dcm_to_quat(C: np.ndarray) -> np.ndarray:
    """DCM to scalar-first quaternion with q0 >= 0 (Shepperd's method, accurate at any angle)."""
    C = np.asarray(C, dtype=float)
    tr = np.trace(C)
    b2 = 0.25 * np.array(
        [1.0 + tr, 1.0 + 2 * C[0, 0] - tr, 1.0 + 2 * C[1, 1] - tr, 1.0 + 2 * C[2, 2] - tr]
    )
    i = int(np.argmax(b2))
    b = np.empty(4)
    b[i] = np.sqrt(b2[i])
    pairs = {
        0: ((1, (C[1, 2] - C[2, 1])), (2, (C[2, 0] - C[0, 2])), (3, (C[0, 1] - C[1, 0]))),
        1: ((0, (C[1, 2] - C[2, 1])), (2, (C[0, 1] + C[1, 0])), (3, (C[2, 0] + C[0, 2]))),
        2: ((0, (C[2, 0] - C[0, 2])), (1, (C[0, 1] + C[1, 0])), (3, (C[1, 2] + C[2, 1]))),
        3: ((0, (C[0, 1] - C[1, 0])), (1, (C[2, 0] + C[0, 2])), (2, (C[1, 2] + C[2, 1]))),
    }
    for j, value in pairs[i]:
        b[j] = 0.25 * value / b[i]
    if b[0] < 0.0:
        b = -b
    return b / np.linalg.norm(b)


def quat_to_mrp(q: np.ndarray) -> np.ndarray:
    """Scalar-first quaternion to the MRP shadow set with |sigma| <= 1."""
    q = np.asarray(q, dtype=float)
    if q[0] < 0.0:
        q = -q
    return q[1:] / (1.0 + q[0])


def dcm_to_mrp(C: np.ndarray) -> np.ndarray:
    """DCM to MRP with |sigma| <= 1."""
    return quat_to_mrp(dcm_to_quat(C))


def mrp_shadow(sigma: np.ndarray) -> np.ndarray:
    """The MRP of the same attitude with |sigma| <= 1 (shadow set -sigma/|sigma|^2 if > 1)."""
    s = np.asarray(sigma, dtype=float)
    s2 = s @ s
    return -s / s2 if s2 > 1.0 else s


def rotation_angle(C: np.ndarray) -> float:
    """Principal rotation angle of a DCM in [0, pi], rad (from its quaternion, accurate near 0)."""
    q = dcm_to_quat(C)
    return float(2.0 * np.arctan2(np.linalg.norm(q[1:]), abs(q[0])))


def angle_about(C: np.ndarray, e: np.ndarray) -> float:
    """Angle phi in [-pi, pi] (rad) with C = PRV(e, phi) for a DCM C that rotates about unit e."""
    e = np.asarray(e, dtype=float)
    anti = 0.5 * np.array([C[1, 2] - C[2, 1], C[2, 0] - C[0, 2], C[0, 1] - C[1, 0]])
    return float(np.arctan2(e @ anti, 0.5 * (np.trace(C) - 1.0)))


def vector_angle(u: np.ndarray, w: np.ndarray) -> float:
    """Angle between two vectors in [0, pi], rad: atan2(|u x w|, u . w), exact near 0 and pi."""
    return float(np.arctan2(np.linalg.norm(np.cross(u, w)), np.dot(u, w)))
