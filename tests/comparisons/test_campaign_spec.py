"""Campaigns as a user says them: a spec file and the flags are one CampaignSpec; campaign-wide
tolerances; rows that keep their scenarios; standard input; a candidate that checks nothing
fails; a replay from the manifest, equal or not; --json that fits its schema."""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path

import pytest

from comparisons import campaign, cli, schemas
from comparisons.campaign import store
from comparisons.commands.campaign import spec_of
from comparisons.errors import InputError
from comparisons.scenario import Scenario, builtin_text, dumps_toml

CHEAP = ["--solver", "analytic", "--truth", "sampling", "--workers", "0", "--quiet"]


def xcheck(capsys, *argv: str, stdin: str | None = None) -> tuple[int, str, str]:
    """`xcheck ARGV` in this process: exit code, stdout, stderr."""
    capsys.readouterr()
    saved = sys.stdin
    if stdin is not None:
        sys.stdin = io.StringIO(stdin)
    try:
        code = cli.main(list(argv))
    finally:
        sys.stdin = saved
    out, err = capsys.readouterr()
    return code, out, err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


@pytest.fixture
def mine(tmp_path: Path) -> Path:
    path = tmp_path / "mine.toml"
    path.write_text(builtin_text("psyche-cruise").replace('"psyche-cruise"', '"mine"'))
    return path


SPEC = '''
name = "equal"
solvers = ["analytic"]
truth = "sampling"
seed = 5
[tolerances]
violation = 1e-7
[[sources]]
kind = "random"
n = 3
[[sources]]
kind = "files"
paths = ["mine.toml", "earth-antenna"]
[[sources]]
kind = "disperse"
file = "d.toml"
'''
DISPERSE = '''scenario = "mine.toml"
count = 4
[[dispersion]]
field = "attitude"
angle_deg = 20.0
'''


def test_a_spec_file_and_the_same_flags_are_one_campaign(mine, tmp_path):
    (tmp_path / "d.toml").write_text(DISPERSE)
    (tmp_path / "spec.toml").write_text(SPEC)
    from_file, out = campaign.load_spec(tmp_path / "spec.toml")
    args = cli.build_parser().parse_args([
        "campaign", "--name", "equal", "--random", "3", "--seed", "5", "--scenario", str(mine),
        "--scenario", "earth-antenna", "--disperse", str(tmp_path / "d.toml"), "--solver",
        "analytic", "--truth", "sampling", "--tolerance", "violation=1e-7"])
    from_flags, _ = spec_of(args)
    assert from_file == from_flags and out is None
    assert from_file.tolerances == {"violation": 1e-7}
    kinds = [s.kind for s in from_file.sources]
    assert kinds == ["random", "files", "disperse"]
    assert from_file.sources[2].options["seed"] == 5  # the file's seed, as --seed gives it
    scenarios = campaign.build_scenarios(from_file)
    assert [s.name for s in scenarios[-4:]] == [f"mine-d000{k}" for k in range(4)]
    assert all(s.tolerances.violation == 1e-7 for s in scenarios)


@pytest.mark.parametrize(("old", "new", "field"), [
    ('name = "equal"', 'colour = "red"', "colour"),
    ('name = "equal"', 'chunk_size = "8"', "chunk_size"),
    ('solvers = ["analytic"]', 'solvers = "analytic"', "solvers"),
    ("violation = 1e-7", "violatio = 1e-7", "tolerances.violatio"),
    ("violation = 1e-7", "violation = 0", "tolerances.violation"),
    ("", '[[sources]]\nkind = "randm"', "sources[3].kind"),
    ("", '[[sources]]\nkind = "random"\nn = 2\ncolour = 1', "sources[3].colour"),
    ("", '[[sources]]\nkind = "disperse"\nfile = "d.toml"\ncount = 3', "sources[3].count"),
    ("", '[[sources]]\nkind = "disperse"\nscenario = "mine.toml"\ncount = 3',
     "sources[3].dispersion"),
])
def test_bad_spec_files_name_the_field(capsys, mine, tmp_path, old, new, field):
    (tmp_path / "d.toml").write_text(DISPERSE)
    text = SPEC.replace(old, new) if old else SPEC + new + "\n"
    (tmp_path / "spec.toml").write_text(text)
    code, out, err = xcheck(capsys, "campaign", "--spec", str(tmp_path / "spec.toml"))
    assert code == 2 and out == ""
    assert one_line(err).startswith(f"xcheck campaign: error: {tmp_path / 'spec.toml'}: {field}:")


