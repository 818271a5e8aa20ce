"""Each erratum of docs/errata.md on its scenario file: printed form vs corrected vs sampling."""

from __future__ import annotations

import itertools
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import analytic as an
from analytic import published
from analytic.alignment import alignment_error
from analytic.array import ArrayFlag
from analytic.coefficients import circle_coefficients, quadratic_form
from analytic.reference import _reference
from conftest import prv_scipy

DIR = Path(__file__).resolve().parents[2] / "scenarios" / "errata"
GRID = np.linspace(-np.pi, np.pi, 360000, endpoint=False)
KINDS = {"align": an.Align, "power": an.Power, "keep_in": an.KeepIn, "keep_out": an.KeepOut}


def _angle(d: dict, key: str, default: float | None = None) -> float | None:
    if f"{key}_deg" in d:
        return math.radians(d[f"{key}_deg"])
    return d.get(key, default)


def load(name: str):
    d = tomllib.loads((DIR / f"{name}.toml").read_text())
    BN = an.frames.mrp_to_dcm(np.array(d["attitude"]["sigma_BN"], float))
    reqs = []
    for r in d["requirements"]:
        args = [np.array(r["body_B"], float), np.array(r["inertial_N"], float)]
        if r["kind"] == "power":
            args.append(r["K"] if "K" in r else math.sin(_angle(r, "gamma")))
        elif r["kind"] != "align":
            args.append(_angle(r, "theta"))
        reqs.append(KINDS[r["kind"]](*args))
    array = None
    if "array" in d:
        a = d["array"]
        array = an.ArrayGeometry(np.array(a["zero_B"], float), _angle(a, "angle", 0.0),
                                 _angle(a, "sigma"))
    return BN, reqs, array


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def coefficients(BN, reqs, j):
    """(A, B, C) of requirement j on the circle of reqs[0] (general Eq. 1 form)."""
    ref = an.reference(BN, reqs[:1])
    return quadratic_form(*circle_coefficients(unit(reqs[j].u_B), unit(reqs[j].v_N),
                                               unit(reqs[0].u_B), ref.DN))


def sampled_cosine(BN, reqs, j):
    DN = an.reference(BN, reqs[:1]).DN
    h1 = unit(reqs[0].u_B)
    RN = prv_scipy(np.broadcast_to(h1, (*GRID.shape, 3)), GRID) @ DN
    return np.einsum("i,mij,j->m", unit(reqs[j].u_B), RN, unit(reqs[j].v_N))


def test_eq22c_gamma_is_the_complement():
    BN, reqs, _ = load("eq22c-incidence-definition")
    ref = an.reference(BN, reqs)
    s_R = ref.RN @ unit(reqs[1].v_N)
    assert ref.holds.all()
    assert published.gamma_eq22c(unit(reqs[1].u_B), s_R) == pytest.approx(np.pi / 2)
    assert ref.gamma == pytest.approx(0.0, abs=1e-15)
    assert np.arcsin(np.abs(sampled_cosine(BN, reqs, 1)).min()) == pytest.approx(0.0, abs=1e-5)


def test_alg1_a_zero_loses_the_root_at_pi():
    BN, reqs, _ = load("alg1-a-zero-lost-root")
    A, B, C = coefficients(BN, reqs, 1)
    assert (A, B, C) == (0.0, 2.0, 0.0)
    candidates = published.optimal_pra(A, B, C)
    assert len(candidates) == 1  # the root at psi = pi is lost
    h1 = unit(reqs[0].u_B)
    # Section 3's choice among the candidates, g = h2 . RN (-s) >= cos(pi - theta)
    g = [-unit(reqs[2].u_B) @ prv_scipy(h1, p) @ unit(reqs[2].v_N) for p in candidates]
    psi_printed = published.section3_choice(candidates, g, -math.cos(reqs[2].theta))
    c_keep = unit(reqs[2].u_B) @ prv_scipy(h1, psi_printed) @ unit(reqs[2].v_N)
    assert c_keep == pytest.approx(1.0)  # printed: panel faces the Sun, keep-out violated
    ref = an.reference(BN, reqs)
    assert ref.holds.all() and abs(ref.psi) == pytest.approx(np.pi)
    assert sorted(np.abs(an.optimal_pra(A, B, C))) == pytest.approx([0.0, np.pi])


