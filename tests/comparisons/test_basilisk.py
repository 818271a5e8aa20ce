"""The Basilisk adapter against independent truth: the closed-form best incidence (the
geometry behind paper Eq. 23), a dense sampling of the circle of aligned attitudes, a closed
form for the power-first alignment, and Eqs. (39)-(40) with a signed angle."""

from __future__ import annotations

import math
import random
import sys

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

pytest.importorskip("Basilisk")

from Basilisk.utilities import RigidBodyKinematics as rbk

from comparisons import frames
from comparisons.scenario import ArrayGeometry, Requirement, Scenario
from comparisons.solvers import Solver
from comparisons.solvers.basilisk import BasiliskSolver

pytestmark = pytest.mark.basilisk


@pytest.fixture(scope="module")
def solver() -> BasiliskSolver:
    return BasiliskSolver()


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def angle(u, w) -> float:
    return math.atan2(float(np.linalg.norm(np.cross(u, w))), float(np.dot(u, w)))


def prv(e, psi: float) -> np.ndarray:
    """Passive rotation by psi about unit e (written here, independent of the harness)."""
    e = unit(e)
    ex = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
    return math.cos(psi) * np.eye(3) + (1 - math.cos(psi)) * np.outer(e, e) - math.sin(psi) * ex


def triad(x) -> np.ndarray:
    x = unit(x)
    t = np.array([1.0, 0, 0]) if abs(x[0]) < 0.9 else np.array([0, 1.0, 0])
    y = unit(np.cross(x, t))
    return np.column_stack([x, y, np.cross(x, y)])


def max_power_attitudes(h1_B, hR_N, a_B, s_N, n: int = 3601) -> list[np.ndarray]:
    """The zeros of a . RN(psi) s on RN(psi) = PRV(h1, psi) R0, by sampling and bisection."""
    R0 = triad(h1_B) @ triad(hR_N).T  # any attitude with R0 hR = h1

    def f(psi: float) -> float:
        return float(a_B @ prv(h1_B, psi) @ R0 @ s_N)

    psi = -math.pi + 0.1234 + np.linspace(0.0, 2 * math.pi, n)
    fs = np.array([f(p) for p in psi])
    roots = [
        brentq(f, psi[i], psi[i + 1], xtol=1e-15) for i in range(n - 1) if fs[i] * fs[i + 1] < 0
    ]
    return [prv(h1_B, p) @ R0 for p in roots]


def best_incidence(h1_B, hR_N, a_B, s_N) -> float:
    """Smallest Sun incidence with h1 on hR (rad): a sits at beta from hR, s at delta, so the
    angle between them spans [|beta - delta|, min(beta + delta, 2 pi - beta - delta)] and
    gamma = max(0, |pi/2 - beta| + |pi/2 - delta| - pi/2), the paper's Eq. (23) in one line."""
    beta, delta = angle(a_B, h1_B), angle(s_N, hR_N)
    return max(0.0, abs(math.pi / 2 - beta) + abs(math.pi / 2 - delta) - math.pi / 2)


def scenario(
    h1_B,
    hR_N,
    a_B,
    s_N,
    sigma_BN=(0.1, -0.2, 0.3),
    keep=None,
    order=("align", "power"),
    array=None,
    K=0.0,
) -> Scenario:
    reqs = {
        "align": Requirement("align", tuple(h1_B), tuple(hR_N)),
        "power": Requirement("power", tuple(a_B), tuple(s_N), K=K),
    }
    requirements = [reqs[k] for k in order] + ([keep] if keep is not None else [])
    return Scenario("t", tuple(sigma_BN), tuple(requirements), array=array)


def random_geometry(rng: np.random.Generator):
    return [unit(rng.normal(size=3)) for _ in range(4)] + [rng.uniform(-0.6, 0.6, 3)]


unit_vectors = (
    st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.2).map(unit)
)
mrps = st.tuples(*[st.floats(-0.8, 0.8)] * 3)


def test_is_a_solver(solver):
    assert isinstance(solver, Solver) and solver.name == "basilisk"


