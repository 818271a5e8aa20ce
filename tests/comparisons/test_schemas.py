"""The JSON Schema files: they load, ship in the package, accept every scenario the loader
accepts and real outputs, and reject what the loader or the writers never produce."""

from __future__ import annotations

import fnmatch
import json
import tomllib
from pathlib import Path

import pytest

from comparisons import campaign, dispersions, edge_cases, generators, scenario, schemas, verdict
from comparisons.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "reliability" / "malformed"


def test_every_schema_file_is_named_and_shipped_as_package_data():
    folder = ROOT / "comparisons" / "schemas"
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        f"{n}.schema.json" for n in schemas.NAMES)
    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"]["comparisons"]
    for name in schemas.NAMES:
        assert any(fnmatch.fnmatch(f"schemas/{name}.schema.json", p) for p in patterns)
        from jsonschema import Draft202012Validator

        Draft202012Validator.check_schema(schemas.schema(name))


def test_the_outcomes_of_the_schemas_are_the_verdicts():
    row = schemas.schema("result-row")["properties"]["verdict"]["properties"]["outcome"]["enum"]
    summary = schemas.schema("summary")["properties"]["solvers"]["additionalProperties"][
        "properties"]["verdicts"]["propertyNames"]["enum"]
    assert tuple(row) == tuple(summary) == verdict.OUTCOMES


def raw_scenario_files() -> list[Path]:
    """Every scenario file shipped (scenarios/campaigns/ holds campaign spec files)."""
    return sorted([*(p for p in ROOT.glob("scenarios/**/*.toml")
                     if "campaigns" not in p.relative_to(ROOT).parts),
                   *ROOT.glob("comparisons/data/examples/*.toml")])


@pytest.mark.parametrize("path", raw_scenario_files(), ids=lambda p: p.name)
def test_every_shipped_scenario_file_fits_the_schema(path):
    assert schemas.errors("scenario", tomllib.loads(path.read_text())) == []


def test_every_canonical_scenario_fits_the_schema():
    cases = [*edge_cases.library(), *generators.random_scenarios(200, seed=3),
             *generators.random_scenarios(50, seed=4, family="section3")]
    for sc in cases:
        assert schemas.errors("scenario", json.loads(scenario.dumps_json(sc))) == [], sc.name


def corpus_files() -> list[Path]:
    return sorted(CORPUS.glob("*.toml"))


@pytest.mark.parametrize("path", corpus_files(), ids=lambda p: p.name)
def test_a_file_the_schema_rejects_is_rejected_by_the_loader(path):
    """The schema is never stricter than the loader: every rejection is one the loader makes
    too (the loader checks more: norms, orthonormality, perpendicular arrays)."""
    try:
        data = tomllib.loads(path.read_text(errors="replace"))
    except (tomllib.TOMLDecodeError, RecursionError):
        pytest.skip("not TOML")
    if schemas.errors("scenario", data):
        with pytest.raises(InputError):
            scenario.from_dict(data)


@pytest.mark.parametrize(("edit", "field"), [
    (lambda d: d["requirements"][1].update(K=1.5), "requirements[1].K"),
    (lambda d: d["requirements"][1].update(theta=0.3), "requirements[1]"),
    (lambda d: d["requirements"][0].update(kind="point"), "requirements[0].kind"),
    (lambda d: d["attitude"].update(BN=[[1, 0, 0]] * 3), "attitude"),
    (lambda d: d.update(colour="red"), "file"),
    (lambda d: d["tolerances"].update(violation=0), "tolerances.violation"),
    (lambda d: d["array"].pop("zero_B"), "array"),
])
def test_the_scenario_schema_names_the_bad_field(edit, field):
    data = scenario.to_dict(scenario.builtin("psyche-cruise"))
    edit(data)
    with pytest.raises(InputError) as err:
        schemas.validate("scenario", data)
    assert err.value.field == field
    with pytest.raises(InputError):
        scenario.from_dict(data)


def test_the_manifest_schema_knows_every_source_kind_and_tolerance():
    spec = schemas.schema("manifest")["properties"]["spec"]["properties"]
    kinds = spec["sources"]["items"]["properties"]["kind"]["enum"]
    assert sorted(kinds) == sorted(campaign.SOURCE_OPTIONS)
    assert tuple(spec["tolerances"]["propertyNames"]["enum"]) == campaign.tolerance_names()


def test_a_schema_refers_to_another_by_its_id():
    line = {"schema_version": 1, "scenario": "00000-x", "variant_of": None,
            "inputs": {"attitude": {"sigma_BN": [0, 0, 0]}, "requirements": []},
            "checksum": "sha256:0123456789abcdef"}
    assert schemas.errors("scenario-line", line) == ["inputs.requirements: [] should be "
                                                     "non-empty"]


def test_the_shipped_spec_and_dispersion_files_load():
    spec, out = campaign.load_spec(ROOT / "scenarios" / "campaigns" / "psyche-dispersed.toml")
    assert out == ROOT / "runs" / "psyche-dispersed"  # normalised, no ".."
    assert len(campaign.build_scenarios(spec)) == 202
    for name in dispersions.builtin_names():
        assert dispersions.plan(dispersions.options_from_file(name)).count > 0


@pytest.mark.parametrize(("argv", "kind", "lines"), [
    (["--scenario", "psyche-cruise"], "orders", 6),  # 3! orders
    (["--wahba", "--random", "2"], "weights", None),
])
def test_experiment_json_fits_its_schema(tmp_path, capsys, argv, kind, lines):
    from comparisons import cli
    from comparisons.solvers import wahba

    capsys.readouterr()
    code = cli.main(["experiment", *argv, "--solver", "analytic", "--json", "--workers", "0",
                     "--out", str(tmp_path)])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    schemas.validate("experiment-output", data)
    assert data["experiment"] == kind and "written:" in err
    assert len(data["table"]) == (lines or len(wahba.STUDY_RATIOS))
    bad = {**data, "table": [{k: v for k, v in data["table"][0].items() if k != "solved"
                              and k != "counts"}]}
    assert schemas.errors("experiment-output", bad)  # a line without its required key
