"""The JSON Schema files: they load, ship in the package, accept every scenario the loader
accepts and real outputs, and reject what the loader or the writers never produce."""

from __future__ import annotations

import fnmatch
import json
import tomllib
from pathlib import Path

import pytest

from comparisons import edge_cases, generators, scenario, schemas, verdict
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
    return sorted([*ROOT.glob("scenarios/**/*.toml"),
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
