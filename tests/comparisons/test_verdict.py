"""Verdicts on hand-built solutions whose relation to the truth is known by construction."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from decimal import Decimal, getcontext

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from comparisons import frames, generators, scenario, verdict, verdict_spaces
from comparisons.scenario import ArrayGeometry, Scenario
from comparisons.solvers import Solution

H1 = np.array(generators.H1_B)


def circle(s: Scenario):
    DN = generators.smallest_rotation_DN(s.BN, generators.H1_B, generators.HR1_N)
    return DN, (lambda psi: generators.on_aligned_circle(s.BN, psi))


def power_cosine(s: Scenario, RN: np.ndarray) -> float:
    r = s.requirements[1]
    return float(np.asarray(r.body_B) @ RN @ np.asarray(r.inertial_N))


# Delta > 0, K = 0: f = m + p cos + q sin has two roots psi0 +- acos(-m / r)
M, P, Q = 0.1, -0.5, 0.3
R, PSI0 = math.hypot(P, Q), math.atan2(Q, P)
ROOTS = (PSI0 - math.acos(-M / R), PSI0 + math.acos(-M / R))
S = generators.coefficients_scenario("two-roots", M - P, 2 * Q, M + P, 0.0)
DN, RN_OF = circle(S)


def ok(RN, **kw) -> Solution:
    return Solution("ok", RN=RN, **kw)


def test_same_attitude_agrees() -> None:
    RN = RN_OF(ROOTS[0])
    assert abs(power_cosine(S, RN)) < 1e-14  # the construction really is a root
    v = verdict.judge(S, ok(RN), ok(RN.copy(), certified=True))
    assert v.outcome == "agree" and v.level is None


def slew(RN: np.ndarray, s: Scenario = S) -> float:
    return float(Rotation.from_matrix(RN.T @ s.BN).magnitude())


def test_other_root_loses_the_tie_break_by_its_extra_slew() -> None:
    near, far = sorted((RN_OF(x) for x in ROOTS), key=slew)
    v = verdict.judge(S, ok(far), ok(near, certified=True))
    assert v.outcome == "worse" and v.level_name == "tie-break"
    assert v.amount == pytest.approx(slew(far) - slew(near), abs=1e-12)
    v = verdict.judge(S, ok(near), ok(far, certified=True))
    assert v.outcome == "truth_uncertified" and v.level_name == "tie-break"
    v = verdict.judge(S, ok(far, extra={"honours_tie_break": False}), ok(near, certified=True))
    assert v.outcome == "tie"


def test_equidistant_roots_are_a_tie() -> None:
    mid = 0.5 * (ROOTS[0] + ROOTS[1])
    s = Scenario("mid", tuple(frames.dcm_to_mrp(RN_OF(mid))), S.requirements)
    a, b = RN_OF(ROOTS[0]), RN_OF(ROOTS[1])
    assert slew(a, s) == pytest.approx(slew(b, s), abs=1e-12)
    v = verdict.judge(s, ok(a), ok(b, certified=True))
    assert v.outcome == "tie"
    gap = ROOTS[1] - ROOTS[0]
    assert v.details["distance_rad"] == pytest.approx(min(gap, 2 * math.pi - gap), abs=1e-9)


def test_off_root_is_worse_at_the_power_level_by_the_cosine() -> None:
    psi = ROOTS[0] + 1e-3
    expected = abs(M + P * math.cos(psi) + Q * math.sin(psi))
    v = verdict.judge(S, ok(RN_OF(psi)), ok(RN_OF(ROOTS[0]), certified=True))
    assert v.outcome == "worse" and v.level == 1
    assert v.amount == pytest.approx(expected, rel=1e-9)
    assert v.level_name == "1:power array"


def test_misalignment_is_worse_at_level_zero_in_radians() -> None:
    tilt = frames.prv(np.array([1.0, 0.0, 0.0]), 1e-5)
    v = verdict.judge(S, ok(tilt @ RN_OF(ROOTS[0])), ok(RN_OF(ROOTS[0]), certified=True))
    assert v.outcome == "worse" and v.level == 0
    assert v.amount == pytest.approx(1e-5, rel=1e-6)


def test_candidate_better_than_truth_means_the_truth_failed() -> None:
    v = verdict.judge(S, ok(RN_OF(ROOTS[0])), ok(RN_OF(ROOTS[0] + 0.01), certified=True))
    assert v.outcome == "truth_uncertified" and v.level == 1 and v.amount < 0


def test_uncertified_failed_unsupported_and_garbage() -> None:
    RN = RN_OF(ROOTS[0])
    assert verdict.judge(S, ok(RN), ok(RN, certified=False)).outcome == "truth_uncertified"
    assert verdict.judge(S, ok(RN), Solution("failed", message="x")).outcome == \
        "truth_uncertified"
    assert verdict.judge(S, Solution("failed", message="boom"), ok(RN, certified=True)).outcome \
        == "solver_error"
    assert verdict.judge(S, Solution("unsupported"), ok(RN, certified=True)).outcome == \
        "unsupported"
    assert verdict.judge(S, ok(np.ones((3, 3))), ok(RN, certified=True)).outcome == \
        "solver_error"
    assert verdict.judge(S, ok(np.full((3, 3), np.nan)), ok(RN, certified=True)).outcome == \
        "solver_error"


def test_tolerance_comes_from_the_scenario() -> None:
    psi = ROOTS[0] + 1e-3
    loose = Scenario(S.name, S.sigma_BN, S.requirements,
                     tolerances=scenario.Tolerances(violation=1e-2, attitude_rad=1e-2))
    assert verdict.judge(loose, ok(RN_OF(psi)), ok(RN_OF(ROOTS[0]), certified=True)).outcome \
        == "agree"


def test_array_angle_off_target_is_worse_at_the_array_level() -> None:
    a = np.asarray(S.requirements[1].body_B)
    b = np.cross(a, [1.0, 0.0, 0.0])
    b /= np.linalg.norm(b)
    s = Scenario(S.name, S.sigma_BN, S.requirements, array=ArrayGeometry(tuple(b)))
    RN = RN_OF(ROOTS[0])
    s_R = RN @ np.asarray(S.requirements[1].inertial_N)
    # the Sun is perpendicular to a at a root: the best array angle points b at s_R
    alpha = math.atan2(np.cross(a, b) @ s_R, b @ s_R)
    truth = ok(RN, certified=True)
    assert verdict.judge(s, ok(RN, alpha=alpha), truth).outcome == "agree"
    v = verdict.judge(s, ok(RN, alpha=alpha + 1e-3), truth)
    assert v.outcome == "worse" and v.level_name == "array"
    assert v.amount == pytest.approx(1e-3, rel=1e-6)


def test_verdict_serialises_and_prints_one_line() -> None:
    psi = ROOTS[0] + 1e-3
    v = verdict.judge(S, ok(RN_OF(psi)), ok(RN_OF(ROOTS[0]), certified=True))
    text = json.dumps(v.to_dict())
    assert json.loads(text)["outcome"] == "worse"
    line = str(v)
    assert "\n" not in line and "worse" in line and S.name in line
    failed = verdict.judge(S, Solution("failed", message="Traceback\n  line 1\nBoom"), ok(RN_OF(0)))
    assert "\n" not in str(failed) and "Boom" in str(failed)
    assert set(verdict.OUTCOMES) >= {"agree", "worse", "tie", "truth_uncertified",
                                     "solver_error", "unsupported"}


def test_reproducer_reads_back_to_the_scenario(tmp_path) -> None:
    v = verdict.judge(S, ok(RN_OF(ROOTS[0] + 1e-3)), ok(RN_OF(ROOTS[0]), certified=True))
    path = verdict.write_reproducer(S, v, tmp_path / "repro")
    back = scenario.load(path)
    assert back.requirements == S.requirements and back.sigma_BN == S.sigma_BN
    assert "worse" in back.notes


# ------------------------------------------------------------------------ spaces


def spaces_solutions(arcs, phi: float, shift: float = 0.0, psi: float = 0.0):
    """A candidate on the D circle and a sampling answer on R0 = PRV(h1, phi) DN."""
    R0 = frames.prv(H1, phi) @ DN
    cand = Solution("ok", RN=RN_OF(psi), psi=psi, spaces=[arcs])
    sampled = Solution("ok", RN=R0, spaces=[[(lo - phi + shift, hi - phi + shift)
                                             for lo, hi in arcs]],
                       extra={"R0": R0.tolist()})
    return cand, sampled


def band_arcs(K: float):
    """Exact arcs of |f| <= K for the two-root geometry (K below both critical values)."""
    lo1, hi1 = sorted(PSI0 - math.acos((s - M) / R) for s in (K, -K))
    lo2, hi2 = sorted(PSI0 + math.acos((s - M) / R) for s in (K, -K))
    return [(lo1, hi1), (lo2, hi2)]


def test_spaces_agree_after_the_offset_and_find_it() -> None:
    s = generators.coefficients_scenario("band", M - P, 2 * Q, M + P, 0.1)
    cand, sampled = spaces_solutions(band_arcs(0.1), phi=0.7)
    v = verdict_spaces.judge_spaces(s, cand, sampled)
    assert v.outcome == "agree", v
    assert v.details["psi_offset_rad"] == pytest.approx(0.7, abs=1e-12)
    assert v.details["levels"][0]["judged_by"] == "arcs"


def test_shifted_spaces_are_worse_by_the_shift() -> None:
    s = generators.coefficients_scenario("band", M - P, 2 * Q, M + P, 0.1)
    cand, sampled = spaces_solutions(band_arcs(0.1), phi=-2.0, shift=1e-4)
    v = verdict_spaces.judge_spaces(s, cand, sampled)
    assert v.outcome == "worse" and v.level == 1
    assert v.amount == pytest.approx(1e-4, rel=1e-6)


def test_tangent_level_is_judged_by_the_extrema() -> None:
    # K just below max|f| = r - m: f < -K only on a tiny arc around psi0 + pi, whose ends have
    # |df/dpsi| ~ 1e-4 (ill-conditioned); the sampling answer that misses the gap still agrees
    K = (R - M) - 1e-8
    s = generators.coefficients_scenario("tangent", M - P, 2 * Q, M + P, K)
    c1, c2 = math.acos((K - M) / R), math.acos((-K - M) / R)
    exact = [(PSI0 + c1, PSI0 + c2), (PSI0 + 2 * math.pi - c2, PSI0 + 2 * math.pi - c1)]
    exact = [(lo - 2 * math.pi, hi - 2 * math.pi) if lo >= math.pi else (lo, hi)
             for lo, hi in exact]
    merged = [(PSI0 + c1, PSI0 + 2 * math.pi - c1)]
    cand, sampled = spaces_solutions(exact, phi=0.3)
    sampled.spaces = spaces_solutions(merged, phi=0.3)[1].spaces
    truth = [None, (M - R, M + R)]
    v = verdict_spaces.judge_spaces(s, cand, sampled, truth)
    assert v.outcome == "agree" and "extrema" in v.reason
    level = v.details["levels"][0]
    assert level["judged_by"] == "extrema" and level["hausdorff_rad"] > 1e-4
    v = verdict_spaces.judge_spaces(s, cand, sampled, [None, (M - R - 1e-4, M + R)])
    assert v.outcome == "worse" and v.amount == pytest.approx(1e-4, rel=1e-6)
    # without the extrema: the arcs, within 2 sqrt(2 * 1e-8 / r) = 3.7e-4 rad near tangency
    v = verdict_spaces.judge_spaces(s, cand, sampled)
    assert v.outcome == "agree" and "loose" in v.reason
    far = spaces_solutions([(lo + 1e-3, hi + 1e-3) for lo, hi in exact], phi=0.3)[1]
    assert verdict_spaces.judge_spaces(s, cand, far).outcome == "worse"


def test_misaligned_sampling_circle_is_not_trusted() -> None:
    cand, sampled = spaces_solutions(band_arcs(0.1), phi=0.7)
    tilt = frames.prv(np.array([1.0, 0.0, 0.0]), 1e-6)
    sampled.extra["R0"] = (tilt @ np.asarray(sampled.extra["R0"])).tolist()
    s = generators.coefficients_scenario("band", M - P, 2 * Q, M + P, 0.1)
    assert verdict_spaces.judge_spaces(s, cand, sampled).outcome == "truth_uncertified"


def test_spaces_need_alignment_first_and_both_answers() -> None:
    s = generators.coefficients_scenario("band", M - P, 2 * Q, M + P, 0.1)
    cand, sampled = spaces_solutions(band_arcs(0.1), phi=0.7)
    swapped = Scenario("p", s.sigma_BN, s.requirements[::-1])
    assert verdict_spaces.judge_spaces(swapped, cand, sampled).outcome == "unsupported"
    assert verdict_spaces.judge_spaces(s, Solution("failed"), sampled).outcome == "solver_error"
    assert verdict_spaces.judge_spaces(s, cand, Solution("failed")).outcome == "truth_uncertified"
    cand.spaces = cand.spaces * 2
    assert verdict_spaces.judge_spaces(s, cand, sampled).outcome == "solver_error"


def test_uncertified_truth_names_its_levels() -> None:
    RN = RN_OF(ROOTS[0])
    levels = [{"index": 0, "kind": "align", "certified": True},
              {"index": 1, "kind": "power", "certified": False, "gap": 3e-7,
               "status": "Solve_Succeeded"}]
    v = verdict.judge(S, ok(RN), ok(RN, certified=False, extra={"levels": levels}))
    assert v.outcome == "truth_uncertified" and "1:power" in v.reason and "3e-07" in v.reason


def minimiser_scenario(eps: float) -> Scenario:
    """Align, maximum power (two roots ROOTS), then a keep-out infeasible everywhere whose
    cosine 0.8 + eps cos(psi) is nearly constant: its two candidate points differ by
    eps (cos ROOTS[0] - cos ROOTS[1]) in violation."""
    power = generators.requirement_on_circle("power", M, P, Q, K=0.0, name="array")
    keep = generators.requirement_on_circle("keep_out", 0.8, eps, 0.0, theta=1.0, name="cone")
    return generators.aligned_scenario("minimiser", [power, keep])


@pytest.mark.parametrize(("eps", "outcome"), [(1e-11, "tie"), (1e-12, "tie"), (1e-5, "worse")])
def test_a_minimiser_level_is_a_tie_when_its_points_differ_within_the_tolerance(eps, outcome):
    s = minimiser_scenario(eps)
    gap = abs(eps * (math.cos(ROOTS[0]) - math.cos(ROOTS[1])))
    assert (gap < s.tolerances.violation) == (outcome == "tie")
    better = min(ROOTS, key=lambda x: eps * math.cos(x))
    both = sorted((x, x) for x in ROOTS)
    phi = 0.4
    R0 = frames.prv(H1, phi) @ DN
    cand = Solution("ok", RN=RN_OF(better), psi=better, spaces=[both, both])
    sampled = Solution("ok", RN=R0, spaces=[[(x - phi, x - phi) for x, _ in both],
                                            [(better - phi, better - phi)]],
                       extra={"R0": R0.tolist()})
    v = verdict_spaces.judge_spaces(s, cand, sampled)
    assert v.outcome == outcome, v
    level = v.details["levels"][1]
    assert level["hausdorff_rad"] > 1.0 and level["tie_excess"] == pytest.approx(gap, rel=1e-3)
    if outcome == "worse":
        assert v.level == 2
    else:
        assert v.details["ties"] == [2]
        # the same arcs with a tolerance below the gap are worse at the keep-out level
        tight = replace(s, tolerances=replace(s.tolerances, violation=gap / 10))
        assert verdict_spaces.judge_spaces(tight, cand, sampled).level == 2


def exact_minimiser_gap(s: Scenario) -> Decimal:
    """|difference| of the keep-out cosine (level 2) between the two max-power points (level
    1) of the aligned circle, in 60-digit decimals from the scenario's doubles, without
    trigonometry: DN by Rodrigues from cos = h1 . BN hR1 and sin = |h1 x BN hR1|, the two
    roots of m + p cos + q sin = 0 in closed form."""
    getcontext().prec = 60

    def dot(a, b):
        return sum(x * y for x, y in zip(a, b, strict=True))

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

    def unit(a):
        a = [Decimal(x) for x in a]
        n = dot(a, a).sqrt()
        return [x / n for x in a]

    def rotate(e, c, sn, v):  # PRV(e, angle) v with cos c, sin sn (passive)
        return [c * x + (1 - c) * dot(e, v) * ei - sn * y
                for x, ei, y in zip(v, e, cross(e, v), strict=True)]

    sig = [Decimal(x) for x in s.sigma_BN]
    s2 = dot(sig, sig)

    def BN(v):  # Eq. 3.153: v + (8 [s~]^2 v - 4 (1 - s^2) [s~] v) / (1 + s^2)^2
        sv = cross(sig, v)
        return [x + (8 * y - 4 * (1 - s2) * z) / (1 + s2) ** 2
                for x, y, z in zip(v, cross(sig, sv), sv, strict=True)]

    align, power, keep = s.requirements
    h1, x = unit(align.body_B), BN(unit(align.inertial_N))
    axis = cross(h1, x)
    sa = dot(axis, axis).sqrt()
    e, ca = [a / sa for a in axis], dot(h1, x)

    def mpq(r):
        u, w = unit(r.body_B), rotate(e, ca, sa, BN(unit(r.inertial_N)))
        m = dot(u, h1) * dot(w, h1)
        return m, dot(u, w) - m, -dot(u, cross(h1, w))

    (mP, pP, qP), (mK, pK, qK) = mpq(power), mpq(keep)
    r2 = pP * pP + qP * qP
    root = (r2 - mP * mP).sqrt()
    cosines = [mK + pK * (-mP * pP + g * qP * root) / r2 + qK * (-mP * qP - g * pP * root) / r2
               for g in (1, -1)]
    return abs(cosines[0] - cosines[1])


def test_keep_h1_parallel_1e_12_is_a_tie_by_the_exact_gap() -> None:
    """The edge case's two max-power points differ by 6.2e-13 in keep-out violation (exact
    decimals), far inside the 1e-8 tolerance: both points are optimal within it. The
    analytic arcs keep both, the sampling oracle the strictly better one; not worse."""
    from comparisons import edge_cases
    from comparisons.solvers.analytic import AnalyticSolver
    from comparisons.solvers.sampling import SamplingSolver

    s = next(x for x in edge_cases.library() if x.name == "keep-h1-parallel-1e-12")
    gap = float(exact_minimiser_gap(s))
    assert 1e-13 < gap < 1e-12
    cand, sampled = AnalyticSolver().solve([s])[0], SamplingSolver().solve([s])[0]
    v = verdict_spaces.judge_spaces(s, cand, sampled)
    assert v.outcome in ("agree", "tie"), v
    if v.outcome == "tie":
        assert v.details["ties"] == [2]
        assert v.details["levels"][1]["tie_excess"] == pytest.approx(gap, rel=1e-3)


def test_a_level_below_a_minimiser_keeps_the_minimisers_tolerance() -> None:
    """Maximum power without a root (|m| > r): the power level is the single minimiser of
    |c| at psi* = atan2(q, p) + pi, located by a sampler only to about sqrt(violation / r).
    A keep-out level below (violated there, slope 0.6) that inherits the point must accept
    the same error (found on the section3 random family: 3e-6 rad at both levels), and
    still catch a real shift."""
    m, p, q = 0.6, 0.3, 0.2
    psi_star = math.atan2(q, p) + math.pi - 2 * math.pi
    power = generators.requirement_on_circle("power", m, p, q, K=0.0, name="array")
    keep = generators.requirement_on_circle("keep_out", 0.1, 0.5, -0.4, theta=1.8, name="cone")
    s = generators.aligned_scenario("minimiser-below", [power, keep])
    R0 = frames.prv(H1, 0.0) @ DN
    cand = Solution("ok", RN=RN_OF(psi_star), psi=psi_star, spaces=[[(psi_star, psi_star)]] * 2)
    for shift, outcome in ((3e-6, "agree"), (3e-2, "worse")):
        x = psi_star + shift
        sampled = Solution("ok", RN=R0, spaces=[[(x, x)]] * 2, extra={"R0": R0.tolist()})
        v = verdict_spaces.judge_spaces(s, cand, sampled)
        assert v.outcome == outcome, v
        below = v.details["levels"][1]
        assert below["hausdorff_rad"] == pytest.approx(shift, rel=1e-6)
    assert v.level == 1  # the shift is caught where it happens, at the power level
    assert "inherited_limit_rad" in below and below["inherited_limit_rad"] > 3e-6


# --------------------------------------------------------------------- the tolerance model


def test_an_uncertified_truth_tie_break_never_makes_the_candidate_worse() -> None:
    near, far = sorted((RN_OF(p) for p in ROOTS), key=slew)
    truth = ok(near, certified=True, extra={"tie_break_certified": False})
    v = verdict.judge(S, ok(far), truth)
    assert v.outcome == "tie" and "uncertified" in v.reason
    assert verdict.judge(S, ok(far), ok(near, certified=True)).outcome == "worse"


# Align, a keep-in band the circle enters by 1e-12 (an arc 4e-6 rad wide about psi = 0 of
# the standard circle), a keep-out c2 = 0.6 sin(psi) violated everywhere: the exact answer
# is the arc's end at negative psi.
BAND = generators.aligned_scenario("band", [
    generators.requirement_on_circle("keep_in", 0.2, 0.5, 0.0,
                                     theta=math.acos(0.7 - 1e-12), name="band"),
    generators.requirement_on_circle("keep_out", 0.0, 0.0, 0.6, theta=math.acos(-0.3))])
BAND_DN, BAND_RN = circle(BAND)


def band_end(spent: float) -> float:
    """psi (< 0) of the band's end when it is spent by `spent` (c1 = 0.7 - 1e-12 - spent)."""
    return -math.acos((0.5 - 1e-12 - spent) / 0.5)


