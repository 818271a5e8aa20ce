"""Campaigns: scenarios x solvers judged against a truth solver, in chunks, as JSON Lines.

A campaign directory holds
- `manifest.json`: the campaign spec; a re-run resumes only into the same spec,
- `results.jsonl`: one line per scenario x solver (chunk, scenario, solver, verdict, metrics,
  seconds), appended chunk by chunk, flushed and fsynced after each chunk,
- `summary.json`, `summary.csv`: verdict counts per solver, worst cases, metric percentiles,
- `reproducers/<solver>/`: one scenario file per disagreement.

Rows of `<solver>/spaces` judge a candidate's solution spaces (arcs of psi, rad) against the
sampling oracle; the other rows judge its attitude against the truth solver. Metrics are in
radians (names end in `_rad`), timings in seconds.

Re-running the same spec into the same directory skips the chunks already complete, drops a
torn last line and any partial chunk, and never writes a row twice.
"""

from __future__ import annotations

import csv
import functools
import json
import math
import multiprocessing
import os
import socket
import sys
from collections import Counter, defaultdict
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import ExitStack, contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from comparisons import worker
from comparisons.errors import InputError

MANIFEST = "manifest.json"
SPACES_SUFFIX = "/spaces"
RESULTS = "results.jsonl"
PERCENTILES = (50, 90, 99, 100)
WORST_PER_SOLVER = 5


def row_solvers(solvers: Sequence[str], spaces: Sequence[str]) -> tuple[str, ...]:
    """The solver column of a scenario's rows: each candidate, then `<name>/spaces` for the
    candidates whose solution spaces are judged."""
    return tuple(solvers) + tuple(f"{name}{SPACES_SUFFIX}" for name in spaces)


@dataclass(frozen=True)
class Source:
    """Where a campaign's scenarios come from.

    kind: `random` (options n, seed, family: `general` or `section3`, see
    generators.random_scenarios), `edge_cases` (option stride: every stride-th case of
    the library, default 1), `figure2` (options n_beta, n_delta), `k_sweep` (options A, B,
    C, n: K evenly over [0, 1]) or `files` (option paths).
    """

    kind: str
    options: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class CampaignSpec:
    """A campaign: the scenario sources, the solvers checked, the truth, the chunk size.

    spaces: candidates whose solution spaces (arcs of psi per level) are also judged against
    the sampling oracle (verdict.judge_spaces), as extra rows named `<solver>/spaces`.
    """

    name: str
    sources: tuple[Source, ...]
    solvers: tuple[str, ...]
    truth: str = "oracle"
    chunk_size: int = 8
    spaces: tuple[str, ...] = ()

    @property
    def row_solvers(self) -> tuple[str, ...]:
        """The solver column of the rows of each scenario."""
        return row_solvers(self.solvers, self.spaces)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form written to the manifest."""
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CampaignSpec:
        """Inverse of `to_dict`."""
        try:
            sources = tuple(Source(s["kind"], dict(s.get("options", {}))) for s in data["sources"])
            return cls(
                name=str(data["name"]),
                sources=sources,
                solvers=tuple(data["solvers"]),
                truth=str(data.get("truth", "oracle")),
                chunk_size=int(data.get("chunk_size", 8)),
                spaces=tuple(data.get("spaces", ())),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError("spec", f"not a campaign spec ({exc})") from exc

    def validate(self) -> None:
        """Raise InputError naming the field if the spec cannot run."""
        if not self.name or "/" in self.name:
            raise InputError("name", f"campaign name {self.name!r} must be a non-empty file name")
        if self.chunk_size < 1:
            raise InputError("chunk_size", f"must be >= 1, got {self.chunk_size}")
        if not self.sources:
            raise InputError("sources", "a campaign needs at least one scenario source")
        if not self.solvers:
            raise InputError("solvers", "a campaign needs at least one solver to check")
        if self.truth in self.solvers:
            raise InputError("solvers", f"the truth {self.truth!r} cannot also be a candidate")
        if not set(self.spaces) <= set(self.solvers):
            raise InputError("spaces", f"{self.spaces} must be among the solvers {self.solvers}")


@dataclass(frozen=True)
class ChunkTask:
    """One unit of work shipped to a worker: a slice of scenarios and the solver names."""

    index: int
    scenario_ids: tuple[str, ...]
    scenarios: tuple[Any, ...]
    solvers: tuple[str, ...]
    truth: str
    spaces: tuple[str, ...] = ()

    @property
    def row_solvers(self) -> tuple[str, ...]:
        """The solver column of the rows of each scenario."""
        return row_solvers(self.solvers, self.spaces)


@dataclass
class CampaignResult:
    """What a campaign run leaves behind (rows sorted by chunk, then scenario, then solver)."""

    directory: Path
    records: list[dict[str, Any]]
    summary: dict[str, Any]
    complete: bool

    @property
    def disagreements(self) -> int:
        """Rows whose verdict is a disagreement."""
        return sum(1 for r in self.records if r["disagreement"])


# --- executing chunks -------------------------------------------------------------------------

WORKER_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
}
"""Environment of every local worker process (pool and `local:N` Dask): one thread for
numba, OpenMP and BLAS, so N workers keep to N cores. Set before the worker starts, so before
it imports numpy or numba. Glibc's malloc keeps its defaults (Dask's pre-spawn default
MALLOC_TRIM_THRESHOLD_ cost the oracle about 20 % more CPU per scenario)."""

DASK_CONFIG = {
    "distributed.nanny.pre-spawn-environ": WORKER_ENV,
    "distributed.worker.profile.enabled": False,
    "distributed.worker.preload": ["comparisons.worker"],
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.scheduler.work-stealing": False,
}
"""Settings of a `local:N` Dask cluster: the worker environment (also for workers the nanny
restarts), no statistical profiler (it samples every worker thread every 10 ms), the worker
set-up of `comparisons.worker` (a longer GIL switch interval, a quick exit), and fewer
wake-ups of every event loop on the two cores the workers need: the loop-health tick (20 ms
by default), the system and memory monitors (0.5 s, 0.1 s) and work stealing (a scheduler
callback every second; tasks wait on the scheduler until a worker is free anyway). These cut
the runner process's CPU from 1.4-1.9 to 0.8-1.0 s per 960 scenarios (docs/performance.md)."""