@given(mrps)
def test_basilisk_mrp_convention_is_the_harness_one(sigma):
    np.testing.assert_allclose(
        rbk.MRP2C(np.array(sigma)), frames.mrp_to_dcm(np.array(sigma)), atol=1e-14
    )


FLATTENED = 5e-8
"""The module loses rotations below about 1.5e-8 rad (docs/basilisk.md, B13; up to 3.3e-8 rad
measured): the tolerance of the property tests over adversarial (hypothesis) geometry.
Seeded generic geometry is held to 1e-12."""


@settings(max_examples=80, deadline=None)
@given(unit_vectors, unit_vectors, unit_vectors, unit_vectors, mrps)
def test_alignment_first_is_aligned_with_best_incidence(solver, h1, hR, a, s, sigma):
    sol = solver.solve([scenario(h1, hR, a, s, sigma)])[0]
    assert sol.status == "ok"
    assert angle(h1, sol.RN @ hR) <= FLATTENED
    assert abs(a @ sol.RN @ s) == pytest.approx(
        math.sin(best_incidence(h1, hR, a, s)), abs=FLATTENED
    )


def power_first_alignment_error(h1_B, hR_N, a_B, s_N) -> float:
    """Smallest angle between h1 and hR with a . RN s = 0: the reference-frame hR lies within
    min(delta, pi - delta) of the plane normal to a, and h1 sits |pi/2 - beta| from it."""
    delta = angle(hR_N, s_N)
    return max(0.0, abs(math.pi / 2 - angle(a_B, h1_B)) - min(delta, math.pi - delta))


@settings(max_examples=60, deadline=None)
@given(unit_vectors, unit_vectors, unit_vectors, unit_vectors, mrps)
def test_power_first_holds_power_and_aligns_as_close_as_possible(solver, h1, hR, a, s, sigma):
    # h1 parallel to a together with hR parallel to s loses more digits (docs/basilisk.md, B5).
    assume(min(abs(math.sin(angle(h1, a))), abs(math.sin(angle(hR, s)))) > 1e-3)
    sol = solver.solve([scenario(h1, hR, a, s, sigma, order=("power", "align"))])[0]
    assert sol.status == "ok" and sol.extra["alignmentPriority"] == 1
    assert abs(a @ sol.RN @ s) <= 1e-12
    assert angle(h1, sol.RN @ hR) == pytest.approx(
        power_first_alignment_error(h1, hR, a, s), abs=FLATTENED
    )


def test_generic_geometry_is_exact_to_1e_12(solver):
    rng = np.random.default_rng(17)
    for _ in range(200):
        h1, hR, a, s, sigma = random_geometry(rng)
        RN = solver.solve([scenario(h1, hR, a, s, sigma)])[0].RN
        assert angle(h1, RN @ hR) <= 1e-12
        assert abs(a @ RN @ s) == pytest.approx(math.sin(best_incidence(h1, hR, a, s)), abs=1e-12)
        RP = solver.solve([scenario(h1, hR, a, s, sigma, order=("power", "align"))])[0].RN
        assert abs(a @ RP @ s) <= 1e-12
        assert angle(h1, RP @ hR) == pytest.approx(
            power_first_alignment_error(h1, hR, a, s), abs=1e-12
        )


def test_already_aligned_current_attitude_stays_within_1e_7(solver):
    # B13: h1 already on hR in the current attitude; the reference alignment is off by up to
    # 3.3e-8 rad (not 1e-16), still inside the harness's alignment tolerance of 1e-7 rad.
    rng = np.random.default_rng(6)
    for _ in range(100):
        h1, hR, a, s, sigma = random_geometry(rng)
        hR = frames.mrp_to_dcm(sigma).T @ h1
        sc = scenario(h1, hR, a, s, sigma)
        hR = np.asarray(sc.requirements[0].inertial_N)
        RN = solver.solve([sc])[0].RN
        assert angle(h1, RN @ hR) < 1e-7
        assert abs(abs(a @ RN @ s) - math.sin(best_incidence(h1, hR, a, s))) < 1e-7


