"""Campaign throughput: the oracle campaign on 1 and 2 local workers and on a local Dask
cluster of 2 workers (each three times, in rotated order, the fastest of each; also a Dask
cluster started once, for reading only), the runner's own overhead per scenario, and `xcheck
run` end to end.

    .venv/bin/python bench/bench_campaign.py [N]     (default N = 2000 scenarios)

Every campaign goes through `comparisons.campaign.execute` (the runner: chunks, process pool
or Dask, JSON Lines result file) with the analytic solver as candidate and the oracle as
truth. The chunk function is `evaluate_chunk` wrapped to record the seconds the worker spent
on the chunk, so the wall time splits into work and runner. Before the clock starts, one chunk
runs in this process so that numba's on-disk cache is current (otherwise the first campaign's
workers compile the kernels, which only the first campaign pays).
"""

from __future__ import annotations

import functools
import os
import pickle
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from common import ROOT, best_of

from comparisons import campaign
from comparisons.campaign import CampaignSpec, Source


def timed_chunk(task: campaign.ChunkTask) -> list[dict[str, Any]]:
    """evaluate_chunk, each row carrying the chunk's wall and CPU seconds in the worker (CPU
    well below wall means the worker waited for a core: other load on the machine) and its
    start on time.perf_counter's clock (CLOCK_MONOTONIC, one clock for all processes)."""
    start, cpu = time.perf_counter(), time.process_time()
    rows = campaign.evaluate_chunk(task)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    return [{**r, "chunk_seconds": seconds, "chunk_cpu_seconds": cpu, "chunk_started": start}
            for r in rows]


def spec(n: int, name: str = "bench") -> CampaignSpec:
    """The benchmark campaign: n random scenarios, analytic against the oracle."""
    return CampaignSpec(name, (Source("random", {"n": n, "seed": 0}),), ("analytic",))


def process_cpu() -> float:
    """CPU seconds of this process and of its finished children (worker processes)."""
    mine = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return mine.ru_utime + mine.ru_stime + children.ru_utime + children.ru_stime


def run(n: int, workers: int | None = None, dask: str | None = None) -> dict[str, Any]:
    """One campaign of n scenarios in a fresh directory: wall seconds, summed chunk work
    seconds (wall and CPU, in the workers), CPU seconds of everything (this process, its
    scheduler, the workers with their start-up), summed oracle seconds (per scenario, as
    the oracle adapter measured them) and the seconds until the first chunk started (the
    pool's or the cluster's start)."""
    sp = spec(n)
    scenarios = campaign.build_scenarios(sp)
    campaign.evaluate_chunk(campaign.make_tasks(sp, scenarios)[0])  # numba cache current
    with tempfile.TemporaryDirectory(prefix="bench-campaign-") as tmp:
        start, cpu_start = time.perf_counter(), process_cpu()
        rows, complete = campaign.execute(sp, scenarios, Path(tmp), timed_chunk,
                                          workers=workers, dask=dask)
        wall, total_cpu = time.perf_counter() - start, process_cpu() - cpu_start
    if not complete or len(rows) != n:
        raise RuntimeError(f"campaign incomplete: {len(rows)} rows of {n}")
    work = sum({r["chunk"]: r["chunk_seconds"] for r in rows}.values())
    cpu = sum({r["chunk"]: r["chunk_cpu_seconds"] for r in rows}.values())
    return {"n": n, "wall_s": wall, "work_s": work, "work_cpu_s": cpu, "total_cpu_s": total_cpu,
            "oracle_s": sum(r["truth_seconds"] for r in rows),
            "first_chunk_s": min(r["chunk_started"] for r in rows) - start, "rows": rows}


def run_started(n: int) -> dict[str, Any]:
    """`run` on a Dask cluster of 2 local workers started before the clock, which has already
    served a campaign of 16 scenarios: a cluster that `xcheck cluster` keeps up for many
    campaigns, after its first."""
    with campaign.local_cluster(2) as cluster:
        run(16, dask=cluster.scheduler_address)
        return run(n, dask=cluster.scheduler_address)


CONFIGS: dict[str, Callable[[int], dict[str, Any]]] = {
    "one": functools.partial(run, workers=1),
    "two": functools.partial(run, workers=2),
    "dask": functools.partial(run, dask="local:2"),
    "started": run_started,
}
"""The campaigns of target 5 (1 and 2 pool workers, a Dask cluster of 2 local workers started
by the campaign) and, for reading only, the Dask cluster started once."""


def round_order(rounds: int) -> list[str]:
    """The campaigns of `rounds` rounds in the order they run: CONFIGS rotated by one each
    round (one, two, dask, started; two, dask, started, one; ...), so that every configuration
    takes every place in turn and none runs twice in a row; a slow spell of the shared
    machine (a minute or two) then does not fall on all the rounds of one."""
    names = list(CONFIGS)
    return [names[(i + j) % len(names)] for i in range(rounds) for j in range(len(names))]


