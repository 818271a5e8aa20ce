"""A campaign SIGKILLed while writing manifest.json (before any result) leaves a torn manifest:
the manifest is written atomically, and a torn one with no results is rewritten on resume.
"""

import json

from comparisons import campaign, cli

SPEC = ["campaign", "--name", "m", "--k-sweep", "0.2", "0.1", "-0.3", "3", "--workers", "0",
        "--quiet"]


def test_torn_manifest_without_results_is_rewritten(tmp_path):
    reference = tmp_path / "reference"
    assert cli.main([*SPEC, "--out", str(reference)]) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    torn = tmp_path / "torn"
    torn.mkdir()
    (torn / campaign.MARKER).write_bytes((reference / campaign.MARKER).read_bytes())  # first
    text = (reference / campaign.MANIFEST).read_text()
    (torn / campaign.MANIFEST).write_text(text[: len(text) // 2])
    assert cli.main([*SPEC, "--out", str(torn)]) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    assert json.loads((torn / campaign.MANIFEST).read_text())["spec"] == \
        json.loads(text)["spec"]

    def rows(d):
        return [{k: v for k, v in json.loads(line).items()
                 if "seconds" not in k and k != "checksum"}
                for line in (d / campaign.RESULTS).read_text().splitlines()]

    assert rows(torn) == rows(reference)


EXAMPLE = campaign.__file__.rsplit("/campaign/", 1)[0] + "/data/examples/earth-antenna.toml"
FILES = ["campaign", "--name", "f", "--truth", "sampling", "--workers", "0", "--quiet"]


def _rows_of(folder):
    return [json.loads(line) for line in (folder / campaign.RESULTS).read_text().splitlines()]


def test_an_edited_scenario_file_is_refused_until_fresh(tmp_path, capsys):
    scenario = tmp_path / "s.toml"
    text = open(EXAMPLE).read()
    scenario.write_text(text)
    out = tmp_path / "out"
    args = [*FILES, "--scenario", str(scenario), "--out", str(out)]
    assert cli.main(args) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    before = _rows_of(out)
    scenario.write_text(text.replace("theta_deg = 40.0", "theta_deg = 80.0"))
    capsys.readouterr()
    assert cli.main(args) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(scenario) in err and "--fresh" in err
    assert _rows_of(out) == before  # nothing was touched
    assert cli.main([*args, "--fresh"]) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    manifest = json.loads((out / campaign.MANIFEST).read_text())
    from comparisons.versions import file_digest

    assert manifest["inputs"][str(scenario)] == file_digest(scenario)


def test_the_manifest_pins_the_code_version_and_a_change_is_refused(tmp_path, capsys):
    from importlib.metadata import version

    import numpy

    out = tmp_path / "out"
    args = [*SPEC, "--truth", "sampling", "--out", str(out)]
    assert cli.main(args) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    path = out / campaign.MANIFEST
    manifest = json.loads(path.read_text())
    assert manifest["code"]["numpy"] == numpy.__version__
    assert manifest["code"]["attref-xcheck"] == version("attref-xcheck")
    manifest["code"]["numpy"] = "0.0.1"
    path.write_text(json.dumps(manifest))
    capsys.readouterr()
    assert cli.main(args) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert "numpy 0.0.1" in err and numpy.__version__ in err and "--fresh" in err


def test_rows_without_a_manifest_are_never_adopted(tmp_path, capsys):
    out = tmp_path / "out"
    args = [*SPEC, "--truth", "sampling", "--out", str(out)]
    assert cli.main(args) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    rows = (out / campaign.RESULTS).read_text()
    (out / campaign.MANIFEST).unlink()
    capsys.readouterr()
    assert cli.main(args) == cli.EXIT_INPUT
    assert "without a manifest" in capsys.readouterr().err
    assert (out / campaign.RESULTS).read_text() == rows


def test_an_edited_user_solver_module_is_refused(tmp_path, monkeypatch, capsys):
    module = tmp_path / "edited_solver_mod.py"
    module.write_text("from comparisons.solvers.analytic import AnalyticSolver\n"
                      "def solve(scenarios):\n    return AnalyticSolver().solve(scenarios)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "out"
    args = [*SPEC, "--truth", "sampling", "--solver", "edited_solver_mod:solve", "--out", str(out)]
    assert cli.main(args) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    module.write_text(module.read_text() + "# edited\n")
    capsys.readouterr()
    assert cli.main(args) == cli.EXIT_INPUT
    assert str(module) in capsys.readouterr().err


def test_version_prints_the_installed_versions(capsys):
    from importlib.metadata import version

    assert cli.main(["--version"]) == cli.EXIT_OK
    lines = dict(line.split(" ", 1) for line in capsys.readouterr().out.splitlines())
    assert lines["attref-xcheck"] == version("attref-xcheck")
    assert lines["numpy"] == version("numpy") and lines["cvxpy"] == version("cvxpy")
