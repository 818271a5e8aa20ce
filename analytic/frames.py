"""Attitude parameterisations: DCM, scalar-first quaternion, MRP, principal rotation (PRV).

Conventions (docs/architecture.md): `[XY]` maps Y components to X components (`v_B = BN v_N`);
quaternions are scalar-first Euler parameters `q = (q0, q1, q2, q3)` with
`BN = (q0^2 - |q|^2) I + 2 q q^T - 2 q0 [q~]`; MRPs are `sigma = q_vec / (1 + q0)` on the
shadow set with |sigma| <= 1; the principal rotation by `phi` (rad) about unit `e` is the
passive `PRV(e, phi) = cos(phi) I + (1 - cos(phi)) e e^T - sin(phi) [e~]`.
All functions take leading batch axes.

Examples
--------
A quarter turn about z: the passive DCM maps N components to B components, so x_N has the
B components (0, -1, 0); the quaternion, MRP and PRV agree:

>>> import numpy as np
>>> from analytic import frames
>>> BN = frames.prv_to_dcm(np.array([0.0, 0.0, 1.0]), np.pi / 2)
>>> BN.round(12) + 0.0
array([[ 0.,  1.,  0.],
       [-1.,  0.,  0.],
       [ 0.,  0.,  1.]])
>>> q = frames.dcm_to_quat(BN)
>>> q.round(12) + 0.0, bool(np.allclose(frames.quat_to_dcm(q), BN))
(array([0.70710678, 0.        , 0.        , 0.70710678]), True)
>>> sigma = frames.dcm_to_mrp(BN)  # tan(phi / 4) e
>>> sigma.round(12) + 0.0, bool(np.allclose(frames.mrp_to_dcm(sigma), BN))
(array([0.        , 0.        , 0.41421356]), True)
>>> e, phi = frames.dcm_to_prv(BN)
>>> e.round(12) + 0.0, round(float(phi), 12)
(array([0., 0., 1.]), 1.570796326795)

Batches stack on the left:

>>> frames.mrp_to_dcm(np.zeros((4, 2, 3))).shape
(4, 2, 3, 3)
"""

from __future__ import annotations

import numpy as np

from analytic.vectors import dot


def tilde(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix [v~] (..., 3, 3) with [v~] w = v x w."""
    v = np.asarray(v, dtype=np.float64)
    z = np.zeros(v.shape[:-1])
    x, y, w = v[..., 0], v[..., 1], v[..., 2]
    return np.stack(
        [np.stack([z, -w, y], -1), np.stack([w, z, -x], -1), np.stack([-y, x, z], -1)], -2
    )


def quat_to_dcm(q: np.ndarray) -> np.ndarray:
    """DCM (..., 3, 3) of the scalar-first quaternion q (..., 4); q need not be normalised."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q0, v = q[..., 0], q[..., 1:]
    eye = np.broadcast_to(np.eye(3), (*q.shape[:-1], 3, 3))
    return (
        (q0**2 - dot(v, v))[..., None, None] * eye
        + 2.0 * v[..., :, None] * v[..., None, :]
        - 2.0 * q0[..., None, None] * tilde(v)
    )


def dcm_to_quat(C: np.ndarray) -> np.ndarray:
    """Scalar-first quaternion (..., 4) with q0 >= 0 of the DCM C (Shepperd's method)."""
    C = np.asarray(C, dtype=np.float64)
    tr = C[..., 0, 0] + C[..., 1, 1] + C[..., 2, 2]
    # 4 q_i q_j from the DCM; the row with the largest 4 q_i^2 is divided by 2 |q_i|.
    d = [1 + tr, 1 + 2 * C[..., 0, 0] - tr, 1 + 2 * C[..., 1, 1] - tr, 1 + 2 * C[..., 2, 2] - tr]
    a, b = C[..., [1, 2, 0], [2, 0, 1]], C[..., [2, 0, 1], [1, 2, 0]]  # (C12, C20, C01), mirrors
    u01, u02, u03 = (a - b)[..., 0], (a - b)[..., 1], (a - b)[..., 2]
    u23, u13, u12 = (a + b)[..., 0], (a + b)[..., 1], (a + b)[..., 2]
    rows = [(d[0], u01, u02, u03), (u01, d[1], u12, u13), (u02, u12, d[2], u23),
            (u03, u13, u23, d[3])]
    i = np.argmax(np.stack(d, -1), axis=-1)
    pick = [i == k for k in range(4)]
    q = np.stack([np.select(pick, [r[j] for r in rows]) for j in range(4)], -1)
    q /= 2.0 * np.sqrt(np.select(pick, d))[..., None]
    q = np.where(q[..., :1] < 0, -q, q)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_to_mrp(q: np.ndarray) -> np.ndarray:
    """MRP (..., 3) on the shadow set |sigma| <= 1 of the scalar-first quaternion q."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q = np.where(q[..., :1] < 0, -q, q)
    return q[..., 1:] / (1.0 + q[..., :1])


def mrp_to_quat(sigma: np.ndarray) -> np.ndarray:
    """Scalar-first quaternion (..., 4) of the MRP sigma (..., 3)."""
    sigma = np.asarray(sigma, dtype=np.float64)
    s2 = dot(sigma, sigma)[..., None]
    return np.concatenate([(1.0 - s2) / (1.0 + s2), 2.0 * sigma / (1.0 + s2)], axis=-1)


def mrp_to_dcm(sigma: np.ndarray) -> np.ndarray:
    """DCM (..., 3, 3) of the MRP sigma (..., 3)."""
    return quat_to_dcm(mrp_to_quat(sigma))


def dcm_to_mrp(C: np.ndarray) -> np.ndarray:
    """MRP (..., 3) with |sigma| <= 1 of the DCM C (..., 3, 3)."""
    return quat_to_mrp(dcm_to_quat(C))


def prv_to_quat(e: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Scalar-first quaternion of the principal rotation by phi (rad) about unit e."""
    half = 0.5 * np.asarray(phi, dtype=np.float64)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * e], axis=-1)


