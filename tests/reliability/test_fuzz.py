"""Hypothesis fuzzing of the scenario parser and of the analytic and oracle entry points.

Valid input: no exception and no NaN in any output. Invalid input: only the package's own
InputError, with a non-empty field. Examples are derandomised so that every run tries the
same inputs (counts in docs/reliability.md).
"""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import analytic
import oracle
from comparisons import scenario
from comparisons.errors import InputError

FUZZ = settings(max_examples=300, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])
ORACLE_FUZZ = settings(max_examples=40, deadline=None, derandomize=True,
                       suppress_health_check=[HealthCheck.too_slow])

BASE = scenario.to_dict(scenario.default_scenario())

# --- scenario parser ------------------------------------------------------------------------

# TOML integers are 64-bit; larger JSON integers are pending a parser fix (see docs).
scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
    st.sampled_from(["align", "power", "keep_in", "keep_out", "K", "theta_deg"]))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=6), inner, max_size=4)),
    max_leaves=12)


def paths(d, prefix=()):
    """Every (path, value) inside nested dicts and lists."""
    yield prefix, d
    if isinstance(d, dict):
        for k, v in d.items():
            yield from paths(v, (*prefix, k))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield from paths(v, (*prefix, i))


ALL_PATHS = [p for p, _ in paths(BASE) if p]
KEYS = ["K", "gamma", "gamma_deg", "theta", "theta_deg", "angle_deg", "sigma_deg", "BN",
        "q_BN", "sigma_BN", "zero_B", "name", "kind", "violation", "array", "extra"]


@st.composite
def mutated(draw):
    d = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        live = [p for p, _ in paths(d) if p]
        if not live:
            break
        path = draw(st.sampled_from(live))
        parent = d
        for k in path[:-1]:
            parent = parent[k]
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "replace":
            parent[path[-1]] = draw(values)
        elif action == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.sampled_from(KEYS))] = draw(values)
        else:
            parent.append(draw(values))
    return d


def assert_valid_scenario(sc: scenario.Scenario) -> None:
    """The invariants of a validated Scenario, and its canonical round trip."""
    assert all(math.isfinite(x) for x in sc.sigma_BN) and np.linalg.norm(sc.sigma_BN) <= 1 + 1e-12
    for r in sc.requirements:
        for v in (r.body_B, r.inertial_N):
            assert all(math.isfinite(x) for x in v) and abs(np.linalg.norm(v) - 1) < 1e-12
        assert 0.0 <= r.K <= 1.0 and 0.0 <= r.theta <= math.pi
    assert scenario.from_dict(scenario.to_dict(sc)) == sc


def parse_or_refuse(parse, data) -> None:
    try:
        sc = parse(data)
    except InputError as err:
        assert isinstance(err.field, str) and err.field
        event("refused")
        return
    event("accepted")
    assert_valid_scenario(sc)


@FUZZ
@given(mutated())
def test_mutated_dicts_give_a_scenario_or_the_documented_error(d):
    parse_or_refuse(scenario.from_dict, d)


@FUZZ
@given(mutated())
def test_mutated_dicts_through_json_text(d):
    parse_or_refuse(scenario.loads_json, json.dumps(d))


TOML_TEXT = scenario.dumps_toml(scenario.default_scenario())
JSON_TEXT = scenario.dumps_json(scenario.default_scenario())


@st.composite
def edited(draw, text: str):
    """text with a few characters inserted, deleted or replaced."""
    chars = list(text)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(chars)))
        op = draw(st.sampled_from(["insert", "delete", "replace"]))
        c = draw(st.sampled_from([*"[]{}=,.\"'#\n 0123456789-+eE_naif", "nan", "inf"]))
        if op == "insert" or i == len(chars):
            chars.insert(i, c)
        elif op == "delete":
            del chars[i]
        else:
            chars[i] = c
    return "".join(chars)


@FUZZ
@given(edited(TOML_TEXT))
def test_edited_toml_text(text):
    parse_or_refuse(scenario.loads_toml, text)


@FUZZ
@given(edited(JSON_TEXT))
def test_edited_json_text(text):
    parse_or_refuse(scenario.loads_json, text)


# --- analytic -------------------------------------------------------------------------------

