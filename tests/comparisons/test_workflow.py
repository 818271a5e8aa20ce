"""A GN&C engineer's workflow, end to end: start a scenario from `xcheck scenarios`, solve it
from Python and from the command line, compare the attitudes as scipy Rotations, run a
campaign of it, disperse it 200 times in a campaign spec file, replay that campaign from its
manifest, validate every JSON output against its schema, and check it with the pytest
helper."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from comparisons import frames, scenario, schemas, testing
from comparisons.campaign import read_scenarios
from comparisons.scenario import Scenario

ROOT = Path(__file__).resolve().parents[2]


def xcheck(*argv: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "comparisons.cli", *argv], capture_output=True,
                          text=True, cwd=ROOT, timeout=600, input=stdin)


@pytest.fixture(scope="module")
def mine(tmp_path_factory) -> Path:
    """The user's scenario file, started from the built-in psyche-cruise."""
    listing = xcheck("scenarios")
    assert listing.returncode == 0 and "psyche-cruise" in listing.stdout
    printed = xcheck("scenarios", "psyche-cruise")
    assert printed.returncode == 0, printed.stderr
    path = tmp_path_factory.mktemp("user") / "mine.toml"
    path.write_text(printed.stdout.replace('name = "psyche-cruise"', 'name = "mine"'))
    return path


def angle_between(a: Rotation, b: Rotation) -> float:
    return float((a * b.inv()).magnitude())