def test_eq17_loses_digits_near_a_zero():
    BN, reqs, _ = load("eq17-near-a-zero-precision")
    A, B, C = coefficients(BN, reqs, 1)
    f = lambda p: (A * np.tan(p / 2) ** 2 + B * np.tan(p / 2) + C) / (1 + np.tan(p / 2) ** 2)  # noqa: E731
    near0 = min(published.eq17_roots(A, B, C), key=abs)
    assert abs(f(near0)) > 1e-10
    ref = an.reference(BN, reqs)
    assert ref.violation[1] <= 1e-15


def test_alg3_printed_discriminant_declares_a_nonempty_space_empty():
    BN, reqs, _ = load("alg3-discriminant")
    D, E, F = coefficients(BN, [reqs[0], an.KeepIn(reqs[1].u_B, -unit(reqs[1].v_N), 0.0)], 1)
    Q = -math.cos(reqs[1].theta)
    printed = published.keepout_space(D, E, F, Q)
    assert len(printed) == 1 and printed[0][0] == printed[0][1]
    truth = sampled_cosine(BN, reqs, 1) <= math.cos(reqs[1].theta)
    assert truth.mean() * 360 == pytest.approx(120, abs=0.01)
    Theta = an.keepout_space(D, E, F, Q)
    assert np.degrees(Theta.measure()) == pytest.approx(120, abs=1e-9)
    ref = an.reference(BN, reqs)
    assert ref.holds.all()
    # with the E^2 discriminant the printed branches give the right arc
    s = math.sqrt(E * E - 4 * (D - Q) * (F - Q))
    th1, th2 = (2 * math.atan((-E + k * s) / (2 * (D - Q))) for k in (-1, 1))
    assert np.ravel(Theta.to_list()) == pytest.approx([th2, th1])


def test_alg3_empty_theta_returns_argmin_abs_g_not_argmax_g():
    BN, reqs, _ = load("alg3-empty-theta-choice")
    D, E, F = coefficients(BN, [reqs[0], an.KeepIn(reqs[1].u_B, -unit(reqs[1].v_N), 0.0)], 1)
    Q = -math.cos(reqs[1].theta)
    ((p, _),) = published.keepout_space(D, E, F, Q)
    c = sampled_cosine(BN, reqs, 1)
    bound = math.cos(reqs[1].theta)
    h1 = unit(reqs[0].u_B)
    c_printed = unit(reqs[1].u_B) @ prv_scipy(h1, p) @ unit(reqs[1].v_N)
    assert c_printed - bound == pytest.approx(0.8)
    ref = an.reference(BN, reqs)
    assert ref.violation[1] == pytest.approx(0.3, abs=1e-12)
    assert ref.violation[1] <= (c - bound).min() + 1e-12
    assert np.degrees(ref.psi) == pytest.approx(-90, abs=1e-3)  # near-ties to 1e-12 kept


def test_eq40_is_only_the_magnitude():
    BN, reqs, array = load("eq40-signed-array-angle")
    ref = an.reference(BN, reqs, array)
    b = unit(array.b_B)
    printed = published.alpha_eq40(b, ref.b_R_B)
    assert np.degrees(printed) == pytest.approx(60)
    assert np.degrees(ref.alpha) == pytest.approx(-60)
    a, s_R = unit(reqs[1].u_B), ref.RN @ unit(reqs[1].v_N)
    n = lambda al: np.cos(al) * b + np.sin(al) * np.cross(a, b)  # noqa: E731
    assert np.degrees(np.arccos(n(printed) @ s_R)) == pytest.approx(120)
    alphas = np.linspace(-np.pi, np.pi, 36000, endpoint=False)
    best = alphas[np.argmax([n(x) @ s_R for x in alphas])]
    assert np.degrees(best) == pytest.approx(-60, abs=0.01)


def test_eq39_is_singular_with_the_sun_on_the_axis():
    BN, reqs, array = load("eq39-sun-along-drive-axis")
    ref = an.reference(BN, reqs, array)
    s_R = ref.RN @ unit(reqs[1].v_N)
    assert np.isnan(published.b_R_eq39(unit(reqs[1].u_B), s_R)).all()
    assert ref.array_flag == ArrayFlag.SUN_ALONG_AXIS
    assert np.degrees(ref.alpha) == pytest.approx(40)