def test_a_truth_that_spends_an_earlier_level_within_tolerance_cannot_make_exact_worse() -> None:
    exact = ok(BAND_RN(band_end(0.0)))
    spent = ok(BAND_RN(band_end(5e-9)), certified=True, extra={"levels": []})
    m = verdict.solution_metrics(BAND, spent)
    assert 4e-9 < m["violations"][1] < 6e-9  # within the 1e-8 tolerance at the band
    gain = (verdict.solution_metrics(BAND, exact)["violations"][2] - m["violations"][2])
    assert gain > 1e-5  # and far beyond it at the keep-out
    v = verdict.judge(BAND, exact, spent)
    assert v.outcome == "agree", v  # judged against the truth holding the exact values
    assert v.details["parted_at"] in (0, 1)  # the alignment angles differ by rounding
    assert abs(v.details["violations_resolved"][2] - m["violations"][2] - gain) < 1e-9


def test_a_candidate_that_trades_the_alignment_for_power_is_a_trade() -> None:
    from comparisons.solvers.oracle import OracleSolver

    # c = 0.5 + 0.3 cos + 0.1 sin >= 0.18 on the circle, K 0.05 below: power infeasible there,
    # and off the circle the incidence improves linearly
    sc = generators.coefficients_scenario("trade", 0.2, 0.2, 0.8, 0.0)
    cosines = np.array([power_cosine(sc, circle(sc)[1](p)) for p in np.linspace(-3, 3, 601)])
    sc = replace(sc, requirements=(sc.requirements[0], replace(
        sc.requirements[1], K=float(np.min(np.abs(cosines))) - 0.05)))
    truth = OracleSolver().solve_one(sc)
    assert truth.certified
    best = None
    for axis in np.eye(3):
        for sign in (1.0, -1.0):
            RN = frames.prv(axis, sign * 5.4e-8) @ truth.RN
            m = verdict.solution_metrics(sc, ok(RN))
            if m["alignment_rad"] < 1e-7 and (best is None or m["violations"][1]
                                               < best[1]["violations"][1]):
                best = (RN, m)
    m_t = verdict.solution_metrics(sc, truth)
    assert m_t["violations"][1] - best[1]["violations"][1] > 2e-8  # gained beyond 1e-8
    v = verdict.judge(sc, ok(best[0]), truth)
    assert v.outcome == "trade", v
    assert v.level == 0 and v.amount == pytest.approx(best[1]["alignment_rad"], rel=1e-6)
    assert v.details["gained"] == pytest.approx(
        m_t["violations"][1] - best[1]["violations"][1], rel=1e-6)
    assert "trade" in verdict.OUTCOMES