@pytest.mark.parametrize(("flag", "field"), [
    ("violatio=1e-7", "--tolerance violatio"), ("violation=abc", "--tolerance violation"),
    ("violation=-1", "--tolerance violation"), ("violation=inf", "--tolerance violation"),
    ("violation", "--tolerance"),
])
def test_bad_tolerances_are_one_line_naming_them(capsys, flag, field):
    code, out, err = xcheck(capsys, "campaign", "--scenario", "psyche-cruise", "--tolerance",
                            flag, *CHEAP)
    assert code == 2 and out == ""
    assert one_line(err).startswith(f"xcheck campaign: error: {field}:")


def test_spec_and_replay_take_no_campaign_flags(capsys, tmp_path):
    (tmp_path / "spec.toml").write_text('[[sources]]\nkind = "bsk_grid"\n')
    code, _, err = xcheck(capsys, "campaign", "--spec", str(tmp_path / "spec.toml"), "--random",
                          "3")
    assert code == 2 and "--spec: the spec file says what to run; drop --random" in err
    code, _, err = xcheck(capsys, "campaign", "--replay", str(tmp_path), "--solver", "oracle")
    assert code == 2 and "drop --solver" in one_line(err)
    code, _, err = xcheck(capsys, "campaign", "--replay", str(tmp_path))
    assert code == 2 and "holds no campaign" in one_line(err)


def test_tolerances_are_recorded_and_a_resume_with_others_is_refused(capsys, tmp_path):
    out = tmp_path / "c"
    run = ("campaign", "--scenario", "psyche-cruise", *CHEAP, "--out", str(out))
    code, _, err = xcheck(capsys, *run, "--tolerance", "violation=1e-6", "--tolerance",
                          "attitude_rad=2e-6")
    assert code == 0, err
    manifest = json.loads((out / "manifest.json").read_text())
    schemas.validate("manifest", manifest)
    assert manifest["spec"]["tolerances"] == {"attitude_rad": 2e-6, "violation": 1e-6}
    inputs = [json.loads(line)["inputs"] for line in (out / "scenarios.jsonl").open()]
    assert inputs[0]["tolerances"]["violation"] == 1e-6
    assert inputs[0]["tolerances"]["attitude_rad"] == 2e-6
    code, _, err = xcheck(capsys, *run, "--tolerance", "violation=1e-7")
    assert code == 2
    assert one_line(err).startswith(f"xcheck campaign: error: tolerances: {out} was run with "
                                    "tolerances")
    code, _, err = xcheck(capsys, *run)  # no tolerance is another campaign too
    assert code == 2 and "tolerances" in err


def test_rows_keep_their_scenario_inputs_and_one_id(capsys, mine, tmp_path):
    out = tmp_path / "c"
    code, _, err = xcheck(capsys, "campaign", "--scenario", str(mine), "--scenario",
                          "earth-antenna", "--frames", "1", *CHEAP, "--out", str(out))
    assert code == 0, err
    lines = [json.loads(line) for line in (out / "scenarios.jsonl").open()]
    for line in lines:
        schemas.validate("scenario-line", line)
        assert line["checksum"] == store.row_checksum(line)
    rows = [json.loads(line) for line in (out / "results.jsonl").open()]
    assert {r["scenario"] for r in rows} == {d["scenario"] for d in lines}
    assert all(r["verdict"]["scenario"] == r["scenario"] for r in rows)
    assert [d["variant_of"] for d in lines] == [None, lines[0]["scenario"], None,
                                                lines[2]["scenario"]]
    spec = campaign.CampaignSpec.from_dict(json.loads((out / "manifest.json").read_text())[
        "spec"])
    built = campaign.build_scenarios(spec)
    kept = campaign.read_scenarios(out)
    assert list(kept) == campaign.scenario_ids(built) and list(kept.values()) == built
    assert kept[lines[0]["scenario"]] == Scenario.load(mine)
    damaged = (out / "scenarios.jsonl").read_text().replace('"mine"', '"yours"', 1)
    (out / "scenarios.jsonl").write_text(damaged)
    with pytest.raises(InputError) as err:
        campaign.read_scenarios(out)
    assert "scenarios.jsonl:1" in str(err.value)


