"""The public functions of Sections 3 and 4 on batches and on bad input: Algorithm 1 over a
batch gives each scenario's two roots of Eq. (17) (t = tan(psi / 2), by numpy's polynomial
roots), each coefficient's bad value is named by that coefficient, and a set of several arcs
prints as its docstring says."""

from __future__ import annotations

import numpy as np
import pytest

import analytic as an


def test_optimal_pra_of_a_batch_is_each_scenarios_pair_of_roots(rng):
    n = 12
    A, B, C = rng.uniform(0.2, 1.0, n), rng.uniform(-2.0, 2.0, n), rng.uniform(-1.0, -0.2, n)
    psi = an.optimal_pra(A, B, C)  # A C < 0: two real roots, Delta > 0
    assert psi.shape == (n, 2)
    for k in range(n):
        roots = np.sort(2.0 * np.arctan(np.roots([A[k], B[k], C[k]]).real))
        np.testing.assert_allclose(np.sort(psi[k]), roots, atol=1e-12)
    grid = an.optimal_pra(A.reshape(3, 4), B.reshape(3, 4), C.reshape(3, 4))
    np.testing.assert_array_equal(grid, psi.reshape(3, 4, 2))


@pytest.mark.parametrize("field", ["D", "E", "F", "Q"])
def test_keepout_space_names_each_bad_coefficient(field):
    args = dict(D=0.1, E=0.2, F=0.3, Q=0.4)
    args[field] = np.nan
    with pytest.raises(an.InputError) as e:
        an.keepout_space(**args)
    assert e.value.field == field


@pytest.mark.parametrize(("call", "field"), [
    *((call, field) for call in ("power_space", "optimal_pra", "critical_k")
      for field in ("A", "B", "C")), ("power_space", "K")])
def test_the_power_functions_name_each_bad_coefficient(call, field):
    args = dict(A=0.1, B=0.2, C=0.3, K=0.4) if call == "power_space" else dict(A=0.1, B=0.2,
                                                                               C=0.3)
    args[field] = "x"
    with pytest.raises(an.InputError) as e:
        getattr(an, call)(**args)
    assert e.value.field == field


def test_a_set_of_two_arcs_prints_each_arc():
    arcs = an.ArcSet.from_arcs([0.0, 3.0], [1.5, 0.5], [True, True])
    assert repr(arcs) == "<ArcSet [(0, 1.5), (3, 3.5)]>"
