"""Where chunks run: in this process, on a local process pool, or on a Dask cluster (a
`local:N` cluster started for the campaign, or a scheduler address), with one numerical
thread per local worker process.
"""

from __future__ import annotations

import functools
import multiprocessing
import os
import signal
import socket
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import ExitStack, contextmanager
from typing import Any, TextIO

from comparisons.campaign.worker import load_kernels, load_set_kernels, pool_setup
from comparisons.errors import InputError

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
    "distributed.worker.preload": ["comparisons.campaign.worker"],
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.scheduler.work-stealing": False,
}
"""Settings of a `local:N` Dask cluster: the worker environment (also for workers the nanny
restarts), no statistical profiler (it samples every worker thread every 10 ms), the worker
set-up of `comparisons.campaign.worker` (a longer GIL switch interval, a quick exit), and fewer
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


WORKER_UNSET = ("MALLOC_TRIM_THRESHOLD_",)
"""Variables no local worker inherits (glibc's defaults: see WORKER_ENV), even when the
runner's own environment has them (Dask's pre-spawn default is one such value; a clean
clone's test run once had it in the runner's environment, by a path not yet traced)."""


@contextmanager
def worker_environment(env: dict[str, str] = WORKER_ENV) -> Iterator[None]:
    """Set `env` and unset WORKER_UNSET in os.environ (seen by processes spawned meanwhile),
    then restore."""
    saved = {k: os.environ.get(k) for k in (*env, *WORKER_UNSET)}
    for key in WORKER_UNSET:
        os.environ.pop(key, None)
    os.environ.update(env)
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


COMPILE_SECONDS = 25
"""About how long the one-thread analytic kernels a campaign runs take to compile on one core
of the reference machine (docs/performance.md); printed in the first run's notice, not used
for timing."""

_kernels_warm = False


def kernels_cached() -> bool:
    """Whether numba's on-disk cache holds a current build of the largest analytic kernel that
    campaigns run (`solve_aligned_serial`: chunks are far below kernels.PARALLEL_MIN): False on
    a machine's first run, after the kernels' source changed, and with a fresh
    NUMBA_CACHE_DIR. numba has no public query for this, so its cache index is read as numba
    reads it (empty when missing, of another numba version, or stale)."""
    from analytic import kernels

    return bool(kernels.solve_aligned_serial._cache._cache_file._load_index())


def warm_kernels(workers: int | None, dask: str | None, notice: TextIO | None = None) -> None:
    """Compile (first run) or load the analytic kernels in this process before the workers of
    a local pool or `local:N` cluster start, so that they load numba's on-disk cache instead
    of each compiling the same kernels at once; with the cache cold, a one-line notice goes
    to `notice` first. Once per process; nothing for a remote scheduler (its workers have
    their own cache). The analytic solver on the built-in edge cases compiles every kernel
    a campaign calls, with the same signatures; on a cold cache a second process compiles
    the set kernels (worker.load_set_kernels: the figures' and the spaces') meanwhile, on the
    other core, so that a first `xcheck run` does not wait for them later."""
    global _kernels_warm
    if _kernels_warm or (dask is not None and parse_dask(dask)[0] != "local"):
        return
    if kernels_cached():
        load_kernels()
    else:
        if notice is not None:
            print(f"compiling kernels (first run only, about {COMPILE_SECONDS} s)",
                  file=notice, flush=True)
        with compiled_beside(load_set_kernels):
            load_kernels()
    _kernels_warm = True


def _ignoring_sigint(compile_: Callable[[], object]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the runner's: it kills this process
    compile_()


@contextmanager
def compiled_beside(compile_: Callable[[], object]) -> Iterator[multiprocessing.Process]:
    """Run the module-level `compile_` in a second, spawned process (same environment, hence
    the same numba cache, and the same output streams) while the body runs here (given the
    process); on exit wait for it. Ctrl-C is left to this process, which kills it on any error
    or interrupt. Its failure costs only time: what it would have cached compiles when first
    called."""
    child = multiprocessing.get_context("spawn").Process(target=_ignoring_sigint,
                                                         args=(compile_,), daemon=True)
    child.start()
    try:
        yield child
    except BaseException:
        child.kill()
        raise
    finally:
        child.join()


def map_chunks(
    fn: Callable[[Any], Any],
    tasks: Sequence[Any],
    *,
    workers: int | None = None,
    dask: str | None = None,
    check: Callable[[], str | None] | None = None,
) -> Iterator[tuple[Any, Any]]:
    """Yield (task, fn(task)) as each task finishes, in completion order.

    workers: processes of the local pool (None: one per core; 0: run in this process).
    dask: a scheduler address, or `local:N` for a `distributed.LocalCluster` of N workers.
    check: run on a remote Dask cluster's worker before each of its tasks (`_run_batch`), so
    also on a worker that joins mid-campaign; a problem it returns there is raised here as an
    InputError naming the worker, never turned into rows (local workers share this process's
    packages and path, so the caller's own check holds for them).
    `fn` and the tasks must be picklable (module-level function, plain data). Local worker
    processes (pool and `local:N`) run with WORKER_ENV: one numerical thread each; the
    analytic kernels are compiled or loaded here before they start (warm_kernels).
    """
    if not tasks:
        return
    warm_kernels(workers, dask)
    if dask is not None:
        yield from _map_dask(fn, tasks, dask, check)
    elif workers == 0:
        for task in tasks:
            yield task, fn(task)
    else:
        context = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                   initializer=pool_setup)
        try:
            with worker_environment():  # the pool starts its processes in submit
                futures = {pool.submit(fn, task): task for task in tasks}
            for future in as_completed(futures):
                yield futures[future], future.result()
        except BaseException:  # an interrupt, an error, the caller gone: nothing more is used
            kill_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def kill_workers(pool: ProcessPoolExecutor) -> None:
    """SIGKILL the pool's worker processes at once. Shutting the pool down cancels only the
    chunks not yet handed to a worker: each worker would first finish its chunk and the one
    queued for it, however long a user's solver hangs in them (Ctrl-C reaches the workers too,
    and an interrupted worker goes on to its queued chunk). A user solver's process ends with
    its worker (solvers.isolated_child). Python 3.11 has no public call for this
    (`ProcessPoolExecutor.kill_workers` comes in 3.14), hence the pool's process table."""
    for process in list((pool._processes or {}).values()):
        process.kill()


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


