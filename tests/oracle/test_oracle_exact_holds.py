"""Exact lexicographic holds and honest certificates at degenerate geometry.

Truth is the sampling check (the circle of aligned attitudes from the full DCM, bracketed
roots) and closed forms of constructed cosines; the geometry is the toolkit's near-tangent and
nearly flat families and hand-built near-ties.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import oracle
from oracle import Problem, Requirement
from oracle.attitude import attitude_distance, prv, quaternion_from_dcm

R = Requirement
Z = np.array([0.0, 0.0, 1.0])
HOLD_SLACK = 1e-13
"""The exactness the oracle promises: the final attitude within it of every level's optimum."""


def on_z(m: float, p: float, q: float) -> tuple[np.ndarray, np.ndarray]:
    """(u_B, v_N) with u . PRV(z, psi) v = m + p cos(psi) + q sin(psi) on the circle aligning
    z with z from [BN] = I (both vectors at angles beta, delta from z, azimuths apart)."""
    r = math.hypot(p, q)
    beta = 0.5 * (math.acos(max(-1.0, m - r)) + math.acos(min(1.0, m + r)))
    delta = 0.5 * (math.acos(max(-1.0, m - r)) - math.acos(min(1.0, m + r)))
    phi = math.atan2(q, p)
    u = np.array([math.sin(beta), 0.0, math.cos(beta)])
    v = np.array([math.sin(delta) * math.cos(phi), math.sin(delta) * math.sin(phi),
                  math.cos(delta)])
    return u, v


def cosine(u: np.ndarray, v: np.ndarray, psi: float) -> float:
    return float(u @ prv(Z, psi) @ v)


def test_on_z_builds_the_promised_sinusoid():
    u, v = on_z(0.1, -0.4, 0.25)
    for psi in (0.0, 0.7, -2.0):
        assert abs(cosine(u, v, psi) - (0.1 - 0.4 * math.cos(psi) + 0.25 * math.sin(psi))) < 1e-14


# Align z, then a keep-in band that the circle just misses (by 1e-12 .. 1e-7 in cosine) or
# just enters, then a keep-out that pulls away from the band's best point: the slack a truth
# spends at the band is bought back at the keep-out.
MISSES = (1e-12, -1e-12, 3e-10, -3e-10, 1e-7, -1e-7)


def band_problem(miss: float, BN: np.ndarray) -> Problem:
    u1, v1 = on_z(0.2, 0.5, 0.0)          # c1 = 0.2 + 0.5 cos(psi), top 0.7 at psi = 0
    u2, v2 = on_z(0.0, 0.0, 0.6)          # c2 = 0.6 sin(psi): the keep-out wants psi < 0
    return Problem([R.align(Z, Z), R.keep_in(u1, v1, math.acos(0.7 + miss)),
                    R.keep_out(u2, v2, math.acos(-0.3))], BN)


@pytest.mark.parametrize("miss", MISSES)
def test_final_attitude_holds_every_level_to_the_slack(miss):
    problem = band_problem(miss, prv(Z, 0.4))
    sol = oracle.solve(problem)
    sampled = oracle.sample(problem)
    for lv, best in zip(sol.levels, sampled.optimum, strict=True):
        assert lv.violation - lv.value <= HOLD_SLACK, str(lv)
        # never better than the exact optimum by what a spent slack would buy (a band end
        # at slope 1e-6 moves 1e-10 rad per 1e-16 of cosine rounding: 6e-11 at the keep-out)
        assert lv.violation >= best - 1e-10, (lv, best)
        if lv.certified and lv.bound is not None:
            assert lv.bound - 1e-9 <= lv.value <= lv.bound + 1e-8
        assert lv.hold_excess == lv.violation - lv.value
    # the band's optimum and the keep-out's, both exact to far below the verdict tolerance
    assert abs(sol.levels[1].violation - max(miss, 0.0)) <= 1e-13
    assert abs(sol.violations[2] - sampled.optimum[2]) <= 1e-10


@pytest.mark.parametrize("seed", range(6))
def test_random_near_tangent_and_flat_levels_are_never_below_sampling(seed):
    rng = np.random.default_rng([seed, 19])
    for _ in range(4):
        miss = float(10 ** rng.uniform(-15, -6)) * (1 if rng.uniform() < 0.5 else -1)
        amp = float(10 ** rng.uniform(-12, -0.5))
        m, phase = float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-np.pi, np.pi))
        u1, v1 = on_z(m, amp * math.cos(phase), amp * math.sin(phase))
        u2, v2 = on_z(*(float(x) for x in rng.uniform(-0.3, 0.3, size=3)))
        top = min(m + amp + miss, 1.0)
        q = rng.normal(size=4)
        problem = Problem([R.align(Z, Z), R.keep_in(u1, v1, math.acos(top)),
                           R.keep_out(u2, v2, float(rng.uniform(0.5, 2.5)))],
                          oracle.attitude.dcm_from_quaternion(q))
        sol = oracle.solve(problem)
        sampled = oracle.sample(problem)
        for lv, best in zip(sol.levels, sampled.optimum, strict=True):
            if sol.certified:
                assert lv.violation >= best - 1e-10, (miss, amp, lv, best)
            assert lv.violation - lv.value <= HOLD_SLACK or not lv.certified


