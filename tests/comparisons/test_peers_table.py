"""The two-vector mapping, the peers' scenario library, the side-by-side table of a real
campaign and the Wahba weight-ratio study."""

from __future__ import annotations

import importlib.util
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from comparisons import campaign, frames, peers
from comparisons.errors import InputError
from comparisons.scenario import Requirement, Scenario
from comparisons.solvers import registry
from comparisons.solvers.wahba import primary_error, weight_ratio_study

HAVE_OREKIT = importlib.util.find_spec("orekit_jpype") is not None
HAVE_BASILISK = importlib.util.find_spec("Basilisk") is not None


def two(kind: str = "keep_in", theta: float = 0.0) -> Scenario:
    return Scenario("s", (0.1, 0.2, -0.3), (
        Requirement("align", (1, 0, 0), (0, 1, 0)),
        Requirement(kind, (0, 1, 0), (0.6, 0.0, 0.8), theta=theta)))  # type: ignore[arg-type]


def test_keep_in_zero_and_keep_out_pi_are_the_two_vector_problem():
    assert peers.two_vector_reason(two()) == ""
    assert peers.two_vector_reason(two("keep_out", math.pi)) == ""
    flipped = peers.two_vector(two("keep_out", math.pi))
    np.testing.assert_array_equal(flipped.S_N, -np.array([0.6, 0.0, 0.8]))
    np.testing.assert_array_equal(peers.two_vector(two()).S_N, [0.6, 0.0, 0.8])


@pytest.mark.parametrize("kind,theta", [("keep_in", 1e-300), ("keep_in", 0.5),
                                        ("keep_out", math.pi - 1e-15), ("keep_out", 0.0)])
def test_any_other_half_angle_is_refused_naming_it(kind, theta):
    assert "half-angle" in peers.two_vector_reason(two(kind, theta))


def test_the_library_is_deterministic_and_extends():
    short, long = peers.random_two_vector(3, seed=2), peers.random_two_vector(5, seed=2)
    assert short == long[:3]
    assert peers.library(4) == peers.library(4)
    names = [s.name for s in peers.library(10)]
    assert len(set(names)) == len(names)


def test_degenerate_cases_have_the_angle_their_name_says():
    for sc in peers.degenerate_two_vector():
        if sc.name.endswith("reachable"):
            t = peers.two_vector(sc)
            assert frames.vector_angle(t.p_B, t.s_B) == pytest.approx(
                frames.vector_angle(t.P_N, t.S_N), abs=1e-15)
            continue
        _, _, pair, tag, label = sc.name.split("-", 4)
        t = peers.two_vector(sc)
        a, b = (t.p_B, t.s_B) if pair == "body" else (t.P_N, t.S_N)
        if tag == "antiparallel":
            b = -b
        off = 0.0 if label == "exact" else float(label)
        assert frames.vector_angle(a, b) == pytest.approx(off, rel=0.01, abs=3e-16)


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    if not (HAVE_OREKIT and HAVE_BASILISK):
        pytest.skip("needs orekit_jpype and Basilisk")
    folder = tmp_path_factory.mktemp("cases")
    from comparisons import scenario

    chosen = peers.random_two_vector(4) + [s for s in peers.degenerate_two_vector()
                                          if s.name.endswith("exact")]
    paths = []
    for sc in chosen:
        paths.append(str(folder / f"{sc.name}.toml"))
        scenario.dump(sc, paths[-1])
    spec = campaign.CampaignSpec("peers", (campaign.Source("files", {"paths": paths}),
                                           campaign.Source("random", {"n": 2})),
                                 ("orekit", "basilisk-twobody", "wahba-baseline"))
    return campaign.run_campaign(spec, tmp_path_factory.mktemp("run"), workers=0).records


def test_peer_table_counts_only_scenarios_every_peer_expresses(rows):
    table = peers.peer_table(rows)
    # 4 random + inertial exact (2): the body-exact pair is unsupported by basilisk-twobody,
    # the 2 general random scenarios by all three
    assert table["scenarios"] == 6
    by_name = {r["solver"]: r for r in table["rows"]}
    assert all(sum(r["counts"].values()) == 6 for r in table["rows"])
    assert by_name["orekit"]["counts"]["solver_error"] == 2  # Hipparchus raises
    assert by_name["orekit"]["counts"]["agree"] == 4
    assert by_name["basilisk-twobody"]["counts"]["solver_error"] == 2  # NaN rates
    wahba = by_name["wahba-baseline"]
    assert wahba["counts"]["worse"] == 6 and set(wahba["worst_by_level"]) == {"0:align primary"}
    assert wahba["worst_by_level"]["0:align primary"] < math.atan(1 / 1000)
    assert all(r["median_seconds"] > 0 for r in table["rows"])


