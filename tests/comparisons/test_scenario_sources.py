"""Scenario.load's sources (a path, a built-in name, standard input) and `xcheck scenarios`."""

from __future__ import annotations

import io

import pytest

from comparisons import cli, scenario
from comparisons.errors import InputError
from comparisons.scenario import Scenario


@pytest.mark.parametrize("name", scenario.builtin_names())
def test_a_built_in_name_a_path_and_stdin_give_the_same_scenario(name, tmp_path, capsys):
    assert cli.main(["scenarios", name]) == 0
    text = capsys.readouterr().out
    path = tmp_path / "start.toml"
    path.write_text(text)
    by_name = Scenario.load(name)
    assert Scenario.load(path) == by_name
    assert scenario.load_source("-", stdin=io.StringIO(text)) == by_name
    as_json = scenario.dumps_json(by_name)
    assert scenario.load_source("-", stdin=io.StringIO(as_json)) == by_name


def test_a_file_wins_over_a_built_in_of_the_same_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    other = scenario.dumps_json(scenario.builtin("earth-antenna"))
    (tmp_path / "psyche-cruise").write_text(other)
    with pytest.raises(InputError) as err:  # an existing file is read as a file
        Scenario.load("psyche-cruise")
    assert err.value.field == "path"


def test_an_unknown_name_lists_the_built_ins():
    with pytest.raises(InputError) as err:
        Scenario.load("psyche")
    assert err.value.field == "path"
    assert all(name in err.value.problem for name in scenario.builtin_names())


def test_stdin_is_limited_and_its_errors_name_the_field():
    big = io.StringIO("#" * (scenario.MAX_FILE_BYTES + 1))
    with pytest.raises(InputError) as err:
        scenario.load_source("-", stdin=big)
    assert err.value.field == "stdin"
    with pytest.raises(InputError) as err:
        scenario.load_source("-", stdin=io.StringIO("{not json"))
    assert err.value.field == "file"


def test_xcheck_scenarios_lists_every_built_in_with_its_order(capsys):
    assert cli.main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == scenario.builtin_names()
    for line, name in zip(lines, scenario.builtin_names(), strict=True):
        assert " > ".join(scenario.builtin(name).order) in line


def test_xcheck_scenarios_of_an_unknown_name_exits_2(capsys):
    assert cli.main(["scenarios", "nope"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "psyche-cruise" in err
