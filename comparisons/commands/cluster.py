"""`xcheck cluster`: a local Dask cluster kept up for many campaigns.
"""

from __future__ import annotations

import argparse
import os
import signal
import time
from pathlib import Path
from typing import Any

from comparisons.commands.options import (
    EXIT_OK,
    count,
    positive_int,
)
from comparisons.errors import InputError


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `cluster` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "cluster", help="keep a local Dask cluster up for many campaigns",
        description="Start a local Dask cluster (one thread per worker process, the workers' "
        "settings of local:N) and keep it up until Ctrl-C or SIGTERM. Campaigns run on it with "
        "--dask ADDRESS: they skip the cluster's start (a second or two), and after the first "
        "one the workers have their imports done and their solvers built.",
    )
    p.add_argument("--workers", type=positive_int, default=2,
                   help="worker processes (default 2)")
    p.add_argument("--port", type=count, default=8786,
                   help="the scheduler's port on 127.0.0.1 (default 8786, Dask's; 0: any free)")
    p.add_argument("--address-file", type=Path, metavar="FILE",
                   help="also write the scheduler's address to FILE (in one rename, so a script "
                   "polling for FILE reads it whole; removed at the stop)")
    return p


def run(args: argparse.Namespace) -> int:
    """Keep a local Dask cluster up until SIGINT or SIGTERM (campaign.local_cluster)."""
    from comparisons import campaign

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    path = args.address_file
    if path is not None and not path.parent.is_dir():
        raise InputError("address-file", f"no such folder: {path.parent}")
    previous = signal.signal(signal.SIGTERM, stop)
    try:
        with campaign.local_cluster(args.workers, args.port) as cluster:
            address = cluster.scheduler_address
            if path is not None:
                try:  # whole or absent for a script that polls for it
                    partial = path.with_name(path.name + ".partial")
                    partial.write_text(address + "\n", encoding="utf-8")
                    os.replace(partial, path)
                except OSError as exc:
                    raise InputError("address-file", f"cannot write {path}: {exc.strerror}") \
                        from None
            print(f"Dask cluster of {args.workers} workers at {address}; run campaigns with "
                  f"--dask {address}; Ctrl-C stops it", flush=True)
            try:
                while True:
                    time.sleep(3600)
            except KeyboardInterrupt:
                print("stopping the cluster", flush=True)
            finally:
                if path is not None:
                    path.unlink(missing_ok=True)
    finally:
        signal.signal(signal.SIGTERM, previous)
    return EXIT_OK
