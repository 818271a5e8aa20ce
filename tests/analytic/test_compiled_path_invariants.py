"""The compiled path (analytic.kernels.solve_aligned, which `reference` runs) on a few dozen
scenarios of both priority orders, with the array and the diagnostics: every output against
what it must be, recomputed here from the attitude with scipy and numpy (orthonormal RN,
exact alignment, cosines, violations, margins, quaternion, MRP, psi on the circle of DN,
incidence, the array's Sun angle) and against the numpy path (the same method written
separately); bad values are rejected under their field's name.

Small on purpose: the mutation job (docs/mutation.md) runs this file against every mutant of
the kernel source with the JIT off (bench/mutation/nojit.py), where a scenario costs a
millisecond of plain Python.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.spatial.transform import Rotation

import analytic as an
import analytic.coefficients
from analytic.reference import Case, _reference
from conftest import prv_scipy, random_dcms, random_units

N = 40


def _problem(rng: np.random.Generator, order: str, n: int = N) -> tuple:
    """n random scenarios: the alignment, power (a fifth at K = 0), a keep-out and a keep-in
    cone, align first or power first, with an array whose zero direction is perpendicular
    to the drive axis and a desired Sun angle."""
    a = random_units(rng, n)
    align = an.Align(random_units(rng, n), random_units(rng, n))
    power = an.Power(a, random_units(rng, n), np.where(rng.random(n) < 0.2, 0.0,
                                                       rng.uniform(0.0, 0.9, n)))
    cones = [an.KeepOut(random_units(rng, n), random_units(rng, n), rng.uniform(0.2, 2.8, n)),
             an.KeepIn(random_units(rng, n), random_units(rng, n), rng.uniform(0.2, 2.8, n))]
    reqs = [align, power, *cones] if order == "align" else [power, align, *cones]
    b = random_units(rng, n)
    b = b - np.einsum("ni,ni->n", a, b)[:, None] * a
    b = b / np.linalg.norm(b, axis=1, keepdims=True) + 5e-7 * a  # |a . b| within 1e-6
    array = an.ArrayGeometry(b,
                             rng.uniform(-3.0, 3.0, n), rng.uniform(0.0, 1.5, n))
    return random_dcms(rng, n), reqs, array


def _bounds(req) -> tuple[np.ndarray, np.ndarray]:
    if req.kind == "align":
        return np.ones(N), np.ones(N)
    if req.kind == "power":
        return -np.asarray(req.K), np.asarray(req.K)
    c = np.cos(req.theta)
    return (c, np.full(N, 2.0)) if req.kind == "keep_in" else (np.full(N, -2.0), c)


def _angle(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.arctan2(np.linalg.norm(np.cross(x, y), axis=-1), np.einsum("...i,...i", x, y))


@pytest.mark.parametrize("order", ["align", "power"])
def test_every_output_is_what_the_attitude_makes_it(rng, order: str) -> None:
    BN, reqs, array = _problem(rng, order)
    ref = an.reference(BN, reqs, array)
    ia = 0 if order == "align" else 1
    h1, hR1 = reqs[ia].u_B, reqs[ia].v_N
    RN = ref.RN
    np.testing.assert_allclose(RN @ np.swapaxes(RN, 1, 2), np.broadcast_to(np.eye(3), RN.shape),
                               atol=1e-13)
    assert np.all(np.linalg.det(RN) > 0)
    cosine = np.stack([np.einsum("ni,nij,nj->n", r.u_B, RN, r.v_N) for r in reqs], -1)
    np.testing.assert_allclose(ref.cosine, cosine, rtol=0, atol=1e-14)
    lo, hi = (np.stack(x, -1) for x in zip(*(_bounds(r) for r in reqs), strict=True))
    np.testing.assert_allclose(ref.violation, np.maximum(0, np.maximum(lo - cosine, cosine - hi)),
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(ref.margin, np.minimum(cosine - lo, hi - cosine), atol=1e-14)
    np.testing.assert_array_equal(ref.holds, ref.violation <= 1e-12)
    # the attitude's other forms, by scipy (its matrices are active: RN transposed)
    q = Rotation.from_matrix(np.swapaxes(RN, 1, 2)).as_quat(scalar_first=True)
    q = np.where(q[:, :1] < 0, -q, q)
    np.testing.assert_allclose(ref.q_RN, q, atol=1e-13)
    assert np.all(ref.q_RN[:, 0] >= 0)
    np.testing.assert_allclose(ref.sigma_RN, q[:, 1:] / (1 + q[:, :1]), atol=1e-13)
    h1_N = np.einsum("nji,nj->ni", RN, h1)
    np.testing.assert_allclose(ref.alignment_error, _angle(h1_N, hR1), atol=1e-13)
    s_R = np.einsum("nij,nj->ni", RN, reqs[1 - ia].v_N)
    a = reqs[1 - ia].u_B
    np.testing.assert_allclose(ref.gamma, np.arcsin(np.abs(np.einsum("ni,ni->n", a, s_R))),
                               atol=1e-7)  # arcsin is ill-conditioned near pi/2 only
    # DN of Eq. (7) aligns h1, and the answer on the circle is PRV(h1, psi) DN
    np.testing.assert_allclose(np.einsum("nji,nj->ni", ref.DN, h1), hR1, atol=1e-13)
    aligned = ref.case[:, ia] == Case.ALIGNED
    np.testing.assert_allclose(prv_scipy(h1, ref.psi)[aligned] @ ref.DN[aligned], RN[aligned],
                               atol=1e-12)
    assert np.all(ref.alignment_error[aligned] <= 1e-13)
    # the array: the Sun's angle to the array normal n(alpha) = cos(alpha) b + sin(alpha) a x b
    # is sigma where it can be (sigma >= gamma), else the least angle gamma
    b = np.asarray(array.b_B)  # the zero direction is used made exactly perpendicular to a
    b = b - np.einsum("ni,ni->n", a, b)[:, None] * a
    b = b / np.linalg.norm(b, axis=1, keepdims=True)
    n_alpha = (np.cos(ref.alpha)[:, None] * b
               + np.sin(ref.alpha)[:, None] * np.cross(a, b))
    seen = _angle(n_alpha, s_R)
    reach = np.asarray(array.sigma) >= ref.gamma + 1e-9
    np.testing.assert_allclose(seen[reach], np.asarray(array.sigma)[reach], atol=1e-7)
    np.testing.assert_allclose(seen[~reach], ref.gamma[~reach], atol=1e-7)
    np.testing.assert_array_equal(ref.array_flag, np.where(~reach & (
        np.asarray(array.sigma) < ref.gamma - 1e-9), 2, 0))
    b_R = s_R - np.einsum("ni,ni->n", a, s_R)[:, None] * a
    np.testing.assert_allclose(ref.b_R_B, b_R / np.linalg.norm(b_R, axis=1, keepdims=True),
                               atol=1e-12)


@pytest.mark.parametrize("order", ["align", "power"])
def test_the_compiled_path_equals_the_numpy_path(rng, order: str) -> None:
    BN, reqs, array = _problem(rng, order)
    fast = an.reference(BN, reqs, array)
    slow = _reference(BN, reqs, array, compiled=False)
    for key in ("RN", "DN", "psi", "cosine", "violation", "margin", "alignment_error", "gamma",
                "alpha", "epsilon", "b_R_B", "q_RN", "sigma_RN"):
        np.testing.assert_allclose(getattr(fast, key), getattr(slow, key), rtol=0, atol=1e-9,
                                   err_msg=key)
    for key in ("case", "conflict", "holds", "array_flag"):
        np.testing.assert_array_equal(getattr(fast, key), getattr(slow, key), err_msg=key)
    assert len(fast.spaces) == len(slow.spaces) == len(reqs) - 1
    g = np.broadcast_to(np.linspace(-np.pi, np.pi, 721), (N, 721))
    for S, T in zip(fast.spaces, slow.spaces, strict=True):
        np.testing.assert_array_equal(S.is_empty(), T.is_empty())
        np.testing.assert_allclose(S.measure(), T.measure(), atol=1e-9)
        np.testing.assert_allclose(S.distance(g), T.distance(g), atol=1e-9)
    if order == "power":  # about a tenth of random power levels miss the circle: tilted
        assert np.any(fast.case[:, 1] == Case.ALIGN_RELAXED)
        assert np.all(fast.violation[:, 0] <= 1e-12)


def test_the_first_level_space_is_where_the_sampled_cosine_meets_its_bounds(rng) -> None:
    # align first: the power level's set on the circle, against the cosine sampled by scipy
    BN, reqs, _ = _problem(rng, "align")
    ref = an.reference(BN, reqs)
    psi = np.linspace(-np.pi, np.pi, 1441)
    K = np.asarray(reqs[1].K)
    for k in range(N):
        RN = prv_scipy(np.broadcast_to(reqs[0].u_B[k], (psi.size, 3)), psi) @ ref.DN[k]
        c = np.einsum("i,mij,j->m", reqs[1].u_B[k], RN, reqs[1].v_N[k])
        inside = np.abs(c) <= K[k]
        clear = np.abs(np.abs(c) - K[k]) > 1e-6  # away from the set's ends
        d = ref.spaces[0].reshape((N,)).take(np.array([k])).distance(psi[None])[0]
        if inside.any():
            assert np.all((d == 0)[clear] == inside[clear]), k
        else:  # missed: the least-violating points, where |c| is least
            best = np.argmin(np.abs(c))
            assert d[best] <= 2 * np.pi / 1440 + 1e-9, k


def test_a_constant_power_level_keeps_the_attitude_nearest_the_current_one() -> None:
    # the drive axis along h1: the incidence is the same at every psi, so the tie-break alone
    # decides, and the aligned attitude nearest BN is DN itself (psi = 0)
    BN = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix().T
    reqs = [an.Align([0, 0, 1], [1, 0, 0]), an.Power([0, 0, 1], [0.6, 0.8, 0.0], 0.9)]
    ref = an.reference(BN, reqs)
    assert ref.case[1] == Case.CONSTANT and abs(ref.psi) <= 1e-15
    np.testing.assert_allclose(ref.RN, ref.DN, atol=1e-15)


@pytest.mark.parametrize("change,field", [
    (lambda r, a: (r[1].__class__(r[1].u_B, [0.0, 0.0, 0.0], r[1].K), a), "requirements[1].v_N"),
    (lambda r, a: (r[1].__class__([np.nan, 0, 1], r[1].v_N, r[1].K), a), "requirements[1].u_B"),
    (lambda r, a: (r[1].__class__(r[1].u_B, [0, 1, np.inf], r[1].K), a), "requirements[1].v_N"),
    (lambda r, a: (r[1].__class__(r[1].u_B, r[1].v_N, 1.5), a), "requirements[1].K"),
    (lambda r, a: (r[1].__class__(r[1].u_B, r[1].v_N, np.nan), a), "requirements[1].K"),
    (lambda r, a: (r[1], an.ArrayGeometry(a.b_B, np.inf, a.sigma)), "array.alpha_current"),
    (lambda r, a: (r[1], an.ArrayGeometry(a.b_B, 0.0, 1.7)), "array.sigma"),
    (lambda r, a: (r[1], an.ArrayGeometry([0.0, 0.6, 0.8], 0.0, a.sigma)), "array.b_B"),
])
def test_a_bad_value_is_rejected_under_its_field(change, field: str) -> None:
    reqs = [an.Align([0, 0, 1], [1, 0, 0]), an.Power([0, 1, 0], [0.6, 0.8, 0.0], 0.1),
            an.KeepOut([1, 0, 0], [0, 0, 1], 0.5)]
    array = an.ArrayGeometry([1.0, 0.0, 0.0], 0.1, 0.3)
    power, array = change(reqs, array)
    with pytest.raises(an.InputError) as err:
        an.reference(np.eye(3), [reqs[0], power, reqs[2]], array)
    assert err.value.field == field


def test_a_bad_attitude_or_cone_is_rejected_under_its_field() -> None:
    reqs = [an.Align([0, 0, 1], [1, 0, 0]), an.KeepIn([1, 0, 0], [0, 0, 1], 0.5)]
    for BN, field in ((np.diag([1.0, 1.0, -1.0]), "BN"), (np.eye(3) * (1 + 1e-6), "BN")):
        with pytest.raises(an.InputError) as err:
            an.reference(BN, reqs)
        assert err.value.field == field
    with pytest.raises(an.InputError) as err:
        an.reference(np.eye(3), [reqs[0], an.KeepIn([1, 0, 0], [0, 0, 1], 3.5)])
    assert err.value.field == "requirements[1].theta"
    # and scale-free: a vector of any finite length is its direction
    big = an.reference(np.eye(3), [an.Align([0, 1e200, 1e200], [1e-200, 2e-200, 0]),
                                   an.KeepIn([3.0, 0, 4.0], [0, 1e-300, 1e-300], 0.5)])
    unit = an.reference(np.eye(3), [an.Align([0, 1, 1], [1, 2, 0]),
                                    an.KeepIn([3.0, 0, 4.0], [0, 1, 1], 0.5)])
    np.testing.assert_allclose(big.RN, unit.RN, atol=1e-15)


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("sun_sign", [1.0, -1.0])
def test_power_first_tilt_holds_power_with_the_closed_form_least_error(compiled: bool,
                                                                       sun_sign: float) -> None:
    # h1 = x_B on hR1 = x_N, the drive axis a 0.2 rad from h1 and the Sun 0.3 rad from hR1 (or
    # opposite: a . s < 0): on the aligned circle angle(a, s) stays within [0.1, 0.5] rad, so
    # |a . s| >= cos(0.5) > K and the band misses. The least tilt that holds |a . s| <= K
    # turns a until angle(a, s) = arccos(K), from at most 0.5 rad (or pi - 0.5): the
    # alignment error is arccos(K) - 0.5 (Eq. 23's gap), and power holds exactly
    K = 0.1
    a = [np.cos(0.2), np.sin(0.2), 0.0]
    s = sun_sign * np.array([np.cos(0.3), -np.sin(0.3), 0.0])
    reqs = [an.Power(a, s, K), an.Align([1.0, 0, 0], [1.0, 0, 0])]
    ref = _reference(np.eye(3), reqs, None, compiled=compiled)
    assert ref.case[1] == Case.ALIGN_RELAXED
    assert ref.violation[0] <= 1e-12
    assert float(ref.alignment_error) == pytest.approx(np.arccos(K) - 0.5, abs=1e-12)


@pytest.mark.parametrize("compiled", [True, False])
def test_power_first_constant_level_holds_power_with_the_closed_form_least_error(
        compiled: bool) -> None:
    # the drive axis along h1: the incidence is the same on the whole circle (a constant
    # level) and misses K; every attitude whose h1 is arccos(K) - delta from hR1 (delta = 0.3,
    # the Sun's angle to hR1) holds power, and none nearer
    K = 0.5
    s = [np.cos(0.3), np.sin(0.3), 0.0]
    reqs = [an.Power([1.0, 0, 0], s, K), an.Align([1.0, 0, 0], [1.0, 0, 0]),
            an.KeepOut([0, 1.0, 0], [0, 0, 1.0], 0.1)]
    BN = Rotation.from_rotvec([0.1, 0.2, -0.3]).as_matrix().T
    ref = _reference(BN, reqs, None, compiled=compiled)
    assert ref.case[0] == Case.CONSTANT and ref.case[1] == Case.ALIGN_RELAXED
    assert ref.violation[0] <= 1e-12
    assert float(ref.alignment_error) == pytest.approx(np.arccos(K) - 0.3, abs=1e-12)
    # and of those the nearest BN: h1 must point along d (arccos(K) from the Sun, toward hR1),
    # which leaves a turn about h1; the nearest BN on that circle, by a scalar search
    d = np.array([np.cos(0.3 - np.arccos(K)), np.sin(0.3 - np.arccos(K)), 0.0])
    R0 = Rotation.align_vectors([d], [[1.0, 0.0, 0.0]])[0].as_matrix().T  # R0^T x_B = d

    def slew(psi: float) -> float:
        return -np.trace(prv_scipy(np.array([1.0, 0, 0]), np.array(psi)) @ R0 @ BN.T)

    grid = np.linspace(-np.pi, np.pi, 3601)
    start = grid[np.argmin([slew(x) for x in grid])]
    best = minimize_scalar(slew, bounds=(start - 0.01, start + 0.01), method="bounded",
                           options={"xatol": 1e-12}).x
    np.testing.assert_allclose(ref.RN, prv_scipy(np.array([1.0, 0, 0]), np.array(best)) @ R0,
                               atol=1e-6)


def test_the_sinusoid_is_the_t_form_at_every_angle(rng) -> None:
    # (A t^2 + B t + C) / (1 + t^2) = m + r cos(psi - psi0), t = tan(psi / 2), r >= 0
    A, B, C = rng.uniform(-2, 2, (3, 50))
    m, r, psi0 = an.coefficients.sinusoid(A, B, C)
    psi = np.linspace(-3.0, 3.0, 61)[:, None]
    t = np.tan(psi / 2)
    np.testing.assert_allclose(m + r * np.cos(psi - psi0), (A * t * t + B * t + C) / (1 + t * t),
                               atol=1e-12)
    assert np.all(r >= 0)


@pytest.mark.parametrize("ulps", [0, 1, -4])
@pytest.mark.parametrize("frame", range(4))
@pytest.mark.parametrize("beta,delta", [(0.0, 0.3), (0.3, 0.0)])
def test_a_constant_power_level_first_is_the_same_in_both_paths(beta: float, delta: float,
                                                                frame: int, ulps: int) -> None:
    # the drive axis on h1 (beta = 0) or the Sun on hR1 (delta = 0), in the xy plane, in the
    # coordinate frame and in random body and inertial frames, exactly or with the pinned
    # vector's y component moved by `ulps` units in the last place: the power level is constant on
    # the circle and misses K. The attitudes of least alignment error arccos(K) - beta - delta
    # are those with h1's inertial direction at h1_N* (beta = 0: the point of the band
    # |h1_N . s| <= K nearest hR1) or hR1's body direction at x* (delta = 0: the point of
    # |a . x| <= K nearest h1); the nearest of them to BN is the angle from BN^T h1 to h1_N*
    # (or from BN hR1 to x*) away. Both paths reach it to rounding. Before, the kernel took a
    # point of another circle 1e-8 rad off the set (a tangency's rounding) that is nearer BN.
    K = 0.5
    Q_B, Q_N = (np.eye(3),) * 2 if frame == 0 else Rotation.random(
        2, random_state=frame).as_matrix()
    x = np.array([1.0, 0.0, 0.0])
    a, s = np.array([np.cos(beta), np.sin(beta), 0.0]), np.array([np.cos(delta), -np.sin(delta),
                                                                 0.0])
    BN = Rotation.from_rotvec([0.1, 0.2, -0.3]).as_matrix().T
    rho = np.arccos(K) - beta - delta
    if beta == 0.0:
        h1_N = np.array([np.cos(rho), np.sin(rho), 0.0])
        slew = float(_angle(BN.T @ x, h1_N))
    else:
        x_B = np.array([np.cos(-rho), np.sin(-rho), 0.0])
        slew = float(_angle(BN @ x, x_B))
    a, s = Q_B @ a, Q_N @ s
    for _ in range(abs(ulps)):  # the pinned vector's y in its frame (a generic float there)
        v = a if beta == 0.0 else s
        v[1] = np.nextafter(v[1], np.copysign(np.inf, ulps))
    reqs = [an.Power(a, s, K), an.Align(Q_B @ x, Q_N @ x)]
    BN = Q_B @ BN @ Q_N.T
    fast = _reference(BN, reqs, None, compiled=True)
    slow = _reference(BN, reqs, None, compiled=False)
    for ref in (fast, slow):
        assert ref.case[0] == Case.CONSTANT and ref.case[1] == Case.ALIGN_RELAXED
        assert ref.violation[0] <= 1e-12
        assert float(ref.alignment_error) == pytest.approx(rho, abs=1e-12)
        got = np.arccos(np.clip((np.trace(ref.RN @ BN.T) - 1) / 2, -1, 1))
        assert got == pytest.approx(slew, abs=1e-12)
    np.testing.assert_allclose(fast.RN, slow.RN, atol=1e-12)


def test_algorithm_2_space_is_where_the_sampled_t_form_meets_k(rng) -> None:
    # power_space (the compiled solution_space from the whole circle) against |f| <= K
    # sampled, away from the set's ends
    A, B, C = rng.uniform(-1, 1, (3, 30))
    K = rng.uniform(0.0, 0.8, 30)
    Psi = an.power_space(A, B, C, K)
    psi = np.linspace(-3.1, 3.1, 621)
    t = np.tan(psi / 2)[None, :]
    f = (A[:, None] * t * t + B[:, None] * t + C[:, None]) / (1 + t * t)
    inside, clear = np.abs(f) <= K[:, None], np.abs(np.abs(f) - K[:, None]) > 1e-6
    d = Psi.distance(np.broadcast_to(psi, (30, psi.size)))
    met = inside.any(axis=1)
    assert np.all(((d == 0) == inside)[met[:, None] & clear])
