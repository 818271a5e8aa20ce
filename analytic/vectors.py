"""Small batched 3-vector operations on (..., 3) arrays, written out for speed."""

from __future__ import annotations

import numpy as np


def dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """x . y over the last axis."""
    return x[..., 0] * y[..., 0] + x[..., 1] * y[..., 1] + x[..., 2] * y[..., 2]


def cross(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """x x y over the last axis."""
    x0, x1, x2 = x[..., 0], x[..., 1], x[..., 2]
    y0, y1, y2 = y[..., 0], y[..., 1], y[..., 2]
    return np.stack([x1 * y2 - x2 * y1, x2 * y0 - x0 * y2, x0 * y1 - x1 * y0], -1)


def norm(x: np.ndarray) -> np.ndarray:
    """|x| over the last axis."""
    return np.sqrt(dot(x, x))


def matvec(M: np.ndarray, v: np.ndarray) -> np.ndarray:
    """M v for matrices (..., 3, 3) and vectors (..., 3)."""
    return (M @ v[..., None])[..., 0]


def tmatvec(M: np.ndarray, v: np.ndarray) -> np.ndarray:
    """M^T v for matrices (..., 3, 3) and vectors (..., 3)."""
    return (v[..., None, :] @ M)[..., 0, :]