DASK_BATCH = 4
"""Chunks per Dask task at most (fewer when that would leave under 8 tasks per worker thread):
each Dask task costs some milliseconds of scheduler and worker event-loop CPU."""


def dask_batches(tasks: Sequence[Any], slots: int) -> list[list[Any]]:
    """The tasks in order, grouped for Dask: batches of k chunks (DASK_BATCH, fewer for a short
    campaign), then the last k * slots chunks one per task, so that the workers run out of
    work at nearly the same time (a batch of 4 oracle chunks takes about a second; a worker
    left idle while the other finishes one costs half of that on average)."""
    k = max(1, min(DASK_BATCH, len(tasks) // (8 * slots)))
    split = max(0, len(tasks) - k * slots)
    return ([list(tasks[i : min(i + k, split)]) for i in range(0, split, k)]
            + [[t] for t in tasks[split:]])


@contextmanager
def worker_environment(env: dict[str, str] = WORKER_ENV) -> Iterator[None]:
    """Set `env` in os.environ (inherited by processes spawned meanwhile), then restore."""
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def map_chunks(
    fn: Callable[[Any], Any],
    tasks: Sequence[Any],
    *,
    workers: int | None = None,
    dask: str | None = None,
) -> Iterator[tuple[Any, Any]]:
    """Yield (task, fn(task)) as each task finishes, in completion order.

    workers: processes of the local pool (None: one per core; 0: run in this process).
    dask: a scheduler address, or `local:N` for a `distributed.LocalCluster` of N workers.
    `fn` and the tasks must be picklable (module-level function, plain data). Local worker
    processes (pool and `local:N`) run with WORKER_ENV: one numerical thread each.
    """
    if not tasks:
        return
    if dask is not None:
        yield from _map_dask(fn, tasks, dask)
    elif workers == 0:
        for task in tasks:
            yield task, fn(task)
    else:
        context = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                   initializer=worker.pool_setup)
        try:
            with worker_environment():  # the pool starts its processes in submit
                futures = {pool.submit(fn, task): task for task in tasks}
            for future in as_completed(futures):
                yield futures[future], future.result()
        finally:  # on an error or an interrupt, do not run the chunks still queued
            pool.shutdown(wait=True, cancel_futures=True)


def parse_dask(address: str) -> tuple[str, int | None]:
    """Split `local:N` into ("local", N) (`local` alone: 2 workers); any other string is a
    scheduler address."""
    if address == "local" or address.startswith("local:"):
        _, _, n = address.partition(":")
        try:
            workers = int(n) if n else 2
        except ValueError:
            raise InputError("dask", f"expected local:N, N an integer; got {address!r}") from None
        if workers < 1:
            raise InputError("dask", f"local cluster needs at least 1 worker, got {workers}")
        return "local", workers
    if not address:
        raise InputError("dask", "empty scheduler address")
    return address, None


def _run_batch(fn: Callable[[Any], Any], batch: list[Any]) -> list[Any]:
    return [fn(task) for task in batch]


def _distributed() -> Any:
    """The `distributed` package, or an InputError naming `dask` when it is not installed."""
    try:
        import distributed
    except ImportError as exc:  # the dask extra is optional
        raise InputError("dask", "dask[distributed] is not installed") from exc
    return distributed


@contextmanager
def local_cluster(workers: int, port: int = 0) -> Iterator[Any]:
    """A `distributed.LocalCluster` on this machine, closed on exit: `workers` processes of one
    thread each, started with WORKER_ENV and DASK_CONFIG, the scheduler listening on
    127.0.0.1:`port` (0: any free port) with no dashboard. `local:N` campaigns start one per
    campaign; `xcheck cluster` keeps one up for many campaigns (no start per campaign, the
    workers' imports and solvers already built)."""
    distributed = _distributed()
    import dask

    if workers < 1:
        raise InputError("workers", f"a local cluster needs at least 1 worker, got {workers}")
    if port:
        _check_port_free(port)
    with dask.config.set(DASK_CONFIG), worker_environment():
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            scheduler_port=port, dashboard_address=None,
        )
    try:
        yield cluster
    finally:
        cluster.close()


