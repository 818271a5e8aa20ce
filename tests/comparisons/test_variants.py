"""Generic-frame variants: the physics does not depend on the frames the vectors are written in.

Properties, not copied values: a fixed attitude has the same violations in every variant once
carried over (RN' = Q_B RN Q_N^T); a solver's answers, carried back, agree across variants
(the analytic solver to rounding, the oracle to its tolerance).
"""

from __future__ import annotations

import numpy as np
import pytest

from comparisons import generators, metrics, variants
from comparisons.solvers.analytic import AnalyticSolver
from comparisons.solvers.oracle import OracleSolver

SCENARIOS = generators.random_scenarios(40, seed=5) + generators.random_scenarios(
    20, seed=6, order=("power", "align", "keep_out"))


def test_variants_are_seeded_named_and_rotate_every_vector():
    s = SCENARIOS[0]
    one, two = variants.frame_variants(s, 3, seed=11), variants.frame_variants(s, 3, seed=11)
    assert [v.scenario for v in one] == [v.scenario for v in two]
    assert len({v.scenario.name for v in one}) == 3
    assert variants.frame_variants(s, 1, seed=12)[0].scenario != one[0].scenario
    for v in one:
        for r, r2 in zip(s.requirements, v.scenario.requirements, strict=True):
            np.testing.assert_allclose(r2.body_B, v.Q_B @ r.body_B, atol=1e-15)
            np.testing.assert_allclose(r2.inertial_N, v.Q_N @ r.inertial_N, atol=1e-15)
        np.testing.assert_allclose(v.scenario.BN, v.Q_B @ s.BN @ v.Q_N.T, atol=1e-14)


@pytest.mark.parametrize("s", SCENARIOS[:10], ids=lambda s: s.name)
def test_a_fixed_attitude_has_the_same_violations_in_every_frame(s, rng_seed=3):
    RN = variants.random_rotations(1, rng_seed)[0]
    base = metrics.evaluate(s, RN)["violations"]
    for v in variants.frame_variants(s, 4, seed=7):
        moved = v.Q_B @ RN @ v.Q_N.T
        np.testing.assert_allclose(metrics.evaluate(v.scenario, moved)["violations"], base,
                                   atol=1e-14)
        np.testing.assert_allclose(variants.undo(moved, v.Q_B, v.Q_N), RN, atol=1e-14)


def _spreads(solver, scenarios, n):
    out = []
    for s in scenarios:
        vs = [variants.identity(s), *variants.frame_variants(s, n, seed=1)]
        sols = solver.solve([v.scenario for v in vs])
        out.append(variants.covariance(vs, [x.RN for x in sols]))
    return out


def test_the_analytic_solver_is_covariant():
    spreads = _spreads(AnalyticSolver(), SCENARIOS, 4)
    assert max(c.violation for c in spreads) <= 1e-12
    assert max(c.attitude_rad for c in spreads) <= 1e-8


def test_the_oracle_is_covariant():
    spreads = _spreads(OracleSolver(), SCENARIOS[:2] + SCENARIOS[-1:], 1)
    tol = SCENARIOS[0].tolerances
    assert max(c.violation for c in spreads) <= tol.violation
    assert max(c.attitude_rad for c in spreads) <= tol.attitude_rad


def test_covariance_sees_a_frame_dependent_answer():
    s = SCENARIOS[0]
    vs = [variants.identity(s), *variants.frame_variants(s, 2, seed=1)]
    fixed = np.eye(3)  # the same components in every frame: not covariant
    assert variants.covariance(vs, [fixed] * 3).attitude_rad > 1e-3
