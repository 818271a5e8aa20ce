"""Eqs. (12)-(16), (20), (21) and the general Eq. (1) form on the aligned circle."""

from __future__ import annotations

import numpy as np
import pytest

from analytic.alignment import align_frame, vector_angle
from analytic.coefficients import (
    circle_coefficients,
    keepout_coefficients,
    power_coefficients,
    quadratic_form,
    sinusoid,
)
from conftest import circle_cosines, random_dcms, random_units


def _geometry(rng, n):
    BN = random_dcms(rng, n)
    h1_B, hR1_N = random_units(rng, n), random_units(rng, n)
    u_B, v_N = random_units(rng, n), random_units(rng, n)
    return BN, h1_B, hR1_N, u_B, v_N, align_frame(BN, h1_B, hR1_N)


def test_general_form_equals_direct_cosines_on_the_circle(rng):
    _BN, h1, _hR1, u, v, DN = _geometry(rng, 30)
    m, p, q = circle_coefficients(u, v, h1, DN)
    psi = np.linspace(-np.pi, np.pi, 361)
    for k in range(30):
        truth = circle_cosines(u[k], v[k], h1[k], DN[k], psi)
        np.testing.assert_allclose(m[k] + p[k] * np.cos(psi) + q[k] * np.sin(psi), truth,
                                   atol=1e-14)
        # Eq. (12) rational form in t = tan(psi/2), away from t = infinity
        A, B, C = quadratic_form(m[k], p[k], q[k])
        t = np.tan(psi[1:-1] / 2)
        np.testing.assert_allclose((A * t**2 + B * t + C) / (1 + t**2), truth[1:-1], atol=1e-12)


def test_eq13_and_eq21_are_the_general_form(rng):
    _BN, h1, _hR1, a, s_N, DN = _geometry(rng, 200)
    s_D = np.einsum("nij,nj->ni", DN, s_N)
    A, B, C = power_coefficients(a, s_D, h1)
    np.testing.assert_allclose(np.stack([A, B, C]),
                               np.stack(quadratic_form(*circle_coefficients(a, s_N, h1, DN))),
                               atol=1e-15)
    # Eq. (21) is the keep-in form for the cone axis -s
    D, E, F = keepout_coefficients(a, s_D, h1)
    np.testing.assert_allclose(np.stack([D, E, F]),
                               np.stack(quadratic_form(*circle_coefficients(a, -s_N, h1, DN))),
                               atol=1e-15)


def test_bounds_of_eqs_14_to_16_on_random_geometry(rng):
    _BN, h1, _hR1, a, s, DN = _geometry(rng, 20000)
    A, B, C = quadratic_form(*circle_coefficients(a, s, h1, DN))
    tol = 1e-12
    assert np.all(np.abs(C) <= 1 + tol)
    assert np.all(np.abs(B) <= 2 * np.sqrt(np.maximum(1 - C**2, 0)) + tol)
    assert np.all(B**2 / 2 - C - 2 <= A + tol)
    assert np.all(A <= 2 - C - B**2 / 2 + tol)


def test_sinusoid_is_the_range_of_beta_and_delta(rng):
    _BN, h1, hR1, a, s, DN = _geometry(rng, 2000)
    m, p, q = circle_coefficients(a, s, h1, DN)
    mm, r, psi0 = sinusoid(*quadratic_form(m, p, q))
    beta, delta = vector_angle(a, h1), vector_angle(s, hR1)
    np.testing.assert_allclose(mm, np.cos(beta) * np.cos(delta), atol=1e-14)
    np.testing.assert_allclose(r, np.sin(beta) * np.sin(delta), atol=1e-14)
    np.testing.assert_allclose(mm + r, np.cos(beta - delta), atol=1e-14)
    np.testing.assert_allclose(mm - r, np.cos(beta + delta), atol=1e-14)
    np.testing.assert_allclose(np.cos(psi0) * r, p, atol=1e-14)
    np.testing.assert_allclose(np.sin(psi0) * r, q, atol=1e-14)
    # Delta = B^2 - 4AC = 4 (r^2 - m^2)
    A, B, C = quadratic_form(m, p, q)
    np.testing.assert_allclose(B**2 - 4 * A * C, 4 * (r**2 - mm**2), atol=1e-13)


@pytest.mark.parametrize("shapes", [((), (), ()), ((5,), (), (5,)), ((4, 1), (1, 3), ()),
                                    ((2, 3), (2, 3), (2, 3))])
def test_sinusoid_broadcasts_and_reproduces_the_quadratic_form(rng, shapes):
    A, B, C = (rng.uniform(-1.0, 1.0, s) if s else float(rng.uniform(-1.0, 1.0))
               for s in shapes)
    m, r, psi0 = sinusoid(A, B, C)
    shape = np.broadcast_shapes(*shapes)
    assert m.shape == r.shape == psi0.shape == shape
    assert np.all(r >= 0.0) and np.all(np.abs(psi0) <= np.pi)
    for psi in np.linspace(-3.0, 3.0, 7):  # t = tan(psi/2) finite
        t = np.tan(psi / 2.0)
        np.testing.assert_allclose(m + r * np.cos(psi - psi0),
                                   (A * t**2 + B * t + C) / (1.0 + t**2), atol=1e-14)