def test_power_first_doubly_parallel_geometry_stays_within_1e_7(solver):
    rng = np.random.default_rng(4)
    for eps in (0.0, 1e-9, 1e-7, 1e-6):
        a, hR = unit(rng.normal(size=3)), unit(rng.normal(size=3))
        h1 = unit(a + eps * unit(np.cross(a, rng.normal(size=3))))
        s = unit(hR + eps * unit(np.cross(hR, rng.normal(size=3))))
        RN = solver.solve([scenario(h1, hR, a, s, order=("power", "align"))])[0].RN
        assert abs(a @ RN @ s) < 1e-7
        assert angle(h1, RN @ hR) - power_first_alignment_error(h1, hR, a, s) < 1e-7


@pytest.mark.parametrize("order", [("align", "power"), ("power", "align")])
@pytest.mark.parametrize(
    ("kind", "sun_sign", "prefer"),
    [("keep_out", 1, min), ("keep_in", 1, max), ("keep_out", -1, max), ("keep_in", -1, min)],
)
def test_sun_cone_picks_the_better_of_the_two_max_power_attitudes(
    solver, kind, sun_sign, prefer, order
):
    # With two max-power aligned attitudes both orders have the same two optima.
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 15:
        h1, hR, a, s, sigma = random_geometry(rng)
        candidates = max_power_attitudes(h1, hR, a, s)
        u = unit(rng.normal(size=3))
        cosines = [u @ R @ s for R in candidates]
        if len(candidates) != 2 or abs(cosines[0] - cosines[1]) < 1e-3:
            continue
        keep = Requirement(kind, tuple(u), tuple(sun_sign * s), theta=math.radians(40.0))
        sol = solver.solve([scenario(h1, hR, a, s, sigma, keep=keep, order=order)])[0]
        assert sol.status == "ok"
        best = candidates[cosines.index(prefer(cosines))]
        assert frames.rotation_angle(sol.RN @ best.T) < 1e-7
        checked += 1


def test_without_a_third_level_the_result_is_one_of_the_two_max_power_attitudes(solver):
    rng = np.random.default_rng(9)
    for _ in range(20):
        h1, hR, a, s, sigma = random_geometry(rng)
        candidates = max_power_attitudes(h1, hR, a, s)
        if len(candidates) != 2:
            continue
        RN = solver.solve([scenario(h1, hR, a, s, sigma)])[0].RN
        assert min(frames.rotation_angle(RN @ R.T) for R in candidates) < 1e-7


def keep(kind="keep_out", u=(1.0, 0, 0), v=(1.0, 0, 0), theta=0.5) -> Requirement:
    return Requirement(kind, u, v, theta=theta)


S_N = (1.0, 0.0, 0.0)
ALIGN = Requirement("align", (0, 0, 1.0), (0.6, 0.8, 0))
POWER = Requirement("power", (0, 1.0, 0), S_N)
UNSUPPORTED = {
    "K > 0": ((ALIGN, Requirement("power", (0, 1.0, 0), S_N, K=0.1)), None, "K = 0.1 > 0"),
    "alignment only": ((ALIGN,), None, "priority order"),
    "power only": ((POWER,), None, "priority order"),
    "cone before power": ((ALIGN, keep(), POWER), None, "priority order"),
    "two cones": ((ALIGN, POWER, keep(), keep("keep_in")), None, "priority order"),
    "non-Sun cone": ((ALIGN, POWER, keep(v=(0, 1.0, 0))), None, "90 deg from the Sun line"),
    "cone 1e-6 off the Sun": ((ALIGN, POWER, keep(v=(1.0, 1e-6, 0))), None, "5.73e-05 deg"),
    "second alignment": ((ALIGN, POWER, ALIGN), None, "third requirement align"),
    "array sigma": ((ALIGN, POWER), ArrayGeometry((0, 0, 1.0), 0.0, 0.3), "Eq. (42)"),
}


@pytest.mark.parametrize("name", list(UNSUPPORTED))
def test_unsupported_scenarios_say_why(solver, name):
    requirements, array, reason = UNSUPPORTED[name]
    s = Scenario(name, (0.1, 0.2, 0.3), requirements, array=array)
    assert not solver.supports(s)
    sol = solver.solve([s])[0]
    assert sol.status == "unsupported" and sol.RN is None and reason in sol.message