# --------------------------------------------------------------------- NaN fails closed


def test_a_nan_array_angle_is_never_agree() -> None:
    a = np.asarray(S.requirements[1].body_B)
    b = np.cross(a, [1.0, 0.0, 0.0])
    s = Scenario(S.name, S.sigma_BN, S.requirements,
                 array=ArrayGeometry(tuple(b / np.linalg.norm(b))))
    RN = RN_OF(ROOTS[0])
    v = verdict.judge(s, ok(RN, alpha=math.nan), ok(RN, certified=True))
    assert v.outcome == "solver_error" and "array_error_rad" in v.reason


def test_nan_metrics_fail_closed_on_either_side() -> None:
    RN = RN_OF(ROOTS[0])
    truth = ok(RN, certified=True)
    m = verdict.solution_metrics(S, truth)
    bad = {**m, "requirements": [{**m["requirements"][0], "angle_rad": math.nan},
                                 *m["requirements"][1:]]}
    assert verdict.judge_metrics(S, ok(RN), truth, bad, m).outcome == "solver_error"
    assert verdict.judge_metrics(S, ok(RN), truth, m, bad).outcome == "truth_uncertified"
    slewless = {**m, "slew_rad": math.nan}
    for m_c, m_t in ((slewless, m), (m, slewless)):
        assert verdict.judge_metrics(S, ok(RN), truth, m_c, m_t).outcome not in (
            "agree", "tie")


