"""Numerical edges: extreme magnitudes, subnormals, float32, and geometry within one ulp of
every singular case. Results are checked against dense sampling of the aligned circle
written here (reliability_helpers.circle_cosines), or must be the documented error."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reliability_helpers import circle_cosines
from scipy.spatial.transform import Rotation

import analytic

N_SAMPLES = 200_001
PSI = np.linspace(-np.pi, np.pi, N_SAMPLES)
STEP = 2 * np.pi / (N_SAMPLES - 1)
BN0 = Rotation.from_rotvec([0.3, -0.5, 0.2]).as_matrix().T
H1 = np.array([3.0, 4.0, 12.0])          # integer components: exact under subnormal scaling
HR1 = np.array([-2.0, 6.0, 9.0])
A_B = np.array([4.0, -3.0, 0.0])         # perpendicular to H1
S_N = np.array([1.0, 2.0, 2.0])
C_B = np.array([12.0, 0.0, -3.0])        # perpendicular to H1
C_N = np.array([2.0, -1.0, 2.0])
ZERO_B = np.cross(A_B, [0.0, 0.0, 1.0])  # perpendicular to the drive axis A_B


def up(x: float, n: int = 1) -> float:
    for _ in range(n):
        x = math.nextafter(x, math.inf)
    return x


def down(x: float, n: int = 1) -> float:
    for _ in range(n):
        x = math.nextafter(x, -math.inf)
    return x


def problem(scale: float = 1.0, dtype=np.float64, K: float = 0.3, theta: float = 0.7):
    v = [np.asarray(x * scale, dtype=dtype) for x in (H1, HR1, A_B, S_N, C_B, C_N, ZERO_B)]
    reqs = [analytic.Align(v[0], v[1]), analytic.Power(v[2], v[3], dtype(K)),
            analytic.KeepOut(v[4], v[5], dtype(theta))]
    return reqs, analytic.ArrayGeometry(v[6], dtype(0.1))


def finite(ref: analytic.Reference) -> bool:
    arrays = [ref.RN, ref.q_RN, ref.sigma_RN, ref.psi, ref.cosine, ref.violation, ref.gamma,
              ref.alpha, ref.alignment_error]
    return all(np.all(np.isfinite(a)) for a in arrays if a is not None)


# --- magnitudes and dtypes ------------------------------------------------------------------

@pytest.mark.parametrize("scale", [5e-324, 1e-320, 1e-300, 1e-150, 1e-20, 1e20, 1e150, 1e300,
                                   1e307])
def test_every_vector_scaled_gives_the_unit_result(scale):
    ref_1 = analytic.reference(BN0, *problem())
    ref = analytic.reference(BN0, *problem(scale))
    assert finite(ref)
    for a, b in ((ref.RN, ref_1.RN), (ref.violation, ref_1.violation), (ref.alpha, ref_1.alpha),
                 (ref.gamma, ref_1.gamma)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-14)


def test_subnormal_vectors_keep_their_direction_exactly():
    """5e-324 * (3, 4, 12) is exact, so the reference is the one of (3, 4, 12) to rounding."""
    tiny = analytic.reference(BN0, [analytic.Align(H1 * 5e-324, HR1 * 5e-324)])
    one = analytic.reference(BN0, [analytic.Align(H1, HR1)])
    np.testing.assert_allclose(tiny.RN, one.RN, rtol=0, atol=4e-16)


@pytest.mark.parametrize("bad", [[5e-324 / 2, 0.0, 0.0], [0.0, -0.0, 0.0]])
def test_vectors_that_are_zero_after_rounding_are_the_documented_error(bad):
    with pytest.raises(analytic.InputError) as info:
        analytic.reference(BN0, [analytic.Align(bad, HR1)])
    assert info.value.field == "requirements[0].u_B"


def test_float32_inputs_equal_their_float64_values():
    reqs32, arr32 = problem(dtype=np.float32)
    to64 = [type(r)(*(np.asarray(getattr(r, f), np.float64)
                      for f in r.__dataclass_fields__)) for r in reqs32]
    arr64 = analytic.ArrayGeometry(np.asarray(arr32.b_B, np.float64),
                                   np.float64(arr32.alpha_current))
    ref32 = analytic.reference(BN0, reqs32, arr32)
    ref64 = analytic.reference(BN0, to64, arr64)
    assert ref32.RN.dtype == np.float64 and finite(ref32)
    np.testing.assert_array_equal(ref32.RN, ref64.RN)
    np.testing.assert_array_equal(ref32.alpha, ref64.alpha)


def test_float32_attitude_is_the_documented_error():
    """A float32 DCM is orthonormal only to about 5e-8, beyond the 1e-9 DCM tolerance."""
    BN32 = BN0.astype(np.float32)
    assert np.abs(BN32.astype(float) @ BN32.astype(float).T - np.eye(3)).max() > 1e-9
    with pytest.raises(analytic.InputError) as info:
        analytic.reference(BN32, [analytic.Align(H1, HR1)])
    assert info.value.field == "BN" and "orthonormal" in str(info.value)


# --- alignment: parallel and anti-parallel, one ulp off -------------------------------------

def h1_N() -> np.ndarray:
    return BN0.T @ (H1 / np.linalg.norm(H1))


def one_ulp_off(v: np.ndarray, sign: int) -> np.ndarray:
    w = v.copy()
    w[0] = math.nextafter(w[0], sign * math.inf)
    return w


@pytest.mark.parametrize("target", ["parallel", "parallel+ulp", "parallel-ulp", "anti",
                                    "anti+ulp", "anti-ulp"])
def test_alignment_at_parallel_and_anti_parallel(target):
    base = h1_N() if target.startswith("parallel") else -h1_N()
    hR1 = base if "ulp" not in target else one_ulp_off(base, 1 if "+" in target else -1)
    ref = analytic.reference(BN0, [analytic.Align(H1, hR1)])
    assert finite(ref)
    RN = ref.RN.reshape(3, 3)
    np.testing.assert_allclose(RN @ RN.T, np.eye(3), atol=1e-15)
    assert float(ref.alignment_error.ravel()[0]) <= 1e-14
    # the smallest rotation: its angle is the angle between h1_N and hR1 (independent atan2)
    u = hR1 / np.linalg.norm(hR1)
    want = math.atan2(np.linalg.norm(np.cross(h1_N(), u)), h1_N() @ u)
    got = Rotation.from_matrix((RN @ BN0.T).T).magnitude()
    assert abs(got - want) <= 1e-12


# --- power: Algorithm 2 at A = 0, B = 0, Delta = 0, K = A and the critical K ---------------

def f_of_psi(A: float, B: float, C: float, psi: np.ndarray = PSI) -> np.ndarray:
    """(A t^2 + B t + C) / (1 + t^2), t = tan(psi/2), as half-angle sinusoid (no t at pi)."""
    s, c = np.sin(psi / 2), np.cos(psi / 2)
    return A * s * s + B * s * c + C * c * c


def inside(arcs: list[tuple[float, float]], psi: np.ndarray, slack: float) -> np.ndarray:
    out = np.zeros(psi.shape, bool)
    for lo, hi in arcs:
        out |= np.mod(psi - lo + slack, 2 * np.pi) <= hi - lo + 2 * slack
    return out


def check_band(arcs: list[tuple[float, float]], f, lo: float, hi: float):
    """Arcs are {lo <= f <= hi} up to sampling: clear members in, clear non-members out, and
    every arc (ends and middle) feasible, or when the band is empty of least violation."""
    def gap(psi):
        value = f(psi)
        return np.maximum(lo - value, value - hi)

    g = gap(PSI)
    least = max(g.min(), 0.0)
    assert np.all(inside(arcs, PSI[g < -1e-9], 1e-9)), "a feasible psi is missing"
    assert not np.any(inside(arcs, PSI[g > least + 1e-9], -1e-9)), "a worse psi is included"
    assert arcs, "a solution space is never empty (empty bands give the least violation)"
    ends = np.array([x for a, b in arcs for x in (a, (a + b) / 2, b)])
    assert np.all(gap(ends) <= least + 1e-9), (arcs, gap(ends), g.min())


def extremes(A: float, B: float, C: float) -> tuple[float, float]:
    m, r = (A + C) / 2, math.hypot(A - C, B) / 2
    return m - r, m + r


COEFFICIENTS = {
    "A=0": (0.0, 0.6, -0.3), "A=+ulp": (5e-324, 0.6, -0.3), "A=-ulp": (-5e-324, 0.6, -0.3),
    "B=0": (0.7, 0.0, -0.2), "B=ulp": (0.7, 5e-324, -0.2),
    "Delta=0": (0.5, 1.0, 0.5), "Delta=+ulp": (0.5, up(1.0), 0.5),
    "Delta=-ulp": (0.5, down(1.0), 0.5),
    "A=C,B=0": (0.4, 0.0, 0.4), "A=C,B=ulp": (0.4, 5e-324, 0.4),
    "all zero": (0.0, 0.0, 0.0),
}


def k_values(A: float, B: float, C: float) -> list[float]:
    lo, hi = extremes(A, B, C)
    ks = [0.0, 5e-324, 1.0, down(1.0)]
    for k in (abs(A), abs(lo), abs(hi), min(abs(lo), abs(hi))):
        ks += [k, up(k), down(k)]
    return sorted({k for k in ks if 0.0 <= k <= 1.0})


@pytest.mark.parametrize("name", sorted(COEFFICIENTS))
def test_power_space_at_singular_coefficients_and_critical_K(name):
    A, B, C = COEFFICIENTS[name]
    for K in k_values(A, B, C):
        space = analytic.power_space(A, B, C, K)
        assert np.all(np.isfinite(space.start)) and np.all(np.isfinite(space.stop))
        check_band(space.to_list(0), lambda p: f_of_psi(A, B, C, p), -K, K)


@pytest.mark.parametrize("name", sorted(COEFFICIENTS))
def test_optimal_pra_at_singular_coefficients(name):
    A, B, C = COEFFICIENTS[name]
    psi = analytic.optimal_pra(A, B, C)
    assert np.all(np.isfinite(psi))
    f = f_of_psi(A, B, C)
    s, c = np.sin(psi / 2), np.cos(psi / 2)
    at = np.abs(A * s * s + B * s * c + C * c * c)
    assert np.all(at <= np.abs(f).min() + 1e-12)


@pytest.mark.parametrize("name", sorted(COEFFICIENTS))
def test_keepout_space_at_singular_coefficients_and_cones_0_and_pi(name):
    D, E, F = COEFFICIENTS[name]
    lo, hi = extremes(D, E, F)
    for Q in sorted({-1.0, up(-1.0), 1.0, down(1.0), lo, hi, up(lo), down(hi), 0.0}):
        if not -1.0 <= Q <= 1.0:
            continue
        space = analytic.keepout_space(D, E, F, Q)
        check_band(space.to_list(0), lambda p: f_of_psi(D, E, F, p), Q, 2.0)


# --- the whole reference on singular geometry, against the sampled circle -------------------

def sampled_best(u_B, v_N, lo: float, hi: float, h1_B=H1, hR1_N=HR1) -> float:
    """Least violation on the circle: the dense grid, then a 1e-9 rad grid about its best
    samples (a zero crossing is only resolved to the grid step otherwise)."""
    def violation(psi):
        c = circle_cosines(u_B, v_N, h1_B, hR1_N, psi)
        return np.maximum(0.0, np.maximum(lo - c, c - hi))

    v = violation(PSI)
    if v.min() == 0.0:
        return 0.0
    near = np.flatnonzero(v <= v.min() + 2 * STEP)
    near = near[np.linspace(0, len(near) - 1, min(len(near), 50)).astype(int)]
    fine = (PSI[near, None] + np.linspace(-STEP, STEP, 60001)).ravel()
    return float(min(v.min(), violation(fine).min()))


def level_one(req, BN=BN0, h1_B=H1, hR1_N=HR1) -> tuple[float, np.ndarray]:
    ref = analytic.reference(BN, [analytic.Align(h1_B, hR1_N), req])
    assert finite(ref)
    return float(ref.violation.reshape(-1)[1]), ref.RN.reshape(3, 3)


def assert_lexicographic(req, lo: float, hi: float, h1_B=H1, hR1_N=HR1) -> None:
    got, RN = level_one(req, h1_B=h1_B, hR1_N=hR1_N)
    best = sampled_best(req.u_B, req.v_N, lo, hi, h1_B, hR1_N)
    # the refined sampled minimum is above the true one by at most a few 1e-9
    assert best - 1e-8 <= got <= best + 1e-12, (got, best)
    h = np.asarray(h1_B, float) / np.linalg.norm(h1_B)
    v = np.asarray(hR1_N, float) / np.linalg.norm(hR1_N)
    assert np.linalg.norm(RN.T @ h - v) <= 1e-14


@pytest.mark.parametrize("theta", [0.0, 5e-324, 1e-8, math.pi - 1e-8, down(math.pi), math.pi])
@pytest.mark.parametrize("kind", ["keep_in", "keep_out"])
def test_cones_at_zero_and_pi(kind, theta):
    cls = analytic.KeepIn if kind == "keep_in" else analytic.KeepOut
    lo, hi = (math.cos(theta), 1.0) if kind == "keep_in" else (-1.0, math.cos(theta))
    assert_lexicographic(cls(C_B, C_N, theta), lo, hi)


@pytest.mark.parametrize("K", [0.0, 5e-324, 0.3, down(1.0), 1.0])
@pytest.mark.parametrize("case", ["s along the drive axis", "s one ulp off the drive axis",
                                  "a along h1", "a one ulp off h1", "s along hR1",
                                  "s one ulp off hR1"])
def test_power_with_the_sun_or_the_drive_axis_on_a_singular_direction(case, K):
    a_B, s_N = A_B, S_N
    aligned_RN = analytic.reference(BN0, [analytic.Align(H1, HR1)]).RN.reshape(3, 3)
    if case.startswith("s along the drive") or case.startswith("s one ulp off the drive"):
        s_N = aligned_RN.T @ (A_B / np.linalg.norm(A_B))   # a . RN s = 1 at the aligned start
    elif case.startswith("a "):
        a_B = H1 / np.linalg.norm(H1)                       # beta = 0: f constant
    else:
        s_N = HR1 / np.linalg.norm(HR1)                     # delta = 0: f constant
    if "ulp" in case:
        target = s_N if case.startswith("s") else a_B
        target[2] = math.nextafter(target[2], math.inf)
    assert_lexicographic(analytic.Power(a_B, s_N, K), -K, K)


def test_power_first_with_a_band_that_just_misses_the_circle():
    """Power, then alignment: K one ulp below the best incidence's sine relaxes the
    alignment by at most a few ulp of angle; K at it keeps the alignment exact."""
    c = circle_cosines(A_B, S_N, H1, HR1, PSI)
    k_best = float(np.abs(c).min())
    for K in (k_best, down(k_best)):
        ref = analytic.reference(BN0, [analytic.Power(A_B, S_N, K), analytic.Align(H1, HR1)])
        assert finite(ref)
        assert float(ref.alignment_error.ravel()[0]) <= 1e-6
        assert float(ref.violation.reshape(-1)[0]) <= 1e-12


# --- the oracle at extreme magnitudes -------------------------------------------------------

@pytest.mark.parametrize("scale", [5e-324, 1e-300, 1e300])
def test_oracle_scaled_vectors_give_the_unit_solution(scale):
    import oracle

    def solve(s: float):
        reqs = [oracle.Requirement.align(H1 * s, HR1 * s),
                oracle.Requirement.power(A_B * s, S_N * s, 0.3),
                oracle.Requirement.keep_out(C_B * s, C_N * s, 0.7)]
        return oracle.solve(oracle.Problem(reqs, BN0), starts=4)

    one, scaled = solve(1.0), solve(scale)
    assert np.all(np.isfinite(scaled.RN)) and np.all(np.isfinite(scaled.violations))
    np.testing.assert_allclose(scaled.violations, one.violations, rtol=0, atol=1e-9)
    assert Rotation.from_matrix((scaled.RN @ one.RN.T).T).magnitude() <= 1e-6
