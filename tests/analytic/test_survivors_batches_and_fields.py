"""The public functions on batches, single scenarios and bad input: Algorithm 1 over a batch
gives each scenario's two roots of Eq. (17) (t = tan(psi / 2), by numpy's polynomial roots),
each coefficient's bad value is named by that coefficient, a set of several arcs prints as its
docstring says, the numpy path and the compiled kernel give every field of the Reference the
same type, and one power-first scenario reports the incidence of the attitude it returns."""

from __future__ import annotations

import numpy as np
import pytest

import analytic as an
from analytic.reference import _reference
from conftest import random_dcms, random_units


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
    # f constant (A = C, B = 0): both entries 0, as documented
    np.testing.assert_array_equal(an.optimal_pra([0.5, -0.3], 0.0, [0.5, -0.3]), np.zeros((2, 2)))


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


def _power_first(rng, n):
    a, s = random_units(rng, n), random_units(rng, n)
    return random_dcms(rng, n), [an.Power(a, s, rng.uniform(0.0, 0.3, n)),
                                 an.Align(random_units(rng, n), random_units(rng, n)),
                                 an.KeepOut(random_units(rng, n), random_units(rng, n),
                                           rng.uniform(0.5, 2.0, n))]


def test_both_paths_give_every_field_the_same_type(rng):
    """The numpy path and the compiled kernel fill one record: the same dtype per field, in
    both orders (power first: some alignments relaxed)."""
    BN, reqs = _power_first(rng, 30)
    for order in (reqs, [reqs[1], reqs[0], reqs[2]]):
        fast, slow = an.reference(BN, order), _reference(BN, order, None, compiled=False)
        for name, x in vars(fast).items():
            if isinstance(x, np.ndarray):
                assert getattr(slow, name).dtype == x.dtype, name
        if order is reqs:
            assert np.any(slow.case[:, 1] == an.Case.ALIGN_RELAXED)


def test_one_power_first_scenario_reports_its_incidence(rng):
    """gamma = arcsin |a . RN s| of the attitude returned, for one scenario of either order."""
    BN, reqs = _power_first(rng, 5)
    for k in range(5):
        one = [type(r)(*(np.asarray(x)[k] for x in vars(r).values())) for r in reqs]
        for order in (one, [one[1], one[0], one[2]]):
            ref = an.reference(BN[k], order)
            a, s = one[0].u_B, one[0].v_N
            assert ref.gamma == pytest.approx(np.arcsin(abs(a @ ref.RN @ s)), abs=1e-9)
