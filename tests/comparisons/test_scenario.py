"""Scenario model: validation with named fields, exact TOML/JSON round trips, built-ins."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from comparisons import scenario as S
from comparisons.errors import InputError

BASE = {
    "name": "t",
    "attitude": {"sigma_BN": [0.1, -0.2, 0.05]},
    "requirements": [
        {"kind": "align", "body_B": [0.0, 0.0, 1.0], "inertial_N": [0.6, 0.8, 0.0]},
        {"kind": "power", "body_B": [0.0, 1.0, 0.0], "inertial_N": [1.0, 0.0, 0.0], "K": 0.0},
        {"kind": "keep_out", "body_B": [1.0, 0.0, 0.0], "inertial_N": [1.0, 0.0, 0.0],
         "theta_deg": 30.0},
    ],
    "array": {"zero_B": [1.0, 0.0, 0.0], "angle": 0.0, "sigma_deg": 20.0},
}


def mutated(path: list, value, delete: bool = False) -> dict:
    d = copy.deepcopy(BASE)
    target = d
    for key in path[:-1]:
        target = target[key]
    if delete:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return d


# ------------------------------------------------------------------------ hypothesis model

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
vectors = st.tuples(finite, finite, finite).filter(lambda v: np.linalg.norm(v) > 1e-3)


# printable text (S.printable_text): no control, format, private, unassigned or separator
# characters but the space; no `|` in names; notes may hold line breaks and tabs
_UNPRINTABLE = ("Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp", "Zs")
NAME_CHARS = st.characters(blacklist_categories=_UNPRINTABLE, blacklist_characters="|",
                           whitelist_characters=" ")
NOTES_CHARS = st.characters(blacklist_categories=_UNPRINTABLE, whitelist_characters=" \n\t|")

@st.composite
def requirements(draw, kind=None):
    kind = kind or draw(st.sampled_from(S.KINDS))
    K = draw(st.floats(0.0, 1.0)) if kind == "power" else 0.0
    theta = draw(st.floats(0.0, math.pi)) if kind in ("keep_in", "keep_out") else 0.0
    return S.Requirement(kind, draw(vectors), draw(vectors), K=K, theta=theta,
                         name=draw(st.text(NAME_CHARS, max_size=5)))


@st.composite
def scenarios(draw):
    reqs = draw(st.lists(requirements(), min_size=1, max_size=4))
    array = None
    if draw(st.booleans()):
        reqs = [r for r in reqs if r.kind != "power"] + [draw(requirements("power"))]
        a = np.asarray(reqs[-1].body_B)
        b = np.cross(a, draw(vectors))
        if np.linalg.norm(b) > 1e-3:
            b /= np.linalg.norm(b)
            b -= (b @ a) * a
            sigma = draw(st.none() | st.floats(0.0, math.pi / 2))
            array = S.ArrayGeometry(tuple(b), draw(finite), sigma)
    tol = S.Tolerances(violation=draw(st.floats(1e-15, 1.0)))
    sigma_BN = draw(st.tuples(finite, finite, finite))
    return S.Scenario(draw(st.text(NAME_CHARS, max_size=8)), sigma_BN, tuple(reqs), array, tol,
                      draw(st.text(NOTES_CHARS, max_size=20)))


@settings(max_examples=150, deadline=None)
@given(scenarios())
def test_toml_and_json_round_trips_are_exact(s: S.Scenario) -> None:
    assert S.loads_toml(S.dumps_toml(s)) == s
    assert S.loads_json(S.dumps_json(s)) == s
    assert S.from_dict(S.to_dict(s)) == s


@settings(max_examples=100, deadline=None)
@given(scenarios())
def test_stored_vectors_are_unit_and_sigma_is_the_short_mrp(s: S.Scenario) -> None:
    for r in s.requirements:
        assert abs(np.linalg.norm(r.body_B) - 1.0) < 1e-15
        assert abs(np.linalg.norm(r.inertial_N) - 1.0) < 1e-15
    assert np.linalg.norm(s.sigma_BN) <= 1.0 + 1e-15
    BN = s.BN
    np.testing.assert_allclose(BN @ BN.T, np.eye(3), atol=1e-12)


def test_file_round_trip_both_formats(tmp_path) -> None:
    s = S.from_dict(BASE)
    for suffix in (".toml", ".json"):
        path = tmp_path / f"x{suffix}"
        S.dump(s, path)
        assert S.load(path) == s


# ------------------------------------------------------------------------ meaning of fields


def test_degree_keys_and_gamma_become_radians_and_K() -> None:
    s = S.from_dict(BASE)
    assert s.requirements[2].theta == math.radians(30.0)
    assert s.array is not None and s.array.sigma == math.radians(20.0)
    d = mutated(["requirements", 1], {"kind": "power", "body_B": [0, 2, 0],
                                      "inertial_N": [3, 0, 0], "gamma_deg": 30.0})
    r = S.from_dict(d).requirements[1]
    assert r.K == pytest.approx(0.5, abs=1e-15)
    assert r.body_B == (0.0, 1.0, 0.0) and r.inertial_N == (1.0, 0.0, 0.0)
    d["requirements"][1] = {"kind": "power", "body_B": [0, 1, 0], "inertial_N": [1, 0, 0],
                            "gamma": math.pi / 6}
    assert S.from_dict(d).requirements[1].K == pytest.approx(0.5, abs=1e-15)


def test_bounds_follow_the_contract_table() -> None:
    s = S.from_dict(BASE)
    assert s.requirements[0].bounds == (1.0, 1.0)
    assert s.requirements[1].bounds == (-0.0, 0.0)
    assert s.requirements[2].bounds == (-1.0, math.cos(math.radians(30.0)))
    keep_in = S.Requirement("keep_in", (1, 0, 0), (0, 1, 0), theta=1.0)
    assert keep_in.bounds == (math.cos(1.0), 1.0)


@pytest.mark.parametrize("seed", range(5))
def test_attitude_forms_agree_with_scipy(seed: int) -> None:
    rot = Rotation.random(random_state=seed)
    BN = rot.as_matrix().T  # scipy's matrix is the transpose of the DCM BN
    x, y, z, w = rot.as_quat()  # scalar last
    for att in ({"BN": BN.tolist()}, {"q_BN": [w, x, y, z]}, {"q_BN": [-2 * w, -2 * x, -2 * y,
                                                                        -2 * z]}):
        s = S.from_dict(mutated(["attitude"], att))
        np.testing.assert_allclose(s.BN, BN, atol=1e-13)
    mrp = rot.as_mrp()  # scipy's MRP of the active rotation = sigma_BN
    s = S.from_dict(mutated(["attitude"], {"sigma_BN": list(mrp)}))
    np.testing.assert_allclose(s.BN, BN, atol=1e-13)


def test_long_mrp_is_replaced_by_its_shadow() -> None:
    sigma = np.array([0.9, -0.8, 0.7])
    s = S.from_dict(mutated(["attitude"], {"sigma_BN": sigma.tolist()}))
    assert np.linalg.norm(s.sigma_BN) <= 1.0
    BN = Rotation.from_mrp(sigma).as_matrix().T
    np.testing.assert_allclose(s.BN, BN, atol=1e-13)


# ------------------------------------------------------------------------ validation

BAD = [
    (["colour"], "red", False, "colour"),
    (["requirements", 0, "colour"], 1, False, "requirements[0].colour"),
    (["attitude", "spin"], 1, False, "attitude.spin"),
    (["attitude"], {"sigma_BN": [0, 0, 0], "q_BN": [1, 0, 0, 0]}, False, "attitude"),
    (["attitude"], {}, False, "attitude"),
    (["attitude"], None, True, "attitude"),
    (["attitude", "sigma_BN"], [0.1, "x", 0.0], False, "attitude.sigma_BN[1]"),
    (["attitude", "sigma_BN"], [0.1, True, 0.0], False, "attitude.sigma_BN[1]"),
    (["attitude", "sigma_BN"], [0.1, 0.2], False, "attitude.sigma_BN"),
    (["attitude", "sigma_BN"], [0.1, float("nan"), 0.0], False, "attitude.sigma_BN[1]"),
    (["attitude"], {"BN": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, False, "attitude.BN"),
    (["attitude"], {"BN": [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]}, False, "attitude.BN"),
    (["attitude"], {"q_BN": [0, 0, 0, 0]}, False, "attitude.q_BN"),
    (["requirements"], [], False, "requirements"),
    (["requirements"], "align", False, "requirements"),
    (["requirements", 0, "kind"], "point", False, "requirements[0].kind"),
    (["requirements", 0, "body_B"], [0, 0, 0], False, "requirements[0].body_B"),
    (["requirements", 0, "inertial_N"], [1e-320, 0, 0], False, "requirements[0].inertial_N"),
    (["requirements", 0, "inertial_N"], [float("inf"), 0, 0], False,
     "requirements[0].inertial_N[0]"),
    (["requirements", 0, "body_B"], None, True, "requirements[0].body_B"),
    (["requirements", 1, "K"], 1.5, False, "requirements[1].K"),
    (["requirements", 1, "K"], -0.1, False, "requirements[1].K"),
    (["requirements", 1, "gamma_deg"], 10.0, False, "requirements[1].gamma_deg"),
    (["requirements", 1, "theta"], 1.0, False, "requirements[1].theta"),
    (["requirements", 0, "K"], 0.1, False, "requirements[0].K"),
    (["requirements", 2, "theta_deg"], 181.0, False, "requirements[2].theta"),
    (["requirements", 2, "theta_deg"], -1.0, False, "requirements[2].theta"),
    (["requirements", 2, "theta_deg"], None, True, "requirements[2].theta"),
    (["requirements", 2, "theta"], 0.5, False, "requirements[2].theta_deg"),
    (["array", "zero_B"], [0.0, 1.0, 0.0], False, "array.zero_B"),
    (["array", "zero_B"], [1.0, 1e-6, 0.0], False, "array.zero_B"),
    (["array", "sigma_deg"], 100.0, False, "array.sigma"),
    (["array", "angle"], "0", False, "array.angle"),
    (["array", "angle_deg"], 1.0, False, "array.angle_deg"),
    (["array", "flip"], 1, False, "array.flip"),
    (["tolerances"], {"violation": 0.0}, False, "tolerances.violation"),
    (["tolerances"], {"wiggle": 1.0}, False, "tolerances.wiggle"),
    (["name"], 3, False, "name"),
    (["requirements", 1, "name"], 3, False, "requirements[1].name"),
]


@pytest.mark.parametrize(("path", "value", "delete", "field"), BAD)
def test_bad_input_names_the_field(path, value, delete, field) -> None:
    with pytest.raises(InputError) as info:
        S.from_dict(mutated(path, value, delete))
    assert info.value.field == field
    assert info.value.problem


def test_array_without_a_power_requirement() -> None:
    d = copy.deepcopy(BASE)
    del d["requirements"][1]
    with pytest.raises(InputError) as info:
        S.from_dict(d)
    assert info.value.field == "array"


def test_not_a_table() -> None:
    with pytest.raises(InputError):
        S.from_dict([1, 2])


def test_bad_files(tmp_path) -> None:
    cases = {
        "a.toml": "name = [",
        "b.json": "{\"name\": ",
        "c.yaml": "name: x",
        "d.toml": "\xff\xfe",
    }
    for name, text in cases.items():
        (tmp_path / name).write_text(text, encoding="latin-1")
        with pytest.raises(InputError) as info:
            S.load(tmp_path / name)
        assert info.value.field in ("file", "path")
    big = tmp_path / "big.json"
    big.write_text(json.dumps(BASE) + " " * S.MAX_FILE_BYTES)
    with pytest.raises(InputError, match="limit"):
        S.load(big)
    with pytest.raises(InputError) as info:
        S.load(tmp_path / "missing.toml")
    assert info.value.field == "path"


def test_nan_in_toml_is_rejected() -> None:
    text = S.dumps_toml(S.from_dict(BASE)).replace("K = 0.0", "K = nan")
    with pytest.raises(InputError) as info:
        S.loads_toml(text)
    assert info.value.field == "requirements[1].K"


# ------------------------------------------------------------------------ built-ins


def test_builtins_load_and_match_their_descriptions() -> None:
    assert S.builtin_names() == ["earth-antenna", "psyche-cruise"]
    assert S.default_scenario() == S.builtin("psyche-cruise")
    for name in S.builtin_names():
        s = S.builtin(name)
        assert s.name == name
        assert s.order == ("align", "power", "keep_out")
        assert s.array is not None and s.notes
        # the keep-out cone is centred on the Sun, the power requirement's inertial vector
        assert s.requirements[2].inertial_N == s.requirements[1].inertial_N
    with pytest.raises(InputError):
        S.builtin("voyager")


def test_psyche_geometry() -> None:
    s = S.builtin("psyche-cruise")
    thrust, sun = np.array(s.requirements[0].inertial_N), np.array(s.requirements[1].inertial_N)
    assert math.degrees(math.acos(thrust @ sun)) == pytest.approx(65.0, abs=1e-9)
    assert s.requirements[1].K == pytest.approx(math.sin(math.radians(5.0)))