def test_a_scenario_from_standard_input_is_kept_in_the_manifest(capsys, mine, tmp_path):
    out = tmp_path / "c"
    text = dumps_toml(Scenario.load(mine))
    run = ("campaign", "--scenario", "-", *CHEAP, "--out", str(out))
    code, _, err = xcheck(capsys, *run, stdin=text)
    assert code == 0, err
    (source,) = json.loads((out / "manifest.json").read_text())["spec"]["sources"]
    assert source["kind"] == "inline" and source["options"]["scenarios"][0]["name"] == "mine"
    code, _, _ = xcheck(capsys, *run, stdin=text)  # resumes: the same campaign
    assert code == 0 and len((out / "results.jsonl").read_text().splitlines()) == 1
    code, _, err = xcheck(capsys, "campaign", "--scenario", "-", "--scenario", "-", *CHEAP,
                          stdin=text)
    assert code == 2 and "read only once" in one_line(err)


def test_a_candidate_that_supports_no_scenario_fails_the_check(capsys, tmp_path):
    run = ("campaign", "--scenario", "psyche-cruise", "--solver", "wahba-baseline", "--truth",
           "sampling", "--workers", "0", "--quiet")
    code, out, err = xcheck(capsys, *run, "--out", str(tmp_path / "a"))
    assert code == 1
    assert one_line(err).startswith("campaign: wahba-baseline supports none of the 1 scenarios")
    assert "0 disagreements" in out
    code, out, err = xcheck(capsys, *run, "--out", str(tmp_path / "b"), "--allow-unsupported",
                            "--json")
    assert code == 0 and err.strip().splitlines()[-1].endswith(f"{tmp_path / 'b'}/")
    data = json.loads(out)
    schemas.validate("campaign-output", data)
    assert data["unchecked"] == ["wahba-baseline"] and data["exit_code"] == 0


def rewrite_first_metric(path: Path, factor: float) -> str:
    """Scale the first row's first metric by factor, its checksum made right again: a row
    the store accepts, with another value."""
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    first = rows[0]
    name = sorted(first["metrics"])[0]
    first["metrics"][name] = first["metrics"][name] * factor + 1e-6
    first.pop("checksum")
    path.unlink()
    store.append_rows(path, [first] + [{k: v for k, v in r.items() if k != "checksum"}
                                       for r in rows[1:]])
    return first["scenario"]


def test_a_replay_equals_its_campaign_and_sees_a_changed_row(capsys, mine, tmp_path):
    (tmp_path / "d.toml").write_text(DISPERSE)
    original = tmp_path / "orig"
    code, _, err = xcheck(capsys, "campaign", "--disperse", str(tmp_path / "d.toml"),
                          "--scenario", "earth-antenna", *CHEAP, "--out", str(original))
    assert code == 0, err
    code, out, err = xcheck(capsys, "campaign", "--replay", str(original), "--workers", "0",
                            "--quiet", "--json")
    assert code == 0, err
    data = json.loads(out)
    schemas.validate("campaign-output", data)
    assert data["directory"] == str(tmp_path / "orig-replay")
    assert data["replay"]["equal"] and data["replay"]["rows_equal"] == 5
    assert data["replay"]["scenarios_equal"] == 5
    assert "replay equals" in err
    changed = rewrite_first_metric(original / "results.jsonl", 1.0)
    code, out, err = xcheck(capsys, "campaign", "--replay", str(original), "--out",
                            str(tmp_path / "again"), "--workers", "0", "--quiet")
    assert code == 1
    assert "replay DIFFERS" in out and f"  {changed} [analytic]: " in out
    mine.write_text(mine.read_text().replace("0.12, -0.25", "0.13, -0.25"))
    code, _, err = xcheck(capsys, "campaign", "--replay", str(original), "--out",
                          str(tmp_path / "third"), "--workers", "0", "--quiet")
    assert code == 2 and one_line(err).startswith(f"xcheck campaign: error: inputs: {mine} "
                                                  "changed since the campaign ran")


def test_the_manifest_form_keeps_tolerances_and_omits_none():
    spec = campaign.CampaignSpec("t", (campaign.Source("bsk_grid"),), ("analytic",),
                                 tolerances={"psi_rad": 1e-5})
    assert campaign.CampaignSpec.from_dict(json.loads(json.dumps(spec.to_dict()))) == spec
    plain = campaign.CampaignSpec("t", (campaign.Source("bsk_grid"),), ("analytic",))
    assert "tolerances" not in plain.to_dict()  # manifests and baselines written before
    from comparisons import regress

    baseline = json.loads((regress.BASELINE / regress.BASELINE_FILE).read_text())["spec"]
    assert baseline == regress.REGRESSION_SPEC.to_dict()