def scheduler_of(text: str) -> tuple[str, Any]:
    """A scheduler's address and the Security to join it: from an address file of `xcheck
    cluster` (the address on its first line, then the cluster's credentials), else `text` is a
    plain address (no credentials: `tcp://` only)."""
    from pathlib import Path

    path = Path(text)
    if not path.is_file():
        if text.startswith("tls://"):
            raise InputError("dask", "a tls:// scheduler needs its address file: pass --dask "
                             "FILE (the --address-file of xcheck cluster)")
        return text, None
    try:
        address, _, pem = path.read_text(encoding="utf-8").partition("\n")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("dask", f"cannot read the address file {path}: {exc}") from None
    if "-----BEGIN" not in pem:
        return address.strip(), None
    try:
        return address.strip(), client_security(pem)
    except ValueError:
        raise InputError("dask", f"{path} holds no certificate and key") from None


class WorkerUnavailable(Exception):
    """Raised by a Dask task on a worker where the campaign's check found a problem: (worker
    address, problem). Picklable as it is, so that the client receives it as raised."""


def _run_batch(fn: Callable[[Any], Any], check: Callable[[], str | None] | None,
               batch: list[Any]) -> list[Any]:
    """The chunks of one Dask task, after `check` (None: no check) passes on this worker."""
    problem = check() if check is not None else None
    if problem:
        from distributed import get_worker

        raise WorkerUnavailable(get_worker().address, problem)
    return [fn(task) for task in batch]


