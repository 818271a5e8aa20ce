"""Set-up run in the local worker processes of a campaign: the process pool's initializer
(`pool_setup`) and the preload of a `local:N` Dask cluster (`dask_setup`, `dask_teardown`;
executors.DASK_CONFIG preloads this module, also into workers that the nanny restarts); the
analytic kernels' load (`load_kernels`), so that no row's `seconds` holds it; the candidates
solved one scenario per call (`SOLVED_ALONE`), so that a row's `seconds` is its own."""

from __future__ import annotations

import atexit
import gc
import signal
import sys
from functools import cache

SWITCH_INTERVAL = 0.05
"""Seconds (CPython's default is 0.005) a thread may hold the GIL while another waits for it.
A Dask worker runs its task in one thread while its event loop wakes in another (ticks,
heartbeats, monitors); a longer interval means fewer forced switches away from the oracle.
Interleaved campaign rounds: 0.8 to 9 % less task-thread CPU per scenario in five of six
pairs (docs/performance.md)."""


SOLVED_ALONE = frozenset({"analytic"})
"""Candidates a campaign calls once per scenario. The analytic solver answers a batch in one
vectorised call and reports the batch's mean time per scenario; alone, a row's `seconds` is
the time of that scenario's own call (a scenario alone gives the bits it gives inside a
batch: tests/analytic/test_reference.py). The other built-in solvers time each scenario
themselves."""


@cache
def load_kernels() -> None:
    """Compile (first run) or load from numba's cache every analytic kernel a campaign calls,
    with the signatures it calls them with: the analytic solver on the built-in edge cases.
    Once per process; a chunk calls it before it times a SOLVED_ALONE candidate (a worker
    loading the kernels inside its first timed call made that scenario's `seconds` about
    0.5 s)."""
    from comparisons import edge_cases
    from comparisons.solvers import registry

    registry.get("analytic").solve(edge_cases.library())


def load_set_kernels() -> None:
    """Compile (first run) or load the one-thread kernels of analytic's set operations (the
    power and keep-out spaces, intersection, compaction, Eq. 38, unit vectors, DCM checks) as
    the figures and the spaces call them. On a cold cache `executors.warm_kernels` runs this
    in a second process while its own compiles the large kernel (`load_kernels`), so that the
    two compiles share the machine's cores instead of following each other."""
    import numpy as np

    import analytic
    from analytic import inputs
    from analytic.choice import closest_to

    x, K = np.linspace(-1.0, 1.0, 4), np.full(4, 0.5)
    Psi = analytic.power_space(x, -x, x, K)
    Theta = analytic.keepout_space(-x, x, x, K)
    closest_to(Psi, Psi.intersection(Theta))
    closest_to(Psi, Theta.compact())
    inputs.unit_vectors(np.ones((2, 3)), "v")
    inputs.dcm(np.stack([np.eye(3)] * 2))


def pool_setup() -> None:
    """The pool's initializer: freeze the garbage collector when the worker exits.

    A worker that has run the oracle holds CasADi, cvxpy and IPOPT objects; collecting them
    one last time at interpreter exit took 0.7 s per pool (measured: shutdown of 2 workers
    0.75 s, frozen 0.07 s), which the campaign's wall time pays. Frozen objects are still
    freed by reference counting; the process is exiting either way."""
    atexit.register(gc.freeze)


def dask_setup(worker: object) -> None:
    """Dask's preload hook, called once when the worker starts: the switch interval, and
    Ctrl-C ignored. A terminal sends SIGINT to the whole process group; the worker then
    leaves it to its cluster's owner (the campaign runner, `xcheck cluster`), which closes
    it, instead of dying mid-chunk with tracebacks from every worker and nanny."""
    sys.setswitchinterval(SWITCH_INTERVAL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def dask_teardown(worker: object) -> None:
    """Dask's preload hook at worker close: freeze the collector, as `pool_setup` does (closing
    a cluster of 2 workers that ran the oracle: 0.91 s, frozen 0.09 s)."""
    gc.freeze()
