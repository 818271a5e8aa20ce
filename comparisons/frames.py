"""Attitude conversions of the harness (docs/architecture.md conventions), on one attitude.

DCMs are `[XY]` (maps Y components to X components). MRPs `sigma_BN` take the shadow set with
|sigma| <= 1. Quaternions are scalar first, `q0 = cos(Phi/2)`. Angles in radians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from comparisons.errors import InputError

Vec3 = tuple[float, float, float]
Rows = tuple[Vec3, Vec3, Vec3]
"""A 3-vector and a 3 x 3 matrix (its rows) as Python floats: for one vector at a time, plain
float arithmetic is several times faster than numpy's calls on tiny arrays."""


def vec3(v: Sequence[float] | np.ndarray) -> Vec3:
    """The three components of v as floats."""
    x, y, z = v.tolist() if isinstance(v, np.ndarray) else v
    return float(x), float(y), float(z)


def dot(x: Vec3, y: Vec3) -> float:
    """x . y"""
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


def cross(x: Vec3, y: Vec3) -> Vec3:
    """x cross y"""
    return (x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0])


def apply(M: Rows, v: Vec3) -> Vec3:
    """M v for M given by its rows (a DCM [XY] maps Y components to X components)."""
    return dot(M[0], v), dot(M[1], v), dot(M[2], v)


def unit(v: np.ndarray) -> tuple[np.ndarray, float]:
    """(v / |v|, |v|) for a finite vector of any magnitude: scaled by its largest component
    before the norm, so that neither |v|^2 overflows (1e200) nor underflows (1e-170). A zero
    vector gives (v, 0.0)."""
    v = np.asarray(v, dtype=float)
    scale = float(np.max(np.abs(v)))
    if scale == 0.0:
        return v, 0.0
    w = v / scale
    n = float(np.linalg.norm(w))
    return w / n, n * scale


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


def _quat(C: Rows) -> list[float]:
    """Shepperd's method on the rows of C: a scalar-first quaternion with q0 >= 0, not yet
    normalised (its norm is 1 to rounding)."""
    (c00, c01, c02), (c10, c11, c12), (c20, c21, c22) = C
    tr = c00 + c11 + c22
    b2 = (0.25 * (1.0 + tr), 0.25 * (1.0 + 2 * c00 - tr), 0.25 * (1.0 + 2 * c11 - tr),
          0.25 * (1.0 + 2 * c22 - tr))
    d0, d1, d2 = c12 - c21, c20 - c02, c01 - c10
    s0, s1, s2 = c01 + c10, c20 + c02, c12 + c21
    # 4 b_i b_j for i != j: row i of this table gives the others from the largest b_i
    products = ((0.0, d0, d1, d2), (d0, 0.0, s0, s1), (d1, s0, 0.0, s2), (d2, s1, s2, 0.0))
    i = max(range(4), key=b2.__getitem__)
    bi = math.sqrt(b2[i])
    b = [bi if j == i else 0.25 * products[i][j] / bi for j in range(4)]
    return [-x for x in b] if b[0] < 0.0 else b


def dcm_to_quat(C: np.ndarray) -> np.ndarray:
    """DCM to scalar-first quaternion with q0 >= 0 (Shepperd's method, accurate at any angle)."""
    b = np.array(_quat(np.asarray(C, dtype=float).tolist()))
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
    u, n = unit(s)
    return -u / n if n > 1.0 else s


def rotation_angle(C: np.ndarray | Rows) -> float:
    """Principal rotation angle of a DCM in [0, pi], rad (from its quaternion, accurate near 0)."""
    q0, q1, q2, q3 = _quat(np.asarray(C, dtype=float).tolist() if isinstance(C, np.ndarray)
                           else C)
    return 2.0 * math.atan2(math.hypot(q1, q2, q3), abs(q0))


def angle_about(C: np.ndarray, e: np.ndarray) -> float:
    """Angle phi in [-pi, pi] (rad) with C = PRV(e, phi) for a DCM C that rotates about unit e."""
    e = np.asarray(e, dtype=float)
    anti = 0.5 * np.array([C[1, 2] - C[2, 1], C[2, 0] - C[0, 2], C[0, 1] - C[1, 0]])
    return float(np.arctan2(e @ anti, 0.5 * (np.trace(C) - 1.0)))


def vector_angle(u: Sequence[float] | np.ndarray, w: Sequence[float] | np.ndarray) -> float:
    """Angle between two vectors in [0, pi], rad: atan2(|u x w|, u . w), exact near 0 and pi."""
    u, w = vec3(u), vec3(w)
    return math.atan2(math.hypot(*cross(u, w)), dot(u, w))


# --------------------------------------------------------------------------------- Attitude

ORTHONORMAL_TOL = 1e-9
"""Largest entry of |C C^T - I| that Attitude.from_dcm accepts as a rotation matrix."""


