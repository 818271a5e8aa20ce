"""frames.Attitude, Scenario.attitude and the Solution's attitude views, against scipy's
Rotation (an independent implementation) and the geometry of the requirements."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from comparisons import frames
from comparisons.errors import InputError
from comparisons.frames import Attitude
from comparisons.scenario import Scenario, builtin_names

seeds = st.integers(0, 2**31 - 1)


@settings(max_examples=100, deadline=None)
@given(seeds)
def test_every_constructor_gives_the_attitude_scipy_gives(seed: int) -> None:
    r = Rotation.random(random_state=seed)  # carries N's axes onto B's
    BN = r.as_matrix().T
    built = [Attitude.from_scipy(r), Attitude.from_dcm(BN), Attitude.from_mrp(r.as_mrp()),
             Attitude.from_quat(r.as_quat(), scalar_first=False),
             Attitude.from_quat(r.as_quat(scalar_first=True), scalar_first=True),
             Attitude.from_quat(-r.as_quat(), scalar_first=False)]
    for att in built:
        np.testing.assert_allclose(att.dcm, BN, atol=1e-13)
        # v_B = BN v_N: the body components of an inertial vector, as scipy's inverse gives them
        v_N = np.array([0.3, -0.5, 0.8])
        np.testing.assert_allclose(att.dcm @ v_N, r.inv().apply(v_N), atol=1e-13)
        np.testing.assert_allclose(att.as_scipy().as_matrix(), r.as_matrix(), atol=1e-13)
        q = att.quat()
        assert q[0] >= 0.0 and abs(np.linalg.norm(q) - 1.0) < 1e-15
        np.testing.assert_allclose(np.abs(att.quat(scalar_first=False)), np.abs(r.as_quat()),
                                   atol=1e-13)
        np.testing.assert_allclose(att.quat(scalar_first=False), np.roll(q, -1))
        assert np.linalg.norm(att.mrp) <= 1.0 + 1e-15
        np.testing.assert_allclose(frames.mrp_to_dcm(att.mrp), BN, atol=1e-13)


def test_from_scipy_is_not_from_matrix_of_as_matrix() -> None:
    """The transposed-matrix trap: scipy's as_matrix() is [BN]^T, not [BN]."""
    r = Rotation.from_rotvec([0.0, 0.0, 0.7])
    trap = Attitude.from_dcm(r.as_matrix())
    right = Attitude.from_scipy(r)
    assert frames.rotation_angle(trap.dcm @ right.dcm.T) == pytest.approx(1.4, abs=1e-12)


def test_the_quaternion_order_keyword_reads_both_orders() -> None:
    half = math.sqrt(0.5)  # 90 deg about body z
    a = Attitude.from_quat([half, 0.0, 0.0, half], scalar_first=True)
    b = Attitude.from_quat([0.0, 0.0, half, half], scalar_first=False)
    np.testing.assert_allclose(a.dcm, b.dcm, atol=1e-15)
    # passive 90 deg about z: inertial x has body components (0, -1, 0)
    np.testing.assert_allclose(a.dcm @ [1.0, 0.0, 0.0], [0.0, -1.0, 0.0], atol=1e-15)


@settings(max_examples=50, deadline=None)
@given(seeds)
def test_repr_names_the_pair_and_rebuilds_the_attitude(seed: int) -> None:
    att = Attitude.from_scipy(Rotation.random(random_state=seed), pair="RN")
    text = repr(att)
    assert text.startswith("Attitude.from_mrp(") and "pair='RN'" in text and len(text) < 120
    rebuilt = eval(text, {"Attitude": Attitude})
    np.testing.assert_allclose(rebuilt.dcm, att.dcm, atol=1e-15)
    assert rebuilt.pair == "RN"


@pytest.mark.parametrize(("build", "field"), [
    (lambda: Attitude.from_dcm(np.diag([1.0, 1.0, -1.0])), "dcm"),
    (lambda: Attitude.from_dcm(2.0 * np.eye(3)), "dcm"),
    (lambda: Attitude.from_dcm([[1.0, 0.0], [0.0, 1.0]]), "dcm"),
    (lambda: Attitude.from_mrp([0.1, math.nan, 0.0]), "sigma"),
    (lambda: Attitude.from_mrp("abc"), "sigma"),
    (lambda: Attitude.from_quat([0.0, 0.0, 0.0, 0.0]), "q"),
    (lambda: Attitude.from_quat([1.0, 0.0, 0.0]), "q"),
    (lambda: Attitude.from_mrp([0.0, 0.0, 0.0], pair="body"), "pair"),
])
def test_bad_attitudes_name_the_field(build, field) -> None:
    with pytest.raises(InputError) as err:
        build()
    assert err.value.field == field


def test_the_dcm_is_read_only() -> None:
    att = Attitude.from_mrp([0.1, 0.2, 0.3])
    with pytest.raises(ValueError):
        att.dcm[0, 0] = 1.0


@pytest.mark.parametrize("name", builtin_names())
def test_scenario_attitude_is_its_sigma_BN(name: str) -> None:
    sc = Scenario.load(name)
    np.testing.assert_allclose(sc.attitude.mrp, sc.sigma_BN, atol=1e-15)
    np.testing.assert_allclose(sc.attitude.dcm, sc.BN, atol=0.0)
    assert sc.attitude.pair == "BN"


@pytest.mark.parametrize("name", builtin_names())
def test_the_solution_views_agree_with_the_geometry(name: str) -> None:
    sc = Scenario.load(name)
    sol = sc.solve("analytic")
    assert sol.status == "ok"
    align = sc.requirements[0]
    # the aligned body axis, carried by the scipy rotation, is the inertial target
    np.testing.assert_allclose(sol.rotation.apply(align.body_B), align.inertial_N, atol=1e-12)
    np.testing.assert_allclose(sol.rotation.as_quat(scalar_first=True), sol.q_RN, atol=1e-14)
    np.testing.assert_allclose(sol.rotation.as_mrp(), sol.sigma_RN, atol=1e-14)
    np.testing.assert_allclose(sol.attitude.dcm, sol.RN, atol=0.0)
    # psi is measured from DN: RN = PRV(h1_B, psi) DN (docs/architecture.md)
    np.testing.assert_allclose(frames.prv(np.array(align.body_B), sol.psi_rad) @ sol.DN, sol.RN,
                               atol=1e-12)
    # DN puts h1 on hR1 (paper Eq. 7)
    np.testing.assert_allclose(sol.DN.T @ np.array(align.body_B), align.inertial_N, atol=1e-12)
    assert sol.alpha_rad == sol.alpha and sol.psi_rad == sol.psi


def test_an_unsolved_scenario_has_no_attitude_views() -> None:
    sc = Scenario.load("psyche-cruise")
    reordered = Scenario(sc.name, sc.sigma_BN, sc.requirements[::-1])
    sol = reordered.solve("analytic")
    assert sol.status == "unsupported"
    assert (sol.attitude, sol.rotation, sol.sigma_RN, sol.q_RN) == (None, None, None, None)


def test_an_unknown_solver_is_an_input_error() -> None:
    with pytest.raises(InputError) as err:
        Scenario.load("psyche-cruise").solve("no-such-solver")
    assert err.value.field == "solver"