def test_close_minimisers_are_reported_not_pinned():
    # Power (K = 0) on c = -delta + 0.5 (1 - cos psi): two roots 1e-3 rad apart; a keep-out
    # violated equally at both (its cosine even in psi): two minimisers 1e-3 rad apart.
    half = 5e-4
    delta = 0.5 * (1.0 - math.cos(half))
    up, vp = on_z(0.5 - delta, -0.5, 0.0)
    uk, vk = on_z(0.0, 0.5, 0.0)
    for side in (1.0, -1.0):
        BN = prv(Z, side * 0.9)  # nearer the root at psi = side * half
        problem = Problem([R.align(Z, Z), R.power(up, vp, 0.0), R.keep_out(uk, vk, 2.0)], BN)
        sol = oracle.solve(problem)
        ambiguous = [lv for lv in sol.all_levels if lv.ambiguous]
        assert ambiguous and all(lv.note for lv in ambiguous)
        expected = quaternion_from_dcm(prv(Z, side * half))
        assert attitude_distance(sol.q_RN, expected) < 1e-6, [str(lv) for lv in sol.all_levels]


def test_certificate_says_which_levels_it_covers():
    problem = band_problem(1e-9, prv(Z, 0.4))
    sol = oracle.solve(problem)
    assert sol.certified_levels == ["0:align", "1:keep_in", "2:keep_out"]
    assert sol.tie_break_certified is sol.tie_break.certified
    d = sol.to_dict()
    assert d["certified_levels"] == sol.certified_levels
    assert all("hold_excess" in lv and "note" in lv for lv in d["levels"])
    assert "tie-break" in str(sol)


def test_held_limits_let_later_levels_gain_only_what_the_limit_buys():
    # holding the band 1e-8 looser than its optimum buys the keep-out at most what moving
    # along c1 = 0.7 - 1e-8 gives: c2 = 0.6 sin(psi) at the band's new end
    problem = band_problem(-1e-12, prv(Z, 0.4))
    exact = oracle.solve(problem)
    loose = oracle.solve(problem, held=[0.0, 1e-8])
    psi_end = math.acos((0.7 - 1e-12 - 1e-8 - 0.2) / 0.5)
    gain = 0.6 * (math.sin(psi_end) - math.sin(math.acos((0.7 - 1e-12 - 0.2) / 0.5)))
    assert loose.levels[1].status == "held"
    assert loose.violations[1] <= 1e-8 + HOLD_SLACK
    assert abs((exact.violations[2] - loose.violations[2]) - gain) <= 1e-10


def test_bad_held_limits_are_refused():
    problem = band_problem(0.0, np.eye(3))
    with pytest.raises(oracle.InputError) as info:
        oracle.solve(problem, held=[0.0, -1.0])
    assert info.value.field == "held"
    with pytest.raises(oracle.InputError) as info:
        oracle.solve(problem, start_RN=np.ones((3, 3)))
    assert info.value.field == "start_RN"


def test_sampling_finds_the_figure5_gap_just_below_the_critical_k():
    # Figure 5's Eq. 13 coefficients A, B, C = -0.863, -0.216, -0.483: c = m + p cos + q sin
    # with |c| at most |m| + r (the critical K). At K = |m| + r - 1e-12 the power space misses
    # a gap of 2 acos(1 - 1e-12 / r) = 6.05e-6 rad about the extremum.
    A, B, C = -0.863, -0.216, -0.483
    m, p, q = 0.5 * (A + C), 0.5 * (C - A), 0.5 * B
    u, v = on_z(m, p, q)
    r = float(np.linalg.norm(np.cross(u, Z)) * np.linalg.norm(np.cross(v, Z)))
    K = abs(float((u @ Z) * (v @ Z))) + r - 1e-12
    sampled = oracle.sample(Problem([R.align(Z, Z), R.power(u, v, K)], np.eye(3)))
    gap = 2 * math.pi - sum(b - a for a, b in sampled.arcs[1])
    expected = 2 * math.acos(1 - 1e-12 / r)
    assert expected == pytest.approx(6.05e-6, rel=1e-3)
    assert gap == pytest.approx(expected, rel=1e-4)  # the cosine's rounding: 1e-16 / 1e-12
    assert sampled.optimum[1] == 0.0 and sampled.resolution <= 1e-12
    # and the mirror case: a 4e-6-rad arc of a keep-in whose bound is 1e-12 below the top
    u1, v1 = on_z(0.2, 0.5, 0.0)
    tiny = oracle.sample(Problem([R.align(Z, Z), R.keep_in(u1, v1, math.acos(0.7 - 1e-12))],
                                 np.eye(3)))
    width = sum(b - a for a, b in tiny.arcs[1])
    assert width == pytest.approx(2 * math.acos(1 - 2e-12), rel=1e-3)