def test_eq43_is_undefined_below_gamma():
    BN, reqs, array = load("eq43-sigma-below-gamma")
    ref = an.reference(BN, reqs, array)
    assert np.degrees(ref.gamma) == pytest.approx(30)
    assert np.isnan(published.epsilon_eq43(array.sigma, float(ref.gamma)))
    assert ref.epsilon == 0.0 and np.isfinite(ref.alpha)
    assert ref.array_flag == ArrayFlag.SIGMA_BELOW_GAMMA


@pytest.mark.parametrize("name,expect", [("alg2-empty-branch", "empty"),
                                         ("alg2-whole-circle-branch", "undefined")])
def test_alg2_extracted_branches(name, expect):
    BN, reqs, _ = load(name)
    A, B, C = coefficients(BN, reqs, 1)
    K = float(reqs[1].K)
    printed = published.power_space(A, B, C, K)
    truth = np.abs(sampled_cosine(BN, reqs, 1)) <= K
    Psi = an.power_space(A, B, C, K)
    assert np.degrees(Psi.measure()) == pytest.approx(truth.mean() * 360, abs=0.01)
    if expect == "empty":
        assert printed == [] and truth.any()
        assert B * B - 4 * A * C > 0
    else:
        assert printed is None and truth.all()
        assert Psi.measure() == pytest.approx(2 * np.pi)


@pytest.mark.parametrize("name,printed_min", [("eq7-near-parallel", 1e-9),
                                              ("eq7-near-antiparallel", 1e-4)])
def test_eq7_loses_the_alignment_near_parallel_and_antiparallel(name, printed_min):
    BN, reqs, _ = load(name)
    h1, hR1 = unit(reqs[0].u_B), unit(reqs[0].v_N)
    DN = published.dn_eq7(BN, h1, hR1)
    assert alignment_error(DN, h1, hR1) > printed_min
    assert an.reference(BN, reqs).alignment_error <= 1e-15
    # exactly anti-parallel the printed axis is 0/0
    assert np.isnan(published.dn_eq7(np.eye(3), h1, -h1)).all()


def _rotated_problem(BN, reqs, Q_B, Q_N):
    """The same problem written in the body frame Q_B B and the inertial frame Q_N N."""
    return Q_B @ BN @ Q_N.T, [type(r)(Q_B @ unit(r.u_B), Q_N @ unit(r.v_N), *(
        [r.K] if r.kind == "power" else [])) for r in reqs]


def _nudged(v, k, i):
    """v with component i moved by k units in the last place."""
    v = np.array(v, float)
    for _ in range(abs(k)):
        v[i] = np.nextafter(v[i], np.copysign(np.inf, k))
    return v


@pytest.mark.parametrize("compiled", [True, False])
def test_power_first_with_two_parallel_pairs_holds_power_nearest_the_current_attitude(
        rng, compiled):
    # h1 = a and hR1 = s: the power is constant (incidence 90 deg) on the aligned circle and the
    # tilt axis a x s is rounding noise. Independent truth: every attitude with h1 at
    # phi = 90 deg - arcsin K from hR1 holds power (a . RN s = h1 . RN hR1 = cos phi), none
    # nearer hR1 does, and the nearest of them to BN is |angle(BN^T h1, hR1) - phi| away.
    BN0, reqs0, _ = load("power-first-two-parallel-pairs")
    cases = [(BN0, reqs0)]
    for k, i in ((1, 0), (-1, 1), (4, 2), (-4, 0)):  # ulp neighbourhood of both pairs
        a = _nudged(reqs0[0].u_B, k, i)
        s = _nudged(reqs0[0].v_N, -k, (i + 1) % 3)
        cases.append((BN0, [an.Power(a, s, 0.0), reqs0[1]]))
    for Q in Rotation.random(6, random_state=rng).as_matrix().reshape(3, 2, 3, 3):
        cases.append(_rotated_problem(BN0, reqs0, Q[0], Q[1]))  # generic frames
    cases.append((Rotation.random(random_state=rng).as_matrix(),
                  [an.Power(reqs0[0].u_B, -unit(reqs0[0].v_N), 0.2), reqs0[1]]))
    for BN, reqs in cases:
        ref = _reference(BN[None], reqs, None, compiled=compiled)
        h1, hR1 = unit(reqs[1].u_B), unit(reqs[1].v_N)
        phi = np.pi / 2 - np.arcsin(reqs[0].K)
        theta0 = np.arccos(np.clip(h1 @ BN @ hR1, -1, 1))
        slew = np.arccos(np.clip((np.trace(ref.RN[0] @ BN.T) - 1) / 2, -1, 1))
        assert ref.violation[0, 0] <= 1e-12
        assert ref.alignment_error[0] == pytest.approx(phi, abs=1e-9)
        assert slew == pytest.approx(abs(theta0 - phi), abs=1e-7)


