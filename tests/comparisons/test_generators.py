"""Generators: reproducibility, distributions, and geometry that produces what it promises."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import analytic
from analytic.coefficients import power_coefficients
from comparisons import frames, generators, metrics, scenario
from comparisons.errors import InputError
from comparisons.solvers.analytic import AnalyticSolver


def cosine_on_circle(s: scenario.Scenario, index: int, psi):
    """u . PRV(h1, psi) DN v from full DCMs (scipy), DN the smallest rotation aligning h1."""
    h1 = np.asarray(s.requirements[0].body_B)
    DN = generators.smallest_rotation_DN(s.BN, h1, s.requirements[0].inertial_N)
    r = s.requirements[index]
    psi = np.atleast_1d(psi)
    # PRV(e, psi) is passive: the transpose of scipy's active rotation by psi about e
    RD = np.swapaxes(Rotation.from_rotvec(psi[:, None] * h1).as_matrix(), 1, 2)
    c = np.einsum("i,nij,j->n", np.asarray(r.body_B), RD, DN @ np.asarray(r.inertial_N))
    return c if c.size > 1 else float(c[0])


def test_random_scenarios_are_reproducible_and_extend() -> None:
    a = generators.random_scenarios(20, seed=7)
    assert a == generators.random_scenarios(20, seed=7)
    assert a[:5] == generators.random_scenarios(5, seed=7)
    assert a != generators.random_scenarios(20, seed=8)
    assert len({s.name for s in a}) == 20


def test_random_scenarios_follow_the_order_and_ranges() -> None:
    order = ("power", "align", "keep_in", "keep_out")
    out = generators.random_scenarios(200, seed=1, order=order)
    for s in out:
        assert s.order == order
        assert 0.0 <= s.requirements[0].K <= 1.0
        assert 0.0 <= s.requirements[2].theta <= math.pi
        assert s.array is not None
        assert abs(np.dot(s.array.zero_B, s.requirements[0].body_B)) < 1e-12
    # directions uniform on the sphere: mean near 0, each coordinate's variance 1/3
    v = np.array([s.requirements[1].inertial_N for s in out])
    assert np.all(np.abs(v.mean(axis=0)) < 4 / math.sqrt(3 * 200))
    assert np.all(np.abs(v.var(axis=0) - 1 / 3) < 0.1)
    assert generators.random_scenarios(3, 1, order=("align",), array=True)[0].array is None


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"n": -1, "seed": 0}, "n"), ({"n": 2, "seed": -3}, "seed"), ({"n": 2.5, "seed": 0}, "n"),
    ({"n": 2, "seed": 0, "order": ("align", "spin")}, "order"),
    ({"n": 2, "seed": 0, "order": ()}, "order"),
    ({"n": 2, "seed": 0, "family": "section4"}, "family"),
    ({"n": 2, "seed": 0, "family": "section3", "order": ("align", "keep_out")}, "order"),
    ({"n": 2, "seed": 0, "family": "section3", "order": ("align", "power", "power")}, "order"),
])
def test_random_scenarios_bad_arguments(kwargs, field) -> None:
    with pytest.raises(InputError) as info:
        generators.random_scenarios(**kwargs)
    assert info.value.field == field


def _rounded(x: object) -> object:
    """Every float of a scenario's dict to 9 significant digits."""
    if isinstance(x, float):
        return float(f"{x:.9g}")
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_rounded(v) for v in x]
    return x


