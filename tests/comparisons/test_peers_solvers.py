"""The two-vector peers (Orekit AlignedAndConstrained, Basilisk celestialTwoBodyPoint, the
weighted Wahba baseline) against independent truth: the TRIAD construction of the
prioritised attitude, covariance under rotations of either frame, the oracle, and the closed
form of the weighted optimum's primary error."""

from __future__ import annotations

import math
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from comparisons import frames, peers, verdict
from comparisons.scenario import ArrayGeometry, Requirement, Scenario
from comparisons.solvers import Solver, registry
from comparisons.solvers.wahba import WahbaSolver, primary_error

PRIORITISED = ("orekit", "basilisk-twobody", "wahba-baseline:weight=inf")


def has(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


NEEDS = {"orekit": "orekit_jpype", "basilisk-twobody": "Basilisk"}


@pytest.fixture(scope="module", params=PRIORITISED)
def prioritised(request) -> Solver:
    needed = NEEDS.get(request.param)
    if needed and not has(needed):
        pytest.skip(f"{needed} is not installed")
    return registry.get(request.param)


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def triad(p_B, P_N, s_B, S_N) -> np.ndarray:
    """The prioritised RN built from orthonormal triads (independent of every peer)."""
    def basis(a, b):
        n = unit(np.cross(a, b))
        return np.column_stack([a, np.cross(n, a), n])

    return basis(p_B, s_B) @ basis(P_N, S_N).T


def scenario(p_B, P_N, s_B, S_N, sigma=(0.1, -0.2, 0.3), kind="keep_in") -> Scenario:
    theta, sign = (0.0, 1.0) if kind == "keep_in" else (math.pi, -1.0)
    reqs = (Requirement("align", tuple(p_B), tuple(P_N)),
            Requirement(kind, tuple(s_B), tuple(sign * np.asarray(S_N)), theta=theta))
    return Scenario("t", tuple(sigma), reqs)


def pairs_of(sc: Scenario) -> list[np.ndarray]:
    t = peers.two_vector(sc)
    return [t.p_B, t.P_N, t.s_B, t.S_N]


RANDOM = peers.random_two_vector(40, seed=5)


def test_random_scenarios_match_the_triad(prioritised):
    for sc, sol in zip(RANDOM, prioritised.solve(RANDOM), strict=True):
        assert sol.status == "ok", sol.message
        p_B, P_N, s_B, S_N = pairs_of(sc)
        np.testing.assert_allclose(sol.RN @ P_N, p_B, atol=1e-13)  # the mapping's direction
        np.testing.assert_allclose(sol.RN, triad(p_B, P_N, s_B, S_N), atol=1e-12)


def test_rotating_either_frame_rotates_the_answer(prioritised):
    rng = np.random.default_rng(8)
    for sc in RANDOM[:10]:
        p_B, P_N, s_B, S_N = pairs_of(sc)
        C_N = frames.mrp_to_dcm(frames.quat_to_mrp(unit(rng.normal(size=4))))  # N -> N'
        D_B = frames.mrp_to_dcm(frames.quat_to_mrp(unit(rng.normal(size=4))))  # B -> B'
        base, turned_N, turned_B = prioritised.solve([
            sc, scenario(p_B, C_N @ P_N, s_B, C_N @ S_N),
            scenario(D_B @ p_B, P_N, D_B @ s_B, S_N)])
        np.testing.assert_allclose(turned_N.RN, base.RN @ C_N.T, atol=1e-12)
        np.testing.assert_allclose(turned_B.RN, D_B @ base.RN, atol=1e-12)


def test_keep_out_of_the_opposite_direction_is_the_same_problem(prioritised):
    sc = RANDOM[3]
    p_B, P_N, s_B, S_N = pairs_of(sc)
    a, b = prioritised.solve([sc, scenario(p_B, P_N, s_B, S_N, kind="keep_out")])
    np.testing.assert_allclose(a.RN, b.RN, atol=1e-15)


def test_agrees_with_the_oracle_on_random_scenarios(prioritised):
    oracle = registry.get("oracle")
    batch = RANDOM[:6]
    for sc, sol, truth in zip(batch, prioritised.solve(batch), oracle.solve(batch), strict=True):
        assert verdict.judge(sc, sol, truth).outcome == "agree"


@pytest.mark.parametrize("bad", [
    Scenario("cone", (0.1, 0.0, 0.0), (Requirement("align", (1, 0, 0), (0, 1, 0)),
                                        Requirement("keep_in", (0, 1, 0), (1, 0, 0),
                                                    theta=0.2))),
    Scenario("power", (0.1, 0.0, 0.0), (Requirement("align", (1, 0, 0), (0, 1, 0)),
                                         Requirement("power", (0, 1, 0), (1, 0, 0)))),
    Scenario("alone", (0.1, 0.0, 0.0), (Requirement("align", (1, 0, 0), (0, 1, 0)),)),
    Scenario("three", (0.1, 0.0, 0.0), (Requirement("align", (1, 0, 0), (0, 1, 0)),
                                         Requirement("keep_in", (0, 1, 0), (1, 0, 0)),
                                         Requirement("keep_in", (0, 0, 1), (1, 0, 0)))),
    Scenario("array", (0.1, 0.0, 0.0), (Requirement("align", (1, 0, 0), (0, 1, 0)),
                                         Requirement("keep_in", (0, 1, 0), (1, 0, 0)),
                                         Requirement("power", (0, 0, 1), (1, 0, 0))),
             array=ArrayGeometry((1, 0, 0))),
], ids=lambda s: s.name)
def test_what_is_not_two_vector_is_unsupported_with_a_reason(prioritised, bad):
    (sol,) = prioritised.solve([bad])
    assert sol.status == "unsupported" and sol.message
    assert not prioritised.supports(bad)


# --- degenerate geometries, in generic frames ------------------------------------------------

P, Q = unit([0.3, -0.5, 0.8]), unit([-0.6, 0.2, 0.4])


def degenerate(which: str, sign: float) -> Scenario:
    if which == "body":
        return scenario(P, Q, sign * P, unit([0.1, 0.9, -0.2]))
    return scenario(Q, P, unit([0.1, 0.9, -0.2]), sign * P)


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["parallel", "antiparallel"])
@pytest.mark.parametrize("which", ["body", "inertial"])
def test_exactly_degenerate_pairs(prioritised, which, sign):
    sc = degenerate(which, sign)
    (sol,) = prioritised.solve([sc])
    name = prioritised.name
    if name == "orekit":  # Hipparchus cannot build the rotation
        assert sol.status == "failed" and "zero norm" in sol.message
    elif name == "basilisk-twobody" and which == "body":  # no body frame carries both axes
        assert sol.status == "unsupported" and "parallel" in sol.message
    elif name == "basilisk-twobody":  # r3 = 0: NaN rates
        assert sol.status == "failed" and "non-finite" in sol.message
    else:  # scipy's primary-exact mode: some aligned attitude (every one ties)
        assert sol.status == "ok"
        t = peers.two_vector(sc)
        np.testing.assert_allclose(sol.RN @ t.P_N, t.p_B, atol=1e-14)


