"""The oracle's own starts on the aligned circle (oracle.circle) against dense grids, and the
levels that rounding above leaves uncertain at degenerate geometry: ill-conditioned with a
stated figure, never `inconsistent`, and never better than the sampling check beyond it.

Truth: a dense grid of the circle for the held set's least value, the sampling check
(`oracle.sample`, the circle from the full DCM with bracketed roots) for the scenarios.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from comparisons import generators
from comparisons.solvers.oracle import oracle_problem
from oracle import Problem, sample, solve
from oracle.attitude import cosine_form, quaternion_from_dcm
from oracle.circle import circle_points
from oracle.nlp import Row
from oracle.problem import Requirement

BAR = 1e-10
"""A level better than the sampling check by more than this, beyond its own figure, is wrong
(tests/oracle/truth_vs_sampling.py's bar)."""


def plane() -> np.ndarray:
    """The quaternions aligning z_B with z_N: q = (cos(t/2), 0, 0, sin(t/2)), t the angle."""
    return np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 1.0]])


def on_grid(V: np.ndarray, n: int = 200001) -> np.ndarray:
    t = np.linspace(-np.pi, np.pi, n)
    return (V @ np.stack([np.cos(0.5 * t), np.sin(0.5 * t)])).T


@pytest.mark.parametrize("seed", range(12))
def test_the_held_sets_least_value_is_at_one_of_its_points(seed):
    # random held cone rows and a random objective form on the circle aligning z with z:
    # the least objective over the held set on a dense grid is never below the least over
    # the circle points that lie in the held set (beyond the grid's own step)
    rng = np.random.default_rng([2026, seed])
    V = plane()

    def unit() -> np.ndarray:
        x = rng.normal(size=3)
        return x / np.linalg.norm(x)

    t0 = rng.uniform(-np.pi, np.pi)  # every row's band holds the attitude at t0
    q0 = V @ np.array([np.cos(0.5 * t0), np.sin(0.5 * t0)])
    rows = []
    for _ in range(int(rng.integers(1, 4))):
        M = cosine_form(np.outer(unit(), unit()))
        c0 = float(q0 @ M @ q0)
        below, above = rng.uniform(0.0, 0.4, size=2)
        rows.append(Row(M, c0 - below if below > 0.1 else -np.inf, c0 + above))
    F = cosine_form(np.outer(unit(), unit()))
    Q = on_grid(V)
    c = np.stack([np.einsum("ni,ij,nj->n", Q, r.M, Q) for r in rows])
    inside = np.all((c >= np.array([r.lb for r in rows])[:, None] - 1e-12)
                    & (c <= np.array([r.ub for r in rows])[:, None] + 1e-12), axis=0)
    assert inside.any()
    objective = np.einsum("ni,ij,nj->n", Q, F, Q)
    grid_best = float(objective[inside].min())
    points = [q for q in circle_points(V, rows, [F])
              if all(r.lb - 1e-12 <= q @ r.M @ q <= r.ub + 1e-12 for r in rows)]
    assert points
    best = min(float(q @ F @ q) for q in points)
    assert best <= grid_best + 1e-12  # no grid point of the held set does better
    # and the grid (step 3.1e-5 rad, slopes at most 1) comes within its step of the points
    assert best >= grid_best - 4e-5


def scenario(family: str, i: int):
    return generators.random_scenarios(i + 1, seed=0, family=family)[i]


# Rows of the 2000-scenario acceptance campaign whose truth was `inconsistent` (a later level
# below its own bound by 2.9e-9 to 0.278) on the code before the held set's ends.
INCONSISTENT = [("near_tangent", 19), ("near_tangent", 75), ("nearly_flat", 298),
                ("near_parallel_cone", 311)]


@pytest.mark.parametrize(("family", "i"), INCONSISTENT)
def test_a_level_below_its_bound_by_rounding_is_ill_conditioned_not_inconsistent(family, i):
    problem = oracle_problem(scenario(family, i))
    sol, sampled = solve(problem), sample(problem)
    for lv, best in zip(sol.levels, sampled.optimum, strict=True):
        assert lv.status != "inconsistent", str(lv)
        assert lv.certified or lv.status == "ill_conditioned", str(lv)
        # never better than the sampling check beyond the stated figure
        assert lv.violation >= best - BAR - lv.rounding, str(lv)
    assert sol.tie_break.status != "inconsistent", str(sol.tie_break)