def _check_port_free(port: int) -> None:
    """InputError naming `port` when 127.0.0.1:port cannot be listened on (in use, or not a
    port), before Dask would fail with a traceback in its log."""
    if not 0 < port < 65536:
        raise InputError("port", f"expected a TCP port 1..65535 (0: any free), got {port}")
    with socket.socket() as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as Tornado's listener
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as exc:
            raise InputError("port", f"cannot listen on 127.0.0.1:{port}: {exc.strerror}") from None


def _map_dask(fn: Callable[[Any], Any], tasks: Sequence[Any], address: str):
    distributed = _distributed()
    kind, n = parse_dask(address)
    with ExitStack() as stack:
        if kind == "local":
            client = distributed.Client(stack.enter_context(local_cluster(n)))
        else:
            try:
                client = distributed.Client(kind, timeout="10s")
            except OSError as exc:
                raise InputError("dask", f"cannot reach scheduler {kind!r}: {exc}") from None
        stack.callback(client.close)  # before the cluster's close (last in, first out)
        slots = sum(client.nthreads().values()) or 1
        batches = dask_batches(tasks, slots)
        futures = client.map(functools.partial(_run_batch, fn), batches, pure=False)
        owner = {f.key: b for f, b in zip(futures, batches, strict=True)}
        for future, results in distributed.as_completed(futures, with_results=True):
            yield from zip(owner[future.key], results, strict=True)


# --- the results file -------------------------------------------------------------------------


def read_results(path: Path) -> tuple[list[dict[str, Any]], bool]:
    """The rows of a JSON Lines file and whether it was clean (False: a torn or bad line)."""
    if not path.exists():
        return [], True
    rows, clean = [], True
    with path.open("rb") as fh:
        data = fh.read()
    for line in data.split(b"\n"):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            clean = False
            continue
        if isinstance(row, dict) and {"chunk", "scenario", "solver"} <= row.keys():
            rows.append(row)
        else:
            clean = False
    if data and not data.endswith(b"\n"):
        clean = False
    return rows, clean