def best_rounds(n: int, rounds: int = 3) -> dict[str, dict[str, Any]]:
    """Each of CONFIGS `rounds` times in `round_order`; per configuration its fastest run,
    with the walls of all its runs in "walls_s"."""
    runs: dict[str, list[dict[str, Any]]] = {k: [] for k in CONFIGS}
    for name in round_order(rounds):
        runs[name].append(CONFIGS[name](n))
    return {name: {**min(rs, key=lambda r: r["wall_s"]), "walls_s": [r["wall_s"] for r in rs]}
            for name, rs in runs.items()}


def runner_overhead(rows: list[dict[str, Any]], n: int) -> dict[str, float]:
    """Seconds per scenario of the runner's own work on these rows: chunking, serialisation
    (pickling each task and its rows, as the pool and Dask do) and result files (append with
    fsync per chunk, read back, resume, sort, summary files), best of 3."""
    sp = spec(n)
    scenarios = campaign.build_scenarios(sp)
    tasks = campaign.make_tasks(sp, scenarios)
    by_chunk: dict[int, list[dict[str, Any]]] = {}
    for r in rows:
        by_chunk.setdefault(r["chunk"], []).append(r)
    chunking = best_of(lambda: campaign.make_tasks(sp, scenarios), 3)

    def serialise() -> None:
        for t in tasks:
            pickle.loads(pickle.dumps(t))
            pickle.loads(pickle.dumps(by_chunk[t.index]))

    def files() -> None:
        with tempfile.TemporaryDirectory(prefix="bench-files-") as tmp:
            path = Path(tmp) / campaign.RESULTS
            for t in tasks:
                campaign.append_rows(path, by_chunk[t.index])
            campaign.resume_rows(path, campaign.expected_keys(tasks))
            done, _ = campaign.read_results(path)
            campaign.write_summary(Path(tmp), campaign.summarise(campaign.sort_rows(done), sp,
                                                                 True))

    return {"chunking_s": chunking / n, "serialisation_s": best_of(serialise, 3) / n,
            "files_s": best_of(files, 3) / n}


def xcheck_run_seconds() -> tuple[float, int]:
    """Wall seconds and exit code of the real `xcheck run` (default campaign and report) into
    a fresh folder."""
    xcheck = Path(sys.executable).parent / "xcheck"
    with tempfile.TemporaryDirectory(prefix="bench-xcheck-") as tmp:
        start = time.perf_counter()
        done = subprocess.run([str(xcheck), "run", "--out", tmp, "--quiet"], cwd=ROOT,
                              capture_output=True, text=True, check=False)
        seconds = time.perf_counter() - start
    if done.returncode not in (0, 1):
        raise RuntimeError(f"xcheck run failed ({done.returncode}): {done.stderr[-2000:]}")
    return seconds, done.returncode


def share(r: dict[str, Any]) -> str:
    """Cores the machine gave the workers (CPU s in chunks / wall s: with other load on the
    machine, a speedup cannot exceed the ratio of the cores delivered), CPU per scenario, the
    first chunk's start and the walls of all rounds."""
    return (f"{r['work_cpu_s'] / r['wall_s']:.2f} cores delivered, "
            f"{r['work_cpu_s'] / r['n'] * 1e3:.1f} ms CPU/scenario, first chunk after "
            f"{r['first_chunk_s']:.2f} s, rounds " + ", ".join(f"{w:.1f}" for w in r["walls_s"])
            + " s")


def main(argv: list[str]) -> int:
    n = int(argv[1]) if len(argv) > 1 else 2000
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    best = best_rounds(n)
    one, two, dask = best["one"], best["two"], best["dask"]
    oracle_per = one["oracle_s"] / n
    print(f"{n} scenarios, oracle {oracle_per * 1e3:.1f} ms/scenario")
    print(f"best of {len(one['walls_s'])} rotated rounds each")
    print(f"  1 worker      {one['wall_s']:6.1f} s         ({share(one)})")
    print(f"  2 workers     {two['wall_s']:6.1f} s {one['wall_s'] / two['wall_s']:.2f}x  "
          f"({share(two)})")
    print(f"  Dask local:2  {dask['wall_s']:6.1f} s {one['wall_s'] / dask['wall_s']:.2f}x  "
          f"({share(dask)})")
    started = best["started"]
    print(f"  Dask started  {started['wall_s']:6.1f} s "
          f"{one['wall_s'] / started['wall_s']:.2f}x  ({share(started)})")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    over = runner_overhead(one["rows"], n)
    print({k: f"{v / oracle_per:.3%} of the oracle" for k, v in over.items()})
    seconds, code = xcheck_run_seconds()
    print(f"xcheck run: {seconds:.1f} s (exit {code})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