# ------------------------------------------- spaces: one tolerance model with the attitudes


def test_spaces_after_a_requirement_flat_to_1e_12_are_a_trade_not_worse() -> None:
    from comparisons.solvers.analytic import AnalyticSolver
    from comparisons.solvers.sampling import SamplingSolver

    # a keep-in or power requirement varying by 1.8e-13 on the aligned circle (the analytic
    # solver keeps it whole, VIOLATION_TIE = 1e-12; the sampling oracle cuts it at its
    # COS_EPS = 1e-13), then a keep-out that the whole circle meets better
    sc = generators.random_scenarios(139, seed=0, family="nearly_flat")[138]
    (cand,) = AnalyticSolver().solve([sc])
    sampled = SamplingSolver().solve_one(sc)
    DN = verdict_spaces.circle_frame(sc, cand)
    h1 = np.asarray(sc.requirements[0].body_B)
    cosines = [verdict.solution_metrics(sc, ok(frames.prv(h1, p) @ DN))["requirements"][1]
               ["cosine"] for p in np.linspace(-math.pi, math.pi, 721)]
    assert np.ptp(cosines) < 1e-12  # flat to the analytic tie, by an independent evaluation
    v = verdict_spaces.judge_spaces(sc, cand, sampled)
    assert v.outcome == "trade", v
    assert v.level == 2 and v.amount > 1e-8 and v.details["trades"] == [2]


