"""Bad input raises analytic.InputError naming the field; extreme magnitudes normalise."""

from __future__ import annotations

import numpy as np
import pytest

import analytic as an

ALIGN = an.Align([0, 0, 1], [1, 0, 0])
POWER = an.Power([0, 1, 0], [0.6, 0.8, 0], 0.1)


@pytest.mark.parametrize("reqs,array,field", [
    ([an.Align([0, 0, 0], [1, 0, 0])], None, "requirements[0].u_B"),
    ([an.Align([0, 0, 1], [np.nan, 0, 0])], None, "requirements[0].v_N"),
    ([an.Align([0, 0, 1], [np.inf, 0, 0])], None, "requirements[0].v_N"),
    ([an.Align([0, 0, 1], [1, 0])], None, "requirements[0].v_N"),
    ([an.Align("up", [1, 0, 0])], None, "requirements[0].u_B"),
    ([ALIGN, an.Power([0, 1, 0], [1, 0, 0], 1.5)], None, "requirements[1].K"),
    ([ALIGN, an.Power([0, 1, 0], [1, 0, 0], -0.1)], None, "requirements[1].K"),
    ([ALIGN, an.KeepOut([0, 1, 0], [1, 0, 0], 4.0)], None, "requirements[1].theta"),
    ([ALIGN, an.KeepIn([0, 1, 0], [1, 0, 0], -0.1)], None, "requirements[1].theta"),
    ([ALIGN, POWER], an.ArrayGeometry([0, 1, 0.01], 0.0), "array.b_B"),
    ([ALIGN, POWER], an.ArrayGeometry([1, 0, 0], np.nan), "array.alpha_current"),
    ([ALIGN, POWER], an.ArrayGeometry([1, 0, 0], 0.0, 2.0), "array.sigma"),
    ([ALIGN], an.ArrayGeometry([1, 0, 0], 0.0), "array"),
    ([], None, "requirements"),
    ([ALIGN, "power"], None, "requirements[1]"),
])
def test_bad_requirement_inputs_name_the_field(reqs, array, field):
    with pytest.raises(an.InputError) as e:
        an.reference(np.eye(3), reqs, array)
    assert e.value.field == field
    assert isinstance(e.value, ValueError) and str(e.value).startswith(field)


@pytest.mark.parametrize("BN", [np.eye(3) * 2, np.diag([1.0, 1.0, -1.0]), np.ones((3, 2)),
                                np.full((3, 3), np.nan)])
def test_bad_attitude(BN):
    with pytest.raises(an.InputError) as e:
        an.reference(BN, [ALIGN])
    assert e.value.field == "BN"


def test_empty_batch():
    with pytest.raises(an.InputError) as e:
        an.reference(np.zeros((0, 3, 3)), [an.Align(np.zeros((0, 3)), [1, 0, 0])])
    assert e.value.field == "BN"


def test_batch_shapes_that_do_not_broadcast():
    with pytest.raises(an.InputError) as e:
        an.reference(np.eye(3), [an.Align(np.ones((2, 3)), np.ones((3, 3)))])
    assert e.value.field == "requirements"


def test_public_functions_validate():
    with pytest.raises(an.InputError) as e:
        an.power_space(0.1, 0.2, 0.3, 2.0)
    assert e.value.field == "K"
    with pytest.raises(an.InputError) as e:
        an.keepout_space(0.1, 0.2, np.nan, 0.3)
    assert e.value.field == "F"
    with pytest.raises(an.InputError) as e:
        an.best_incidence(-0.1, 1.0)
    assert e.value.field == "beta"
    with pytest.raises(an.InputError) as e:
        an.optimal_pra(0.1, [np.inf], 0.2)
    assert e.value.field == "B"


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1.0, 1e200, 1e300])
def test_extreme_magnitudes_normalise(scale):
    s = np.array([0.6, 0.8, 0.0]) * scale
    ref = an.reference(np.eye(3), [an.Align(np.array([0, 0, 1.0]) * scale, [1e300, 0, 0]),
                                   an.Power(np.array([0, 1.0, 0]) * scale, s, 0.0)],
                       an.ArrayGeometry(np.array([1.0, 0, 0]) * scale, 0.0))
    assert np.all(np.isfinite(ref.RN)) and ref.alignment_error <= 1e-15
    assert np.all(ref.holds)
    # with a subnormal vector too
    ref2 = an.reference(np.eye(3), [an.Align([5e-324, 0, 0], [0, 1, 0])])
    assert ref2.alignment_error <= 1e-15
