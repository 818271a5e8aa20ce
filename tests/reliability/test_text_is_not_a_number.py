"""Text is not a number: analytic and oracle refuse strings where they expect floats."""

import numpy as np
import pytest

import analytic
import oracle

X, Y, Z = [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]


@pytest.mark.parametrize(("make", "field"), [
    (lambda: [analytic.Align(["0", "0", "1"], X)], "requirements[0].u_B"),
    (lambda: [analytic.Align(Z, X), analytic.Power(Y, X, "0.5")], "requirements[1].K"),
    (lambda: [analytic.Align(Z, X), analytic.KeepOut(X, X, b"0.5")], "requirements[1].theta"),
])
def test_analytic_refuses_text_for_numbers(make, field):
    with pytest.raises(analytic.InputError) as info:
        analytic.reference(np.eye(3), make())
    assert info.value.field == field and "expected numbers" in str(info.value)


@pytest.mark.parametrize(("call", "field"), [
    (lambda: oracle.Requirement.power(Y, X, "0.5"), "K"),
    (lambda: oracle.Requirement.align(["0", "0", "1"], X), "u_B"),
    (lambda: oracle.Requirement.keep_in(X, X, b"1"), "theta"),
])
def test_oracle_refuses_text_for_numbers(call, field):
    with pytest.raises(oracle.InputError) as info:
        call()
    assert info.value.field == field and "expected numbers" in str(info.value)