@pytest.mark.parametrize("eps", [1e-9, 1e-6, 1e-3])
@pytest.mark.parametrize("which", ["body", "inertial"])
def test_near_degenerate_pairs_keep_the_alignment(prioritised, which, eps):
    base = degenerate(which, 1.0)
    t = peers.two_vector(base)
    axis = unit(np.cross(P, [0.2, 0.3, 0.9]))
    tilted = frames.prv(axis, eps) @ P
    sc = (scenario(t.p_B, t.P_N, tilted, t.S_N) if which == "body"
          else scenario(t.p_B, t.P_N, t.s_B, tilted))
    (sol,) = prioritised.solve([sc])
    assert sol.status == "ok"
    m = verdict.solution_metrics(sc, sol)
    # Basilisk's r3 is not re-orthogonalised: within the harness's tolerance here, not exact
    off = 1e-7 if (prioritised.name, which) == ("basilisk-twobody", "inertial") else 1e-12
    assert m is not None and m["alignment_rad"] < off
    # the secondary as close as it can be: the angle between the pairs' angles
    best = abs(frames.vector_angle(*pairs_of(sc)[0::2]) - frames.vector_angle(*pairs_of(sc)[1::2]))
    assert -off < m["requirements"][1]["angle_rad"] - best < 1e-7


def test_basilisk_twobody_breaks_the_alignment_for_targets_1e12_apart():
    """Finding T1 (docs/basilisk-twobody.md): the module's r3 is not made perpendicular to r1."""
    if not has("Basilisk"):
        pytest.skip("Basilisk is not installed")
    t = peers.two_vector(degenerate("inertial", 1.0))
    axis = unit(np.cross(P, [0.2, 0.3, 0.9]))
    sc = scenario(t.p_B, t.P_N, t.s_B, frames.prv(axis, 1e-12) @ P)
    (sol,) = registry.get("basilisk-twobody").solve([sc])
    assert verdict.solution_metrics(sc, sol)["alignment_rad"] > 1e-8
    (ok,) = registry.get("orekit").solve([sc]) if has("orekit_jpype") else (None,)
    if ok is not None:
        assert verdict.solution_metrics(sc, ok)["alignment_rad"] < 1e-13


# --- Wahba ---------------------------------------------------------------------------------


@pytest.mark.parametrize("weight", [1.0, 10.0, 1e3, 1e6])
def test_wahba_primary_error_is_the_closed_form(weight):
    for sc, sol in zip(RANDOM, WahbaSolver(weight).solve(RANDOM), strict=True):
        m = verdict.solution_metrics(sc, sol)
        assert m["alignment_rad"] == pytest.approx(primary_error(sc, weight), abs=1e-12)


def test_wahba_with_a_large_finite_weight_breaks_the_primary():
    oracle = registry.get("oracle")
    batch = RANDOM[:4]
    for sc, sol, truth in zip(batch, WahbaSolver(1e3).solve(batch), oracle.solve(batch),
                              strict=True):
        v = verdict.judge(sc, sol, truth)
        assert (v.outcome, v.level) == ("worse", 0)


@pytest.mark.parametrize("weight", [0.0, -1.0, True, "x", math.nan])
def test_wahba_rejects_a_weight_that_is_not_positive(weight):
    from comparisons.errors import InputError

    with pytest.raises(InputError, match="weight"):
        WahbaSolver(weight)


# --- Orekit: the JVM ------------------------------------------------------------------------


def test_orekit_answers_the_same_from_several_threads():
    if not has("orekit_jpype"):
        pytest.skip("orekit_jpype is not installed")
    solver = registry.get("orekit")
    alone = solver.solve(RANDOM)
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda s: solver.solve([s])[0], RANDOM))
    for a, b in zip(alone, together, strict=True):
        np.testing.assert_array_equal(a.RN, b.RN)


def test_orekit_without_the_extra_is_unsupported_naming_it():
    code = """
import sys
sys.modules['orekit_jpype'] = None  # as if not installed: find_spec gives None
from comparisons import peers
from comparisons.solvers import registry
s = registry.get('orekit')
sol = s.solve(peers.random_two_vector(2))
print(all(x.status == 'unsupported' and 'attref-xcheck[orekit]' in x.message for x in sol),
      s.supports(peers.random_two_vector(1)[0]), 'jpype' in sys.modules)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.stdout.split() == ["True", "False", "False"], out.stderr
