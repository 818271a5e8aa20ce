"""The committed corpus of malformed scenario files: each is refused with its own message.

`malformed/expected.json` maps every file to the field its InputError must name and a
fragment its message must contain (what is wrong). Each file is loaded with
`comparisons.scenario.load` and given to the CLI (`xcheck solve FILE`): exit code 2, one line
on stderr naming the field, no traceback.
"""

from __future__ import annotations

import json

import pytest
from reliability_helpers import CORPUS, run_cli

from comparisons import cli, scenario
from comparisons.errors import InputError

EXPECTED: dict[str, dict[str, str]] = json.loads((CORPUS / "expected.json").read_text())


def test_the_corpus_is_large_and_indexed():
    files = {p.name for p in CORPUS.iterdir() if p.name != "expected.json"}
    assert len(files) >= 60
    assert files == set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_malformed_file_is_refused_naming_the_field(name):
    want = EXPECTED[name]
    with pytest.raises(InputError) as info:
        scenario.load(CORPUS / name)
    assert info.value.field == want["field"]
    assert want["message"].lower() in str(info.value).lower()
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_cli_refuses_malformed_file_in_one_line(name, capsys):
    code = cli.main(["solve", str(CORPUS / name)])
    out, err = capsys.readouterr()
    assert code == cli.EXIT_INPUT
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert EXPECTED[name]["field"] in lines[0]


@pytest.mark.parametrize("name", ["K-above-one.toml", "json-truncated.json", "not-utf8.toml",
                                  "BN-reflection.toml"])
def test_cli_subprocess_exit_code_two_without_traceback(name):
    proc = run_cli("solve", str(CORPUS / name))
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1
    assert EXPECTED[name]["field"] in proc.stderr


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_campaign_and_experiment_refuse_malformed_file_before_any_work(name, capsys, tmp_path):
    for argv in (["campaign", "--scenario", str(CORPUS / name), "--out", str(tmp_path / "c"),
                  "--workers", "0", "--quiet"],
                 ["experiment", "--scenario", str(CORPUS / name), "--out", str(tmp_path / "e"),
                  "--workers", "0"]):
        assert cli.main(argv) == cli.EXIT_INPUT
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and EXPECTED[name]["field"] in err
    assert not (tmp_path / "c" / "results.jsonl").exists()