def test_python_and_cli_give_the_same_rotation(mine):
    sc = Scenario.load(mine)
    assert sc.name == "mine" and sc.requirements == Scenario.load("psyche-cruise").requirements
    solution = sc.solve("analytic")
    done = xcheck("solve", str(mine), "--json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    schemas.validate("solve", data)
    assert [r["name"] for r in data["requirements"]] == ["thrust", "arrays", "radiator"]
    assert data["code"]["attref-xcheck"] and data["schema_version"] == schemas.SCHEMA_VERSION
    cli_rotation = Rotation.from_quat(data["q_RN"], scalar_first=True)
    assert angle_between(cli_rotation, solution.rotation) < 1e-12
    # the thrust axis lands on the thrust direction, seen through either rotation
    thrust = sc.requirements[0]
    np.testing.assert_allclose(cli_rotation.apply(thrust.body_B), thrust.inertial_N, atol=1e-12)
    # the JSON's RN, psi and DN tie together as docs/architecture.md says
    RN = frames.prv(np.array(thrust.body_B), data["psi_rad"]) @ np.array(data["DN"])
    np.testing.assert_allclose(RN, data["RN"], atol=1e-12)


def test_solve_reads_standard_input_in_either_format(mine):
    from_file = json.loads(xcheck("solve", str(mine), "--json").stdout)
    for text in (mine.read_text(), scenario.dumps_json(Scenario.load(mine))):
        done = xcheck("solve", "-", "--json", stdin=text)
        assert done.returncode == 0, done.stderr
        assert json.loads(done.stdout)["q_RN"] == from_file["q_RN"]


def test_a_campaign_of_my_scenario_and_a_built_in_has_valid_outputs(mine, tmp_path):
    out = tmp_path / "campaign"
    done = xcheck("campaign", "--name", "mine", "--scenario", str(mine), "--scenario",
                  "earth-antenna", "--solver", "analytic", "--spaces", "analytic", "--truth",
                  "oracle", "--workers", "0", "--quiet", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    schemas.validate("manifest", manifest)
    assert manifest["spec"]["sources"][0]["options"]["paths"] == [str(mine), "earth-antenna"]
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(rows) == 4
    for row in rows:
        schemas.validate("result-row", row)
    summary = json.loads((out / "summary.json").read_text())
    schemas.validate("summary", summary)
    assert summary["solvers"]["analytic"]["verdicts"] == {"agree": 2}


def test_the_pytest_helper_passes_my_scenario(mine, tmp_path):
    result = testing.check_against_truth([mine, Scenario.load("earth-antenna")], "analytic",
                                         tmp_path)
    assert result.summary["solvers"]["analytic"]["verdicts"] == {"agree": 2}


DISPERSIONS = """
scenario = "mine.toml"
count = 200
seed = 11

[[dispersion]]
field = "requirements[0].inertial_N"
angle_deg = 5.0

[[dispersion]]
field = "requirements[1].inertial_N"
distribution = "normal"
sigma_deg = 2.0
bound_deg = 6.0

[[dispersion]]
field = "requirements[1].K"
low = 0.0
high = 0.25

[[dispersion]]
field = "requirements[2].theta"
distribution = "normal"
sigma_deg = 3.0

[[dispersion]]
field = "attitude"
angle_deg = 60.0

[[dispersion]]
field = "array.angle"
plus_minus_deg = 180.0
"""

SPEC = """
name = "mine-dispersed"
solvers = ["analytic"]
truth = "sampling"
chunk_size = 50
out = "runs/mine-dispersed"

[tolerances]
violation = 1e-8

[[sources]]
kind = "disperse"
file = "mine-dispersions.toml"
"""


def json_lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_my_scenario_dispersed_200_times_from_a_spec_file_then_replayed(mine, tmp_path):
    folder = mine.parent
    (folder / "mine-dispersions.toml").write_text(DISPERSIONS)
    (folder / "campaign.toml").write_text(SPEC)
    done = xcheck("campaign", "--spec", str(folder / "campaign.toml"), "--workers", "0",
                  "--quiet", "--json")
    assert done.returncode == 0, done.stderr
    output = json.loads(done.stdout)
    schemas.validate("campaign-output", output)
    out = folder / "runs" / "mine-dispersed"
    assert output["directory"] == str(out) and output["exit_code"] == 0
    manifest = json.loads((out / "manifest.json").read_text())
    schemas.validate("manifest", manifest)
    assert manifest["spec"]["tolerances"] == {"violation": 1e-8}
    assert manifest["inputs"] == {str(mine): manifest["inputs"][str(mine)]}
    lines = json_lines(out / "scenarios.jsonl")
    rows = json_lines(out / "results.jsonl")
    for item in (*lines, *rows):
        schemas.validate("scenario-line" if "inputs" in item else "result-row", item)
    summary = json.loads((out / "summary.json").read_text())
    schemas.validate("summary", summary)
    assert len(lines) == len(rows) == 200 and output["summary"] == summary
    assert [d["inputs"]["name"] for d in lines[:2]] == ["mine-d0000", "mine-d0001"]
    assert summary["solvers"]["analytic"]["verdicts"].get("agree", 0) >= 190, summary
    # the inputs kept beside the rows are the scenarios: solve one without regenerating it
    kept = read_scenarios(out)
    sc = kept[rows[7]["scenario"]]
    assert angle_between(sc.solve("analytic").rotation, sc.solve("sampling").rotation) < 1e-6
    thrust = np.array([s.requirements[0].inertial_N for s in kept.values()])
    nominal = np.array(Scenario.load(mine).requirements[0].inertial_N)
    assert np.arccos(np.clip(thrust @ nominal, -1, 1)).max() <= np.radians(5.0) + 1e-12

    replay = xcheck("campaign", "--replay", str(out), "--workers", "0", "--quiet", "--json")
    assert replay.returncode == 0, replay.stderr
    again = json.loads(replay.stdout)
    schemas.validate("campaign-output", again)
    assert again["replay"]["equal"] and again["replay"]["rows_equal"] == 200
    assert again["directory"] == str(out.with_name("mine-dispersed-replay"))

    # the pytest helper, against the certified oracle, on a handful of them
    handful = [kept[r["scenario"]] for r in rows[:5]]
    result = testing.check_against_truth(handful, "analytic", tmp_path / "helper")
    assert result.summary["solvers"]["analytic"]["rows"] == 5
