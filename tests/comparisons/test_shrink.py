"""The shrinker: a disagreement that needs only part of a scenario is cut down to that part,
the shrunk scenario still disagrees, and shrinking is deterministic and bounded."""

from __future__ import annotations

from pathlib import Path

import pytest

from comparisons import shrink
from comparisons.scenario import ArrayGeometry, Requirement, Scenario, dump, load

HERE = Path(__file__).parent
BROKEN = "broken_eq7:solve"


@pytest.fixture(autouse=True)
def _broken_importable(monkeypatch):
    monkeypatch.syspath_prepend(str(HERE))


def antiparallel_with_extras() -> Scenario:
    """h1 exactly away from hR1 in the current attitude (the printed Eq. 7 is 0/0 there: the
    broken candidate gives no attitude) plus a power requirement, a cone and an array that the
    fault does not need."""
    reqs = (Requirement("align", (0.0, 0.0, 1.0), (0.0, 0.0, -1.0), name="h1"),
            Requirement("power", (0.0, 1.0, 0.0), (0.26726124191242440, 0.5345224838248488,
                                                   0.8017837257372732), K=0.3, name="array"),
            Requirement("keep_out", (1.0, 0.0, 0.0), (0.0, 0.7071067811865476,
                                                      0.7071067811865476), theta=0.6123))
    return Scenario("extras", (0.0, 0.0, 0.0), reqs, array=ArrayGeometry((1.0, 0.0, 0.0)))


def test_shrinking_keeps_the_fault_and_drops_what_it_does_not_need(tmp_path):
    s = antiparallel_with_extras()
    (own,) = shrink.excesses([s], BROKEN, "analytic")
    assert own == pytest.approx(3.141592653589793)
    small, e, evals = shrink.shrink(s, BROKEN, "analytic", threshold=own / 2, max_evals=60)
    assert e >= own / 2 and evals <= 60
    assert [r.kind for r in small.requirements] == ["align"] and small.array is None
    assert small.requirements[0] == s.requirements[0]  # the fault needs h1 exactly on -hR1
    assert shrink.excesses([small], BROKEN, "analytic")[0] >= own / 2
    # the file form: NAME.min.toml beside the original, deterministic
    path = tmp_path / "case.toml"
    dump(s, path)
    out = shrink.shrink_file(path, BROKEN, "analytic", max_evals=60)
    assert out == tmp_path / "case.min.toml"
    first = out.read_text()
    assert load(out).requirements == small.requirements
    shrink.shrink_file(path, BROKEN, "analytic", max_evals=60)
    assert out.read_text() == first


def test_no_disagreement_no_shrunk_file_and_the_budget_holds(tmp_path):
    s = antiparallel_with_extras()
    agreeing = Scenario("fine", (0.1, 0.2, 0.3), s.requirements[1:])
    path = tmp_path / "fine.toml"
    dump(agreeing, path)
    assert shrink.shrink_file(path, BROKEN, "analytic") is None
    _, _, evals = shrink.shrink(s, BROKEN, "analytic", threshold=1.0, max_evals=5)
    assert evals <= 5


def test_edits_are_valid_and_simpler():
    s = antiparallel_with_extras()
    seen = list(shrink.edits(s))
    assert seen and all(t != s for t in seen)
    assert seen[0].requirements == s.requirements[:2]  # the last requirement goes first
    assert any(t.array is None for t in seen)
