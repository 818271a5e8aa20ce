"""The xcheck command end to end: help, usage errors, solve, campaigns (resumed, on Dask),
figures, experiments, regression, exit codes 0/1/2."""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from comparisons import campaign, cli, frames, scenario, timeline, verdict
from comparisons.solvers import Solution, registry

ROOT = Path(__file__).resolve().parents[2]
XCHECK = [sys.executable, "-m", "comparisons.cli"]
COMMANDS = ("run", "solve", "scenarios", "campaign", "figures", "experiment", "regress", "cluster",
            "timeline")


def xcheck(*argv: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([*XCHECK, *argv], capture_output=True, text=True, cwd=ROOT,
                          timeout=timeout)


def test_help_lists_every_command(capsys):
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in COMMANDS:
        assert command in out
    assert "Exit codes" in out


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help(command, capsys):
    assert cli.main([command, "--help"]) == 0
    assert "usage: xcheck " + command in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["frobnicate"],
        ["campaign", "--random", "x"],
        ["campaign", "--chunk-size", "0", "--random", "2"],
        ["figures", "--which", "3"],
        ["campaign", "--workers", "-1", "--random", "2"],
    ],
)
def test_usage_errors_exit_2_with_one_line(argv, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0] and "Traceback" not in err[0]


def test_campaign_without_scenarios_is_bad_input(capsys, tmp_path):
    assert cli.main(["campaign", "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "scenarios" in err[0]


def test_solve_of_a_missing_or_broken_file_exits_2(tmp_path):
    broken = tmp_path / "broken.toml"
    broken.write_text('name = "x"\n[attitude]\nsigma_BN = [0.1, 0.2]\n')
    for path in (tmp_path / "missing.toml", broken):
        done = xcheck("solve", str(path))
        assert done.returncode == 2, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in done.stderr


# --- solve ------------------------------------------------------------------------------------


def check_reference(data: dict, sc: scenario.Scenario) -> None:
    """The printed reference is one attitude three ways, and its cosines are the scenario's."""
    RN = np.array(data["RN"])
    assert np.allclose(RN @ RN.T, np.eye(3), atol=1e-12) and np.linalg.det(RN) > 0
    assert np.allclose(frames.mrp_to_dcm(np.array(data["sigma_RN"])), RN, atol=1e-12)
    assert np.allclose(frames.quat_to_dcm(np.array(data["q_RN"])), RN, atol=1e-12)
    assert data["order"] == list(sc.order)
    for req, printed in zip(sc.requirements, data["requirements"], strict=True):
        c = np.array(req.body_B) @ RN @ np.array(req.inertial_N)
        assert printed["kind"] == req.kind
        assert printed["cosine"] == pytest.approx(c, abs=1e-12)
        lo, hi = req.bounds
        assert printed["holds"] == (max(0.0, lo - c, c - hi) <= sc.tolerances.violation)
    assert data["requirements"][0]["cosine"] == pytest.approx(1.0, abs=1e-12)  # aligned


def test_solve_default_scenario_as_json_and_text():
    done = xcheck("solve", "--json")
    assert done.returncode == 0, done.stderr
    check_reference(json.loads(done.stdout), scenario.default_scenario())
    text = xcheck("solve")
    assert text.returncode == 0
    assert "psyche-cruise" in text.stdout and "sigma_RN" in text.stdout
    assert "(scalar first)" in text.stdout


def test_solve_a_scenario_file(tmp_path):
    sc = scenario.builtin("earth-antenna")
    path = tmp_path / "antenna.json"
    path.write_text(scenario.dumps_json(sc))
    done = xcheck("solve", str(path), "--json")
    assert done.returncode == 0, done.stderr
    check_reference(json.loads(done.stdout), sc)


# --- campaigns ----------------------------------------------------------------------------------

# the sampling oracle is the truth of the runner's tests: they are about the runner, and fast
SMALL = ["campaign", "--name", "small", "--random", "8", "--seed", "5", "--solver", "analytic",
         "--truth", "sampling", "--spaces", "analytic", "--chunk-size", "2", "--quiet"]
TIMING = ("seconds", "truth_seconds", "checksum")  # the checksum covers the timings


def rows_of(directory: Path) -> list[dict]:
    """The results file's rows without their timings, in campaign order."""
    rows = [json.loads(line) for line in (directory / "results.jsonl").read_text().splitlines()]
    keys = [(r["scenario"], r["solver"]) for r in rows]
    assert len(keys) == len(set(keys)), "duplicate rows"
    rows = [{k: v for k, v in r.items() if k not in TIMING} for r in rows]
    return sorted(rows, key=lambda r: (r["chunk"], r["scenario"], r["solver"]))


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[int, Path]:
    """The small campaign, uninterrupted, in this process."""
    out = tmp_path_factory.mktemp("reference")
    return cli.main([*SMALL, "--workers", "0", "--out", str(out)]), out


def test_small_campaign_files_agree_with_each_other(reference):
    code, out = reference
    rows = rows_of(out)
    assert {r["chunk"] for r in rows} == {0, 1, 2, 3}
    solvers = ("analytic", "analytic/spaces")
    assert sorted((r["scenario"], r["solver"]) for r in rows) == sorted(
        (sid, v) for sid in {r["scenario"] for r in rows} for v in solvers
    )
    assert len(rows) == 16
    summary = json.loads((out / "summary.json").read_text())
    bad_total = 0
    for solver in solvers:
        mine = [r for r in rows if r["solver"] == solver]
        counts: dict[str, int] = {}
        for r in mine:
            counts[r["verdict"]["outcome"]] = counts.get(r["verdict"]["outcome"], 0) + 1
        assert summary["solvers"][solver]["verdicts"] == counts
        bad = sum(r["disagreement"] for r in mine)
        assert summary["solvers"][solver]["disagreements"] == bad
        bad_total += bad
    assert code == (1 if bad_total else 0)
    assert len(list((out / "reproducers").rglob("*.toml"))) == bad_total
    csv_lines = (out / "summary.csv").read_text().splitlines()
    assert len(csv_lines) == 3 and csv_lines[1].startswith("analytic,8,")
    assert json.loads((out / "manifest.json").read_text())["spec"]["name"] == "small"
    spaces = [r for r in rows if r["solver"] == "analytic/spaces"]
    assert all("hausdorff_rad" in r["metrics"] for r in spaces if r["verdict"]["outcome"]
               in ("agree", "worse"))


def test_partial_campaign_resumes_to_the_same_rows(reference, tmp_path):
    _, ref = reference
    cli.main([*SMALL, "--workers", "0", "--out", str(tmp_path), "--max-chunks", "1"])
    assert len(rows_of(tmp_path)) == 2 * 2
    assert not json.loads((tmp_path / "summary.json").read_text())["complete"]
    cli.main([*SMALL, "--workers", "2", "--out", str(tmp_path)])
    assert rows_of(tmp_path) == rows_of(ref)
    cli.main([*SMALL, "--workers", "0", "--out", str(tmp_path)])  # nothing left to do
    assert rows_of(tmp_path) == rows_of(ref)


def test_killed_campaign_resumes_without_duplicates(reference, tmp_path):
    _, ref = reference
    argv = [*XCHECK, *SMALL, "--chunk-size", "1", "--workers", "0", "--out", str(tmp_path)]
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    results = tmp_path / "results.jsonl"
    try:
        while proc.poll() is None and not (results.exists() and results.read_text().strip()):
            time.sleep(0.01)
    finally:
        proc.kill()
        proc.wait()
    text = results.read_text()
    if len(text.splitlines()) == 16:  # it finished before the kill: tear its tail instead
        results.write_text(text[: len(text) * 3 // 4])
    argv_resume = [*SMALL, "--chunk-size", "1", "--workers", "0", "--out", str(tmp_path)]
    cli.main(argv_resume)
    resumed = rows_of(tmp_path)
    expected = rows_of(ref)
    for r in expected:
        r["chunk"] = int(r["scenario"].split("-")[0])  # chunks of 1 scenario
    assert sorted(resumed, key=lambda r: r["scenario"]) == expected


def test_resuming_into_another_campaign_is_refused(reference, capsys):
    _, ref = reference
    other = [*SMALL, "--seed", "6", "--workers", "0", "--out", str(ref)]
    assert cli.main(other) == 2
    assert "different campaign" in capsys.readouterr().err


@pytest.mark.dask
def test_campaign_on_a_local_dask_cluster_of_two_workers(reference, tmp_path):
    pytest.importorskip("distributed")
    _, ref = reference
    done = xcheck(*SMALL, "--dask", "local:2", "--out", str(tmp_path))
    assert done.returncode in (0, 1), done.stderr
    assert rows_of(tmp_path) == rows_of(ref)


ORACLE_SMALL = ["campaign", "--name", "warm", "--random", "6", "--seed", "9", "--truth", "oracle",
                "--chunk-size", "2", "--quiet"]


@contextmanager
def cluster_command(tmp_path: Path, *options: str) -> Iterator[tuple[subprocess.Popen, str]]:
    """`xcheck cluster --port 0` in its own session (as a terminal's job), until its address
    file appears; yields the process and the address; kills what is left at the end."""
    address_file = tmp_path / "address"
    proc = subprocess.Popen([*XCHECK, "cluster", "--port", "0", "--address-file",
                             str(address_file), *options], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not address_file.exists():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no address file after 120 s"
            time.sleep(0.1)
        yield proc, str(address_file)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def worker_pids(address_file: str) -> set[int]:
    import distributed

    address, security = campaign.scheduler_of(address_file)
    with distributed.Client(address, timeout="10s", security=security) as client:
        return set(client.run(os.getpid).values())


@pytest.mark.dask
@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGINT], ids=["sigterm", "ctrl-c"])
def test_cluster_command_serves_campaigns_until_stopped(stop, tmp_path):
    """Two campaigns on one `xcheck cluster`: the same workers, the rows of an in-process
    run (the second on warm workers, their solvers built). Its workers outlive a SIGINT of
    their own (Ctrl-C is the owner's to handle). Then SIGTERM, or Ctrl-C to the whole process
    group as a terminal sends it, stops the cluster, its workers and the address file, with
    exit 0."""
    psutil = pytest.importorskip("psutil")
    pytest.importorskip("distributed")
    assert cli.main([*ORACLE_SMALL, "--workers", "0", "--out", str(tmp_path / "ref")]) in (0, 1)
    with cluster_command(tmp_path, "--workers", "2") as (proc, address):
        assert Path(address).read_text().startswith("tls://127.0.0.1:")
        pids = worker_pids(address)
        assert len(pids) == 2
        for run in ("first", "second"):
            done = xcheck(*ORACLE_SMALL, "--dask", address, "--out", str(tmp_path / run))
            assert done.returncode in (0, 1), done.stderr
            assert rows_of(tmp_path / run) == rows_of(tmp_path / "ref")
        assert worker_pids(address) == pids
        for pid in pids:
            os.kill(pid, signal.SIGINT)
        time.sleep(1.0)  # a worker that took it would be dead and replaced by now
        assert worker_pids(address) == pids
        processes = psutil.Process(proc.pid).children(recursive=True)
        if stop == signal.SIGINT:
            os.killpg(proc.pid, stop)
        else:
            proc.send_signal(stop)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    assert f"--dask {address}" in out and "stopping" in out
    assert not (tmp_path / "address").exists()
    assert not psutil.wait_procs(processes, timeout=10)[1]  # none left alive


def test_cluster_command_refuses_a_port_in_use(capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert cli.main(["cluster", "--port", str(port)]) == cli.EXIT_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "port" in err[0] and str(port) in err[0] and "in use" in err[0]


def stay(scenarios: list) -> list:
    """A wrong solver: it keeps the current attitude."""
    return [Solution("ok", RN=s.BN) for s in scenarios]


def test_a_wrong_solver_exits_1_with_reproducers_that_reproduce(tmp_path, capsys):
    argv = ["campaign", "--name", "wrong", "--random", "2", "--seed", "2", "--solver",
            "test_cli:stay", "--workers", "0", "--quiet", "--out", str(tmp_path), "--report"]
    assert cli.main(argv) == 1
    assert "2 disagreements" in capsys.readouterr().out
    files = sorted((tmp_path / "reproducers").rglob("*.toml"))
    assert len(files) == 2 and not any(":" in str(f.relative_to(tmp_path)) for f in files)
    assert "worse" in (tmp_path / "report.md").read_text()
    for f in files:
        sc = scenario.load(f)
        (truth,) = registry.get("oracle").solve([sc])
        v = verdict.judge(sc, stay([sc])[0], truth)
        assert v.outcome == "worse" and v.level == 0  # the alignment is lost
    replay = ["campaign", "--name", "replay", "--scenario", str(files[0]), "--solver",
              "test_cli:stay", "--workers", "0", "--quiet", "--out", str(tmp_path / "replay")]
    assert cli.main(replay) == 1


# --- figures, experiments, run ------------------------------------------------------------------


def test_figures_reproduce_the_paper(tmp_path):
    done = xcheck("figures", "--out", str(tmp_path), "--grid", "37", "--oracle-grid", "3",
                  "--oracle-k", "5", "--workers", "0")
    assert done.returncode == 0, done.stderr
    for name in ("figure2.png", "figure4.png", "figure5.png"):
        assert (tmp_path / name).read_bytes().startswith(b"\x89PNG")
    numbers = json.loads((tmp_path / "figures.json").read_text())
    fig2 = numbers["figure2"]
    assert fig2["max_abs_analytic_minus_eq23_rad"] < 1e-9
    assert fig2["max_abs_analytic_minus_oracle_rad"] < 1e-6
    assert fig2["max_gamma_rad"] == pytest.approx(np.pi / 2, abs=1e-9)  # the corners
    assert 0.4 < fig2["plateau_fraction"] < 0.6  # the plateau is half of the square
    assert numbers["figure5"]["critical_K"]["K1-"] == pytest.approx(0.454, abs=6e-4)
    assert numbers["figure5"]["critical_K"]["K2-"] == pytest.approx(0.891, abs=6e-4)
    for fig, (A, B, C) in (("figure4", (0.777, -1.112, -0.826)),
                           ("figure5", (-0.863, -0.216, -0.483))):
        m, p, q = (A + C) / 2, (C - A) / 2, B / 2  # Eq. 13: c = m + p cos + q sin
        r = math.hypot(p, q)
        least = max(0.0, abs(m) - r)  # min |c| over the circle
        for K, h in zip(numbers[fig]["K_oracle"], numbers[fig]["hausdorff_rad"], strict=True):
            # below `least` the space is the minimiser of |c|, located only to about
            # sqrt(violation / r): the verdict's near-tangency bound 2 sqrt(2e-8 / r)
            assert h < (1e-6 if K > least + 1e-3 else 2 * math.sqrt(2e-8 / r)), (fig, K, h)


def test_experiment_top_priority_always_holds(tmp_path):
    done = xcheck("experiment", "--random", "2", "--seed", "1", "--workers", "0", "--out",
                  str(tmp_path))
    assert done.returncode == 0, done.stderr
    with (tmp_path / "experiment.csv").open() as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 6  # 3! orders
    labels = {"align", "power", "keep_out"}
    for line in table:
        first = line["order"].split(" > ")[0]
        assert set(line["order"].split(" > ")) == labels
        assert int(line["solved"]) == 2
        # any one requirement of Eq. (1) alone is feasible, so the first always holds
        assert float(line[f"holds:{first}"]) == 1.0
    assert (tmp_path / "experiment.png").read_bytes().startswith(b"\x89PNG")


def test_run_writes_its_report_and_exits_by_its_verdicts(tmp_path, monkeypatch, capsys):
    small = campaign.CampaignSpec("default", (campaign.Source("random", {"n": 4, "seed": 9}),),
                                  ("analytic",), "sampling", 2, ("analytic",))
    monkeypatch.setattr(campaign, "default_spec", lambda *args, **kwargs: small)
    code = cli.main(["run", "--out", str(tmp_path), "--workers", "0", "--quiet", "--no-figures",
                     "--no-peers"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    bad = sum(s["disagreements"] for s in summary["solvers"].values())
    assert code == (1 if bad else 0)
    assert f"{bad} disagreements" in capsys.readouterr().out
    text = (tmp_path / "report.md").read_text()
    assert "## Verdicts" in text
    assert "| analytic | 4 |" in text and "| analytic/spaces | 4 |" in text


def test_fresh_restarts_instead_of_resuming(tmp_path, capsys):
    argv = [*SMALL, "--workers", "0", "--out", str(tmp_path), "--max-chunks", "1"]
    cli.main(argv)
    cli.main([*argv, "--fresh"])
    assert len(rows_of(tmp_path)) == 2 * 2  # one chunk again, not two
    precious = tmp_path / "elsewhere"
    precious.mkdir()
    (precious / "notes.txt").write_text("keep")
    assert cli.main([*SMALL, "--out", str(precious), "--fresh"]) == 2
    assert (precious / "notes.txt").exists()
    assert "not a campaign folder" in capsys.readouterr().err


def short_sweep(folder: Path) -> Path:
    """The built-in gimbal sweep cut to 5 steps (the oracle checks steps 0, 2 and 4)."""
    text = (ROOT / "comparisons" / "data" / "timelines" / "gimbal-sweep.toml").read_text()
    path = folder / "short.toml"
    path.write_text(text.replace("n = 201", "n = 5"))
    return path


def test_timeline_of_a_file_exits_0_and_writes_its_outputs(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["timeline", str(short_sweep(tmp_path)), "--out", str(out), "--oracle-stride", "2",
            "--no-basilisk"]
    assert cli.main(argv) == 0
    assert "## Timeline gimbal-sweep" in capsys.readouterr().out
    rows = list(csv.DictReader((out / "timeline.csv").open()))
    assert len(rows) == 5
    assert (out / "timeline-gimbal-sweep.png").read_bytes().startswith(b"\x89PNG")
    assert (out / "timeline.md").read_text().startswith("## Timeline gimbal-sweep")


def test_timeline_exits_1_when_the_oracle_finds_a_step_worse(tmp_path, monkeypatch):
    real = timeline.oracle_timeline

    def one_worse(ref, stride, **options):
        checks = real(ref, stride, **options)
        return [replace(checks[0], outcome="worse"), *checks[1:]]

    monkeypatch.setattr(timeline.runner, "oracle_timeline", one_worse)
    argv = ["timeline", str(short_sweep(tmp_path)), "--out", str(tmp_path / "out"),
            "--oracle-stride", "4", "--no-basilisk"]
    assert cli.main(argv) == 1


@pytest.mark.parametrize("argv", [
    ["timeline", "no-such-timeline.toml"],
    ["timeline", "notes.txt"],
    ["timeline", "gimbal-sweep", "--oracle-stride", "-1"],
    ["timeline", "gimbal-sweep", "--oracle-stride", "x"],
])
def test_timeline_bad_input_exits_2_with_one_line(argv, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0] and "Traceback" not in err[0]


def test_timeline_broken_file_exits_2_in_a_subprocess(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \"x\"\n[timeline\n")
    done = xcheck("timeline", str(bad), "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "TOML" in done.stderr
