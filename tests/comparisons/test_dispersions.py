"""Dispersions of a user's scenario: each distribution against its closed form (mean angle,
the cap's area measure, the tangent-plane Gaussian, the Haar measure), bounds never exceeded,
determinism, and every bad key refused naming it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, stats
from scipy.spatial.transform import Rotation

from comparisons import dispersions, frames
from comparisons.errors import InputError
from comparisons.scenario import Scenario, builtin_text

N = 20_000
BASE = Scenario.load("psyche-cruise")
NOMINALS = [np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]),
            frames.unit(np.array([0.3, -0.8, 0.52]))[0]]


def draws(seed: int = 1) -> np.ndarray:
    return np.random.default_rng(seed).random((N, 3))


def direction(table: dict, requirement: int = 0, part: str = "inertial_N"):
    return dispersions.parse_dispersion(
        {"field": f"requirements[{requirement}].{part}", **table}, "dispersion[0]", BASE)


def angles(n: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The angle of each row of d from n, by atan2 (accurate at every angle)."""
    return np.arctan2(np.linalg.norm(np.cross(d, n), axis=1), d @ n)


def within_clt(sample: np.ndarray, expected: float, sigmas: float = 5.0) -> bool:
    return abs(sample.mean() - expected) < sigmas * sample.std() / math.sqrt(len(sample))


@pytest.mark.parametrize("a", [1e-3, math.radians(30.0), math.pi])
@pytest.mark.parametrize("n", NOMINALS, ids=["z", "x", "generic"])
def test_uniform_cap_has_the_area_measure_and_never_leaves_the_cap(n, a):
    d = np.array(direction({"distribution": "uniform", "angle": a}).values(n, draws()))
    theta = angles(n, d)
    assert theta.max() <= a * (1 + 1e-12) + 1e-15
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=4e-16)
    # mean angle over the cap: (sin a - a cos a) / (1 - cos a)
    assert within_clt(theta, (math.sin(a) - a * math.cos(a)) / (1 - math.cos(a)))
    # 1 - cos theta uniform on [0, 1 - cos a] (area measure), by Kolmogorov-Smirnov
    versine = 2 * np.sin(theta / 2) ** 2
    assert stats.kstest(versine / (2 * math.sin(a / 2) ** 2), "uniform").pvalue > 1e-3
    # isotropic about n: the mean vector lies along n with length E[cos theta]
    mean = d.mean(axis=0)
    spread = d.std(axis=0).max() / math.sqrt(N)
    np.testing.assert_allclose(mean, (1 + math.cos(a)) / 2 * n, atol=6 * spread)


@pytest.mark.parametrize("n", NOMINALS, ids=["z", "x", "generic"])
def test_normal_direction_is_a_gaussian_in_the_tangent_plane(n):
    sigma = math.radians(2.0)
    d = np.array(direction({"distribution": "normal", "sigma": sigma}).values(n, draws(2)))
    theta = angles(n, d)
    assert within_clt(theta, sigma * math.sqrt(math.pi / 2))  # Rayleigh mean
    # the log map's coordinates in any tangent basis: independent, each of deviation sigma
    e1 = frames.unit(np.cross(n, [0.6, 0.0, 0.8]))[0]
    e2 = np.cross(n, e1)
    perp = d - np.outer(d @ n, n)
    scale = theta / np.maximum(np.linalg.norm(perp, axis=1), 1e-300)
    xy = np.stack([perp @ e1 * scale, perp @ e2 * scale], axis=1)
    np.testing.assert_allclose(xy.std(axis=0), sigma, rtol=0.03)
    assert abs(np.corrcoef(xy.T)[0, 1]) < 0.03
    assert stats.kstest(xy[:, 0] / sigma, "norm").pvalue > 1e-3


def test_normal_direction_never_passes_its_bound():
    n = NOMINALS[2]
    d = np.array(direction({"distribution": "normal", "sigma_deg": 3.0, "bound_deg": 2.0})
                 .values(n, draws(3)))
    theta = angles(n, d)
    assert theta.max() <= math.radians(2.0) * (1 + 1e-12)
    assert theta.max() > math.radians(1.99)  # the bound is reached, not a smaller one


def principal_angles(BN: np.ndarray, sigmas: list) -> np.ndarray:
    out = []
    for s in sigmas:
        C = frames.mrp_to_dcm(np.asarray(s)) @ BN.T
        out.append(Rotation.from_matrix(C).magnitude())
    return np.array(out)


ATTITUDE = dispersions.parse_dispersion
UNIFORM_SO3_MEAN = math.pi / 2 + 2 / math.pi
"""Mean rotation angle of a uniformly random rotation (Haar measure on SO(3))."""


