"""The rounding gain of a level (oracle.rounding) against brute force on dense grids, and the
oracle's certificates at earlier levels that rounding leaves ill-conditioned."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oracle import rounding

SINUSOIDS = [(0.2, 0.5, 0.0), (0.0, -0.3, 0.4), (0.1, 4e-13, -3e-13), (0.5, 0.0, 1e-9)]


def grid(t: float, half: float, n: int = 400001) -> np.ndarray:
    return t + np.linspace(-half, half, n)


def c_of(s, t):
    return s[0] + s[1] * np.cos(t) + s[2] * np.sin(t)


@pytest.mark.parametrize("s", SINUSOIDS)
@pytest.mark.parametrize("t", [0.0, 0.3, 2.0, -2.9])
@pytest.mark.parametrize("e", [1e-12, 1e-8, 1e-3])
def test_spread_is_the_reach_of_the_rounding_band_about_t(s, t, e):
    spread = rounding.spread_of(s, t, e)
    c0 = float(c_of(s, np.array([t]))[0])
    reach = min(spread, math.pi)
    x = reach * np.linspace(-1.5, 1.5, 300001) if spread < math.pi else \
        np.linspace(-math.pi, math.pi, 300001)
    band = np.abs(c_of(s, t + x) - c0) <= e
    mid = len(x) // 2
    # the component of the band about t, on the grid
    lo = mid - int(np.argmin(band[mid::-1])) if not band[:mid + 1].all() else 0
    hi = mid + int(np.argmin(band[mid:])) if not band[mid:].all() else len(x) - 1
    if spread >= math.pi:  # it runs at least half the circle round from t
        assert lo == 0 or hi == len(x) - 1
        return
    extent = max(-x[lo], x[hi])
    assert extent == pytest.approx(spread, rel=1e-4)


@pytest.mark.parametrize("s", SINUSOIDS)
@pytest.mark.parametrize("spread", [1e-9, 1e-3, 0.5, 2.5, 4.0])
def test_cosine_range_matches_a_dense_grid(s, spread):
    t = 0.7
    lo, hi = rounding.cosine_range(s, t, spread)
    c = c_of(s, grid(t, min(spread, math.pi)))
    assert lo <= c.min() + 1e-15 and hi >= c.max() - 1e-15
    assert lo >= c.min() - 1e-9 * max(spread, 1e-6) and hi <= c.max() + 1e-9 * max(spread, 1e-6)


def test_violation_rise_is_zero_without_spread_and_grows_with_it():
    s = (0.0, 0.0, 0.6)  # c = 0.6 sin t; keep-out c <= -0.3 violated at t = 0 by 0.3
    assert rounding.violation_rise(-1.0, -0.3, s, 0.0, 0.0) == 0.0
    rise = rounding.violation_rise(-1.0, -0.3, s, 0.0, 1e-7)
    assert rise == pytest.approx(0.6e-7, rel=1e-6)  # the slope 0.6 times the spread


def test_row_spread_only_where_a_bound_is_active():
    s = (0.2, 0.5, 0.0)  # top 0.7 at t = 0
    # a keep-in c >= 0.7 - 1e-15, the circle entering by 1e-15: active at its ends
    end = math.acos((0.5 - 1e-15) / 0.5)
    assert rounding.row_spread(0.7 - 1e-15, math.inf, s, end, 0.0) > 1e-8
    # inside by far more than the rounding: no spread
    assert rounding.row_spread(0.0, math.inf, s, 0.1, 0.0) == 0.0


# The oracle on geometry where rounding at one level opens freedom at the next: a band the
# circle enters by 2.6e-15 (its arc 1e-7 rad wide, its ends known to 1e-9 rad), a requirement
# varying by 7.1e-8 met on part of the circle (its arc ends known to 1e-8 rad), one varying
# by 5.6e-7 and violated everywhere (its minimiser known to 4e-9 rad): each followed by a
# keep-out that pulls along the circle. A certificate must be right to 1e-10 against the
# sampling check, or the level must say `ill_conditioned` and how far its value may lie below
# the exact optimum.
ROUNDING_CASES = [("near_tangent", 31), ("nearly_flat", 1), ("nearly_flat", 13)]


def adversarial_problem(family: str, i: int):
    from comparisons import generators
    from comparisons.solvers.oracle import oracle_problem

    return oracle_problem(generators.random_scenarios(i + 1, seed=0, family=family)[i])


@pytest.mark.parametrize(("family", "i"), ROUNDING_CASES)
def test_a_certificate_is_never_bought_by_rounding_at_an_earlier_level(family, i):
    import oracle

    problem = adversarial_problem(family, i)
    sol, sampled = oracle.solve(problem), oracle.sample(problem)
    for lv, best in zip(sol.levels, sampled.optimum, strict=True):
        assert lv.violation >= best - 1e-10 or not lv.certified, (str(lv), best)
    for lv, best in zip(sol.levels, sampled.optimum, strict=True):
        assert lv.rounding <= rounding.ROUNDING_GAIN or not lv.certified
        if lv.status == "ill_conditioned":
            assert lv.violation >= best - 1e-10 - lv.rounding, (str(lv), best)
            assert "ill-conditioned" in lv.note and not lv.certified
    # the keep-out after the ill-conditioned level is the one that says so
    assert sol.levels[2].status == "ill_conditioned" or sol.levels[2].violation >= \
        sampled.optimum[2] - 1e-10
    assert "rounding" in sol.levels[2].to_dict()



@pytest.mark.parametrize("i", range(6))
def test_power_first_alignment_is_certified_in_closed_form_against_brute_force(i):
    import sys
    from pathlib import Path

    import oracle
    from comparisons import generators
    from comparisons.solvers.oracle import oracle_problem

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "comparisons"))
    import brute_force

    # power first, the band missing the aligned circle by 1e-15 .. 1e-6: the least
    # alignment error is 1e-15 .. 1e-7 rad, its 1 - c below rounding for most of them
    sc = generators.random_scenarios(i + 1, seed=0, family="power_first_miss")[i]
    sol = oracle.solve(oracle_problem(sc))
    assert sol.certified and sol.levels[1].status == "closed form", [str(x) for x in sol.levels]
    rho = oracle.attitude.angle_between(np.asarray(sc.requirements[1].body_B),
                                        sol.RN @ np.asarray(sc.requirements[1].inertial_N))
    truth = brute_force.relaxed_alignment(sc)
    assert abs(rho - truth) <= 1e-9 * truth + 1e-15, (rho, truth)
    assert sol.levels[0].violation <= 1e-15  # the band held