def _relaxed_circle_cases(rng):
    """Power first (K = 0) with one pair parallel, the Sun on +-hR1 or a on +-h1 (both signs),
    exactly, at +-1 and +-4 ulp of one component of the pinned vector and in two random
    frames, each with a keep-out cone (c <= 1/2) about the attitude of least alignment error
    nearest BN (there c = 1) and a keep-in cone (c >= -1/2) about its opposite (c = -1): where
    the old code stopped, every cone is violated by 1/2."""
    from comparisons import variants
    from comparisons.scenario import Requirement, Scenario

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "comparisons"))
    import brute_force

    out = []
    for pin, sign in itertools.product(("s-hR1", "a-h1"), (1.0, -1.0)):
        h1, hR1, a, sun = (unit(rng.normal(size=3)) for _ in range(4))
        if pin == "s-hR1":
            sun = sign * hR1
        else:
            a = sign * h1
        sigma = tuple(an.frames.dcm_to_mrp(Rotation.random(random_state=rng).as_matrix()))
        for k, i in ((0, 0), (1, 0), (-1, 1), (4, 2), (-4, 1)):
            a_k, s_k = (a, _nudged(sun, k, i)) if pin == "s-hR1" else (_nudged(a, k, i), sun)
            base = (Requirement("power", tuple(a_k), tuple(s_k), K=0.0),
                    Requirement("align", tuple(h1), tuple(hR1)))
            bare = Scenario(f"{pin}{sign:+.0f}-ulp{k}", sigma, base)
            R_n = brute_force.relaxed_truth(bare)  # the least-error attitude nearest BN
            e = R_n @ hR1 if pin == "s-hR1" else h1  # the circle's axis: c = (u.e)^2 + ...
            u = unit(rng.normal(size=3))
            while abs(u @ e) > 0.7:  # ... (1 - (u.e)^2) cos(psi) reaches past the bound
                u = unit(rng.normal(size=3))
            for kind, v, theta in (("keep_out", R_n.T @ u, np.pi / 3),
                                   ("keep_in", -R_n.T @ u, 2 * np.pi / 3)):
                s = Scenario(f"{bare.name}-{kind}", sigma, (*base, Requirement(
                    kind, tuple(u), tuple(v), theta=theta)))
                out.append(s)
                if k == 0:
                    out += [x.scenario for x in variants.frame_variants(s, 2, seed=len(out))]
    return out, brute_force


def _analytic_requirements(s) -> list:
    """A comparisons Scenario's requirements as analytic.reference takes them."""
    return [KINDS[r.kind](np.array(r.body_B), np.array(r.inertial_N), *(
        [r.K] if r.kind == "power" else [] if r.kind == "align" else [r.theta]))
        for r in s.requirements]


def _slew(RN: np.ndarray, BN: np.ndarray) -> float:
    """The principal angle from BN to RN, rad."""
    return float(np.arccos(np.clip((np.trace(RN @ BN.T) - 1) / 2, -1, 1)))


@pytest.mark.parametrize("compiled", [True, False])
def test_power_first_constant_power_refines_the_cones_on_the_least_error_circle(rng, compiled):
    # A constant power level that misses the aligned circle leaves a circle of attitudes of
    # least alignment error; the cones after it are solved on that circle. Independent truth:
    # brute_force.relaxed_truth builds the circle from the geometry (scipy) and samples it.
    scenarios, brute_force = _relaxed_circle_cases(rng)
    assert len(scenarios) == 56
    for s in scenarios:
        truth = brute_force.relaxed_truth(s)
        reqs = _analytic_requirements(s)
        ref = _reference(s.BN[None], reqs, None, compiled=compiled)
        cone = reqs[2]
        c_t = unit(cone.u_B) @ truth @ unit(cone.v_N)
        v_t = max(0.0, c_t - np.cos(cone.theta)) if cone.kind == "keep_out" else max(
            0.0, np.cos(cone.theta) - c_t)
        slew_t, slew = _slew(truth, s.BN), _slew(ref.RN[0], s.BN)
        assert ref.violation[0, 0] <= 1e-12, s.name
        assert ref.alignment_error[0] == pytest.approx(
            alignment_error(truth, unit(reqs[1].u_B), unit(reqs[1].v_N)), abs=1e-9), s.name
        assert ref.violation[0, 2] <= v_t + 1e-12, s.name
        assert v_t == 0.0, s.name  # the cone holds somewhere on the circle: the test bites
        assert slew <= slew_t + 1e-7, s.name