@pytest.mark.parametrize("a", [math.radians(5.0), math.radians(60.0), math.pi])
def test_uniform_attitude_is_the_haar_measure_within_the_angle(a):
    d = ATTITUDE({"field": "attitude", "angle": a}, "dispersion[0]", BASE)
    sigmas = d.values(BASE.sigma_BN, draws(4)[:5000])
    theta = principal_angles(BASE.BN, sigmas)
    assert theta.max() <= a * (1 + 1e-9)
    # density proportional to 1 - cos theta on [0, a]
    mean = (a * a / 2 - a * math.sin(a) - math.cos(a) + 1) / (a - math.sin(a))
    assert within_clt(theta, mean)
    if a == math.pi:  # the whole of SO(3): scipy's uniform rotations agree
        assert abs(mean - UNIFORM_SO3_MEAN) < 1e-12
        scipy_theta = Rotation.random(20000, random_state=5).magnitude()
        assert stats.ks_2samp(theta, scipy_theta).pvalue > 1e-3


def test_normal_attitude_has_a_gaussian_rotation_vector():
    sigma = math.radians(3.0)
    d = ATTITUDE({"field": "attitude", "distribution": "normal", "sigma": sigma},
                 "dispersion[0]", BASE)
    sigmas = d.values(BASE.sigma_BN, draws(6)[:5000])
    vectors = np.array([Rotation.from_matrix(frames.mrp_to_dcm(np.asarray(s)) @ BASE.BN.T)
                        .as_rotvec() for s in sigmas])
    np.testing.assert_allclose(vectors.std(axis=0), sigma, rtol=0.05)
    np.testing.assert_allclose(vectors.mean(axis=0), 0.0, atol=5 * sigma / math.sqrt(5000))
    theta = np.linalg.norm(vectors, axis=1)
    assert within_clt(theta, 2 * sigma * math.sqrt(2 / math.pi))  # Maxwell mean


def test_uniform_and_truncated_normal_numbers():
    u = draws(7)
    K = dispersions.parse_dispersion({"field": "requirements[1].K", "low": 0.05, "high": 0.3},
                                     "d", BASE).values(BASE.requirements[1].K, u)
    K = np.array(K)
    assert K.min() >= 0.05 and K.max() <= 0.3 and within_clt(K, 0.175)
    theta0 = BASE.requirements[2].theta
    t = dispersions.parse_dispersion({"field": "requirements[2].theta", "distribution": "normal",
                                      "sigma_deg": 30.0, "high_deg": 80.0}, "d", BASE)
    theta = np.array(t.values(theta0, u))
    assert theta.min() >= 0.0 and theta.max() <= math.radians(80.0)
    s, lo, hi = math.radians(30.0), 0.0, math.radians(80.0)
    pdf = stats.norm(theta0, s).pdf
    mass = integrate.quad(pdf, lo, hi)[0]
    assert within_clt(theta, integrate.quad(lambda x: x * pdf(x), lo, hi)[0] / mass)
    angle = dispersions.parse_dispersion({"field": "array.angle", "plus_minus_deg": 10.0}, "d",
                                         BASE)
    alpha = np.array(angle.values(BASE.array.angle, u))
    assert abs(alpha - BASE.array.angle).max() <= math.radians(10.0)


def psyche_plan(**changes) -> dispersions.Plan:
    options = dispersions.options_from_file("psyche-cruise")
    return dispersions.plan({**options, **changes})


def test_dispersed_scenarios_are_named_deterministic_and_prefix_stable():
    plan = psyche_plan(count=20)
    first = plan.scenarios()
    assert [s.name for s in first[:2]] == ["psyche-cruise-d0000", "psyche-cruise-d0001"]
    assert first == psyche_plan(count=20).scenarios()
    assert psyche_plan(count=8).scenarios() == first[:8]
    other = psyche_plan(count=20, seed=8).scenarios()
    assert all(a.requirements[0].inertial_N != b.requirements[0].inertial_N
               for a, b in zip(first, other, strict=True))
    # each dispersion draws from its own stream: dropping one leaves the others' values
    fewer = psyche_plan(count=20, dispersion=dispersions.options_from_file(
        "psyche-cruise")["dispersion"][1:]).scenarios()
    assert [s.requirements[1].K for s in fewer] == [s.requirements[1].K for s in first]
    assert all(s.requirements[0].inertial_N == BASE.requirements[0].inertial_N for s in fewer)
    backwards = psyche_plan(count=20, dispersion=dispersions.options_from_file(
        "psyche-cruise")["dispersion"][::-1]).scenarios()
    assert [(s.sigma_BN, s.requirements, s.array) for s in backwards] == [
        (s.sigma_BN, s.requirements, s.array) for s in first]
    # what is not dispersed stays nominal
    assert all(s.requirements[2].body_B == BASE.requirements[2].body_B for s in first)


