"""Campaign costs: the oracle campaign on 1 and 2 workers of a Dask cluster started once (as
`xcheck cluster` keeps one), a local cluster's start, the runner's own overhead per scenario,
the scheduler's task rate, and `xcheck run` end to end on an empty and on a warm kernel cache.

    .venv/bin/python bench/bench_campaign.py [N]            (default N = 2000 scenarios)
    .venv/bin/python bench/bench_campaign.py --scale W...   (scheduler rate on W workers)

Every campaign goes through `comparisons.campaign.execute` (the runner: chunks, Dask, the
JSON Lines result file) with the analytic solver as candidate and the oracle as truth. The
chunk function is `evaluate_chunk` wrapped to record the seconds the worker spent on the
chunk, so the wall time splits into work and runner.
"""

from __future__ import annotations

import os
import pickle
import resource
import subprocess
import sys
import tempfile
import time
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
    seconds (wall and CPU, in the workers), CPU seconds of this process and its finished
    children, summed oracle seconds (per scenario, as the oracle adapter measured them) and
    the seconds until the first chunk started."""
    sp = spec(n)
    scenarios = campaign.build_scenarios(sp)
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


def workers_now(client: Any) -> int:
    """Workers the scheduler knows of."""
    return len(client.scheduler_info(n_workers=-1)["workers"])


def started_rounds(n: int, rounds: int) -> dict[str, Any]:
    """Target 4 on Dask clusters started before the clock, as `xcheck cluster` keeps one: per
    round, a cluster of 2 local workers is started (its start timed), serves a first campaign
    of 32 scenarios (imports and solver builds in both workers), runs the n-scenario campaign
    on its 2 workers, is scaled down to 1 of the same warm workers and runs it again. Returns
    the fastest run of each ("two", "one", with the walls of all rounds in "walls_s") and the
    start seconds of every cluster ("start_s"). The cluster is only scaled down (a worker
    added later would start cold), so the 2-worker run goes first in every round."""
    import distributed

    runs: dict[str, list[dict[str, Any]]] = {"two": [], "one": []}
    starts = []
    for _ in range(rounds):
        start = time.perf_counter()
        with campaign.local_cluster(2) as cluster, distributed.Client(cluster) as client:
            starts.append(time.perf_counter() - start)
            address = cluster.scheduler_address
            run(32, dask=address)
            runs["two"].append(run(n, dask=address))
            cluster.scale(1)
            while workers_now(client) != 1:
                time.sleep(0.05)
            runs["one"].append(run(n, dask=address))
    best = {name: {**min(rs, key=lambda r: r["wall_s"]), "walls_s": [r["wall_s"] for r in rs]}
            for name, rs in runs.items()}
    return {**best, "start_s": starts}


def noop_chunk(task: object) -> list[dict[str, Any]]:
    """A chunk function that does no work: what is left is the runner's and the scheduler's."""
    return []


def scheduler_throughput(workers: int, tasks: int) -> dict[str, float]:
    """Dask tasks per second that a local cluster of `workers` processes completes when the
    tasks do nothing (client.map of `noop_chunk`, results taken as they finish, as the runner
    does), timed after the cluster is up; and the cluster's start seconds."""
    import distributed

    start = time.perf_counter()
    with campaign.local_cluster(workers) as cluster, distributed.Client(cluster) as client:
        up = time.perf_counter() - start
        client.gather(client.map(noop_chunk, range(4 * workers), pure=False))
        start = time.perf_counter()
        futures = client.map(noop_chunk, range(tasks), pure=False)
        for _ in distributed.as_completed(futures, with_results=True):
            pass
        seconds = time.perf_counter() - start
    return {"workers": workers, "tasks": tasks, "tasks_per_s": tasks / seconds, "start_s": up}


def result_bytes(rows: list[dict[str, Any]]) -> float:
    """Mean bytes of one result row as a worker sends it (pickled) to the runner."""
    return len(pickle.dumps(rows)) / len(rows)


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


