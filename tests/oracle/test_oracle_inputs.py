"""Bad input raises oracle.InputError naming the field; good input is normalised."""

from __future__ import annotations

import numpy as np
import pytest

import oracle
from oracle import InputError, Problem, Requirement

R = Requirement
Z = [0.0, 0.0, 1.0]
X = [1.0, 0.0, 0.0]


def test_vectors_are_normalised_and_bounds_follow_the_kind():
    r = R.power([0, 0, 2.0], [3.0, 4.0, 0], 0.25)
    assert np.allclose(r.u_B, Z) and np.allclose(r.v_N, [0.6, 0.8, 0])
    assert (r.lo, r.hi, r.parameter) == (-0.25, 0.25, 0.25)
    assert (R.align(Z, X).lo, R.align(Z, X).hi) == (1.0, 1.0)
    assert R.keep_in(Z, X, np.pi / 3).lo == pytest.approx(0.5)
    assert R.keep_out(Z, X, np.pi / 3).hi == pytest.approx(0.5)
    tiny = R.align([1e-300, 0, 0], [0, 1e300, 0])
    assert np.allclose(tiny.u_B, X) and np.allclose(tiny.v_N, [0, 1, 0])


@pytest.mark.parametrize(("make", "field"), [
    (lambda: R.align([0, 0, 0], X), "u_B"),
    (lambda: R.align(Z, [np.nan, 0, 1]), "v_N"),
    (lambda: R.align(Z, [1, 0]), "v_N"),
    (lambda: R.align("up", X), "u_B"),
    (lambda: R.power(Z, X, 1.5), "K"),
    (lambda: R.power(Z, X, -0.1), "K"),
    (lambda: R.power(Z, X, np.inf), "K"),
    (lambda: R.power(Z, X, [0.1, 0.2]), "K"),
    (lambda: R.keep_in(Z, X, -0.1), "theta"),
    (lambda: R.keep_out(Z, X, 3.2), "theta"),
    (lambda: R("cone", Z, X, -1.0, 1.0), "kind"),
    (lambda: R("keep_in", Z, [0, 0, 0], 0.5, 1.0), "v_N"),
    (lambda: R("keep_in", Z, X, 0.5, 0.2), "lo"),
    (lambda: R("power", Z, X, -1.5, 0.2), "lo"),
    (lambda: Problem([], np.eye(3)), "requirements"),
    (lambda: Problem(R.align(Z, X), np.eye(3)), "requirements"),
    (lambda: Problem([R.align(Z, X), "power"], np.eye(3)), "requirements[1]"),
    (lambda: Problem([R.align(Z, X)], np.eye(3) * 2), "BN"),
    (lambda: Problem([R.align(Z, X)], np.diag([1.0, 1.0, -1.0])), "BN"),
    (lambda: Problem([R.align(Z, X)], np.eye(2)), "BN"),
    (lambda: Problem([R.align(Z, X)], np.full((3, 3), np.nan)), "BN"),
])
def test_bad_input_names_the_field(make, field):
    with pytest.raises(InputError) as info:
        make()
    assert info.value.field == field
    assert isinstance(info.value, ValueError)
    assert field in str(info.value)


def problem(first_align: bool = True) -> Problem:
    reqs = [R.align(Z, X), R.power(X, Z, 0.1)]
    return Problem(reqs if first_align else reqs[::-1], np.eye(3))


@pytest.mark.parametrize(("call", "field"), [
    (lambda: oracle.solve("problem"), "problem"),
    (lambda: oracle.solve(problem(), starts=-1), "starts"),
    (lambda: oracle.solve(problem(), starts=2.5), "starts"),
    (lambda: oracle.solve(problem(), hold_tol=np.nan), "hold_tol"),
    (lambda: oracle.solve(problem(), cert_tol=-1.0), "cert_tol"),
    (lambda: oracle.sample(problem(first_align=False)), "problem"),
    (lambda: oracle.sample(problem(), grid=3), "grid"),
    (lambda: oracle.sample(None), "problem"),
    (lambda: oracle.extrema(problem(first_align=False), 1), "problem"),
    (lambda: oracle.extrema(problem(), 0), "index"),
    (lambda: oracle.extrema(problem(), 2), "index"),
    (lambda: oracle.extrema(problem(), True), "index"),
    (lambda: oracle.extrema(problem(), 1, starts=-2), "starts"),
])
def test_bad_options_name_the_field(call, field):
    with pytest.raises(InputError) as info:
        call()
    assert info.value.field == field


def test_nearly_orthonormal_attitude_is_accepted():
    BN = np.eye(3) + 1e-12
    assert Problem([R.align(Z, X)], BN).BN.shape == (3, 3)