def test_every_field_of_the_shipped_file_moves_within_its_bounds():
    scenarios = psyche_plan().scenarios()
    assert len(scenarios) == 200
    thrust = np.array([s.requirements[0].inertial_N for s in scenarios])
    assert angles(np.array(BASE.requirements[0].inertial_N), thrust).max() <= math.radians(3.0)
    sun = np.array([s.requirements[1].inertial_N for s in scenarios])
    assert angles(np.array(BASE.requirements[1].inertial_N), sun).max() <= math.radians(4.0)
    assert all(0.0 <= s.requirements[1].K <= 0.2 for s in scenarios)
    attitude = principal_angles(BASE.BN, [s.sigma_BN for s in scenarios])
    assert attitude.max() <= math.radians(40.0) * (1 + 1e-9)
    assert len({s.array.angle for s in scenarios}) == 200


@pytest.mark.parametrize(("table", "field"), [
    ({"field": "requirements[9].K"}, "dispersion[0].field"),
    ({"field": "requirements[0].K", "low": 0, "high": 1}, "dispersion[0].field"),
    ({"field": "requirements[1].body_B", "angle": 0.1}, "dispersion[0].field"),
    ({"field": "array.zero_B", "angle": 0.1}, "dispersion[0].field"),
    ({"field": "attitude", "angle": 4.0}, "dispersion[0].angle"),
    ({"field": "attitude", "angle_deg": 10, "angle": 0.1}, "dispersion[0].angle_deg"),
    ({"field": "attitude", "distribution": "cauchy", "angle": 1}, "dispersion[0].distribution"),
    ({"field": "attitude", "sigma": 0.1}, "dispersion[0].sigma"),
    ({"field": "attitude", "distribution": "normal"}, "dispersion[0].sigma"),
    ({"field": "requirements[1].K", "low_deg": 0, "high": 0.1}, "dispersion[0].low_deg"),
    ({"field": "requirements[1].K", "low": 0.5, "high": 1.5}, "dispersion[0].high"),
    ({"field": "requirements[1].K", "low": -0.5, "high": 0.5}, "dispersion[0].low"),
    ({"field": "requirements[1].K", "plus_minus": 0.1}, "dispersion[0].plus_minus"),
    ({"field": "requirements[1].K", "low": 0.3, "high": 0.3}, "dispersion[0].low"),
    ({"field": "requirements[1].K", "low": 0.3}, "dispersion[0].high"),
    ({"field": "requirements[1].K", "plus_minus": 0.1, "low": 0}, "dispersion[0].plus_minus"),
    ({"field": "requirements[2].theta", "low": "a", "high": 1}, "dispersion[0].low"),
    ({"field": "array.sigma", "low": 0, "high": 1}, "dispersion[0].field"),
])
def test_bad_dispersions_name_the_key(table, field):
    with pytest.raises(InputError) as err:
        dispersions.parse_dispersion(table, "dispersion[0]", BASE)
    assert err.value.field == field


@pytest.mark.parametrize(("changes", "field"), [
    ({"count": 0}, "count"), ({"count": 2.5}, "count"), ({"seed": -1}, "seed"),
    ({"colour": 1}, "colour"), ({"dispersion": []}, "dispersion"),
    ({"scenario": "no-such.toml"}, "path"),
])
def test_bad_dispersion_files_name_the_key(changes, field):
    with pytest.raises(InputError) as err:
        psyche_plan(**changes)
    assert err.value.field == field


def test_a_field_dispersed_twice_is_refused():
    twice = [{"field": "attitude", "angle": 0.1}, {"field": "attitude", "angle": 0.2}]
    with pytest.raises(InputError) as err:
        psyche_plan(dispersion=twice)
    assert err.value.field == "dispersion[1].field"


def test_a_dispersion_file_names_its_scenario_relative_to_itself(tmp_path: Path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "mine.toml").write_text(builtin_text("psyche-cruise"))
    text = 'scenario = "mine.toml"\ncount = 3\n[[dispersion]]\nfield = "attitude"\nangle = 0.1\n'
    (tmp_path / "sub" / "d.toml").write_text(text)
    options = dispersions.options_from_file(tmp_path / "sub" / "d.toml", seed=4)
    assert options["scenario"] == str(tmp_path / "sub" / "mine.toml") and options["seed"] == 4
    assert [s.name for s in dispersions.plan(options).scenarios()][-1] == "psyche-cruise-d0002"
    with pytest.raises(InputError) as err:
        dispersions.options_from_file(tmp_path / "sub" / "d.toml.txt")
    assert err.value.field == "disperse"
    bad = text.replace("mine.toml", "psyche-cruise").replace("angle = 0.1", "angle = 9")
    (tmp_path / "bad.toml").write_text(bad)
    with pytest.raises(InputError) as err:
        dispersions.options_from_file(tmp_path / "bad.toml")
    assert err.value.field == f"{tmp_path / 'bad.toml'}: dispersion[0].angle"