def _finite(value: Any, shape: tuple[int, ...], field: str) -> np.ndarray:
    """value as a float array of the given shape, finite, else InputError naming field."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, f"expected numbers of shape {shape}, got {value!r}") from None
    if a.shape != shape:
        raise InputError(field, f"expected shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(field, f"must be finite, got {a.tolist()!r}")
    return a


def _pair(pair: str) -> str:
    if not (isinstance(pair, str) and len(pair) == 2 and pair.isalpha() and pair.isupper()):
        raise InputError("pair", f"expected two frame letters such as 'BN', got {pair!r}")
    return pair


class Attitude:
    """One attitude of frame X relative to frame Y, whatever representation built it.

    Build it with a `from_*` constructor and read it back with the matching property or
    method: the DCM `[XY]` (`v_X = dcm @ v_Y`), the MRP `sigma_XY` (shadow set, |sigma| <= 1),
    the quaternion (scalar first by default) and a scipy `Rotation`. `pair` names the frames,
    `"BN"` for the body relative to inertial, `"RN"` for a reference attitude.

    The scipy convention differs in one place only: `Rotation.as_matrix()` of the rotation
    that carries Y's axes onto X's is the transpose `[XY]^T`, while its quaternion is the
    same one, written scalar last. `from_scipy` and `as_scipy` apply that once, here.

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation
    >>> att = Attitude.from_quat([0.0, 0.0, 0.0, 1.0], scalar_first=True)  # 180 deg about z
    >>> att
    Attitude.from_mrp([0.0, 0.0, 1.0], pair='BN')
    >>> att.quat(scalar_first=False).tolist()
    [0.0, 0.0, 1.0, 0.0]
    >>> r = Rotation.from_rotvec([0.0, 0.0, 0.5])   # carries N's axes onto B's
    >>> bool(np.allclose(Attitude.from_scipy(r).dcm, r.as_matrix().T))
    True
    >>> bool(np.allclose(Attitude.from_scipy(r).as_scipy().as_quat(), r.as_quat()))
    True
    """

    __slots__ = ("_dcm", "pair")

    def __init__(self, dcm: np.ndarray, pair: str = "BN") -> None:
        """Prefer the from_* constructors; this one takes a DCM already checked."""
        self._dcm = np.array(dcm, dtype=float)
        self._dcm.setflags(write=False)
        self.pair = _pair(pair)

    @classmethod
    def from_dcm(cls, dcm: Sequence[Sequence[float]] | np.ndarray, pair: str = "BN") -> Attitude:
        """From the direction cosine matrix [XY] (rows: X's axes in Y components).

        A matrix that is not a rotation (|C C^T - I| > ORTHONORMAL_TOL or det < 0) raises
        InputError("dcm").
        """
        C = _finite(dcm, (3, 3), "dcm")
        err = float(np.max(np.abs(C @ C.T - np.eye(3))))
        if err > ORTHONORMAL_TOL or np.linalg.det(C) < 0.0:
            raise InputError("dcm", f"must be a rotation matrix (|C C^T - I| = {err:.3g}, "
                             "det > 0)")
        return cls(C, pair)

    @classmethod
    def from_mrp(cls, sigma: Sequence[float] | np.ndarray, pair: str = "BN") -> Attitude:
        """From the modified Rodrigues parameters sigma_XY = tan(Phi/4) e, any set (shadow or
        not)."""
        return cls(mrp_to_dcm(_finite(sigma, (3,), "sigma")), pair)

    @classmethod
    def from_quat(cls, q: Sequence[float] | np.ndarray, scalar_first: bool = True,
                  pair: str = "BN") -> Attitude:
        """From a quaternion, normalised on the way in.

        scalar_first=True: q = (q0, q1, q2, q3) with q0 = cos(Phi/2), the Euler parameters
        of Schaub and Junkins (this project's order). scalar_first=False: q = (q1, q2, q3, q0),
        scipy's default order.
        """
        q = _finite(q, (4,), "q")
        n = float(np.linalg.norm(q))
        if not n > 1e-300:
            raise InputError("q", "must be a non-zero quaternion")
        q = q / n
        return cls(quat_to_dcm(q if scalar_first else np.roll(q, 1)), pair)

    @classmethod
    def from_scipy(cls, rotation: Any, pair: str = "BN") -> Attitude:
        """From a scipy Rotation that carries Y's axes onto X's: [XY] = as_matrix().T."""
        return cls(np.asarray(rotation.as_matrix(), dtype=float).T, pair)

    @property
    def dcm(self) -> np.ndarray:
        """The DCM [XY] (read-only), v_X = dcm @ v_Y."""
        return self._dcm

    @property
    def mrp(self) -> np.ndarray:
        """The MRP sigma_XY with |sigma| <= 1."""
        return dcm_to_mrp(self._dcm)

    def quat(self, scalar_first: bool = True) -> np.ndarray:
        """The unit quaternion with non-negative scalar part: (q0, q1, q2, q3) when
        scalar_first, else (q1, q2, q3, q0) as scipy orders it."""
        q = dcm_to_quat(self._dcm)
        return q if scalar_first else np.roll(q, -1)

    def as_scipy(self) -> Any:
        """The scipy Rotation carrying Y's axes onto X's (its as_matrix() is dcm.T)."""
        from scipy.spatial.transform import Rotation

        return Rotation.from_quat(self.quat(scalar_first=False))

    def __repr__(self) -> str:
        return f"Attitude.from_mrp({self.mrp.tolist()!r}, pair={self.pair!r})"