def _surface_cases(rng):
    """The erratum's scenario (a = h1, s = hR1: the least-error attitudes are a surface), at
    +-1 and +-4 ulp of both pairs and in two random frames, each with a keep-out cone about
    the Sun (a cone that depends on hR1's body direction alone) and a keep-in cone of body
    axis -h1 (h1's inertial direction alone), both violated by 0.3 at the attitude of least
    error nearest BN (where the old code stopped)."""
    from comparisons import variants
    from comparisons.scenario import Requirement, Scenario

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "comparisons"))
    import brute_force

    BN0, reqs0, _ = load("power-first-two-parallel-pairs")
    sigma = tuple(an.frames.dcm_to_mrp(BN0))
    a0, s0 = unit(reqs0[0].u_B), unit(reqs0[0].v_N)
    out = []
    for k, i in ((0, 0), (1, 0), (-1, 1), (4, 2), (-4, 0)):
        a, sun = _nudged(a0, k, i), _nudged(s0, -k, (i + 1) % 3)
        base = (Requirement("power", tuple(a), tuple(sun), K=0.0),
                Requirement("align", tuple(a0), tuple(s0)))
        bare = Scenario(f"surface-ulp{k}", sigma, base)
        R_n = brute_force.relaxed_truth(bare, n_surface=181)  # nearest BN, to a degree
        u, v = unit(rng.normal(size=3)), unit(rng.normal(size=3))
        u, v = u * np.sign(u @ R_n @ s0), v * np.sign(a0 @ R_n @ v)
        c_out = u @ R_n @ s0 - 0.3
        c_in = -a0 @ R_n @ v + 0.3
        for kind, cone in (("keep_out", Requirement("keep_out", tuple(u), tuple(s0),
                                                    theta=float(np.arccos(c_out)))),
                           ("keep_in", Requirement("keep_in", tuple(-a0), tuple(v),
                                                   theta=float(np.arccos(c_in))))):
            s = Scenario(f"{bare.name}-{kind}", sigma, (*base, cone))
            out.append(s)
            if k == 0:
                out += [x.scenario for x in variants.frame_variants(s, 2, seed=len(out))]
    return out, brute_force


@pytest.mark.parametrize("compiled", [True, False])
def test_power_first_two_parallel_pairs_refines_cones_of_hR1_or_h1_on_the_surface(rng, compiled):
    # Both pairs parallel: every attitude with h1 . (body hR1) = K holds power with the least
    # alignment error (a surface). A cone about the Sun depends on hR1's body direction alone
    # and a cone of body axis h1 on h1's inertial direction alone: the levels are then solved
    # on one circle of those directions and the nearest attitude is the smallest turn of BN.
    # Independent witness: brute_force.relaxed_truth samples the surface on a (psi1, psi2) grid
    # (scipy); the analytic answer may be no worse at any level, nor farther from BN.
    scenarios, brute_force = _surface_cases(rng)
    assert len(scenarios) == 14
    for s in scenarios:
        truth = brute_force.relaxed_truth(s, n_surface=361)
        reqs = _analytic_requirements(s)
        ref = _reference(s.BN[None], reqs, None, compiled=compiled)
        cone = s.requirements[2]
        c_t = np.array(cone.body_B) @ truth @ np.array(cone.inertial_N)
        lo, hi = cone.bounds
        v_t = max(0.0, lo - c_t, c_t - hi)
        slew_t, slew = _slew(truth, s.BN), _slew(ref.RN[0], s.BN)
        assert ref.violation[0, 0] <= 1e-12, s.name
        assert ref.alignment_error[0] == pytest.approx(np.pi / 2, abs=1e-9), s.name
        assert v_t == 0.0, s.name  # the cone holds somewhere on the surface: the test bites
        assert ref.violation[0, 2] <= 1e-12, s.name
        assert slew <= slew_t + 1e-9, s.name
