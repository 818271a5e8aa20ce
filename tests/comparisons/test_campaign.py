"""The campaign runner: executors, JSON Lines store, resume without duplicates, summaries."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from comparisons import campaign, generators
from comparisons.campaign import CampaignSpec, Source, worker
from comparisons.errors import InputError
from comparisons.scenario import Requirement, Scenario


def toy_scenarios(n: int) -> list[Scenario]:
    rng = np.random.default_rng(7)
    align = Requirement("align", (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    return [
        Scenario(f"toy{i}", tuple(float(x) for x in rng.uniform(-0.5, 0.5, 3)), (align,))
        for i in range(n)
    ]


def norm_chunk(task: campaign.ChunkTask) -> list[dict]:
    """A real per-chunk function: |sigma| per scenario, 'worse' when it exceeds 0.5."""
    rows = []
    for sid, scenario in zip(task.scenario_ids, task.scenarios, strict=True):
        size = math.sqrt(sum(x * x for x in scenario.sigma_BN))
        for solver in task.solvers:
            bad = size > 0.5
            rows.append(
                {
                    "scenario": sid,
                    "solver": solver,
                    "verdict": {"outcome": "worse" if bad else "agree"},
                    "disagreement": bad,
                    "severity": size,
                    "metrics": {"size": size, "nested": {"double": 2 * size}},
                    "seconds": 0.0,
                }
            )
    return rows


def cube(x: int) -> int:
    return x**3


SPEC = CampaignSpec("toy", (Source("random", {"n": 11, "seed": 1}),), ("a", "b"), "truth", 3)


@pytest.mark.parametrize("workers", [0, 2])
def test_map_chunks_returns_every_result_once(workers):
    got = dict(campaign.map_chunks(cube, list(range(9)), workers=workers))
    assert got == {x: x**3 for x in range(9)}


@pytest.mark.dask
def test_map_chunks_on_a_local_dask_cluster():
    pytest.importorskip("distributed")
    got = dict(campaign.map_chunks(cube, list(range(6)), dask="local:2"))
    assert got == {x: x**3 for x in range(6)}


QUIET_KEYS = ("distributed.admin.tick.interval", "distributed.admin.system-monitor.interval",
              "distributed.worker.memory.monitor-interval", "distributed.scheduler.work-stealing")


def worker_threads(_: int) -> dict:
    """What a worker runs with: numba's threads, the thread variables, Dask's profiler and
    monitor intervals, the GIL switch interval."""
    import numba

    profile, quiet = None, None
    if "distributed" in sys.modules:
        import dask

        profile = dask.config.get("distributed.worker.profile.enabled")
        quiet = {k: dask.config.get(k) for k in QUIET_KEYS}
    return {"numba": numba.get_num_threads(), "profile": profile, "quiet": quiet,
            "switch": sys.getswitchinterval(), "sigint": signal.getsignal(signal.SIGINT),
            "env": {k: os.environ.get(k) for k in (*campaign.WORKER_ENV, "MALLOC_TRIM_THRESHOLD_")}}


ONE_THREAD_ENV = {**campaign.WORKER_ENV, "MALLOC_TRIM_THRESHOLD_": None}


def test_pool_workers_run_one_numerical_thread(monkeypatch):
    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "65536")  # left by an earlier Dask nanny
    before = dict(os.environ)
    got = [r for _, r in campaign.map_chunks(worker_threads, [0, 1, 2, 3], workers=2)]
    assert all(r["numba"] == 1 and r["env"] == ONE_THREAD_ENV for r in got)
    assert all(r["switch"] == pytest.approx(0.005) for r in got)  # default: one thread
    assert dict(os.environ) == before  # the runner's own process is left as it was


@pytest.mark.dask
def test_dask_workers_run_one_numerical_thread_without_profiler():
    pytest.importorskip("distributed")
    saved = {k: os.environ.get(k) for k in campaign.WORKER_ENV}
    got = [r for _, r in campaign.map_chunks(worker_threads, [0, 1, 2, 3], dask="local:2")]
    assert all(r["numba"] == 1 and r["env"] == ONE_THREAD_ENV for r in got)
    assert all(r["profile"] is False for r in got)
    assert all(r["quiet"] == {k: campaign.DASK_CONFIG[k] for k in QUIET_KEYS} for r in got)
    assert all(r["switch"] == pytest.approx(worker.SWITCH_INTERVAL) for r in got)
    assert all(r["sigint"] == signal.SIG_IGN for r in got)  # the runner closes the cluster
    assert {k: os.environ.get(k) for k in campaign.WORKER_ENV} == saved


@pytest.mark.dask
def test_dask_batches_of_chunks_return_every_result_once():
    pytest.importorskip("distributed")
    n = 8 * 2 * campaign.DASK_BATCH + 3  # batches of DASK_BATCH chunks, a shorter last one
    got = list(campaign.map_chunks(cube, list(range(n)), dask="local:2"))
    assert sorted(got) == [(x, x**3) for x in range(n)]


@given(st.integers(0, 400), st.integers(1, 8))
def test_dask_batches_keep_order_and_end_in_single_chunks(n, slots):
    tasks = list(range(n))
    batches = campaign.dask_batches(tasks, slots)
    assert [t for b in batches for t in b] == tasks
    sizes = [len(b) for b in batches]
    assert all(1 <= k <= campaign.DASK_BATCH for k in sizes)
    assert sizes == sorted(sizes, reverse=True)
    tail = min(n, slots * max(sizes, default=1))  # one whole batch per worker thread
    assert sizes[len(sizes) - tail:] == [1] * tail


def exit_freeze_count(setup: str) -> int:
    """gc.get_freeze_count() as the interpreter exits, after `setup` (Python source) ran: the
    atexit handler registered first runs last."""
    code = ("import atexit, gc\n"
            "atexit.register(lambda: print(gc.get_freeze_count()))\n"
            f"from comparisons.campaign import worker\n{setup}\n"
            "held = [[i] for i in range(1000)]\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return int(out.stdout.split()[-1])


def test_pool_and_dask_workers_exit_with_the_collector_frozen():
    assert exit_freeze_count("pass") == 0
    assert exit_freeze_count("worker.pool_setup()") >= 1000
    assert exit_freeze_count("worker.dask_teardown(None)") >= 1000


def test_rows_hold_every_scenario_and_solver_once(tmp_path):
    scenarios = toy_scenarios(11)
    rows, complete = campaign.execute(SPEC, scenarios, tmp_path, norm_chunk, workers=0)
    assert complete
    keys = [(r["scenario"], r["solver"]) for r in rows]
    assert len(keys) == len(set(keys)) == 22
    assert sorted({r["chunk"] for r in rows}) == [0, 1, 2, 3]  # ceil(11 / 3)
    for r in rows:
        i = int(r["scenario"].split("-")[0])
        assert r["metrics"]["size"] == pytest.approx(np.linalg.norm(scenarios[i].sigma_BN))


def test_partial_run_then_resume_equals_uninterrupted(tmp_path):
    scenarios = toy_scenarios(11)
    whole, _ = campaign.execute(SPEC, scenarios, tmp_path / "whole", norm_chunk, workers=0)
    part, complete = campaign.execute(
        SPEC, scenarios, tmp_path / "part", norm_chunk, workers=0, max_chunks=2
    )
    assert not complete and len(part) == 2 * 3 * 2
    resumed, complete = campaign.execute(SPEC, scenarios, tmp_path / "part", norm_chunk, workers=2)
    assert complete
    assert resumed == whole


def test_torn_line_and_partial_chunk_are_rewritten(tmp_path):
    scenarios = toy_scenarios(11)
    whole, _ = campaign.execute(SPEC, scenarios, tmp_path / "whole", norm_chunk, workers=0)
    path = tmp_path / "whole" / campaign.RESULTS
    lines = path.read_text().splitlines(keepends=True)
    # drop chunk 3 entirely, keep one row of chunk 2 and half of another: a torn write
    chunk_of = [json.loads(x)["chunk"] for x in lines]
    kept = [x for x, c in zip(lines, chunk_of, strict=True) if c < 2]
    two = [x for x, c in zip(lines, chunk_of, strict=True) if c == 2]
    path.write_text("".join(kept) + two[0] + two[1][: len(two[1]) // 2])
    resumed, complete = campaign.execute(SPEC, scenarios, tmp_path / "whole", norm_chunk)
    assert complete and resumed == whole
    rows, clean = campaign.read_results(path)
    assert clean and len(rows) == len(whole)


def test_resume_into_a_different_spec_is_refused(tmp_path):
    scenarios = toy_scenarios(4)
    campaign.execute(SPEC, scenarios, tmp_path, norm_chunk, workers=0)
    other = CampaignSpec("toy", SPEC.sources, ("a",), "truth", 3)
    with pytest.raises(InputError) as err:
        campaign.execute(other, scenarios, tmp_path, norm_chunk, workers=0)
    assert err.value.field == "spec"


@pytest.mark.parametrize(
    ("spec", "field"),
    [
        (CampaignSpec("x", SPEC.sources, ("a",), "a", 3), "solvers"),
        (CampaignSpec("x", SPEC.sources, ("a",), "t", 0), "chunk_size"),
        (CampaignSpec("x", (), ("a",), "t", 3), "sources"),
        (CampaignSpec("", SPEC.sources, ("a",), "t", 3), "name"),
    ],
)
def test_bad_specs_name_the_field(tmp_path, spec, field):
    with pytest.raises(InputError) as err:
        campaign.execute(spec, toy_scenarios(2), tmp_path, norm_chunk, workers=0)
    assert err.value.field == field


def test_spec_round_trips_through_its_dict():
    assert CampaignSpec.from_dict(json.loads(json.dumps(SPEC.to_dict()))) == SPEC
    with pytest.raises(InputError):
        CampaignSpec.from_dict({"name": "x"})


@pytest.mark.parametrize("bad", ["local:x", "local:0", ""])
def test_bad_dask_addresses(bad):
    with pytest.raises(InputError) as err:
        campaign.parse_dask(bad)
    assert err.value.field == "dask"


@pytest.mark.parametrize(
    ("address", "parsed"),
    [
        ("local:3", ("local", 3)),
        ("local", ("local", 2)),
        ("localhost:8786", ("localhost:8786", None)),
        ("tcp://10.0.0.1:8786", ("tcp://10.0.0.1:8786", None)),
    ],
)
def test_dask_addresses(address, parsed):
    assert campaign.parse_dask(address) == parsed


def failing(x: int) -> int:
    if x == 0:
        raise RuntimeError("boom")
    return x


def test_a_failing_chunk_stops_the_pool_and_raises():
    with pytest.raises(RuntimeError, match="boom"):
        list(campaign.map_chunks(failing, [0, 1, 2], workers=1))


def test_percentile_matches_numpy():
    values = list(np.random.default_rng(3).normal(size=37))
    for p in (0, 13, 50, 90, 99, 100):
        assert campaign.percentile(values, p) == pytest.approx(np.percentile(values, p))


def test_summary_counts_and_worst_cases(tmp_path):
    scenarios = toy_scenarios(11)
    rows, complete = campaign.execute(SPEC, scenarios, tmp_path, norm_chunk, workers=0)
    summary = campaign.summarise(rows, SPEC, complete)
    sizes = [float(np.linalg.norm(s.sigma_BN)) for s in scenarios]
    n_bad = sum(x > 0.5 for x in sizes)
    assert 0 < n_bad < 11
    for solver in ("a", "b"):
        s = summary["solvers"][solver]
        assert s["verdicts"] == {"agree": 11 - n_bad, "worse": n_bad}
        assert s["percentiles"]["size"]["p100"] == pytest.approx(max(sizes))
        assert s["percentiles"]["nested.double"]["p50"] == pytest.approx(2 * np.median(sizes))
        assert s["worst"][0]["severity"] == pytest.approx(max(sizes))
    campaign.write_summary(tmp_path, summary)
    lines = (tmp_path / "summary.csv").read_text().splitlines()
    assert lines[0].startswith("solver,rows,disagreements,agree,worse")
    assert lines[1].startswith(f"a,11,{n_bad},{11 - n_bad},{n_bad}")


def test_every_source_kind_builds_its_scenarios(tmp_path):
    from comparisons import edge_cases, scenario

    path = tmp_path / "one.toml"
    scenario.dump(scenario.default_scenario(), path)
    spec = CampaignSpec("all", (
        Source("random", {"n": 3, "seed": 4}),
        Source("edge_cases", {"stride": 10}),
        Source("figure2", {"n_beta": 3, "n_delta": 4}),
        Source("k_sweep", {"A": 0.777, "B": -1.112, "C": -0.826, "n": 5}),
        Source("files", {"paths": [str(path)]}),
        Source("random", {"n": 2, "seed": 4, "family": "section3"}),
    ), ("analytic",))
    built = campaign.build_scenarios(spec)
    n_edge = len(edge_cases.library()[::10])  # no frame variants unless a source asks
    assert len(built) == 3 + n_edge + 12 + 5 + 1 + 2
    assert built[-2:] == generators.random_scenarios(2, 4, family="section3")
    built = built[:-2]
    sweep = built[3 + n_edge + 12 : 3 + n_edge + 12 + 5]
    assert [s.power.K for s in sweep] == pytest.approx([0.0, 0.25, 0.5, 0.75, 1.0])
    assert built[-1] == scenario.default_scenario()
    ids = campaign.scenario_ids(built)
    assert len(set(ids)) == len(ids)


@pytest.mark.parametrize(
    ("source", "field"),
    [(Source("nonsense"), "sources[0].kind"), (Source("random", {"seed": 1}), "sources[0]"),
     (Source("files", {"paths": []}), "sources"),
     (Source("random", {"n": 2, "family": "nonsense"}), "family")],
)
def test_bad_sources_name_the_field(source, field):
    with pytest.raises(InputError) as err:
        campaign.build_scenarios(CampaignSpec("bad", (source,), ("analytic",)))
    assert err.value.field == field


def test_acceptance_and_default_campaigns_check_basilisk_on_random_scenarios():
    from comparisons import degenerate, edge_cases
    from comparisons.solvers.basilisk import unsupported_reason

    n_edge = len(edge_cases.library()) * (1 + campaign.RUN_EDGE_FRAMES)
    n_degenerate = len(degenerate.library(0, None))
    n_adversarial = 400 * len(generators.ADVERSARIAL_FAMILIES)
    for spec, n, n3, n_dg in ((campaign.acceptance_spec(), 2000, 500,
                               n_degenerate + n_adversarial),
                              (campaign.default_spec(), campaign.DEFAULT_RANDOM,
                               campaign.DEFAULT_SECTION3, 0)):
        assert spec.solvers == ("analytic", "basilisk") and spec.spaces == ("analytic",)
        built = campaign.build_scenarios(spec)
        assert len(built) == n + n3 + n_edge + n_dg
        section3 = [s for s in built if s.name.startswith("section3-")]
        assert len(section3) == n3
        assert all(unsupported_reason(s) == "" for s in section3)


def test_row_metrics_match_the_geometry_of_both_attitudes():
    # each row's metrics, recomputed here from the candidate's and the truth's DCMs with
    # scipy and numpy: distances as rotation magnitudes, angles by arccos and arcsin
    from scipy.spatial.transform import Rotation

    def angle(A, B):
        return Rotation.from_matrix(np.asarray(A) @ np.asarray(B).T).magnitude()

    sp = CampaignSpec("m", (Source("random", {"n": 8, "seed": 5}),), ("analytic",))
    task = campaign.make_tasks(sp, campaign.build_scenarios(sp))[0]
    rows = campaign.evaluate_chunk(task)
    cands = campaign.solve_safely("analytic", list(task.scenarios))
    truths = campaign.solve_safely("oracle", list(task.scenarios))
    checked = 0
    for row, s, c, t in zip(rows, task.scenarios, cands, truths, strict=True):
        m = row["metrics"]
        if c.status != "ok":
            assert m == {}
            continue
        assert m["slew_rad"] == pytest.approx(angle(c.RN, s.BN), abs=1e-12)
        u = [np.asarray(r.body_B) for r in s.requirements]
        w = [np.asarray(c.RN) @ np.asarray(r.inertial_N) for r in s.requirements]
        cos = [float(np.clip(a @ b, -1, 1)) for a, b in zip(u, w, strict=True)]
        kinds = s.order
        assert m["alignment_rad"] == pytest.approx(math.acos(cos[kinds.index("align")]),
                                                   abs=1e-7)
        keep = [(r.theta - math.acos(x)) if r.kind == "keep_in" else (math.acos(x) - r.theta)
                for r, x in zip(s.requirements, cos, strict=True)
                if r.kind in ("keep_in", "keep_out")]
        assert ("keep_margin_rad" in m) == bool(keep)
        if keep:
            assert m["keep_margin_rad"] == pytest.approx(min(keep), abs=1e-7)
        if "power" in kinds:
            gamma = math.asin(abs(cos[kinds.index("power")]))
            assert m["incidence_rad"] == pytest.approx(gamma, abs=1e-7)
            if t.status == "ok":
                s_R = np.asarray(t.RN) @ np.asarray(s.power.inertial_N)
                gamma_t = math.asin(min(1.0, abs(float(np.asarray(s.power.body_B) @ s_R))))
                assert m["incidence_excess_rad"] == pytest.approx(gamma - gamma_t, abs=1e-7)
                assert m["distance_to_truth_rad"] == pytest.approx(angle(c.RN, t.RN),
                                                                   abs=1e-12)
                checked += 1
    assert checked >= 4


# ------------------------------------------------------------------ generic-frame variants


def test_edge_cases_come_with_their_frame_variants_which_are_the_same_physics():
    from comparisons import edge_cases, variants

    spec = CampaignSpec("f", (Source("edge_cases", {"stride": 25}),), ("analytic",))
    built, frames = campaign.build_campaign(spec)
    bases = edge_cases.library()[::25]
    assert [s for s, f in zip(built, frames, strict=True) if f is None] == bases
    for s, f in zip(built, frames, strict=True):
        if f is None:
            continue
        base = built[f.base]
        assert s.name.startswith(base.name + "@frames-")
        Q_B, Q_N = np.array(f.Q_B), np.array(f.Q_N)
        assert Q_B @ Q_B.T == pytest.approx(np.eye(3), abs=1e-15)
        assert variants.rotate_scenario(base, Q_B, Q_N, s.name) == s
    # the count follows the option, and any source takes it
    for n in (0, 2):
        for src in (Source("edge_cases", {"stride": 25, "frames": n}),
                    Source("random", {"n": 3, "frames": n})):
            built, frames = campaign.build_campaign(CampaignSpec("f", (src,), ("analytic",)))
            assert sum(f is not None for f in frames) == n * sum(f is None for f in frames)


@given(st.lists(st.integers(0, 3), min_size=1, max_size=12), st.integers(1, 5))
def test_chunks_never_split_a_scenario_from_its_variants(group_sizes, k):
    frames = []
    for n in group_sizes:
        base = len(frames)
        frames += [None] + [campaign.Frame(base, (), ())] * n
    starts = campaign.chunk_starts(len(frames), k, frames)
    assert starts[0] == 0 and starts == sorted(set(starts))
    assert all(frames[i] is None for i in starts)
    ends = [*starts[1:], len(frames)]
    assert all(e - i >= min(k, len(frames) - i) for i, e in zip(starts, ends, strict=True))
    # without variants the cut is every k-th scenario, as before
    assert campaign.chunk_starts(len(frames), k) == list(range(0, len(frames), k))


def tilted(scenarios):
    """A frame-dependent candidate: the analytic answer turned 1e-5 rad about the body x axis
    of whichever frame the scenario is written in."""
    from comparisons import frames as fr

    out = campaign.solve_safely("analytic", scenarios)
    for s in out:
        if s.RN is not None:
            s.RN = fr.prv(np.array([1.0, 0.0, 0.0]), 1e-5) @ s.RN
    return out


def test_covariance_sees_a_frame_dependent_candidate_and_not_the_analytic_solver():
    spec = CampaignSpec("f", (Source("random", {"n": 4, "seed": 3, "frames": 3}),),
                        ("analytic",))
    scenarios, frames = campaign.build_campaign(spec)
    exact = campaign.covariance_metrics(scenarios, campaign.solve_safely("analytic", scenarios),
                                        frames)
    tilt = campaign.covariance_metrics(scenarios, tilted(scenarios), frames)
    assert sorted(exact) == sorted(tilt) == [i for i, f in enumerate(frames) if f is None]
    for base in exact:
        assert exact[base]["covariance_rad"] < 1e-10
        assert exact[base]["covariance_violation"] < 1e-10
        # four frames: four different physical turns of 1e-5 rad, up to 2e-5 apart
        assert 1e-6 < tilt[base]["covariance_rad"] <= 2e-5 + 1e-12


def test_variant_rows_are_judged_against_the_rotated_truth():
    spec = CampaignSpec("f", (Source("random", {"n": 2, "seed": 8, "frames": 2}),),
                        ("analytic",), truth="sampling")
    scenarios, frames = campaign.build_campaign(spec)
    (task,) = campaign.make_tasks(spec, scenarios, frames)
    truths = campaign.solve_truth("sampling", list(task.scenarios), task.frames)
    for s, t, f in zip(task.scenarios, truths, task.frames, strict=True):
        if f is not None:
            from comparisons import metrics

            base = metrics.evaluate(task.scenarios[f.base], truths[f.base].RN)["violations"]
            assert metrics.evaluate(s, t.RN)["violations"] == pytest.approx(base, abs=1e-12)
    rows = campaign.evaluate_chunk(task)
    assert len(rows) == len(scenarios)
    with_cov = [r for r in rows if "covariance_violation" in r["metrics"]]
    assert len(with_cov) == 2 and all(r["metrics"]["covariance_rad"] < 1e-10 for r in with_cov)
    summary = campaign.summarise(rows, spec, True)["solvers"]["analytic"]["covariance"]
    assert summary["scenarios"] == 2 and summary["frame_dependent"] == []


def test_summary_lists_the_frame_dependent_scenarios():
    rows = [{"scenario": f"s{i}", "solver": "x", "disagreement": False, "severity": 0.0,
             "verdict": {"outcome": "agree"}, "metrics": {"covariance_violation": v,
                                                          "covariance_rad": 0.0}}
            for i, v in enumerate([0.0, 2e-8, 1e-9])]
    c = campaign.summarise(rows, CampaignSpec("c", (Source("edge_cases"),), ("x",)), True)
    assert c["solvers"]["x"]["covariance"]["frame_dependent"] == ["s1"]


def test_cli_lists_the_new_sources_and_applies_frames(tmp_path, capsys):
    from comparisons import cli

    assert cli.main(["campaign", "--help"]) == 0
    text = capsys.readouterr().out
    for option in ("--degenerate", "--bsk-grid", "--frames"):
        assert option in text
    assert cli.main(["campaign", "--random", "2", "--frames", "-1"]) == 2
    args = cli.build_parser().parse_args(["campaign", "--degenerate", "5", "--bsk-grid",
                                          "--random", "1", "--frames", "2", "--seed", "3"])
    from comparisons.commands.campaign import sources_of

    sources = sources_of(args)
    assert [s.kind for s in sources] == ["degenerate", "bsk_grid", "random"]
    assert all(s.options["frames"] == 2 and s.options["frames_seed"] == 3 for s in sources)
    _, frames = campaign.build_campaign(CampaignSpec("c", sources, ("analytic",)))
    assert sum(f is None for f in frames) == 5 + 50 + 1


def test_adversarial_and_two_vector_sources_from_the_command_line():
    # --adversarial N: N of each adversarial truth family; --two-vector N: problems every
    # two-vector peer expresses (align, then a keep-in of half-angle 0)
    from comparisons import generators, peers
    from comparisons.cli import build_parser
    from comparisons.commands.campaign import sources_of

    args = build_parser().parse_args(["campaign", "--adversarial", "2", "--two-vector", "3"])
    spec = campaign.CampaignSpec("cli", sources_of(args), ("analytic",))
    scenarios = campaign.build_scenarios(spec)
    families = [s.options.get("family") for s in spec.sources if s.kind == "random"]
    assert families == list(generators.ADVERSARIAL_FAMILIES)
    n_adversarial = 2 * len(generators.ADVERSARIAL_FAMILIES)
    two = scenarios[n_adversarial:]
    assert len(two) >= 3
    assert all(peers.two_vector_reason(s) == "" for s in two)
