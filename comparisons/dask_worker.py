"""Set-up run in every worker process of a `local:N` Dask cluster (campaign.DASK_CONFIG
preloads this module, also into workers that the nanny restarts)."""

from __future__ import annotations

import sys

SWITCH_INTERVAL = 0.05
"""Seconds (CPython's default is 0.005) a thread may hold the GIL while another waits for it.
A Dask worker runs its task in one thread while its event loop wakes in another (ticks,
heartbeats, monitors); a longer interval means fewer forced switches away from the oracle.
Interleaved campaign rounds: 0.8 to 9 % less task-thread CPU per scenario in five of six
pairs (docs/performance.md)."""


def dask_setup(worker: object) -> None:
    """Dask's preload hook: called once when the worker starts."""
    sys.setswitchinterval(SWITCH_INTERVAL)
