"""Validation and normalisation of inputs at the package boundary."""

from __future__ import annotations

import numpy as np

from analytic import kernels
from analytic.errors import InputError

ORTHONORMAL_TOL = 1e-9
"""Largest entry of |BN BN^T - I| accepted for an attitude given as a DCM."""
FLOAT64 = np.dtype(np.float64)
"""numpy's float64 dtype (arrays of it need no conversion)."""


def as_float(x: object, field: str, finite: bool = True) -> np.ndarray:
    """`x` as a float64 array, finite unless `finite` is False, or InputError naming `field`."""
    if type(x) is np.ndarray and x.dtype is FLOAT64:  # already one: nothing to convert
        a = x
    elif isinstance(x, float):  # a Python float or numpy float64
        a = np.asarray(x)
    else:
        a = _converted(x, field)
    if finite and not np.all(np.isfinite(a)):
        raise InputError(field, "must be finite (found NaN or infinity)")
    return a


def _converted(x: object, field: str) -> np.ndarray:
    """`x` converted to a float64 array, or InputError naming `field`."""
    try:
        raw = np.asarray(x)
        if raw.dtype.kind in "USV":  # numpy would parse text as numbers
            raise TypeError(f"text of dtype {raw.dtype}")
        a = raw.astype(np.float64, copy=False)
    except (TypeError, ValueError) as exc:
        raise InputError(field, f"expected numbers, got {x!r}") from exc
    return a


def vector_array(v: object, field: str, finite: bool = True) -> np.ndarray:
    """Float64 vectors (..., 3) (finite unless `finite` is False), or InputError."""
    a = as_float(v, field, finite)
    if a.ndim == 0 or a.shape[-1] != 3:
        raise InputError(field, f"expected vectors of shape (..., 3), got shape {a.shape}")
    return a


def matrix_array(M: object, field: str, finite: bool = True) -> np.ndarray:
    """Float64 matrices (..., 3, 3) (finite unless `finite` is False), or InputError."""
    a = as_float(M, field, finite)
    if a.ndim < 2 or a.shape[-2:] != (3, 3):
        raise InputError(field, f"expected matrices of shape (..., 3, 3), got shape {a.shape}")
    return a


def unit_vectors(v: object, field: str) -> np.ndarray:
    """Unit vectors (..., 3) from any finite non-zero vectors, overflow- and underflow-free."""
    a = vector_array(v, field)
    flat = np.ascontiguousarray(a.reshape(-1, 3))
    out = np.empty_like(flat)
    if kernels.unit_rows(flat, out):
        raise InputError(field, "zero vector has no direction")
    return out.reshape(a.shape)


def angles(x: object, field: str, low: float, high: float) -> np.ndarray:
    """Finite values in [low, high], or InputError naming `field`."""
    a = as_float(x, field)
    if np.any((a < low) | (a > high)):
        raise InputError(field, f"must lie in [{low:g}, {high:g}], got {a[(a < low) | (a > high)]}")
    return a


def dcm(BN: object, field: str = "BN") -> np.ndarray:
    """A proper orthonormal DCM (..., 3, 3) within ORTHONORMAL_TOL, or InputError."""
    a = matrix_array(BN, field)
    if a.size == 0:
        return a
    err, det = kernels.dcm_defects(np.ascontiguousarray(a.reshape(-1, 3, 3)))
    if err > ORTHONORMAL_TOL:
        raise InputError(field, f"not orthonormal (|BN BN^T - I| up to {err:.3g})")
    if det < 0:
        raise InputError(field, "not a rotation (determinant -1)")
    return a
