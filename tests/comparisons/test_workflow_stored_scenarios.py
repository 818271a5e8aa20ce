"""What a campaign judged is what it stored: reproducers are written from scenarios.jsonl (read
back with campaign.read_scenarios), in the original and in a replay, and a resume whose
scenarios would regenerate otherwise than stored is refused (exit 2) instead of judging the
remaining chunks, and writing reproducers, on other scenarios than the stored rows were.

A generator edited between two runs stands for what the manifest cannot see: an uncommitted
edit reads as the same `<commit>+dirty` (comparisons.versions.git_commit)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from comparisons import campaign, cli, generators, scenario
from comparisons.errors import InputError

FAILING = '''
from comparisons.solvers import Solution


def solve(scenarios):
    return [Solution("failed", message="refuses every scenario") for _ in scenarios]
'''
SPEC = campaign.CampaignSpec("stored", (campaign.Source("random", {"n": 4, "seed": 3}),),
                             ("refusing:solve",), truth="analytic", chunk_size=2)
"""Two chunks of two random scenarios; every row a `solver_error`, so every scenario has a
reproducer."""


@pytest.fixture
def refusing(tmp_path, monkeypatch):
    (tmp_path / "refusing.py").write_text(FAILING)
    monkeypatch.syspath_prepend(str(tmp_path))


def reproduced(folder) -> dict[str, scenario.Scenario]:
    """The scenario of each reproducer file of a campaign folder by scenario id, its notes
    (the verdict) left out."""
    out = {}
    for path in sorted((folder / "reproducers").rglob("*.toml")):
        loaded = scenario.Scenario.load(path)
        out[loaded.name] = replace(loaded, notes="")
    return out


def as_stored(folder) -> dict[str, scenario.Scenario]:
    return {sid: replace(sc, name=sid, notes="")
            for sid, sc in campaign.read_scenarios(folder).items()}


def test_a_resume_whose_scenarios_regenerate_otherwise_is_refused(tmp_path, refusing,
                                                                  monkeypatch, capsys):
    out = tmp_path / "c"
    assert not campaign.run_campaign(SPEC, out, workers=0, max_chunks=1).complete
    stored = (out / campaign.SCENARIOS).read_bytes()
    results = (out / campaign.RESULTS).read_bytes()
    real = generators.random_scenarios

    def edited(*args, **kwargs):
        first, *rest = real(*args, **kwargs)
        return [replace(first, sigma_BN=tuple(x + 1e-3 for x in first.sigma_BN)), *rest]

    monkeypatch.setattr(generators, "random_scenarios", edited)
    with pytest.raises(InputError) as err:
        campaign.run_campaign(SPEC, out, workers=0)
    assert err.value.field == f"{campaign.SCENARIOS}:1"
    assert "00000-" in err.value.problem and "--fresh" in err.value.problem
    assert (out / campaign.SCENARIOS).read_bytes() == stored  # what the rows were judged on
    assert (out / campaign.RESULTS).read_bytes() == results
    assert cli.main(["campaign", "--random", "4", "--seed", "3", "--solver", "refusing:solve",
                     "--truth", "analytic", "--chunk-size", "2", "--name", "stored", "--quiet",
                     "--workers", "0", "--out", str(out)]) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{campaign.SCENARIOS}:1: " in err, err
    # starting over judges, stores and reproduces the new scenarios
    fresh = campaign.run_campaign(SPEC, out, workers=0, fresh=True)
    assert fresh.complete and reproduced(out) == as_stored(out)
    (now,) = [sc for sid, sc in as_stored(out).items() if sid.startswith("00000-")]
    assert now.sigma_BN == edited(4, seed=3)[0].sigma_BN


def test_reproducers_are_the_stored_scenarios_in_a_campaign_and_its_replay(tmp_path,
                                                                           refusing):
    out = tmp_path / "c"
    result = campaign.run_campaign(SPEC, out, workers=0)
    assert len(result.summary["reproducers"]) == 4
    assert reproduced(out) == as_stored(out)
    again = tmp_path / "c-again"
    assert cli.main(["campaign", "--replay", str(out), "--out", str(again), "--workers", "0",
                     "--quiet"]) == cli.EXIT_DISAGREE  # equal rows; every row a solver_error
    assert reproduced(again) == as_stored(again) == as_stored(out)
