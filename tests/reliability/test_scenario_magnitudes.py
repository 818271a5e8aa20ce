"""Scenario vectors with norms from 1e-300 to 1e308 normalise to the right unit vector, as
analytic's and oracle's own normalisation does; norms below 1e-300 stay the documented error.
"""

import math

import numpy as np
import pytest

from comparisons import scenario


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e-160, 1e160, 1e200, 1e300, 1e307])
def test_scenario_vectors_of_every_magnitude_normalise(scale):
    v = [3.0 * scale, 4.0 * scale, 12.0 * scale]
    u = scenario.unit_vector(v, "body_B")
    np.testing.assert_allclose(u, [3 / 13, 4 / 13, 12 / 13], rtol=0, atol=2e-16)
    assert abs(math.hypot(*u) - 1.0) <= 2e-16


@pytest.mark.parametrize("scale", [5e-324, 1e-310])
def test_scenario_vectors_below_the_norm_floor_are_the_documented_error(scale):
    with pytest.raises(scenario.InputError) as info:
        scenario.unit_vector([3.0 * scale, 4.0 * scale, 12.0 * scale], "body_B")
    assert info.value.field == "body_B" and "non-zero" in str(info.value)