def _digest(scenarios) -> str:
    text = json.dumps([_rounded(scenario.to_dict(s)) for s in scenarios], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def test_general_family_is_unchanged_by_the_section3_family() -> None:
    """Digests of the general family (the regression baseline's random scenarios are seed
    2026); a changed stream breaks them. The floats are rounded to 9 digits: their last bits
    vary with the host's CPU and libraries (libm's CPU-specific variants, numpy's SIMD
    dispatch): bit-exact digests taken on 13 December failed on the host of 17 December,
    where these were taken."""
    assert _digest(generators.random_scenarios(20, 2026)) == (
        "bea7457828dd9054fe33a2663963608cb7ab59184c6af9298f9787b95b0ff013")
    assert _digest(generators.random_scenarios(20, 0, order=("align", "keep_in", "power"),
                                               array=False)) == (
        "89519f101c4726da5eed7ab1de6d888ccea28478efd2262b019b8d61aa44b578")
    assert generators.random_scenarios(5, 3) == generators.random_scenarios(5, 3,
                                                                            family="general")


def test_section3_family_is_the_papers_section3_problem() -> None:
    out = generators.random_scenarios(300, seed=4, family="section3")
    assert out[:10] == generators.random_scenarios(10, seed=4, family="section3")
    assert out != generators.random_scenarios(300, seed=5, family="section3")
    assert {s.order for s in out} == set(generators.SECTION3_ORDERS)
    assert len({s.name for s in out} | {s.name for s in generators.random_scenarios(300, 4)}) == 600
    signs = []
    for s in out:
        power = s.power
        assert power is not None and power.K == 0.0
        assert s.array is not None and s.array.sigma is None
        assert abs(np.dot(s.array.zero_B, power.body_B)) < 1e-12
        if len(s.order) == 3:
            cone = s.requirements[2]
            assert 0.0 <= cone.theta <= math.pi
            cosine = float(np.dot(cone.inertial_N, power.inertial_N))
            assert abs(abs(cosine) - 1.0) < 1e-15  # the Sun line itself
            signs.append(math.copysign(1.0, cosine))
    assert 0.3 < np.mean(np.array(signs) > 0) < 0.7  # both +s and -s
    fixed = generators.random_scenarios(20, seed=4, order=("power", "align"), family="section3")
    assert {s.order for s in fixed} == {("power", "align")}


def test_smallest_rotation_aligns_and_is_smallest() -> None:
    for s in generators.random_scenarios(30, seed=3, order=("align",)):
        h1, hR1 = np.asarray(s.requirements[0].body_B), np.asarray(s.requirements[0].inertial_N)
        DN = generators.smallest_rotation_DN(s.BN, h1, hR1)
        assert frames.vector_angle(DN @ hR1, h1) < 1e-14
        # the slew equals the angle the alignment must close, the least possible
        assert metrics.attitude_distance(DN, s.BN) == pytest.approx(
            frames.vector_angle(s.BN.T @ h1, hR1), abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(-1, 1), st.floats(-2, 2), st.floats(-1, 1))
@example(0.0, 1.192092896e-07, 1.0)  # |m| + r = 1 + 3.6e-15: on the boundary, accepted
def test_coefficients_scenario_produces_eq13(A: float, B: float, C: float) -> None:
    # pair_from_sinusoid accepts |m| + r up to 1 + 1e-12 (round-off of coefficients on the
    # boundary) and realises the clamped geometry, off by at most that excess
    m, r = 0.5 * (A + C), 0.5 * math.hypot(A - C, B)
    excess = abs(m) + r - 1.0
    if excess > 1e-12:
        with pytest.raises(InputError):
            generators.coefficients_scenario("x", A, B, C, 0.0)
        return
    s = generators.coefficients_scenario("x", A, B, C, 0.0)
    for psi in (-2.5, -0.7, 0.0, 0.4, 1.9, 3.0):
        t = math.tan(psi / 2)
        assert cosine_on_circle(s, 1, psi) == pytest.approx(
            (A * t * t + B * t + C) / (1 + t * t), abs=1e-12 + 2 * max(excess, 0.0))


@pytest.mark.parametrize("ABC", [(0.777, -1.112, -0.826), (-0.863, -0.216, -0.483)])
def test_k_sweep_matches_analytic_coefficients(ABC) -> None:
    Ks = np.linspace(0.0, 1.0, 5)
    sweep = generators.k_sweep(*ABC, Ks)
    assert [s.requirements[1].K for s in sweep] == list(Ks)
    sols = AnalyticSolver().solve(sweep)
    for s, sol in zip(sweep, sols, strict=True):
        DN = np.asarray(sol.extra["DN"])
        r = s.requirements[1]
        coeffs = power_coefficients(np.asarray(r.body_B), DN @ np.asarray(r.inertial_N),
                                    np.asarray(s.requirements[0].body_B))
        np.testing.assert_allclose(coeffs, ABC, atol=1e-12)


def test_figure2_grid_has_the_grid_angles() -> None:
    betas, deltas = generators.figure2_angles(7, 5)
    grid = generators.figure2_grid(7, 5)
    assert len(grid) == 35
    for k, s in enumerate(grid):
        i, j = divmod(k, 5)
        h1, hR1 = s.requirements[0].body_B, s.requirements[0].inertial_N
        a, sun = s.requirements[1].body_B, s.requirements[1].inertial_N
        assert frames.vector_angle(a, h1) == pytest.approx(betas[i], abs=1e-12)
        assert frames.vector_angle(sun, hR1) == pytest.approx(deltas[j], abs=1e-12)
    with pytest.raises(InputError):
        generators.figure2_angles(1, 5)


def eq23(beta: float, delta: float) -> float:
    """The paper's Eq. (23), as printed."""
    h = math.pi / 2
    if beta <= h:
        if delta < h - beta:
            return h - beta - delta
        if delta > beta + h:
            return -h - beta + delta
        return 0.0
    if delta < beta - h:
        return -h + beta - delta
    if delta > 3 * h - beta:
        return beta + delta - 3 * h
    return 0.0


def test_figure2_incidence_follows_eq23_and_dense_sampling() -> None:
    betas, deltas = generators.figure2_angles(9, 9)
    grid = generators.figure2_grid(9, 9)
    sols = AnalyticSolver().solve(grid)
    psi = np.linspace(-math.pi, math.pi, 2001)
    for k, (s, sol) in enumerate(zip(grid, sols, strict=True)):
        i, j = divmod(k, 9)
        gamma = metrics.evaluate(s, sol.RN)["incidence_rad"]
        best = np.abs(cosine_on_circle(s, 1, psi)).min()
        assert math.sin(gamma) <= best + 1e-12  # no sample beats the answer
        assert gamma == pytest.approx(math.asin(min(best, 1.0)), abs=4e-3)
        assert gamma == pytest.approx(eq23(betas[i], deltas[j]), abs=1e-9)
    assert float(analytic.best_incidence(betas[2], deltas[1])) == pytest.approx(
        eq23(betas[2], deltas[1]), abs=1e-12)


# --------------------------------------------------------------------- adversarial families


def on_circle(align: scenario.Requirement, r: scenario.Requirement) -> tuple[float, float]:
    """(m, amplitude) of r's cosine on the circle aligning `align` (Eq. 22: cos b cos d,
    sin b sin d)."""
    h1, hR1 = np.asarray(align.body_B), np.asarray(align.inertial_N)
    u, v = np.asarray(r.body_B), np.asarray(r.inertial_N)
    return (float((u @ h1) * (v @ hR1)),
            float(np.linalg.norm(np.cross(u, h1)) * np.linalg.norm(np.cross(v, hR1))))


@pytest.mark.parametrize("family", generators.ADVERSARIAL_FAMILIES)
def test_adversarial_families_are_seeded_and_named(family) -> None:
    a = generators.random_scenarios(12, seed=4, family=family)
    assert a == generators.random_scenarios(12, seed=4, family=family)
    assert a[:3] == generators.random_scenarios(3, seed=4, family=family)
    assert a != generators.random_scenarios(12, seed=5, family=family)
    assert all(s.name.startswith(f"{family}-4-") for s in a) and family in generators.FAMILIES
    with pytest.raises(InputError) as info:
        generators.random_scenarios(2, seed=0, family=family, order=("align", "power"))
    assert info.value.field == "order"


def test_near_tangent_bands_miss_the_circle_by_what_they_promise() -> None:
    signs = set()
    for s in generators.random_scenarios(60, seed=0, family="near_tangent"):
        band = s.requirements[1]
        m, amp = on_circle(s.requirements[0], band)
        lo, hi = band.bounds
        # the bound's distance beyond the circle's extreme cosine (> 0: missed)
        miss = {"keep_in": lo - (m + amp), "keep_out": (m - amp) - hi,
                "power": (m - amp) - hi}[band.kind]
        if band.kind == "power":
            assert m - amp > 0  # |c| = c on the circle: the band is tangent at one extreme
        assert 1e-15 * 0.5 - 3e-16 <= abs(miss) <= 1e-6 * 1.001, (s.notes, miss)
        signs.add(miss > 0)
    assert signs == {True, False}


def test_nearly_flat_requirements_vary_by_1e_15_to_1e_6() -> None:
    for s in generators.random_scenarios(60, seed=0, family="nearly_flat"):
        _, amp = on_circle(s.requirements[0], s.requirements[1])
        assert 0.5e-15 - 3e-16 <= 2 * amp <= 1e-6 * 1.001, s.notes


def test_two_arcs_give_two_narrow_disjoint_arcs() -> None:
    for s in generators.random_scenarios(10, seed=0, family="two_arcs"):
        arcs = AnalyticSolver().solve([s])[0].spaces[0]
        assert len(arcs) == 2 and all(0.0 < hi - lo < 1e-3 for lo, hi in arcs), (s.notes, arcs)


def test_near_parallel_cones_and_power_first_misses() -> None:
    for s in generators.random_scenarios(30, seed=0, family="near_parallel_cone"):
        h1, hR1 = s.requirements[0].body_B, s.requirements[0].inertial_N
        cone = s.requirements[1]
        tilt = min(frames.vector_angle(cone.body_B, h1), frames.vector_angle(cone.inertial_N, hR1))
        assert 0.5e-12 <= tilt <= 1.001e-3, s.notes
    for s in generators.random_scenarios(30, seed=0, family="power_first_miss"):
        assert s.order == ("power", "align", "keep_out")
        m, amp = on_circle(s.requirements[1], s.requirements[0])
        miss = (m - amp) - s.requirements[0].K
        assert 0.5e-15 - 3e-16 <= miss <= 1.001e-6 and m - amp > 0, s.notes


# The old oracle spent sub-tolerance slack at the band and certified the gain: its certified
# answers lay below the exact optimum by up to 1.1 (cosine) on these scenarios.
SPENT = [("nearly_flat", 43), ("nearly_flat", 11), ("nearly_flat", 34), ("nearly_flat", 64),
         ("near_tangent", 41), ("near_tangent", 65), ("near_tangent", 72)]


@pytest.mark.parametrize(("family", "index"), SPENT)
def test_certified_oracle_answers_are_never_below_the_sampling_truth(family, index) -> None:
    import oracle
    from comparisons.solvers.oracle import oracle_problem

    s = generators.random_scenarios(index + 1, seed=0, family=family)[index]
    problem = oracle_problem(s)
    sol, sampled = oracle.solve(problem), oracle.sample(problem)
    for lv, best in zip(sol.levels, sampled.optimum, strict=True):
        if lv.certified:
            assert lv.violation >= best - 1e-10, (s.notes, str(lv), best)
        assert lv.hold_excess <= 1e-13 or not lv.certified