def prv_to_dcm(e: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """PRV(e, phi) (..., 3, 3): the passive rotation by phi (rad) about unit e (paper Eq. 10)."""
    phi = np.asarray(phi, dtype=np.float64)
    return prv_cos_sin_to_dcm(e, np.cos(phi), np.sin(phi))


def prv_cos_sin_to_dcm(e: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """PRV(e, phi) (..., 3, 3) about unit e from c = cos(phi), s = sin(phi) (paper Eq. 10)."""
    e = np.asarray(e, dtype=np.float64)
    shape = np.broadcast_shapes(e.shape[:-1], np.shape(c), np.shape(s))
    k = 1.0 - c
    x, y, z = e[..., 0], e[..., 1], e[..., 2]
    out = np.empty((*shape, 3, 3))
    out[..., 0, 0], out[..., 1, 1], out[..., 2, 2] = c + k * x * x, c + k * y * y, c + k * z * z
    kxy, kxz, kyz = k * x * y, k * x * z, k * y * z
    out[..., 0, 1], out[..., 1, 0] = kxy + s * z, kxy - s * z
    out[..., 0, 2], out[..., 2, 0] = kxz - s * y, kxz + s * y
    out[..., 1, 2], out[..., 2, 1] = kyz + s * x, kyz - s * x
    return out


def crp_to_dcm(q: np.ndarray) -> np.ndarray:
    """DCM (..., 3, 3) of the classical Rodrigues parameters q = tan(phi/2) e (paper Eq. 10)."""
    q = np.asarray(q, dtype=np.float64)
    qq = dot(q, q)[..., None, None]
    eye = np.broadcast_to(np.eye(3), (*q.shape[:-1], 3, 3))
    return ((1.0 - qq) * eye + 2.0 * q[..., :, None] * q[..., None, :] - 2.0 * tilde(q)) / (
        1.0 + qq
    )


def dcm_to_prv(C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Principal axis e (..., 3) and angle phi in [0, pi] (rad) of C; e = x-axis when phi = 0."""
    q = dcm_to_quat(C)
    s = np.linalg.norm(q[..., 1:], axis=-1)
    phi = 2.0 * np.arctan2(s, q[..., 0])
    e = np.where(s[..., None] > 0, q[..., 1:] / np.where(s > 0, s, 1.0)[..., None], [1.0, 0, 0])
    return e, phi
