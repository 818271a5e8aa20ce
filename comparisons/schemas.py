"""The JSON Schema files of every JSON the toolkit reads or writes (comparisons/schemas/), and
validation against them with `jsonschema`.

`SCHEMA_VERSION` is the `schema_version` field of every JSON output (`xcheck solve --json`,
`xcheck campaign --json`, `xcheck experiment --json`, `xcheck regress --json`, a campaign's
`manifest.json`, `summary.json`, each `results.jsonl` row and `scenarios.jsonl` line); it
changes when a field is removed or changes meaning, not when one is added. docs/outputs.md
documents each schema.

Examples
--------
>>> from comparisons import scenario
>>> validate("scenario", scenario.to_dict(scenario.builtin("psyche-cruise")))
>>> validate("scenario", {"attitude": {"sigma_BN": [0, 0, 0]}, "requirements": []})
Traceback (most recent call last):
...
comparisons.errors.InputError: requirements: [] should be non-empty
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any

from comparisons.errors import InputError

SCHEMA_VERSION = 1
"""The version of the output formats described by the schemas of this package."""

NAMES = ("scenario", "solve", "result-row", "scenario-line", "summary", "manifest",
         "campaign-output", "experiment-output", "regress-output")
"""The schemas: a scenario file, `xcheck solve --json`, one `results.jsonl` row, one
`scenarios.jsonl` line, a campaign's `summary.json` and its `manifest.json`, `xcheck campaign
--json`, `xcheck experiment --json` and `xcheck regress --json`."""


@cache
def schema(name: str) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) called name (one of NAMES)."""
    if name not in NAMES:
        raise InputError("schema", f"no schema {name!r}; have {', '.join(NAMES)}")
    text = resources.files("comparisons").joinpath(f"schemas/{name}.schema.json").read_text()
    return json.loads(text)


@cache
def _validator(name: str) -> Any:
    """The validator of a schema, its `$ref`s to the others resolved by their `$id`."""
    from jsonschema import Draft202012Validator
    from referencing import Registry, Resource

    registry = Registry().with_resources(
        (schema(n)["$id"], Resource.from_contents(schema(n))) for n in NAMES)
    return Draft202012Validator(schema(name), registry=registry)


def _failures(name: str, instance: Any) -> list[Any]:
    return sorted(_validator(name).iter_errors(instance), key=lambda e: list(e.absolute_path))


def errors(name: str, instance: Any) -> list[str]:
    """Every way instance fails the schema, as `field: message` lines (empty: valid)."""
    return [f"{_path(e.absolute_path)}: {e.message}" for e in _failures(name, instance)]


def validate(name: str, instance: Any) -> None:
    """Raise InputError naming the first offending field if instance fails the schema."""
    found = _failures(name, instance)
    if found:
        raise InputError(_path(found[0].absolute_path), found[0].message)


def _path(parts: Any) -> str:
    """A JSON path as the harness names fields: requirements[1].K."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "file"