def test_peer_table_of_named_solvers_narrows_the_common_set(rows):
    assert peers.peer_table(rows, ["orekit", "wahba-baseline"])["scenarios"] == 8


def test_weight_ratio_study_against_the_oracle():
    scenarios = peers.random_two_vector(5, seed=3)
    truths = registry.get("oracle").solve(scenarios)
    small, large, exact = weight_ratio_study(scenarios, truths, [1e2, 1e4, math.inf])
    assert small["counts"] == {"worse:0:align primary": 5} == large["counts"]
    assert exact["counts"] == {"agree": 5}
    worst = max(scenarios, key=lambda s: primary_error(s, 1e2))
    assert small["primary_error_max_rad"] == pytest.approx(primary_error(worst, 1e2), abs=1e-12)
    assert small["primary_error_max_rad"] / large["primary_error_max_rad"] == pytest.approx(
        100.0, rel=0.01)
    # what the broken primary buys: the secondary better by nearly the same angle
    assert 0 < large["secondary_gain_max"] <= large["primary_error_max_rad"]
    with pytest.raises(InputError, match="truths"):
        weight_ratio_study(scenarios, truths[:2], [1.0])


def test_more_weight_past_round_off_breaks_the_secondary_instead():
    """docs/wahba.md: at a ratio of 1e16 the secondary's share is below round-off."""
    scenarios = peers.random_two_vector(5, seed=3)
    truths = registry.get("oracle").solve(scenarios)
    (huge,) = weight_ratio_study(scenarios, truths, [1e16])
    assert set(huge["counts"]) == {"worse:1:keep_in secondary"}
    assert huge["primary_error_max_rad"] < 1e-14 and huge["distance_max_rad"] > 1e-3


def test_a_pool_of_spawned_workers_starts_its_own_jvms():
    if not HAVE_OREKIT:
        pytest.skip("needs orekit_jpype")
    scenarios = peers.random_two_vector(8, seed=4)
    here = registry.get("orekit").solve(scenarios)
    pooled = campaign.solve_parallel("orekit", scenarios, workers=2, chunk_size=4)
    for a, b in zip(here, pooled, strict=True):
        assert b.status == "ok"
        np.testing.assert_array_equal(a.RN, b.RN)


def test_the_weight_option_reaches_the_solver_from_its_name():
    assert registry.get("wahba-baseline:weight=inf").weight == math.inf
    sc = replace(peers.random_two_vector(1)[0])
    assert registry.get("wahba-baseline:weight=10").solve([sc])[0].extra["weight"] == 10.0


def test_xcheck_run_puts_the_installed_peers_side_by_side(tmp_path, monkeypatch, capsys):
    from comparisons import cli
    from comparisons.commands import run as run_command

    small = campaign.CampaignSpec("default", (campaign.Source("random", {"n": 2, "seed": 9}),),
                                  ("analytic",), "sampling", 2)
    monkeypatch.setattr(campaign, "default_spec", lambda *args, **kwargs: small)
    code = cli.main(["run", "--out", str(tmp_path), "--workers", "0", "--quiet", "--no-figures",
                     "--two-vector", "1"])
    installed = ["orekit"] * HAVE_OREKIT + ["basilisk-twobody"] * HAVE_BASILISK
    assert run_command.installed_peers() == [*installed, "wahba-baseline"]
    summary = json.loads((tmp_path / "peers" / "summary.json").read_text())
    assert sorted(summary["solvers"]) == sorted(["analytic", *installed, "wahba-baseline"])
    assert summary["scenarios"] == 1  # random only: the degenerate cases are the campaign's
    bad = sum(s["disagreements"] for s in summary["solvers"].values())
    main = json.loads((tmp_path / "summary.json").read_text())
    assert code == (1 if bad + sum(s["disagreements"] for s in main["solvers"].values()) else 0)
    text = (tmp_path / "report.md").read_text()
    section = text[text.index("## Peers on two-vector problems"):]
    table = section[section.index("### Side by side"):]
    expressed = peers.peer_table(
        [json.loads(x) for x in (tmp_path / "peers" / "results.jsonl").read_text().splitlines()],
        summary["solvers"])["scenarios"]
    assert f"The {expressed} scenarios every candidate expresses" in table
    for name in summary["solvers"]:
        assert f"\n| {name} | " in table
    assert "peers: " in capsys.readouterr().out
