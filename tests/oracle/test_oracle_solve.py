"""The lexicographic solve against geometry with known answers, invariants and the bound.

Most cases put the aligned axis on z (h1_B = hR1_N = z, [BN] aligned), so the aligned attitudes
are RN = PRV(z, psi) and each cosine is elementary: with a_B = (sin b, 0, cos b) and
s_N = (sin d, 0, cos d), a . RN s = sin b sin d cos psi + cos b cos d.
"""

from __future__ import annotations

import json
import multiprocessing
import pickle

import numpy as np
import pytest

import oracle
from oracle import Problem, Requirement
from oracle.attitude import attitude_distance, dcm_from_quaternion, prv, quaternion_from_dcm
from oracle.nlp import Row, solve_level

R = Requirement
X, Y, Z = np.eye(3)
ALIGN_Z = R.align(Z, Z)


def tilted(angle: float) -> np.ndarray:
    return np.array([np.sin(angle), 0.0, np.cos(angle)])


def near(RN: np.ndarray, expected: np.ndarray, tol: float = 1e-7) -> bool:
    return attitude_distance(quaternion_from_dcm(RN), quaternion_from_dcm(expected)) < tol


def check_evidence(sol: oracle.Solution) -> None:
    assert sol.certified
    for lv in sol.all_levels:
        if lv.bound is not None:
            assert lv.bound <= lv.value + 1e-9  # a lower bound, never above the optimum
    assert np.allclose(sol.RN, dcm_from_quaternion(sol.q_RN), atol=1e-12)
    assert np.allclose(sol.RN @ sol.RN.T, np.eye(3), atol=1e-12)


def test_align_only_is_the_smallest_rotation_of_the_current_attitude():
    BN = prv(tilted(1.0), 0.7)
    sol = oracle.solve(Problem([R.align(X, tilted(0.4))], BN))
    check_evidence(sol)
    w = BN @ tilted(0.4)
    smallest = np.arctan2(np.linalg.norm(np.cross(w, X)), w @ X)
    assert np.allclose(sol.RN @ tilted(0.4), X, atol=1e-10)
    assert abs(attitude_distance(sol.q_RN, quaternion_from_dcm(BN)) - smallest) < 1e-7
    assert sol.alignment_residual <= 1e-10


def test_max_power_picks_the_root_nearest_the_current_attitude():
    # a = x, s tilted: c = sin d cos psi, zero at psi = +-pi/2; BN at psi = 0.3.
    reqs = [ALIGN_Z, R.power(X, tilted(0.8), 0.0)]
    sol = oracle.solve(Problem(reqs, prv(Z, 0.3)))
    check_evidence(sol)
    assert near(sol.RN, prv(Z, np.pi / 2))
    assert np.all(sol.violations <= 1e-10)


def test_keep_out_overrides_the_tie_break():
    # keep_out(y, x, pi/2 + 0.1): -sin psi <= cos(pi/2 + 0.1) excludes psi = -pi/2.
    reqs = [ALIGN_Z, R.power(X, tilted(0.8), 0.0), R.keep_out(Y, X, np.pi / 2 + 0.1)]
    sol = oracle.solve(Problem(reqs, prv(Z, -0.3)))
    check_evidence(sol)
    assert near(sol.RN, prv(Z, np.pi / 2))
    assert np.all(sol.violations <= 1e-10)


@pytest.mark.parametrize(("b", "d", "K"), [(0.3, 0.5, 0.0), (0.2, 0.3, 0.4), (0.6, 0.1, 0.05)])
def test_infeasible_power_is_minimised_and_pins_later_levels(b, d, K):
    # b + d < pi/2: |c| is smallest at psi = pi, where c = cos(b + d).
    reqs = [ALIGN_Z, R.power(tilted(b), tilted(d), K), R.keep_out(X, -X, 0.4)]
    sol = oracle.solve(Problem(reqs, np.eye(3)))
    check_evidence(sol)
    power, keep = sol.levels[1], sol.levels[2]
    assert abs(power.value - (np.cos(b + d) - K)) < 1e-10
    assert near(sol.RN, prv(Z, np.pi))
    # At psi = pi, x . RN (-x) = 1: the keep-out violation is 1 - cos(0.4), nothing to optimise.
    assert keep.status == "pinned"
    assert abs(keep.value - (1 - np.cos(0.4))) < 1e-10


