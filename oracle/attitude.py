"""Attitude algebra of the contract: scalar-first quaternions, DCMs [XY], MRPs, PRVs.

Every requirement cosine `u_B . C v_N` is a quadratic form `q^T M q` of the quaternion of C
(`cosine_form`), which is what lets the NLP work with quadratic constraints and the convex bound
with the linear image of `Z = q q^T`.
"""

from __future__ import annotations

import numpy as np

SUPER_FIBONACCI_PSI = 1.533751168755204288118041
"""Root of psi^4 = psi + 4 (Alexa 2022), the second irrational of the super-Fibonacci spiral."""


def tilde(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix [v~] with [v~] w = v x w."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def dcm_from_quaternion(q: np.ndarray) -> np.ndarray:
    """[BN] of the scalar-first Euler parameters q_BN (normalised here)."""
    q = np.asarray(q, dtype=float) / np.linalg.norm(q)
    q0, qv = q[0], q[1:]
    return (q0 * q0 - qv @ qv) * np.eye(3) + 2.0 * np.outer(qv, qv) - 2.0 * q0 * tilde(qv)


def quaternion_from_dcm(C: np.ndarray) -> np.ndarray:
    """Scalar-first q_BN with q0 >= 0 of a rotation matrix [BN] (Shepperd's method)."""
    t = np.trace(C)
    four_sq = np.array([1.0 + t, 1.0 + 2 * C[0, 0] - t, 1.0 + 2 * C[1, 1] - t,
                        1.0 + 2 * C[2, 2] - t])
    i = int(np.argmax(four_sq))
    qi = 0.5 * np.sqrt(four_sq[i])
    # Off-diagonal sums and differences of C give 4 qi qj for every j.
    d = np.array([C[1, 2] - C[2, 1], C[2, 0] - C[0, 2], C[0, 1] - C[1, 0]])
    s = np.array([C[0, 1] + C[1, 0], C[1, 2] + C[2, 1], C[2, 0] + C[0, 2]])
    if i == 0:
        q = np.array([qi, d[0], d[1], d[2]]) / np.array([1.0, 4 * qi, 4 * qi, 4 * qi])
    elif i == 1:
        q = np.array([d[0], 4 * qi * qi, s[0], s[2]]) / (4 * qi)
    elif i == 2:
        q = np.array([d[1], s[0], 4 * qi * qi, s[1]]) / (4 * qi)
    else:
        q = np.array([d[2], s[2], s[1], 4 * qi * qi]) / (4 * qi)
    q = q / np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def mrp_from_quaternion(q: np.ndarray) -> np.ndarray:
    """MRP sigma (|sigma| <= 1, the Basilisk shadow-set choice) of scalar-first q."""
    q = np.asarray(q, dtype=float) / np.linalg.norm(q)
    if q[0] < 0:
        q = -q
    return q[1:] / (1.0 + q[0])


def compose(q_FB: np.ndarray, q_BN: np.ndarray) -> np.ndarray:
    """q_FN with [FN] = [FB][BN], scalar-first Euler parameters (Schaub and Junkins)."""
    a0, a1, a2, a3 = q_FB
    left = np.array([[a0, -a1, -a2, -a3], [a1, a0, a3, -a2], [a2, -a3, a0, a1],
                     [a3, a2, -a1, a0]])
    return left @ np.asarray(q_BN, dtype=float)


def prv(e: np.ndarray, psi: float) -> np.ndarray:
    """Passive principal rotation by psi (rad) about unit axis e (paper Eq. 10)."""
    c, s = np.cos(psi), np.sin(psi)
    return c * np.eye(3) + (1.0 - c) * np.outer(e, e) - s * tilde(e)


def prv_derivative(e: np.ndarray, psi: float) -> np.ndarray:
    """d PRV(e, psi) / d psi, per rad."""
    c, s = np.cos(psi), np.sin(psi)
    return -s * np.eye(3) + s * np.outer(e, e) - c * tilde(e)


def angle_between(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) between two vectors, accurate near 0 and pi."""
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b))


def attitude_distance(q1: np.ndarray, q2: np.ndarray) -> float:
    """Principal angle (rad) of the rotation between the attitudes of two quaternions.

    From the chord: |q1 - q2| = 2 sin(angle / 4) on the same hemisphere, exact near zero.
    """
    q1 = q1 / np.linalg.norm(q1)
    q2 = q2 / np.linalg.norm(q2)
    if q1 @ q2 < 0:
        q2 = -q2
    return float(4.0 * np.arcsin(min(1.0, 0.5 * np.linalg.norm(q1 - q2))))


def cosine_form(W: np.ndarray) -> np.ndarray:
    """Symmetric 4x4 M with q^T M q = trace(W^T C(q)) for every unit quaternion q.

    For W = u v^T this is the requirement cosine u . C v (Eq. 1); for W = [BN] it is
    trace(C BN^T). It follows from C(q) = (q0^2 - qv.qv) I + 2 qv qv^T - 2 q0 [qv~].
    """
    tr = np.trace(W)
    w = np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    M = np.empty((4, 4))
    M[0, 0] = tr
    M[0, 1:] = M[1:, 0] = -w
    M[1:, 1:] = W + W.T - tr * np.eye(3)
    return M


def super_fibonacci(n: int) -> np.ndarray:
    """n unit quaternions (n, 4) spread evenly over SO(3): the super-Fibonacci spiral."""
    s = np.arange(n) + 0.5
    r = np.sqrt(s / n)
    R = np.sqrt(1.0 - s / n)
    alpha = 2.0 * np.pi * s / np.sqrt(2.0)
    beta = 2.0 * np.pi * s / SUPER_FIBONACCI_PSI
    return np.stack([r * np.sin(alpha), r * np.cos(alpha), R * np.sin(beta), R * np.cos(beta)],
                    axis=1)


def shortest_arc(w_B: np.ndarray, u_B: np.ndarray) -> np.ndarray:
    """Quaternion q_XB of the smallest rotation with C(q_XB) w_B = u_B (unit vectors).

    Within 90 degrees, the half-angle form (1 + w.u, -(w x u)) normalised. Beyond, where that
    form cancels, a half turn about the same axis (made exactly perpendicular to w) takes w to
    -w exactly and the half-angle form finishes from -w: the alignment stays exact to rounding
    even for nearly antiparallel vectors.
    """
    d = float(w_B @ u_B)
    if d >= 0.0:
        q = np.concatenate([[1.0 + d], -np.cross(w_B, u_B)])
        return q / np.linalg.norm(q)
    axis = np.cross(w_B, u_B)
    if np.linalg.norm(axis) < 1e-12:
        axis = np.cross(w_B, np.eye(3)[int(np.argmin(np.abs(w_B)))])
    axis = axis - (axis @ w_B) * w_B
    flip = np.concatenate([[0.0], axis / np.linalg.norm(axis)])
    return compose(shortest_arc(-w_B, u_B), flip)


def aligned_quaternion(u_B: np.ndarray, v_N: np.ndarray, BN: np.ndarray) -> np.ndarray:
    """q_RN of the smallest rotation of BN with u_B = [RN] v_N, by quaternion composition."""
    q_RB = shortest_arc(BN @ v_N, u_B)
    q = compose(q_RB, quaternion_from_dcm(BN))
    return q / np.linalg.norm(q)
