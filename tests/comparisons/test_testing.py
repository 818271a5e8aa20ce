"""comparisons.testing: the example of docs/testing-in-your-ci.md runs as written through the
installed pytest plugin; a wrong solver fails with its worst disagreements and reproducers;
a solver that supports nothing fails."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from comparisons import testing
from comparisons.scenario import Scenario
from comparisons.solvers import Solution

pytest_plugins = ["pytester"]

DOC = Path(__file__).resolve().parents[2] / "docs" / "testing-in-your-ci.md"


def doc_files() -> dict[str, str]:
    """The files of the document's example: a line "`NAME.py`:", then its python block."""
    blocks = re.findall(r"^`([\w.]+\.py)`:\n\n```python\n(.*?)^```", DOC.read_text(),
                        flags=re.M | re.S)
    return dict(blocks)


def test_the_documented_example_passes(pytester):
    files = doc_files()
    assert set(files) == {"guidance.py", "test_guidance.py"}
    pytester.makepyfile(**{name[:-3]: text for name, text in files.items()})
    pytester.syspathinsert()
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "test_guidance.py")
    result.assert_outcomes(passed=1)


def standing_still(scenarios: list[Scenario]) -> list[Solution]:
    """A wrong guidance: the reference is the current attitude."""
    return [Solution("ok", RN=np.array(sc.BN)) for sc in scenarios]


def nothing(scenarios: list[Scenario]) -> list[Solution]:
    """A guidance that supports no scenario."""
    return [Solution("unsupported", message="not my order") for _ in scenarios]


@pytest.fixture
def user_module(tmp_path, monkeypatch):
    """This file's solvers importable as user_guidance:NAME."""
    source = Path(__file__).read_text()
    (tmp_path / "user_guidance.py").write_text(source)
    monkeypatch.syspath_prepend(str(tmp_path))
    return "user_guidance"


def test_a_wrong_solver_fails_with_its_worst_disagreements(user_module, tmp_path):
    solver = f"{user_module}:standing_still"
    with pytest.raises(AssertionError) as err:
        testing.check_against_truth(["psyche-cruise", "earth-antenna"], solver,
                                    tmp_path / "run", truth="sampling")
    text = str(err.value)
    first, *rest = text.splitlines()
    assert first.startswith(f"{solver} disagrees with sampling on 2 of 2 scenarios")
    verdicts = [line for line in rest if not line.strip().startswith("reproducer:")]
    # the current attitude misses each scenario's alignment, the first requirement
    assert all(" worse at " in line for line in verdicts), text
    reproducers = [Path(line.split("reproducer:")[1].strip()) for line in rest
                   if "reproducer:" in line]
    assert len(reproducers) == 2
    originals = {Scenario.load(n).requirements for n in ("psyche-cruise", "earth-antenna")}
    assert {Scenario.load(path).requirements for path in reproducers} == originals


def test_a_solver_that_supports_nothing_fails(user_module, tmp_path):
    with pytest.raises(AssertionError, match=r"supports none of the 1 scenarios.*not my order"):
        testing.check_against_truth(["psyche-cruise"], f"{user_module}:nothing",
                                    tmp_path / "run", truth="sampling")


def test_the_fixture_fails_the_test_with_the_same_text(pytester):
    pytester.makepyfile(user_guidance=Path(__file__).read_text(), test_wrong="""
        def test_wrong(xcheck_campaign):
            xcheck_campaign(["psyche-cruise"], "user_guidance:standing_still",
                            truth="sampling")
    """)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*user_guidance:standing_still disagrees with sampling on 1 "
                                 "of 1 scenarios*", "*reproducer: *psyche-cruise.toml"])