# Rows whose candidate beat the truth's tie-break (0.006 to 0.37 rad nearer at equal levels):
# a flat earlier row (a cone 3e-11 rad from the aligned axis) hid the held set's end from
# IPOPT, which stopped 0.37 rad farther than it.
TIE_BREAKS = [("near_parallel_cone", 163), ("near_parallel_cone", 238), ("nearly_flat", 207)]


@pytest.mark.parametrize(("family", "i"), TIE_BREAKS)
def test_the_tie_break_reaches_the_nearest_attitude_of_the_held_set(family, i):
    problem = oracle_problem(scenario(family, i))
    sol, sampled = solve(problem), sample(problem)
    q_BN = quaternion_from_dcm(problem.BN)
    sampled_tie = 1.0 - float(quaternion_from_dcm(sampled.RN) @ q_BN) ** 2
    tie = sol.tie_break
    assert tie.certified or tie.status == "ill_conditioned", str(tie)
    # no farther than the sampling check's nearest attitude beyond its figure
    assert tie.value <= sampled_tie + BAR + tie.rounding, (str(tie), sampled_tie)
    assert tie.value >= sampled_tie - BAR - tie.rounding, (str(tie), sampled_tie)


def test_the_tie_break_after_a_flat_row_is_its_end_in_closed_form():
    # align z with z, then a keep-out c(t) = m + 2e-11 cos(t) <= m (met for |t| >= pi / 2, a
    # cosine IPOPT sees as constant) from [BN] = PRV(z, 0.5): the nearest attitude of the
    # held set is its end |t| = pi / 2, (pi / 2 - 0.5) rad from [BN] (closed form)
    z = np.array([0.0, 0.0, 1.0])
    eps = 2e-11
    beta = math.asin(math.sqrt(eps))
    u = np.array([math.sin(beta), 0.0, math.cos(beta)])
    m = math.cos(beta) ** 2
    BN = np.array([[math.cos(0.5), math.sin(0.5), 0.0], [-math.sin(0.5), math.cos(0.5), 0.0],
                   [0.0, 0.0, 1.0]])
    problem = Problem([Requirement.align(z, z), Requirement.keep_out(u, u, math.acos(m))], BN)
    sol = solve(problem)
    exact = math.sin(0.5 * (0.5 * math.pi - 0.5)) ** 2
    assert sol.levels[1].violation <= 1e-15
    assert abs(sol.tie_break.value - exact) <= sol.tie_break.rounding + 1e-9, str(sol)


def test_an_optimum_within_rounding_of_zero_is_not_pinned_at_its_extremum():
    # a power band whose cosine varies by 1.3e-14 reads 3.9e-15 at its cosine's extremum
    # while the full DCM meets it: pinned there, the keep-out after it was 0.30 worse than
    # the sampling check with a stated figure of 0.026; held by its value it is known to its
    # figure
    problem = oracle_problem(scenario("nearly_flat", 276))
    sol, sampled = solve(problem), sample(problem)
    assert 0.0 < sol.levels[1].value <= 4e-15
    keep_out = sol.levels[2]
    assert keep_out.status == "ill_conditioned", str(keep_out)
    assert abs(keep_out.violation - sampled.optimum[2]) <= keep_out.rounding + BAR, str(keep_out)


def test_power_first_then_the_alignment_counts_the_power_rows_rounding_on_the_circle():
    """Power first with the Sun 1e-12 from anti-parallel to hR1: on the aligned circle the
    power cosine varies by 1e-12, so its exact set (two points) is located only to about
    COSINE_ROUNDING / 1e-12 rad, and a tie-break that spends 3e-17 at the power level lands
    1e-5 rad nearer BN than the exact answer. The tie-break is `ill_conditioned` with that
    freedom in its figure, never certified (it was certified when only an alignment first
    made its levels rows on the circle)."""
    s_N = np.array([-1.0, 7.5277037677406e-13, 6.582831912265721e-13])
    problem = Problem([Requirement.power([0.0, 1.0, 0.0], s_N, K=0.0),
                       Requirement.align([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
                       Requirement.keep_out([1.0, 0.0, 0.0], [0.0, math.sqrt(0.5),
                                                              math.sqrt(0.5)], 0.6)],
                      np.eye(3))
    sol = solve(problem)
    tie = sol.tie_break
    assert not tie.certified and not sol.tie_break_certified
    assert tie.status == "ill_conditioned" and "rounding at level 0" in tie.note
    # the exact tie-break lies 1.15e-5 rad of slew away, 5.6e-6 in sin^2(theta / 2)
    assert tie.rounding > 1e-5
