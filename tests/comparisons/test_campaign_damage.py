"""A damaged results line (NUL bytes, another encoding, a renamed key, a value of the wrong
type, a flipped byte) is dropped, its chunk runs again, and the count is reported: the
resumed rows equal an undamaged run's."""

from __future__ import annotations

import json

import pytest

from comparisons import campaign
from tests.comparisons.test_campaign import SPEC, norm_chunk, toy_scenarios


def nul_run(lines: list[bytes]) -> list[bytes]:
    return [lines[0], b"\0" * 4096, *lines[2:]]


def renamed_key(lines: list[bytes]) -> list[bytes]:
    return [lines[0].replace(b'"verdict"', b'"verdicT"'), *lines[1:]]


def chunk_as_text(lines: list[bytes]) -> list[bytes]:
    row = json.loads(lines[3])
    row["chunk"] = str(row["chunk"])
    return [*lines[:3], json.dumps(row).encode(), *lines[4:]]


def scenario_as_number(lines: list[bytes]) -> list[bytes]:
    row = json.loads(lines[5])
    row["scenario"] = 5
    return [*lines[:5], json.dumps(row).encode(), *lines[6:]]


def flipped_outcome(lines: list[bytes]) -> list[bytes]:
    """A byte of a value changed, the line still valid JSON by the schema: the checksum."""
    i = next(k for k, line in enumerate(lines) if b'"agree"' in line)
    flipped = lines[i].replace(b'"agree"', b'"worse"').replace(b'"disagreement": false',
                                                               b'"disagreement": true ')
    return [*lines[:i], flipped, *lines[i + 1:]]


def flipped_digit(lines: list[bytes]) -> list[bytes]:
    i = lines[1].index(b'"size": 0.') + len(b'"size": 0.')
    digit = b"1" if lines[1][i:i + 1] != b"1" else b"2"
    return [lines[0], lines[1][:i] + digit + lines[1][i + 1:], *lines[2:]]


def not_an_object(lines: list[bytes]) -> list[bytes]:
    return [b"[1, 2, 3]", b'"row"', *lines[2:]]


@pytest.mark.parametrize("damage", [nul_run, renamed_key, chunk_as_text, scenario_as_number,
                                    flipped_outcome, flipped_digit, not_an_object])
def test_a_damaged_line_costs_its_chunk_and_is_counted(tmp_path, capsys, damage):
    scenarios = toy_scenarios(9)
    whole, _ = campaign.execute(SPEC, scenarios, tmp_path / "whole", norm_chunk, workers=0)
    path = tmp_path / "whole" / campaign.RESULTS
    lines = path.read_bytes().splitlines()
    broken = damage(lines)
    path.write_bytes(b"\n".join(broken) + b"\n")
    expected_damaged = sum(1 for a in broken if a not in lines)
    capsys.readouterr()
    resumed, complete = campaign.execute(SPEC, scenarios, tmp_path / "whole", norm_chunk,
                                         workers=0)
    assert complete and resumed == whole
    assert f"{expected_damaged} damaged line(s)" in capsys.readouterr().err
    rows, clean = campaign.read_results(path)
    assert clean and campaign.sort_rows(rows) == whole


def test_a_utf16_results_file_is_recomputed_whole(tmp_path, capsys):
    scenarios = toy_scenarios(6)
    whole, _ = campaign.execute(SPEC, scenarios, tmp_path, norm_chunk, workers=0)
    path = tmp_path / campaign.RESULTS
    path.write_bytes(path.read_text().encode("utf-16"))
    resumed, complete = campaign.execute(SPEC, scenarios, tmp_path, norm_chunk, workers=0)
    assert complete and resumed == whole and "damaged line(s)" in capsys.readouterr().err


def test_every_stored_row_is_valid_by_the_shipped_schema(tmp_path):
    from importlib.resources import files

    from jsonschema import Draft202012Validator

    schema = json.loads(files("comparisons").joinpath("data", campaign.ROW_SCHEMA).read_text())
    Draft202012Validator.check_schema(schema)
    campaign.execute(SPEC, toy_scenarios(4), tmp_path, norm_chunk, workers=0)
    stored = [json.loads(x) for x in (tmp_path / campaign.RESULTS).read_text().splitlines()]
    assert stored and all(Draft202012Validator(schema).is_valid(r) for r in stored)