def test_power_axis_along_the_aligned_axis_is_constant():
    # a = z: c = z . RN s = cos d on every aligned attitude; the tie-break keeps [BN].
    reqs = [ALIGN_Z, R.power(Z, tilted(0.5), 0.2)]
    sol = oracle.solve(Problem(reqs, prv(Z, 0.9)))
    check_evidence(sol)
    assert abs(sol.levels[1].value - (np.cos(0.5) - 0.2)) < 1e-10
    assert near(sol.RN, prv(Z, 0.9))


@pytest.mark.parametrize(("req", "expected_psi"), [
    (R.keep_in(X, X, 0.0), 0.0),          # cone of 0: x must sit on x
    (R.keep_out(X, X, np.pi), np.pi),     # cone of pi: x must sit on -x
    (R.keep_in(X, X, np.pi), 0.7),        # always satisfied: the tie-break decides
    (R.keep_out(X, X, 0.0), 0.7),         # always satisfied
    (R.power(X, Y, 1.0), 0.7),            # K = 1: always satisfied
])
def test_degenerate_cones_and_bands(req, expected_psi):
    sol = oracle.solve(Problem([ALIGN_Z, req], prv(Z, 0.7)))
    check_evidence(sol)
    assert sol.levels[1].value <= 1e-10
    assert near(sol.RN, prv(Z, expected_psi), 1e-6)


def test_antiparallel_alignment():
    sol = oracle.solve(Problem([R.align(Z, -Z), R.power(X, X, 0.0)], np.eye(3)))
    check_evidence(sol)
    assert np.allclose(sol.RN @ -Z, Z, atol=1e-10)
    assert abs(X @ sol.RN @ X) < 1e-10


def test_power_first_then_infeasible_alignment():
    # |z . RN z| <= 0.5 caps the alignment cosine of z on z at 0.5.
    reqs = [R.power(Z, Z, 0.5), R.align(Z, Z), R.keep_out(X, X, 0.3)]
    sol = oracle.solve(Problem(reqs, np.eye(3)))
    check_evidence(sol)
    assert sol.levels[0].value <= 1e-10
    assert abs(sol.levels[1].value - 0.5) < 1e-9


def test_power_first_compatible_alignment_is_exact():
    reqs = [R.power(X, Z, 0.0), R.align(Z, Z), R.keep_out(Y, X, 1.0)]
    sol = oracle.solve(Problem(reqs, prv(tilted(0.4), 0.5)))
    check_evidence(sol)
    assert np.all(sol.violations <= 1e-10)
    assert np.allclose(sol.RN @ Z, Z, atol=1e-10)


def test_feasible_problems_are_solved_in_every_order():
    rng = np.random.default_rng(11)
    RN_true = dcm_from_quaternion(rng.normal(size=4))
    u = [v / np.linalg.norm(v) for v in rng.normal(size=(4, 3))]
    # Requirements that RN_true meets with margin, in every kind.
    reqs = [R.align(u[0], RN_true.T @ u[0]),
            R.power(u[1], RN_true.T @ (u[1] + 0.3 * u[2]), 0.99),
            R.keep_in(u[2], RN_true.T @ u[2], 0.5),
            R.keep_out(u[3], -(RN_true.T @ u[3]), 0.5)]
    for order in ([0, 1, 2, 3], [3, 2, 1, 0], [1, 0, 3, 2], [2, 3, 0, 1]):
        sol = oracle.solve(Problem([reqs[i] for i in order], np.eye(3)))
        assert sol.certified
        assert np.all(sol.violations <= 1e-9), order