def _distributed() -> Any:
    """The `distributed` package, or an InputError naming `dask` when it is not installed."""
    try:
        import distributed
    except ImportError as exc:  # the dask extra is optional
        raise InputError("dask", "dask[distributed] is not installed") from exc
    return distributed


NO_HTTP = {"distributed.scheduler.http.routes": [], "distributed.worker.http.routes": []}
"""Dask always opens an HTTP listener on the scheduler and on each worker; without routes it
serves nothing (404 for every path). The dashboard only when asked for."""


def credentials(security: Any) -> str:
    """The PEM text (the certificate, then its key) of a `Security.temporary()`: what a client
    needs to join the cluster."""
    return security.tls_ca_file + security.tls_client_key


def client_security(pem: str) -> Any:
    """A `distributed.security.Security` that joins a cluster whose `credentials` are `pem`."""
    from distributed.security import Security

    begin = pem.index("-----BEGIN", pem.index("-----END"))
    cert, key = pem[:begin], pem[begin:]
    return Security(require_encryption=True, tls_ca_file=cert, tls_client_cert=cert,
                    tls_client_key=key)


@contextmanager
def local_cluster(workers: int, port: int = 0, *, secure: bool = False,
                  dashboard: bool = False) -> Iterator[Any]:
    """A `distributed.LocalCluster` on this machine, closed on exit: `workers` processes of one
    thread each, started with WORKER_ENV and DASK_CONFIG, the scheduler listening on
    127.0.0.1:`port` (0: any free port), the dashboard only if `dashboard`. `secure`: TLS with
    credentials generated for this cluster (`Security.temporary`; the cluster's `security`
    holds them, `credentials` gives their text). `local:N` campaigns start one per campaign;
    `xcheck cluster` keeps one up for many campaigns (no start per campaign, the workers'
    imports and solvers already built)."""
    distributed = _distributed()
    import dask

    if workers < 1:
        raise InputError("workers", f"a local cluster needs at least 1 worker, got {workers}")
    if port:
        _check_port_free(port)
    tls: dict[str, Any] = {}
    if secure:
        from distributed.security import Security

        tls = {"security": Security.temporary(), "protocol": "tls://"}
    config = DASK_CONFIG if dashboard else {**DASK_CONFIG, **NO_HTTP}
    with dask.config.set(config), worker_environment():
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            scheduler_port=port, dashboard_address="127.0.0.1:8787" if dashboard else
            "127.0.0.1:0", worker_dashboard_address="127.0.0.1:0",
            scheduler_kwargs={"dashboard": dashboard}, **tls,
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


def _map_dask(fn: Callable[[Any], Any], tasks: Sequence[Any], address: str,
              check: Callable[[], str | None] | None):
    distributed = _distributed()
    kind, n = parse_dask(address)
    with ExitStack() as stack:
        if kind == "local":
            client = distributed.Client(stack.enter_context(local_cluster(n)))
        else:
            address, security = scheduler_of(kind)
            try:
                client = distributed.Client(address, timeout="10s", security=security)
            except OSError as exc:
                raise InputError("dask", f"cannot reach scheduler {address!r}: {exc}") from None
        stack.callback(client.close)  # before the cluster's close (last in, first out)
        slots = sum(client.nthreads().values()) or 1
        batches = dask_batches(tasks, slots)
        futures = client.map(functools.partial(_run_batch, fn, check if kind != "local"
                                               else None), batches, pure=False)
        owner = {f.key: b for f, b in zip(futures, batches, strict=True)}
        try:
            for future, results in distributed.as_completed(futures, with_results=True):
                yield from zip(owner[future.key], results, strict=True)
        except WorkerUnavailable as exc:
            worker, problem = exc.args
            raise InputError("solver", f"on the Dask worker {worker}: {problem}") from None
