"""Requirements (the paper's Eq. 1, lo <= u_B . [RN] v_N <= hi) and problems, validated."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from oracle.attitude import cosine_form
from oracle.errors import InputError

KINDS = ("align", "power", "keep_in", "keep_out")
ORTHONORMAL_TOL = 1e-9
"""Largest entry of |BN BN^T - I| accepted for the current attitude."""


def finite_array(x: object, field: str) -> np.ndarray:
    """`x` as a finite float array, or InputError naming `field`."""
    try:
        raw = np.asarray(x)
        if raw.dtype.kind in "USV":  # numpy would parse text as numbers
            raise TypeError(f"text of dtype {raw.dtype}")
        a = raw.astype(float, copy=False)
    except (TypeError, ValueError) as exc:
        raise InputError(field, f"expected numbers, got {x!r}") from exc
    if not np.all(np.isfinite(a)):
        raise InputError(field, "must be finite (found NaN or infinity)")
    return a


def unit_vector(x: object, field: str) -> np.ndarray:
    """A unit 3-vector from any finite non-zero 3-vector, or InputError naming `field`."""
    a = finite_array(x, field)
    if a.shape != (3,):
        raise InputError(field, f"expected a 3-vector, got shape {a.shape}")
    scale = np.max(np.abs(a))
    if scale == 0.0:
        raise InputError(field, "zero vector has no direction")
    a = a / scale
    return a / np.linalg.norm(a)


def scalar_in(x: object, field: str, low: float, high: float) -> float:
    """A finite float in [low, high], or InputError naming `field`."""
    a = finite_array(x, field)
    if a.shape != ():
        raise InputError(field, f"expected a scalar, got shape {a.shape}")
    if not low <= float(a) <= high:
        raise InputError(field, f"must lie in [{low:g}, {high:g}], got {float(a):g}")
    return float(a)


def rotation_matrix(x: object, field: str = "BN") -> np.ndarray:
    """A proper orthonormal 3x3 DCM within ORTHONORMAL_TOL, or InputError naming `field`."""
    a = finite_array(x, field)
    if a.shape != (3, 3):
        raise InputError(field, f"expected a 3x3 matrix, got shape {a.shape}")
    err = float(np.max(np.abs(a @ a.T - np.eye(3))))
    if err > ORTHONORMAL_TOL:
        raise InputError(field, f"not orthonormal (|BN BN^T - I| up to {err:.3g})")
    if np.linalg.det(a) < 0:
        raise InputError(field, "not a rotation (determinant -1)")
    return a


@dataclass(frozen=True, eq=False)
class Requirement:
    """One pointing requirement, lo <= u_B . [RN] v_N <= hi (paper Eq. 1).

    kind: "align" (Eq. 2, c = 1), "power" (Eq. 3, |c| <= K), "keep_in" (Eq. 5, c >= cos theta),
    "keep_out" (c <= cos theta); u_B: body unit vector (B frame); v_N: inertial unit vector
    (N frame); lo, hi: bounds on the cosine; parameter: K for power, theta (rad) for cones.
    Build with the constructors; direct construction is validated the same way, and u_B, v_N
    become unit numpy vectors.
    """

    kind: str
    u_B: np.ndarray
    v_N: np.ndarray
    lo: float
    hi: float
    parameter: float | None = None

    def __post_init__(self) -> None:
        # Direct construction gets the same checks as the constructors.
        if self.kind not in KINDS:
            raise InputError("kind", f"must be one of {', '.join(KINDS)}, got {self.kind!r}")
        object.__setattr__(self, "u_B", unit_vector(self.u_B, "u_B"))
        object.__setattr__(self, "v_N", unit_vector(self.v_N, "v_N"))
        lo, hi = scalar_in(self.lo, "lo", -1.0, 1.0), scalar_in(self.hi, "hi", -1.0, 1.0)
        if lo > hi:
            raise InputError("lo", f"must not exceed hi ({lo:g} > {hi:g})")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    @staticmethod
    def align(u_B: object, v_N: object) -> Requirement:
        """Alignment u_B = [RN] v_N (Eq. 2), e.g. thrust axis h1_B on hR1_N."""
        return Requirement("align", u_B, v_N, 1.0, 1.0)

    @staticmethod
    def power(u_B: object, v_N: object, K: object) -> Requirement:
        """Sun incidence |a_B . [RN] s_N| <= K = sin(gamma_max), K in [0, 1] (Eqs. 3, 24).

        Examples
        --------
        >>> r = Requirement.power([0, 1, 0], [1, 0, 0], K=0.1)
        >>> r.kind, r.lo, r.hi
        ('power', -0.1, 0.1)
        >>> try:
        ...     Requirement.power([0, 1, 0], [1, 0, 0], K=2)
        ... except InputError as err:
        ...     err.field
        'K'
        """
        k = scalar_in(K, "K", 0.0, 1.0)
        return Requirement("power", u_B, v_N, -k, k, k)

    @staticmethod
    def keep_in(u_B: object, v_N: object, theta: object) -> Requirement:
        """Keep-in cone u_B . [RN] v_N >= cos(theta), half-angle theta in [0, pi] rad (Eq. 5)."""
        t = scalar_in(theta, "theta", 0.0, np.pi)
        return Requirement("keep_in", u_B, v_N,
                           float(np.cos(t)), 1.0, t)

    @staticmethod
    def keep_out(u_B: object, v_N: object, theta: object) -> Requirement:
        """Keep-out cone u_B . [RN] v_N <= cos(theta), half-angle theta in [0, pi] rad."""
        t = scalar_in(theta, "theta", 0.0, np.pi)
        return Requirement("keep_out", u_B, v_N,
                           -1.0, float(np.cos(t)), t)

    def cosine(self, RN: np.ndarray) -> float:
        """c = u_B . [RN] v_N, dimensionless."""
        return float(self.u_B @ RN @ self.v_N)

    def violation(self, RN: np.ndarray) -> float:
        """max(0, lo - c, c - hi) at attitude [RN] (for align, 1 - c)."""
        return violation(self.cosine(RN), self.lo, self.hi)

    def form(self) -> np.ndarray:
        """The 4x4 M with c = q^T M q for the unit quaternion q of [RN]."""
        return cosine_form(np.outer(self.u_B, self.v_N))

    def to_dict(self) -> dict:
        """JSON-serialisable description."""
        return {"kind": self.kind, "u_B": self.u_B.tolist(), "v_N": self.v_N.tolist(),
                "lo": self.lo, "hi": self.hi, "parameter": self.parameter}


def violation(c: float | np.ndarray, lo: float, hi: float) -> float | np.ndarray:
    """max(0, lo - c, c - hi), elementwise."""
    return np.maximum(0.0, np.maximum(lo - c, c - hi))


@dataclass(frozen=True, eq=False)
class Problem:
    """An ordered list of requirements (priority order) and the current attitude [BN]."""

    requirements: tuple[Requirement, ...]
    BN: np.ndarray

    def __init__(self, requirements: Sequence[Requirement], BN: object) -> None:
        if isinstance(requirements, Requirement) or not isinstance(requirements, Sequence):
            raise InputError("requirements", "expected a sequence of oracle.Requirement")
        if len(requirements) == 0:
            raise InputError("requirements", "at least one requirement is needed")
        for i, r in enumerate(requirements):
            if not isinstance(r, Requirement) or r.kind not in KINDS:
                raise InputError(f"requirements[{i}]", f"not an oracle.Requirement: {r!r}")
        object.__setattr__(self, "requirements", tuple(requirements))
        object.__setattr__(self, "BN", rotation_matrix(BN, "BN"))

    @property
    def aligned_first(self) -> bool:
        """Whether the top-priority requirement is an alignment (the psi circle exists)."""
        return self.requirements[0].kind == "align"

    def violations(self, RN: np.ndarray) -> np.ndarray:
        """Violation of every requirement at [RN], in priority order."""
        return np.array([r.violation(RN) for r in self.requirements])
