"""Shared helpers: random geometry and an independent circle of aligned attitudes (scipy)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation


def unit(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def random_units(rng: np.random.Generator, n: int) -> np.ndarray:
    return unit(rng.normal(size=(n, 3)))


def random_dcms(rng: np.random.Generator, n: int) -> np.ndarray:
    return Rotation.random(n, random_state=rng).as_matrix()


def prv_scipy(e: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """Passive rotation by psi about e, built by scipy (its matrices are active: transpose)."""
    return Rotation.from_rotvec(-np.asarray(psi)[..., None] * e).as_matrix()


def circle_cosines(u_B, v_N, h1_B, DN, psi):
    """u_B . PRV(h1_B, psi) DN v_N on a grid psi (M,) for one scenario, by scipy."""
    RN = prv_scipy(np.broadcast_to(h1_B, (*psi.shape, 3)), psi) @ DN
    return np.einsum("i,mij,j->m", u_B, RN, v_N)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)