@pytest.mark.parametrize(
    "requirements",
    [
        (ALIGN, POWER),
        (POWER, ALIGN),
        (ALIGN, POWER, keep()),
        (ALIGN, POWER, keep("keep_in", v=(-1.0, 0, 0))),
        (POWER, ALIGN, keep(v=(1.0, 1e-12, 0))),
    ],
)
def test_supported_scenarios(solver, requirements):
    s = Scenario("ok", (0.1, 0.2, 0.3), requirements, array=ArrayGeometry((0, 0, 1.0), 0.4))
    assert solver.supports(s)
    assert solver.solve([s])[0].status == "ok"


def test_without_basilisk_everything_is_unsupported(monkeypatch):
    monkeypatch.setitem(sys.modules, "Basilisk.fswAlgorithms", None)
    missing = BasiliskSolver()
    s = Scenario("x", (0.0, 0.0, 0.0), (ALIGN, POWER))
    assert not missing.supports(s)
    sol = missing.solve([s])[0]
    assert sol.status == "unsupported" and "bsk" in sol.message


def mixed_batch(n: int = 24) -> list[Scenario]:
    rng = np.random.default_rng(21)
    batch = []
    for i in range(n):
        h1, hR, a, s, sigma = random_geometry(rng)
        b = unit(np.cross(a, rng.normal(size=3)))
        order = ("align", "power") if i % 2 else ("power", "align")
        cone = keep(u=tuple(unit(rng.normal(size=3))), v=tuple(s)) if i % 3 else None
        array = ArrayGeometry(tuple(b), rng.uniform(-7, 7)) if i % 4 else None
        batch.append(scenario(h1, hR, a, s, sigma, keep=cone, order=order, array=array))
    return batch


def test_scenario_order_does_not_change_results(solver):
    batch = mixed_batch()
    forward = solver.solve(batch)
    shuffled = list(range(len(batch)))
    random.Random(3).shuffle(shuffled)
    again = solver.solve([batch[i] for i in shuffled])
    for j, i in enumerate(shuffled):
        assert np.array_equal(forward[i].RN, again[j].RN)
        assert forward[i].alpha == again[j].alpha
    fresh = [BasiliskSolver().solve([s])[0] for s in batch[:6]]
    for one, many in zip(fresh, forward[:6], strict=True):
        assert np.array_equal(one.RN, many.RN) and one.alpha == many.alpha


@settings(max_examples=80, deadline=None)
@given(
    unit_vectors,
    unit_vectors,
    unit_vectors,
    unit_vectors,
    unit_vectors,
    mrps,
    st.floats(-20.0, 20.0),
)
def test_array_angle_is_the_signed_eq39_40_angle_nearest_the_current_one(
    solver, h1, hR, a, s, w, sigma, current
):
    b = np.cross(a, w)
    if np.linalg.norm(b) < 0.1:
        return
    b = unit(b)
    sol = solver.solve([scenario(h1, hR, a, s, sigma, array=ArrayGeometry(tuple(b), current))])[0]
    s_R = sol.RN @ s
    if np.linalg.norm(np.cross(a, s_R)) < 1e-6:  # Eq. (39) is 0/0 with a parallel to s
        return
    b_R = unit(s_R - (a @ s_R) * a)  # Eq. (39)
    alpha = math.atan2(np.cross(b, b_R) @ a, b @ b_R)  # Eq. (40) with the sign about a
    wrapped = math.remainder(sol.alpha - alpha, 2 * math.pi)
    assert abs(wrapped) < 3e-8  # the module's arccos flattens angles within 1.5e-8 of 0 or pi (B12)
    assert abs(sol.alpha - current) <= math.pi + 1e-9
    normal = math.cos(sol.alpha) * b + math.sin(sol.alpha) * np.cross(a, b)
    assert normal @ s_R == pytest.approx(math.sqrt(1.0 - (a @ s_R) ** 2), abs=1e-9)


