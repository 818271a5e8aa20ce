"""Power first, the alignment second, the band missing every aligned attitude: the oracle's
alignment level takes the closed form (`oracle.band_align`), against the least error by
geometry. h1 = x_B on hR1 = x_N, the drive axis 0.2 rad from h1 and the Sun 0.3 rad from hR1
(or opposite): on the aligned circle angle(a, s) stays within [0.1, 0.5] rad, so
|a . s| >= cos(0.5) > K; the least turn that holds |a . s| <= K brings angle(a, s) out to
arccos(K) from 0.5 (or in from pi - 0.5): the least alignment error is arccos(K) - 0.5
(Eq. 23's gap), attained by one attitude, which pins the later levels."""

from __future__ import annotations

import math

import numpy as np
import pytest

import oracle
from oracle import Problem, Requirement
from oracle.attitude import angle_between

X, Y, Z = np.eye(3)
K = 0.1


@pytest.mark.parametrize("sun_sign", [1.0, -1.0])
def test_the_alignment_after_a_missed_band_is_the_closed_form_least_error(sun_sign) -> None:
    a = np.array([math.cos(0.2), math.sin(0.2), 0.0])
    s = sun_sign * np.array([math.cos(0.3), -math.sin(0.3), 0.0])
    reqs = [Requirement.power(a, s, K), Requirement.align(X, X), Requirement.keep_out(Y, Z, 1.0)]
    sol = oracle.solve(Problem(reqs, np.eye(3)))
    rho = math.acos(K) - 0.5
    power, align, keep = sol.levels
    assert power.certified and sol.violations[0] <= 1e-12
    assert align.certified and align.status == "closed form"
    assert align.value == pytest.approx(2.0 * math.sin(0.5 * rho) ** 2, rel=1e-12)
    assert angle_between(X, sol.RN @ X) == pytest.approx(rho, abs=1e-12)
    assert keep.status == "pinned" and keep.certified