def test_random_problems_have_valid_bounds_and_agree_with_sampling():
    from oracle.acceptance import random_problem

    rng = np.random.default_rng([7, 7])
    for _ in range(12):
        p = random_problem(rng, "apkk")
        sol = oracle.solve(p)
        check = oracle.sample(p)
        for lv, v in zip(sol.levels, check.optimum, strict=True):
            assert abs(lv.value - v) < 1e-10
            if lv.bound is not None:
                assert lv.bound <= lv.value + 1e-9
        assert attitude_distance(sol.q_RN, quaternion_from_dcm(check.RN)) < 1e-7


def test_results_print_and_serialise():
    reqs = [ALIGN_Z, R.power(X, tilted(0.8), 0.1), R.keep_out(Y, X, 2.0)]
    sol = oracle.solve(Problem(reqs, np.eye(3)))
    text = str(sol)
    assert "certified" in text and "power" in text and "tie-break" in text
    d = json.loads(json.dumps(sol.to_dict()))
    assert len(d["levels"]) == 3 and d["tie_break"]["kind"] == "tie_break"
    assert np.allclose(d["RN"], sol.RN)
    assert pickle.loads(pickle.dumps(sol)).certified == sol.certified


def test_failed_ipopt_is_a_status():
    M = R.align(Z, Z).form()
    res = solve_level(np.array([1.0, 0, 0, 0]), [Row(M, 0.9, np.inf), Row(M, -np.inf, -0.9)],
                      Row(R.power(X, X, 0.0).form(), 0.0, 0.0))
    assert not res.success
    assert isinstance(res.status, str) and res.status
    assert np.isclose(np.linalg.norm(res.q), 1.0)


def _solve_in_child(_: int) -> list[float]:
    reqs = [ALIGN_Z, R.power(X, tilted(0.8), 0.0)]
    return oracle.solve(Problem(reqs, prv(Z, 0.3))).q_RN.tolist()


def test_works_in_a_fresh_process():
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(1) as pool:
        q = np.array(pool.map(_solve_in_child, [0])[0])
    assert near(dcm_from_quaternion(q), prv(Z, np.pi / 2))


def test_two_compatible_alignments_fix_the_attitude():
    # z on z and x on y: RN is the quarter turn about z; later levels are evaluated there.
    reqs = [ALIGN_Z, R.align(X, Y), R.keep_out(Y, X, 0.2)]
    sol = oracle.solve(Problem(reqs, np.eye(3)))
    check_evidence(sol)
    assert near(sol.RN, prv(Z, np.pi / 2))
    assert np.allclose(sol.RN @ Y, X, atol=1e-10)
    assert sol.levels[2].status == "pinned" and sol.levels[2].value <= 1e-10


def test_incompatible_second_alignment_is_minimised():
    # x on z while z is on z: x . RN z = 0 on every aligned attitude, violation exactly 1.
    sol = oracle.solve(Problem([ALIGN_Z, R.align(X, Z)], prv(Z, 0.4)))
    check_evidence(sol)
    assert abs(sol.levels[1].value - 1.0) < 1e-10
    assert near(sol.RN, prv(Z, 0.4))


def test_a_level_the_aligned_attitude_already_meets_costs_no_solve():
    # Body z already points where it must at BN = PRV(x, 0.6), so the aligned attitude is BN.
    # There body y is 55.6 deg from inertial z: a 30 deg keep-out of it is already met.
    BN = prv(X, 0.6)
    met = Problem([R.align(Z, BN.T @ Z), R.keep_out(Y, Z, np.radians(30.0))], BN)
    sol = oracle.solve(met)
    check_evidence(sol)
    keep = sol.levels[1]
    assert keep.status == "warm start met" and keep.solves == 0 and keep.value == 0.0
    assert keep.certified and keep.bound == 0.0
    # nothing needs to move: the answer is BN itself (independent truth)
    assert attitude_distance(sol.q_RN, quaternion_from_dcm(BN)) < 1e-9
    # body x on its own Sun line (a . s = 1 at BN) breaks |a . s| <= 0.2: that level is solved
    unmet = Problem([R.align(Z, BN.T @ Z), R.power(X, BN.T @ X, 0.2)], BN)
    power = oracle.solve(unmet).levels[1]
    assert power.status != "warm start met" and power.solves >= 1 and power.certified
    assert power.value <= 1e-9