def test_equal_violations_elsewhere_on_the_circle_is_a_tie_not_worse(solver):
    from comparisons.solvers import Solution
    from comparisons.verdict import judge

    h1, hR, a, s = (unit(v) for v in ((0, 0, 1.0), (0.6, 0.8, 0), (0, 1.0, 0), (1.0, 0, 0)))
    sc = scenario(h1, hR, a, s, (0.1, -0.2, 0.05))
    candidates = max_power_attitudes(h1, hR, a, s)
    nearest = max(candidates, key=lambda R: np.trace(R @ sc.BN.T))
    sol = solver.solve([sc])[0]
    assert frames.rotation_angle(sol.RN @ nearest.T) > 1.0  # B1: the module takes the other
    truth = Solution(status="ok", RN=nearest, certified=True)
    assert judge(sc, sol, truth).outcome == "tie"


def test_max_power_for_k_passes_a_power_bound_as_maximum_power(solver):
    relaxed = BasiliskSolver(max_power_for_k=True)
    rng = np.random.default_rng(13)
    for _ in range(10):
        h1, hR, a, s, sigma = random_geometry(rng)
        bounded = scenario(h1, hR, a, s, sigma, K=0.3)
        assert not solver.supports(bounded) and relaxed.supports(bounded)
        RN = relaxed.solve([bounded])[0].RN
        assert abs(a @ RN @ s) == pytest.approx(math.sin(best_incidence(h1, hR, a, s)), abs=1e-9)
        assert np.array_equal(RN, solver.solve([scenario(h1, hR, a, s, sigma)])[0].RN)


def test_bad_input_names_the_field(solver):
    from comparisons.errors import InputError

    with pytest.raises(InputError) as err:
        BasiliskSolver(max_power_for_k="yes")
    assert err.value.field == "max_power_for_k"
    with pytest.raises(InputError) as err:
        solver.solve([Scenario("x", (0.0, 0.0, 0.0), (ALIGN, POWER)), {"name": "y"}])
    assert err.value.field == "scenarios[1]"


def test_section3_family_is_expressible_and_the_module_never_loses_to_the_oracle(solver):
    """The section3 random family is the problem oneAxisSolarArrayPoint solves: every scenario
    is supported, and against the certified oracle the module agrees or ties (equal
    violations at every level, another optimal attitude)."""
    from comparisons import generators, verdict
    from comparisons.solvers.oracle import OracleSolver

    scenarios = generators.random_scenarios(10, seed=11, family="section3")
    mine, truth = solver.solve(scenarios), OracleSolver().solve(scenarios)
    outcomes = [verdict.judge(s, m, t).outcome
                for s, m, t in zip(scenarios, mine, truth, strict=True)]
    assert all(m.status == "ok" for m in mine)
    assert set(outcomes) <= {"agree", "tie"}, outcomes


def test_b15_the_cone_about_the_sun_is_not_used_with_both_pairs_parallel(solver):
    # docs/basilisk.md B15: a along h1 and the Sun along -hR1 (to 2.7e-15 and 3.8e-13), power
    # first: power holds exactly when hR1's body direction x is perpendicular to h1, and the
    # keep-out cone about -s is u . x <= cos(theta), so its least violation is the closed form
    # -|u perp h1| - cos(theta) (0.695). Basilisk returns its attitude without the cone.
    from dataclasses import replace
    from pathlib import Path

    from comparisons import metrics
    from comparisons.scenario import load
    from comparisons.solvers.analytic import AnalyticSolver

    s = load(Path(__file__).resolve().parents[2] / "docs" / "basilisk-cases"
             / "b15-power-first-cone-search.toml")
    h1, u = np.array(s.requirements[1].body_B), np.array(s.requirements[2].body_B)
    least = -np.linalg.norm(u - (u @ h1) * h1) - math.cos(s.requirements[2].theta)
    bare = replace(s, requirements=s.requirements[:2])
    R_b, R_bare = solver.solve([s])[0].RN, solver.solve([bare])[0].RN
    v_b = metrics.evaluate(s, R_b)["violations"][2]
    v_a = metrics.evaluate(s, AnalyticSolver().solve([s])[0].RN)["violations"][2]
    assert v_a == pytest.approx(least, abs=1e-9)
    assert v_b > least + 0.4
    assert np.allclose(R_b, R_bare, atol=1e-12)  # the cone changed nothing