def append_rows(path: Path, rows: Iterable[dict[str, Any]]) -> None:
    """Append rows as JSON Lines in one write, then flush and fsync."""
    text = "".join(json.dumps(r, sort_keys=True, allow_nan=False) + "\n" for r in rows)
    with path.open("a", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())


def rewrite_rows(path: Path, rows: Iterable[dict[str, Any]]) -> None:
    """Replace the file atomically with exactly these rows."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.unlink(missing_ok=True)
    append_rows(tmp, rows)
    os.replace(tmp, path)


def complete_chunks(
    rows: Sequence[dict[str, Any]], expected: dict[int, set[tuple[str, str]]]
) -> set[int]:
    """Chunks whose rows are exactly the expected (scenario, solver) pairs, each once."""
    seen: dict[int, list[tuple[str, str]]] = defaultdict(list)
    for r in rows:
        seen[r["chunk"]].append((r["scenario"], r["solver"]))
    return {
        c
        for c, keys in seen.items()
        if c in expected and len(keys) == len(expected[c]) and set(keys) == expected[c]
    }


def resume_rows(path: Path, expected: dict[int, set[tuple[str, str]]]) -> set[int]:
    """Keep the complete chunks of a results file (rewriting it if anything else is there)."""
    rows, clean = read_results(path)
    done = complete_chunks(rows, expected)
    kept = [r for r in rows if r["chunk"] in done]
    if not clean or len(kept) != len(rows):
        rewrite_rows(path, kept)
    return done


def clear_campaign(directory: Path) -> None:
    """Remove a campaign folder (to start afresh); refuse a folder that is not a campaign's."""
    import shutil

    if not directory.exists():
        return
    if not (directory / MANIFEST).exists() and any(directory.iterdir()):
        raise InputError("out", f"{directory} is not a campaign folder; refusing to clear it")
    shutil.rmtree(directory)


def check_manifest(directory: Path, spec: CampaignSpec) -> None:
    """Write the manifest, or refuse (InputError) if the directory holds another spec."""
    path = directory / MANIFEST
    wanted = spec.to_dict()
    found = None
    if path.exists():
        try:
            found = json.loads(path.read_text())
        except json.JSONDecodeError:
            # torn by a kill while it was written: harmless while no result exists
            if (directory / RESULTS).exists():
                raise InputError("manifest", f"{path} is not valid JSON") from None
    if found is not None:
        if not isinstance(found, dict) or found.get("spec") != wanted:
            raise InputError(
                "spec",
                f"{directory} holds a different campaign; use another --out or delete it",
            )
        return
    from datetime import UTC, datetime

    manifest = {"spec": wanted, "created_utc": datetime.now(UTC).isoformat(timespec="seconds")}
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)


# --- chunks of scenarios ----------------------------------------------------------------------


def scenario_ids(scenarios: Sequence[Any]) -> list[str]:
    """Stable ids: position in the campaign and the scenario's name."""
    return [f"{i:05d}-{s.name}" for i, s in enumerate(scenarios)]


def make_tasks(spec: CampaignSpec, scenarios: Sequence[Any]) -> list[ChunkTask]:
    """Cut the scenarios into chunks of `spec.chunk_size`."""
    ids = scenario_ids(scenarios)
    k = spec.chunk_size
    return [
        ChunkTask(
            index=j,
            scenario_ids=tuple(ids[i : i + k]),
            scenarios=tuple(scenarios[i : i + k]),
            solvers=spec.solvers,
            truth=spec.truth,
            spaces=spec.spaces,
        )
        for j, i in enumerate(range(0, len(scenarios), k))
    ]


def expected_keys(tasks: Sequence[ChunkTask]) -> dict[int, set[tuple[str, str]]]:
    """The (scenario, solver) pairs each chunk must produce."""
    return {t.index: {(s, v) for s in t.scenario_ids for v in t.row_solvers} for t in tasks}