def test_spaces_with_nan_extrema_are_never_agree() -> None:
    s = generators.coefficients_scenario("band", M - P, 2 * Q, M + P, 0.1)
    cand, sampled = spaces_solutions(band_arcs(0.1), phi=0.7)
    assert verdict_spaces.judge_spaces(s, cand, sampled).outcome == "agree"
    v = verdict_spaces.judge_spaces(s, cand, sampled, extrema=[None, (math.nan, math.nan)])
    assert v.outcome != "agree"


def test_alignment_angles_apart_by_rounding_do_not_hide_a_trade() -> None:
    from comparisons.solvers.analytic import AnalyticSolver
    from comparisons.solvers.oracle import OracleSolver

    # the analytic solver keeps a requirement flat to 1.8e-13 whole and gives 1.6e-13 there
    # to gain 1.36 at the keep-out; both alignments are exact to 1e-16 rad, but not equal
    sc = generators.random_scenarios(139, seed=0, family="nearly_flat")[138]
    (cand,) = AnalyticSolver().solve([sc])
    truth = OracleSolver().solve_one(sc)
    m_c, m_t = verdict.solution_metrics(sc, cand), verdict.solution_metrics(sc, truth)
    assert max(m_c["alignment_rad"], m_t["alignment_rad"]) < 1e-15
    assert 0 < m_c["violations"][1] - m_t["violations"][1] < 1e-12
    v = verdict.judge(sc, cand, truth)
    assert v.outcome == "trade" and v.level == 1, v
    assert v.details["gained"] == pytest.approx(m_t["violations"][2] - m_c["violations"][2])