magnitudes = st.floats(min_value=-1e300, max_value=1e300, allow_subnormal=True)
any_float = st.one_of(magnitudes, st.sampled_from([0.0, math.nan, math.inf, -math.inf, 5e-324]))
vectors = st.one_of(st.lists(magnitudes, min_size=3, max_size=3),
                    st.lists(any_float, min_size=3, max_size=3))
unit_quaternions = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 1e-3)


def good_vector(v) -> bool:
    return all(math.isfinite(x) for x in v) and any(x != 0.0 for x in v)


@st.composite
def analytic_problems(draw):
    BN = Rotation.from_quat(draw(unit_quaternions)).as_matrix().T
    reqs = [("align", draw(vectors), draw(vectors), None)]
    for kind in draw(st.lists(st.sampled_from(["power", "keep_in", "keep_out"]), max_size=3)):
        hi = 1.0 if kind == "power" else math.pi
        p = draw(st.one_of(st.floats(0.0, hi), st.sampled_from([0.0, hi]),
                           st.floats(-1.0, 5.0), st.just(math.nan)))
        reqs.append((kind, draw(vectors), draw(vectors), p))
    return BN, reqs


CLASSES = {"align": analytic.Align, "power": analytic.Power, "keep_in": analytic.KeepIn,
           "keep_out": analytic.KeepOut}


def valid_problem(reqs) -> bool:
    for kind, u, v, p in reqs:
        if not (good_vector(u) and good_vector(v)):
            return False
        hi = 1.0 if kind == "power" else math.pi
        if p is not None and not 0.0 <= p <= hi:
            return False
    return True


def all_finite(ref: analytic.Reference) -> bool:
    arrays = [ref.RN, ref.sigma_RN, ref.q_RN, ref.DN, ref.psi, ref.cosine, ref.violation,
              ref.margin, ref.alignment_error]
    arrays += [x for x in (ref.gamma,) if x is not None]
    arrays += [a for s in ref.spaces for a in (s.start, s.stop)]
    return all(np.all(np.isfinite(a)) for a in arrays)


@FUZZ
@given(analytic_problems())
def test_analytic_reference_fuzz(problem):
    BN, reqs = problem
    objs = [CLASSES[k](u, v) if p is None else CLASSES[k](u, v, p) for k, u, v, p in reqs]
    try:
        ref = analytic.reference(BN, objs)
    except analytic.InputError as err:
        assert err.field.startswith("requirements")
        assert not valid_problem(reqs), f"valid input refused: {err}"
        event("refused")
        return
    event("accepted")
    assert valid_problem(reqs), "invalid input accepted"
    assert all_finite(ref)
    RN = ref.RN[0] if ref.RN.ndim == 3 else ref.RN
    assert np.allclose(RN @ RN.T, np.eye(3), atol=1e-12)


coefficient = st.one_of(st.floats(-1e3, 1e3), st.sampled_from([0.0, 5e-324, -0.0, math.nan]))


@FUZZ
@given(coefficient, coefficient, coefficient, st.floats(-0.5, 1.5))
def test_analytic_coefficient_functions_fuzz(A, B, C, K):
    finite = all(math.isfinite(x) for x in (A, B, C))
    for fn, last, ok in ((analytic.power_space, K, 0 <= K <= 1),
                         (analytic.keepout_space, K - 0.5, -1 <= K - 0.5 <= 1)):
        try:
            arcs = fn(A, B, C, last)
        except analytic.InputError as err:
            assert not (finite and ok), err
            continue
        assert finite and ok
        assert np.all(np.isfinite(arcs.start)) and np.all(np.isfinite(arcs.stop))
    try:
        psi = analytic.optimal_pra(A, B, C)
    except analytic.InputError:
        assert not finite
    else:
        assert finite and np.all(np.isfinite(psi))


# --- oracle ---------------------------------------------------------------------------------

unit_ish = st.lists(st.floats(-1e6, 1e6).filter(lambda x: abs(x) > 1e-6 or x == 0.0),
                    min_size=3, max_size=3)