def sort_rows(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows in campaign order, independent of completion order."""
    return sorted(rows, key=lambda r: (r["chunk"], r["scenario"], r["solver"]))


def progress_bar(total: int, initial: int, enabled: bool):
    """A tqdm bar over chunks on stderr (silent when disabled)."""
    from tqdm import tqdm

    return tqdm(
        total=total, initial=initial, unit="chunk", disable=not enabled, file=sys.stderr,
        desc="campaign",
    )


def execute(
    spec: CampaignSpec,
    scenarios: Sequence[Any],
    directory: Path,
    fn: Callable[[ChunkTask], list[dict[str, Any]]],
    *,
    workers: int | None = None,
    dask: str | None = None,
    max_chunks: int | None = None,
    progress: bool = False,
) -> tuple[list[dict[str, Any]], bool]:
    """Run the missing chunks of a campaign into `directory`; return (rows, complete).

    `fn` maps a ChunkTask to its rows (each with at least scenario and solver); the runner
    adds the chunk index. `max_chunks` stops after that many new chunks (a partial run).
    """
    spec.validate()
    directory.mkdir(parents=True, exist_ok=True)
    check_manifest(directory, spec)
    tasks = make_tasks(spec, scenarios)
    expected = expected_keys(tasks)
    path = directory / RESULTS
    done = resume_rows(path, expected)
    pending = [t for t in tasks if t.index not in done]
    if max_chunks is not None:
        pending = pending[: max(0, max_chunks)]
    with progress_bar(len(tasks), len(done), progress) as bar:
        for task, rows in map_chunks(fn, pending, workers=workers, dask=dask):
            append_rows(path, [{**r, "chunk": task.index} for r in rows])
            done.add(task.index)
            bar.update(1)
    rows, _ = read_results(path)
    return sort_rows(rows), len(done) == len(tasks)


DEFAULT_RANDOM = 24
DEFAULT_SECTION3 = 16


def default_spec(n_random: int | None = None, seed: int = 0, n_section3: int | None = None,
                 name: str = "default") -> CampaignSpec:
    """The campaign of `xcheck run`: random scenarios of the general and the section3 family
    (the one Basilisk expresses) and the edge-case library; the analytic solver and Basilisk
    against the oracle, and the analytic solution spaces against the sampling oracle (sized
    to finish in under two minutes on 2 cores)."""
    n = DEFAULT_RANDOM if n_random is None else n_random
    n3 = DEFAULT_SECTION3 if n_section3 is None else n_section3
    sources = [Source("random", {"n": n, "seed": seed}) if n else None,
               Source("random", {"n": n3, "seed": seed, "family": "section3"}) if n3 else None,
               Source("edge_cases")]
    return CampaignSpec(name, tuple(s for s in sources if s is not None),
                        ("analytic", "basilisk"), spaces=("analytic",))


ACCEPTANCE_RANDOM = 2000
ACCEPTANCE_SECTION3 = 500


def acceptance_spec(seed: int = 0) -> CampaignSpec:
    """The acceptance campaign (issue 4): 2000 random scenarios, 500 of the section3 family
    and the edge-case library, judged as `xcheck run` judges them."""
    return default_spec(ACCEPTANCE_RANDOM, seed, ACCEPTANCE_SECTION3, name="acceptance")


# --- scenarios, solvers, verdicts -------------------------------------------------------------

# `worse` points at the candidate; a candidate that fails where the truth answers does too.
DISAGREEMENTS = ("worse", "solver_error")
_SOLVERS: dict[str, Any] = {}


def solver_by_name(name: str) -> Any:
    """The solver called `name` (built-in or module:function), built once per process."""
    if name not in _SOLVERS:
        from comparisons.solvers import registry

        _SOLVERS[name] = registry.get(name)
    return _SOLVERS[name]


def build_scenarios(spec: CampaignSpec) -> list[Any]:
    """The campaign's scenarios, source by source, deterministic for a given spec."""
    from comparisons import edge_cases, generators, scenario

    out: list[Any] = []
    for i, src in enumerate(spec.sources):
        o = src.options
        try:
            if src.kind == "random":
                out += generators.random_scenarios(int(o["n"]), seed=int(o.get("seed", 0)),
                                                   family=str(o.get("family", "general")))
            elif src.kind == "edge_cases":
                out += edge_cases.library()[:: int(o.get("stride", 1))]
            elif src.kind == "figure2":
                out += generators.figure2_grid(int(o["n_beta"]), int(o.get("n_delta",
                                                                          o["n_beta"])))
            elif src.kind == "k_sweep":
                K = [k / max(int(o["n"]) - 1, 1) for k in range(int(o["n"]))]
                out += generators.k_sweep(float(o["A"]), float(o["B"]), float(o["C"]), K)
            elif src.kind == "files":
                out += [scenario.load(p) for p in o["paths"]]
            else:
                raise InputError(f"sources[{i}].kind", f"unknown source kind {src.kind!r}")
        except (KeyError, TypeError) as exc:
            raise InputError(f"sources[{i}]", f"bad options {o!r} for {src.kind} ({exc})") from None
    if not out:
        raise InputError("sources", "the campaign has no scenarios")
    return out


def solve_safely(name: str, scenarios: list[Any]) -> list[Any]:
    """Solve with the named solver; an exception becomes a failed Solution per scenario."""
    from comparisons.solvers import Solution

    try:
        solutions = list(solver_by_name(name).solve(scenarios))
    except Exception as exc:  # a solver bug must cost its rows, not the campaign
        return [Solution("failed", message=f"{type(exc).__name__}: {exc}") for _ in scenarios]
    if len(solutions) != len(scenarios):
        message = f"{name} returned {len(solutions)} solutions for {len(scenarios)} scenarios"
        return [Solution("failed", message=message) for _ in scenarios]
    return solutions


def _solve_indexed(task: tuple[str, int, tuple[Any, ...]]) -> list[Any]:
    name, _, scenarios = task
    return solve_safely(name, list(scenarios))


def solve_parallel(
    name: str,
    scenarios: Sequence[Any],
    *,
    workers: int | None = None,
    dask: str | None = None,
    chunk_size: int = 8,
) -> list[Any]:
    """Solutions of the named solver for every scenario, in order, solved chunk by chunk on
    the local pool or a Dask cluster (see map_chunks)."""
    tasks = [(name, i, tuple(scenarios[i : i + chunk_size]))
             for i in range(0, len(scenarios), chunk_size)]
    done = dict((t[1], sols) for t, sols in map_chunks(_solve_indexed, tasks, workers=workers,
                                                         dask=dask))
    return [s for i in sorted(done) for s in done[i]]


def row_metrics(candidate: Any, truth: Any, m_c: dict[str, Any] | None,
                m_t: dict[str, Any] | None) -> dict[str, float]:
    """The candidate's alignment error, incidence, keep margin, slew and array error (rad),
    and its incidence excess over the truth's and distance to it, from the solution_metrics
    of both (m_c, m_t; None: no valid attitude)."""
    from comparisons import metrics

    if m_c is None:
        return {}
    keep = [d["margin_rad"] for d in m_c["requirements"] if d["kind"] in ("keep_in", "keep_out")]
    out = {
        "alignment_rad": m_c["alignment_rad"],
        "incidence_rad": m_c["incidence_rad"],
        "keep_margin_rad": min(keep) if keep else None,
        "slew_rad": m_c["slew_rad"],
        "array_error_rad": m_c.get("array_error_rad"),
    }
    if m_t is not None and m_c["incidence_rad"] is not None:
        out["incidence_excess_rad"] = m_c["incidence_rad"] - m_t["incidence_rad"]
        out["distance_to_truth_rad"] = metrics.attitude_distance(candidate.RN, truth.RN)
    return {k: v for k, v in out.items() if v is not None}


def verdict_row(sid: str, solver: str, v: Any, metrics: dict[str, float],
                seconds: float, truth_seconds: float, message: str) -> dict[str, Any]:
    """One results row (the runner adds the chunk index)."""
    return {
        "scenario": sid,
        "solver": solver,
        "verdict": v.to_dict(),
        "disagreement": v.outcome in DISAGREEMENTS,
        "severity": abs(v.amount) if v.amount is not None else 0.0,
        "metrics": metrics,
        "seconds": float(seconds),
        "truth_seconds": float(truth_seconds),
        "message": message,
    }


def space_metrics(v: Any) -> dict[str, float]:
    """Worst Hausdorff distance and symmetric difference (rad) over a spaces verdict's levels."""
    levels = v.details.get("levels", [])
    out = {}
    for key in ("hausdorff_rad", "symmetric_difference_rad", "extremum_error"):
        values = [d[key] for d in levels if isinstance(d.get(key), int | float)]
        if values:
            out[key] = max(values)
    return out


def evaluate_chunk(task: ChunkTask) -> list[dict[str, Any]]:
    """Solve a chunk with the truth and every candidate; one row per scenario x candidate,
    plus one per scenario x candidate of `task.spaces` judging its arcs against sampling."""
    from comparisons import verdict

    scenarios = list(task.scenarios)
    truths = solve_safely(task.truth, scenarios)
    m_truths = [verdict.solution_metrics(sc, t) for sc, t in zip(scenarios, truths, strict=True)]
    sampled = solve_safely("sampling", scenarios) if task.spaces else []
    rows = []
    for name in task.solvers:
        solutions = solve_safely(name, scenarios)
        for i, (sid, sc, cand) in enumerate(zip(task.scenario_ids, scenarios, solutions,
                                                 strict=True)):
            m_c, m_t = verdict.solution_metrics(sc, cand), m_truths[i]
            v = verdict.judge_metrics(sc, cand, truths[i], m_c, m_t)
            rows.append(verdict_row(sid, name, v, row_metrics(cand, truths[i], m_c, m_t),
                                    cand.seconds, truths[i].seconds, cand.message))
            if name in task.spaces:
                v = verdict.judge_spaces(sc, cand, sampled[i])
                rows.append(verdict_row(sid, name + SPACES_SUFFIX, v, space_metrics(v),
                                        cand.seconds, sampled[i].seconds, cand.message))
    return [sanitise(r) for r in rows]


def sanitise(value: Any) -> Any:
    """JSON-safe copy: non-finite floats become None (JSON has no NaN)."""
    if isinstance(value, dict):
        return {k: sanitise(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [sanitise(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_reproducers(
    directory: Path, rows: Sequence[dict[str, Any]], scenarios: Sequence[Any]
) -> dict[str, str]:
    """One scenario file per disagreement under reproducers/<solver>/, named by scenario id.

    Returns "scenario|solver" -> path relative to `directory`.
    """
    from dataclasses import replace

    from comparisons import verdict

    by_id = dict(zip(scenario_ids(scenarios), scenarios, strict=True))
    fields_of = verdict.Verdict.__dataclass_fields__
    written = {}
    for r in rows:
        if not r["disagreement"]:
            continue
        known = {k: r["verdict"][k] for k in fields_of if k in r["verdict"]}
        v = verdict.Verdict(**{**known, "scenario": r["scenario"]})
        scenario = replace(by_id[r["scenario"]], name=r["scenario"])
        path = verdict.write_reproducer(scenario, v, directory / "reproducers" / r["solver"])
        written[f"{r['scenario']}|{r['solver']}"] = str(path.relative_to(directory))
    return written


def run_campaign(
    spec: CampaignSpec,
    directory: Path,
    *,
    workers: int | None = None,
    dask: str | None = None,
    max_chunks: int | None = None,
    progress: bool = False,
) -> CampaignResult:
    """Run (or resume) a campaign into `directory`: results, summary, reproducers."""
    spec.validate()
    for name in (spec.truth, *spec.solvers):
        solver_by_name(name)  # unknown names fail here, before any work
    scenarios = build_scenarios(spec)
    rows, complete = execute(spec, scenarios, directory, evaluate_chunk, workers=workers,
                             dask=dask, max_chunks=max_chunks, progress=progress)
    summary = summarise(rows, spec, complete)
    summary["reproducers"] = write_reproducers(directory, rows, scenarios)
    write_summary(directory, summary)
    return CampaignResult(directory, rows, summary, complete)


# --- summaries --------------------------------------------------------------------------------


def percentile(values: Sequence[float], p: float) -> float:
    """The p-th percentile (linear interpolation between order statistics)."""
    ordered = sorted(values)
    if not ordered:
        return math.nan
    pos = (len(ordered) - 1) * p / 100.0
    lo, hi = math.floor(pos), math.ceil(pos)
    return ordered[lo] + (ordered[hi] - ordered[lo]) * (pos - lo)


def numeric_metrics(metrics: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """Flatten the finite numeric scalars of a (nested) metrics dict to dotted names."""
    flat: dict[str, float] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(numeric_metrics(value, name + "."))
        elif isinstance(value, int | float) and not isinstance(value, bool):
            if math.isfinite(value):
                flat[name] = float(value)
    return flat


def worst_first(row: dict[str, Any]) -> tuple[bool, int, float]:
    """Sort key of disagreements: a higher-priority level first (the tie-break and the array
    angle after every requirement), then the larger amount."""
    v = row["verdict"]
    tie_break = v.get("level_name") == "tie-break"
    level = v.get("level")
    rank = -1 if level is None or tie_break else level
    return tie_break, rank, -float(row.get("severity", 0.0))


def summarise(
    rows: Sequence[dict[str, Any]], spec: CampaignSpec, complete: bool
) -> dict[str, Any]:
    """Verdict counts per solver, metric percentiles per solver, and the worst cases.

    The worst cases of a solver are its disagreements ranked by `worst_first`.
    """
    by_solver: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        by_solver[r["solver"]].append(r)
    solvers = {}
    for solver in spec.row_solvers:
        mine = by_solver.get(solver, [])
        values: dict[str, list[float]] = defaultdict(list)
        for r in mine:
            for name, v in numeric_metrics(r.get("metrics", {})).items():
                values[name].append(v)
            values["seconds"].append(float(r.get("seconds", 0.0)))
        worst = sorted((r for r in mine if r["disagreement"]), key=worst_first)[:WORST_PER_SOLVER]
        solvers[solver] = {
            "rows": len(mine),
            "verdicts": dict(sorted(Counter(r["verdict"]["outcome"] for r in mine).items())),
            "disagreements": sum(1 for r in mine if r["disagreement"]),
            "percentiles": {
                name: {f"p{p}": percentile(v, p) for p in PERCENTILES}
                for name, v in sorted(values.items())
            },
            "worst": [
                {
                    "scenario": r["scenario"],
                    "verdict": r["verdict"]["outcome"],
                    "severity": r.get("severity", 0.0),
                    "level": r["verdict"].get("level_name", ""),
                    "reason": r["verdict"].get("reason", ""),
                }
                for r in worst
            ],
        }
    return {
        "campaign": spec.name,
        "complete": complete,
        "scenarios": len({r["scenario"] for r in rows}),
        "rows": len(rows),
        "solvers": solvers,
    }


def write_summary(directory: Path, summary: dict[str, Any]) -> None:
    """summary.json (everything) and summary.csv (one line per solver and verdict kind)."""
    (directory / "summary.json").write_text(
        json.dumps(summary, indent=2, sort_keys=True, default=_json_default) + "\n"
    )
    kinds = sorted({k for s in summary["solvers"].values() for k in s["verdicts"]})
    metric_names = sorted({m for s in summary["solvers"].values() for m in s["percentiles"]})
    header = ["solver", "rows", "disagreements", *kinds]
    header += [f"{m}.p{p}" for m in metric_names for p in PERCENTILES]
    with (directory / "summary.csv").open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for solver, s in summary["solvers"].items():
            line = [solver, s["rows"], s["disagreements"]]
            line += [s["verdicts"].get(k, 0) for k in kinds]
            line += [
                s["percentiles"].get(m, {}).get(f"p{p}", "") for m in metric_names
                for p in PERCENTILES
            ]
            writer.writerow(line)


def _json_default(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