def test_a_candidate_nearer_within_the_truths_ill_conditioned_tie_break_is_a_tie() -> None:
    # the truth stops at the farther root with its tie-break ill-conditioned: a candidate at
    # the nearer root is a tie when the truth's figure (sin^2(slew / 2) units) covers the
    # difference, and the truth's failure when it does not
    near, far = sorted((RN_OF(p) for p in ROOTS), key=slew)
    needed = math.sin(0.5 * slew(far)) ** 2 - math.sin(0.5 * slew(near)) ** 2

    def truth(rounding: float) -> Solution:
        tie = {"status": "ill_conditioned", "certified": False, "rounding": rounding,
               "gap": 0.0, "certificate": "held-set ends"}
        return ok(far, certified=True, extra={"tie_break_certified": False, "tie_break": tie})

    v = verdict.judge(S, ok(near), truth(1.1 * needed))
    assert v.outcome == "tie" and "figure" in v.reason, v
    assert v.details["tie_break_figure_rad"] >= slew(far) - slew(near)
    assert verdict.judge(S, ok(near), truth(0.5 * needed)).outcome == "truth_uncertified"


def test_an_ill_conditioned_level_is_known_to_its_open_gap_unless_its_ends_certify_it() -> None:
    # known to [bound, value + rounding]: the gap widens the figure when neither the bound nor
    # the held set's ends certified the level
    level = {"status": "ill_conditioned", "certified": False, "rounding": 1e-3, "gap": 0.02}
    assert verdict.level_figure(level) == 0.02
    assert verdict.level_figure({**level, "certificate": "held-set ends"}) == 1e-3
    assert verdict.level_figure({**level, "status": "Solve_Succeeded"}) == 1e-3
    assert verdict.level_figure({**level, "gap": float("nan")}) == 1e-3