@st.composite
def oracle_problems(draw):
    BN = Rotation.from_quat(draw(unit_quaternions)).as_matrix().T
    reqs = [("align", draw(unit_ish), draw(unit_ish), None)]
    for kind in draw(st.lists(st.sampled_from(["power", "keep_in", "keep_out"]), max_size=2)):
        hi = 1.0 if kind == "power" else math.pi
        reqs.append((kind, draw(unit_ish), draw(unit_ish),
                     draw(st.one_of(st.floats(0.0, hi), st.floats(-0.5, 4.0)))))
    return BN, reqs


@ORACLE_FUZZ
@given(oracle_problems())
def test_oracle_solve_fuzz(problem):
    BN, reqs = problem
    build = {"align": oracle.Requirement.align, "power": oracle.Requirement.power,
             "keep_in": oracle.Requirement.keep_in, "keep_out": oracle.Requirement.keep_out}
    try:
        p = oracle.Problem([build[k](u, v) if x is None else build[k](u, v, x)
                            for k, u, v, x in reqs], BN)
    except oracle.InputError as err:
        assert not valid_problem(reqs), f"valid input refused: {err}"
        event("refused")
        return
    event("accepted")
    assert valid_problem(reqs)
    sol = oracle.solve(p, starts=4)
    assert np.all(np.isfinite(sol.RN)) and np.all(np.isfinite(sol.q_RN))
    assert np.all(np.isfinite(sol.violations)) and np.all(sol.violations >= 0)
    assert all(math.isfinite(lv.value) for lv in sol.all_levels)
    assert np.allclose(sol.RN @ sol.RN.T, np.eye(3), atol=1e-9)
    # the top alignment is always achievable: the oracle must hold it
    assert sol.violations[0] <= 1e-9


@pytest.mark.parametrize("K", [0.0, 0.5, 1.0])
def test_oracle_extrema_and_sampling_stay_finite(K):
    p = oracle.Problem([oracle.Requirement.align([0, 0, 1], [1, 0, 0]),
                        oracle.Requirement.power([0, 1, 0], [0.6, 0.8, 0], K)], np.eye(3))
    e = oracle.extrema(p, 1)
    assert all(math.isfinite(x) for x in (e.minimum, e.maximum)) and e.minimum <= e.maximum
    s = oracle.sample(p)
    assert np.all(np.isfinite(s.R0)) and all(math.isfinite(x) for x in s.optimum)


# --- CLI arguments --------------------------------------------------------------------------

TOKENS = ["run", "solve", "campaign", "figures", "experiment", "regress", "timeline",
          "--random", "--seed", "--edge-cases", "--figure2", "--k-sweep", "--scenario",
          "--solver", "--truth", "--chunk-size", "--max-chunks", "--workers", "--dask",
          "--name", "--which", "--grid", "-1", "0", "1", "2.5", "1e400", "nan", "x", "",
          "local:0", "local:x", "analytic", "a:b", "--", "-"]


FLAGS = [t for t in TOKENS if t.startswith("--") and len(t) > 2]
VALUES = [t for t in TOKENS if not t.startswith("--")]
argvs = st.one_of(
    st.lists(st.one_of(st.sampled_from(TOKENS), st.text(max_size=6)), max_size=8),
    st.builds(lambda cmd, pairs: [cmd, *(x for pair in pairs for x in pair)],
              st.sampled_from(["campaign", "run", "solve", "experiment", "figures"]),
              st.lists(st.tuples(st.sampled_from(FLAGS),
                                 st.one_of(st.sampled_from(VALUES), st.text(max_size=4))),
                       max_size=4)))


@FUZZ
@given(argvs)
def test_cli_argument_parsing_fuzz(argv):
    """Parsing alone: a namespace, or exit code 2 with one line on stderr; `--help` exits 0.
    A parsed campaign's sources are built or refused with InputError."""
    import contextlib
    import io

    from comparisons import cli
    from comparisons.commands.campaign import sources_of

    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            args = cli.build_parser().parse_args(argv)
    except SystemExit as exc:
        assert exc.code in (0, 2)
        if exc.code == 2:
            assert err.getvalue().count("\n") == 1, err.getvalue()
        event("refused" if exc.code else "help")
        return
    event("parsed")
    if args.command == "campaign":
        try:
            sources_of(args)
        except InputError as e:
            assert e.field
