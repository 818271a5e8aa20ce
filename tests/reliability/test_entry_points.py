"""Bad input at every entry point: analytic API, oracle API, CLI arguments.

Each package raises its own one error type (a ValueError subclass with `.field`) whose field
names the offending input and whose message says what is wrong; nothing else escapes.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from reliability_helpers import run_cli

import analytic
import oracle
from comparisons import cli, errors, scenario

I3 = np.eye(3)
Z = [0.0, 0.0, 1.0]
X = [1.0, 0.0, 0.0]
Y = [0.0, 1.0, 0.0]
NAN = float("nan")
INF = float("inf")
REFLECTION = np.diag([1.0, 1.0, -1.0])
SHEARED = np.array([[1.0, 1e-6, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])


def test_error_types_are_value_errors_with_a_field():
    for err in (analytic.InputError, oracle.InputError, errors.InputError):
        assert issubclass(err, ValueError)
        e = err("thing", "is wrong")
        assert e.field == "thing" and "thing" in str(e) and "is wrong" in str(e)


# --- analytic -----------------------------------------------------------------------------

ALIGN = analytic.Align(Z, X)

ANALYTIC_BAD = [
    # (BN, requirements, array, field, fragment)
    (np.full((3, 3), NAN), [ALIGN], None, "BN", "finite"),
    (np.eye(2), [ALIGN], None, "BN", "shape"),
    (np.ones(3), [ALIGN], None, "BN", "shape"),
    (SHEARED, [ALIGN], None, "BN", "orthonormal"),
    (REFLECTION, [ALIGN], None, "BN", "determinant"),
    ("identity", [ALIGN], None, "BN", "numbers"),
    (I3, [], None, "requirements", "empty"),
    (I3, [ALIGN, scenario.Requirement("power", Y, X, K=0.1)], None, "requirements[1]",
     "not an analytic requirement"),
    (I3, [analytic.Align([0, 0, 0], X)], None, "requirements[0].u_B", "zero"),
    (I3, [analytic.Align(Z, [NAN, 0, 0])], None, "requirements[0].v_N", "finite"),
    (I3, [analytic.Align(Z, [INF, 0, 0])], None, "requirements[0].v_N", "finite"),
    (I3, [analytic.Align([1.0, 0.0], X)], None, "requirements[0].u_B", "shape"),
    (I3, [analytic.Align(None, X)], None, "requirements[0].u_B", "finite"),
    (I3, [analytic.Align([[1, 0, 0], [1, 0]], X)], None, "requirements[0].u_B", "numbers"),
    (I3, [analytic.Align("z", X)], None, "requirements[0].u_B", "numbers"),
    (I3, [ALIGN, analytic.Power(Y, X, 1.5)], None, "requirements[1].K", "[0, 1]"),
    (I3, [ALIGN, analytic.Power(Y, X, -1e-300)], None, "requirements[1].K", "[0, 1]"),
    (I3, [ALIGN, analytic.Power(Y, X, NAN)], None, "requirements[1].K", "finite"),
    (I3, [ALIGN, analytic.Power(Y, X, [0.1, 2.0])], None, "requirements[1].K", "[0, 1]"),
    (I3, [ALIGN, analytic.KeepIn(X, X, -0.1)], None, "requirements[1].theta", "[0, 3.14159]"),
    (I3, [ALIGN, analytic.KeepOut(X, X, 3.2)], None, "requirements[1].theta", "[0, 3.14159]"),
    (I3, [ALIGN, analytic.KeepOut(X, X, INF)], None, "requirements[1].theta", "finite"),
    (I3, [ALIGN, {"kind": "align"}], None, "requirements[1]", "not an analytic requirement"),
    (I3, [analytic.KeepIn(X, X, 0.1), ALIGN], None, "requirements", "not supported"),
    (I3, [ALIGN, ALIGN], None, "requirements", "not supported"),
    (I3, [ALIGN], analytic.ArrayGeometry(X), "array", "power requirement"),
    (I3, [ALIGN, analytic.Power(Y, X)], analytic.ArrayGeometry(Y), "array.b_B",
     "perpendicular"),
    (I3, [ALIGN, analytic.Power(Y, X)], analytic.ArrayGeometry([0, 0, 0]), "array.b_B",
     "zero"),
    (I3, [ALIGN, analytic.Power(Y, X)], analytic.ArrayGeometry(X, NAN), "array.alpha_current",
     "finite"),
    (I3, [ALIGN, analytic.Power(Y, X)], analytic.ArrayGeometry(X, 0.0, 2.0), "array.sigma",
     "[0, 1.5708]"),
    (np.broadcast_to(I3, (2, 3, 3)), [analytic.Align(np.tile(Z, (3, 1)), X)], None,
     "requirements", "broadcast"),
    (np.zeros((0, 3, 3)), [ALIGN], None, "BN", "empty"),
]


@pytest.mark.parametrize(("BN", "reqs", "array", "field", "fragment"), ANALYTIC_BAD)
def test_analytic_reference_refuses(BN, reqs, array, field, fragment):
    with pytest.raises(analytic.InputError) as info:
        analytic.reference(BN, reqs, array)
    assert info.value.field == field
    assert fragment.lower() in str(info.value).lower()


@pytest.mark.parametrize(("call", "field", "fragment"), [
    (lambda: analytic.optimal_pra("a", 0.0, 1.0), "A", "numbers"),
    (lambda: analytic.optimal_pra(0.0, NAN, 1.0), "B", "finite"),
    (lambda: analytic.optimal_pra(0.0, 0.0, [INF]), "C", "finite"),
    (lambda: analytic.power_space(1.0, 0.0, 0.5, 1.01), "K", "[0, 1]"),
    (lambda: analytic.power_space(1.0, 0.0, 0.5, -0.01), "K", "[0, 1]"),
    (lambda: analytic.power_space(1.0, NAN, 0.5, 0.2), "B", "finite"),
    (lambda: analytic.keepout_space(1.0, 0.0, 0.5, 1.5), "Q", "[-1, 1]"),
    (lambda: analytic.keepout_space(None, 0.0, 0.5, 0.5), "D", "finite"),
    (lambda: analytic.best_incidence(-0.1, 0.2), "beta", "[0, 3.14159]"),
    (lambda: analytic.best_incidence(0.1, 3.2), "delta", "[0, 3.14159]"),
    (lambda: analytic.best_incidence(0.1, NAN), "delta", "finite"),
    (lambda: analytic.critical_k(object(), 0.0, 0.0), "A", "numbers"),
])
def test_analytic_functions_refuse(call, field, fragment):
    with pytest.raises(analytic.InputError) as info:
        call()
    assert info.value.field == field
    assert fragment.lower() in str(info.value).lower()


# --- oracle -------------------------------------------------------------------------------

OK_PROBLEM = oracle.Problem([oracle.Requirement.align(Z, X)], I3)


@pytest.mark.parametrize(("call", "field", "fragment"), [
    (lambda: oracle.Requirement.align([0, 0, 0], X), "u_B", "zero"),
    (lambda: oracle.Requirement.align(Z, [NAN, 1, 0]), "v_N", "finite"),
    (lambda: oracle.Requirement.align(Z, [1, 0]), "v_N", "3-vector"),
    (lambda: oracle.Requirement.align(np.eye(3), X), "u_B", "3-vector"),
    (lambda: oracle.Requirement.align("z", X), "u_B", "numbers"),
    (lambda: oracle.Requirement.power(Y, X, 1.5), "K", "[0, 1]"),
    (lambda: oracle.Requirement.power(Y, X, NAN), "K", "finite"),
    (lambda: oracle.Requirement.power(Y, X, [0.1, 0.2]), "K", "scalar"),
    (lambda: oracle.Requirement.keep_in(X, X, -0.5), "theta", "[0, 3.14159]"),
    (lambda: oracle.Requirement.keep_out(X, X, 7.0), "theta", "[0, 3.14159]"),
    (lambda: oracle.Requirement.keep_out(X, [INF, 0, 0], 0.5), "v_N", "finite"),
    (lambda: oracle.Problem([], I3), "requirements", "at least one"),
    (lambda: oracle.Problem(oracle.Requirement.align(Z, X), I3), "requirements", "sequence"),
    (lambda: oracle.Problem([analytic.Align(Z, X)], I3), "requirements[0]", "oracle.Requirement"),
    (lambda: oracle.Problem([oracle.Requirement.align(Z, X)], SHEARED), "BN", "orthonormal"),
    (lambda: oracle.Problem([oracle.Requirement.align(Z, X)], REFLECTION), "BN", "determinant"),
    (lambda: oracle.Problem([oracle.Requirement.align(Z, X)], np.eye(4)), "BN", "3x3"),
    (lambda: oracle.Problem([oracle.Requirement.align(Z, X)], np.full((3, 3), NAN)), "BN",
     "finite"),
    (lambda: oracle.solve("problem"), "problem", "oracle.Problem"),
    (lambda: oracle.solve(OK_PROBLEM, starts=-1), "starts", "non-negative"),
    (lambda: oracle.solve(OK_PROBLEM, starts=2.5), "starts", "integer"),
    (lambda: oracle.solve(OK_PROBLEM, hold_tol=NAN), "hold_tol", "finite"),
    (lambda: oracle.solve(OK_PROBLEM, cert_tol=-1e-9), "cert_tol", "non-negative"),
    (lambda: oracle.sample(OK_PROBLEM, grid=3), "grid", ">= 16"),
    (lambda: oracle.sample(oracle.Problem([oracle.Requirement.power(Y, X, 0.1)], I3)),
     "problem", "alignment"),
    (lambda: oracle.extrema(OK_PROBLEM, 1), "index", "[1, 0]"),
    (lambda: oracle.extrema(oracle.Problem([oracle.Requirement.align(Z, X),
                                            oracle.Requirement.power(Y, X, 0.1)], I3), True),
     "index", "integer"),
])
def test_oracle_refuses(call, field, fragment):
    with pytest.raises(oracle.InputError) as info:
        call()
    assert info.value.field == field
    assert fragment.lower() in str(info.value).lower()


# --- CLI ----------------------------------------------------------------------------------

CLI_BAD = [
    # (argv, fragment of the one stderr line)
    ([], "command"),
    (["nosuch"], "invalid choice"),
    (["campaign"], "scenarios"),
    (["campaign", "--random", "-3"], "--random"),
    (["campaign", "--random", "many"], "--random"),
    (["campaign", "--random", "2", "--chunk-size", "0"], "--chunk-size"),
    (["campaign", "--random", "2", "--workers", "-1"], "--workers"),
    (["campaign", "--random", "2", "--seed", "x"], "--seed"),
    (["campaign", "--figure2", "0"], "--figure2"),
    (["campaign", "--k-sweep", "a", "0", "1", "3"], "--k-sweep"),
    (["campaign", "--k-sweep", "1", "0", "1", "three"], "--k-sweep"),
    (["campaign", "--random", "2", "--solver", "nosuch"], "solver"),
    (["campaign", "--random", "2", "--solver", "no_such_module_xyz:solve"], "solver"),
    (["campaign", "--random", "2", "--solver", "json:no_such_function"], "solver"),
    (["campaign", "--random", "2", "--solver", "json:"], "solver"),
    (["campaign", "--random", "2", "--truth", "nosuch"], "solver"),
    (["campaign", "--random", "2", "--solver", "oracle"], "solvers"),
    (["campaign", "--random", "2", "--name", ""], "name"),
    (["campaign", "--random", "2", "--dask", "local:x"], "dask"),
    (["campaign", "--random", "2", "--dask", "local:0"], "dask"),
    (["campaign", "--scenario", "/nonexistent/s.toml"], "path"),
    (["campaign", "--scenario", "scenario.yaml"], "path"),
    (["solve", "/nonexistent/s.toml"], "path"),
    (["solve", "a", "b"], "unrecognized"),
    (["figures", "--which", "7"], "--which"),
    (["figures", "--grid", "0"], "--grid"),
    (["experiment", "--random", "0"], "--random"),
    (["run", "--random", "-1"], "--random"),
    (["cluster", "--workers", "0"], "--workers"),
    (["cluster", "--port", "-1"], "--port"),
    (["cluster", "--port", "70000"], "port"),
    (["cluster", "--address-file", "/nonexistent/address"], "address-file"),
]


@pytest.mark.parametrize(("argv", "fragment"), CLI_BAD)
def test_cli_bad_arguments_exit_two_in_one_line(argv, fragment, capsys, tmp_path,
                                                monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = cli.main([*argv, "--quiet"] if argv[:1] == ["campaign"] else argv)
    err = capsys.readouterr().err
    assert code == cli.EXIT_INPUT
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert fragment.lower() in lines[0].lower()
    assert "Traceback" not in err


def test_cli_refuses_to_resume_into_another_campaign(tmp_path, capsys):
    spec = ["campaign", "--name", "c", "--k-sweep", "0.2", "0.1", "-0.3", "2", "--workers", "0",
            "--quiet", "--out", str(tmp_path)]
    assert cli.main(spec) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    capsys.readouterr()
    spec[4] = "0.3"
    assert cli.main(spec) == cli.EXIT_INPUT
    assert "different campaign" in capsys.readouterr().err


def test_cli_too_large_and_non_file_scenarios(tmp_path, capsys):
    big = tmp_path / "big.json"
    big.write_text(json.dumps({"notes": "x" * scenario.MAX_FILE_BYTES}))
    assert cli.main(["solve", str(big)]) == cli.EXIT_INPUT
    assert "limit" in capsys.readouterr().err
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    assert cli.main(["solve", str(folder)]) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "path" in err


@pytest.mark.parametrize("argv", [["campaign", "--random", "x"],
                                  ["campaign", "--random", "2", "--solver", "nosuch"]])
def test_cli_subprocess_bad_arguments(argv):
    proc = run_cli(*argv)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1