def children_cpu() -> float:
    """CPU seconds (user and system) of this process's finished children so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def xcheck_run(env: dict[str, str]) -> dict[str, Any]:
    """The real `xcheck run` (default campaign, figures and report) into a fresh folder, in a
    subprocess with `env`, as a user starts it: wall seconds, CPU seconds of it and every
    process it started (workers, compile, JVM), exit code and its stderr."""
    xcheck = Path(sys.executable).parent / "xcheck"
    with tempfile.TemporaryDirectory(prefix="bench-xcheck-") as tmp:
        start, cpu = time.perf_counter(), children_cpu()
        done = subprocess.run([str(xcheck), "run", "--out", tmp], cwd=ROOT, env=env,
                              capture_output=True, text=True, check=False)
        seconds, cpu = time.perf_counter() - start, children_cpu() - cpu
    if done.returncode not in (0, 1):
        raise RuntimeError(f"xcheck run failed ({done.returncode}): {done.stderr[-2000:]}")
    return {"seconds": seconds, "cpu_s": cpu, "exit": done.returncode, "stderr": done.stderr}


def cold_start() -> dict[str, Any]:
    """Target 3: `xcheck run` twice on one empty kernel cache (NUMBA_CACHE_DIR a fresh
    directory): the first run compiles the kernels, the second loads them. Wall seconds of
    both, the cache files the first wrote (one index per compiled function) and whether the
    first printed the compile notice before its progress bar. Also the CPU seconds of each
    run (all its processes) and the load average (1 min) before each: on a loaded host the
    warm run's two workers get less than two cores while the first run's compile needed one,
    so the wall ratio reads lower there than on a quiet host; the CPU seconds do not move
    with the load."""
    with tempfile.TemporaryDirectory(prefix="bench-numba-cache-") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        load_cold = os.getloadavg()[0]
        cold = xcheck_run(env)
        files = sorted(p.name for p in Path(cache).rglob("*.nbi"))
        load_warm = os.getloadavg()[0]
        warm = xcheck_run(env)
    return {"cold_s": cold["seconds"], "warm_s": warm["seconds"], "cold_cpu_s": cold["cpu_s"],
            "warm_cpu_s": warm["cpu_s"], "load_before": [load_cold, load_warm],
            "cold_exit": cold["exit"], "warm_exit": warm["exit"], "index_files": files,
            "notice": "compiling kernels" in cold["stderr"]}


def share(r: dict[str, Any]) -> str:
    """Cores the machine gave the workers (CPU s in chunks / wall s: with other load on the
    machine, a speedup cannot exceed the ratio of the cores delivered), CPU per scenario, the
    first chunk's start and the walls of all rounds."""
    return (f"{r['work_cpu_s'] / r['wall_s']:.2f} cores delivered, "
            f"{r['work_cpu_s'] / r['n'] * 1e3:.1f} ms CPU/scenario, first chunk after "
            f"{r['first_chunk_s']:.2f} s, rounds " + ", ".join(f"{w:.1f}" for w in r["walls_s"])
            + " s")


def main(argv: list[str]) -> int:
    if "--scale" in argv:
        for w in (int(x) for x in argv[argv.index("--scale") + 1:]):
            r = scheduler_throughput(w, 2000)
            print(f"{w} workers: {r['tasks_per_s']:.0f} no-op tasks/s, started in "
                  f"{r['start_s']:.1f} s")
        return 0
    n = int(argv[1]) if len(argv) > 1 else 2000
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    best = started_rounds(n, 3)
    one, two = best["one"], best["two"]
    oracle_per = one["oracle_s"] / n
    print(f"{n} scenarios, oracle {oracle_per * 1e3:.1f} ms/scenario, started clusters "
          f"up in " + ", ".join(f"{s:.1f}" for s in best["start_s"]) + " s")
    print(f"  1 worker   {one['wall_s']:6.1f} s        ({share(one)})")
    print(f"  2 workers  {two['wall_s']:6.1f} s {one['wall_s'] / two['wall_s']:.2f}x  "
          f"({share(two)})")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    over = runner_overhead(one["rows"], n)
    print({k: f"{v / oracle_per:.3%} of the oracle" for k, v in over.items()})
    cold = cold_start()
    print(f"xcheck run: {cold['cold_s']:.1f} s on an empty kernel cache, {cold['warm_s']:.1f} s "
          f"warm ({cold['cold_s'] / cold['warm_s']:.2f}x); CPU {cold['cold_cpu_s']:.1f} s and "
          f"{cold['warm_cpu_s']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
