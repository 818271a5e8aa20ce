"""A verdict's JSON form (`Verdict.to_dict`, written into every results row) against the
result-row schema the package ships and the strict JSON grammar, and its one-line text form."""

from __future__ import annotations

import dataclasses
import json
import math

import jsonschema
import numpy as np
import pytest

from comparisons import schemas
from comparisons.verdict import OUTCOMES, Verdict

VERDICT_SCHEMA = schemas.schema("result-row")["properties"]["verdict"]


@pytest.mark.parametrize("outcome", OUTCOMES)
def test_to_dict_is_every_field_by_name_and_meets_the_row_schema(outcome: str) -> None:
    plain = Verdict(outcome, "a scenario")
    full = Verdict(outcome, "a scenario", "a reason", 2, "2:keep_out sun", 0.25, {"k": 1.5})
    for v in (plain, full):
        d = v.to_dict()
        assert d == {f.name: getattr(v, f.name) for f in dataclasses.fields(Verdict)}
        jsonschema.validate(d, VERDICT_SCHEMA)


def test_details_become_strict_json_that_reads_back_to_the_same_values() -> None:
    details = {3: np.float64(0.25), "matrix": np.array([[1.0, np.nan], [np.inf, -2.0]]),
               "pair": (np.int64(7), -math.inf), "nested": {"flag": np.bool_(True),
                                                            "list": [np.float32(0.5)]}}
    text = json.dumps(Verdict("tie", "s", details=details).to_dict(), allow_nan=False)
    back = json.loads(text)["details"]
    assert set(back) == {"3", "matrix", "pair", "nested"}  # keys as text, none lost
    assert back["3"] == 0.25 and back["pair"][0] == 7 and back["nested"] == {
        "flag": True, "list": [0.5]}
    # non-finite numbers, which strict JSON has no form for, come back as text float() reads
    matrix = np.array([[float(x) for x in row] for row in back["matrix"]])
    np.testing.assert_array_equal(matrix, details["matrix"])
    assert float(back["pair"][1]) == -math.inf
    assert isinstance(back["matrix"][0][0], float) and isinstance(back["pair"], list)


def test_text_form_names_scenario_outcome_level_amount_and_the_reason_on_one_line() -> None:
    v = Verdict("worse", "cruise", "violation  larger\n   than the truth's", 1, "1:power",
                0.000123456)
    assert str(v) == "cruise: worse at 1:power by 0.000123: violation larger than the truth's"
    assert str(Verdict("agree", "cruise")) == "cruise: agree"
    assert str(Verdict("tie", "c", amount=0.0)) == "c: tie by 0"
