"""`xcheck cluster`: a local Dask cluster kept up for many campaigns, TLS by default.

A Dask scheduler runs whatever its clients send: whoever can connect can run code as the
cluster's user. So the cluster speaks TLS with credentials generated at its start
(`Security.temporary`), written with its address to an address file readable by its owner
only; a campaign joins with `--dask FILE`. Plain TCP only with `--insecure`.
"""

from __future__ import annotations

import argparse
import os
import signal
import tempfile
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
                   help="write the scheduler's address and the cluster's TLS credentials to FILE, "
                   "readable by you only (in one rename, so a script polling for FILE reads it "
                   "whole; removed at the stop; default: a new private temporary folder); "
                   "campaigns join with --dask FILE")
    p.add_argument("--dashboard", action="store_true",
                   help="also serve Dask's dashboard on 127.0.0.1:8787 (default: none)")
    p.add_argument("--insecure", action="store_true",
                   help="plain TCP without authentication: any local user can connect and run "
                   "code on the workers (default: TLS with credentials made for this cluster)")
    return p


def write_private(path: Path, text: str) -> None:
    """Write `path` readable and writable by its owner only, in one rename (whole or absent
    for a script that polls for it); InputError naming `address-file` when it cannot."""
    partial = path.with_name(path.name + ".partial")
    try:
        partial.unlink(missing_ok=True)
        fd = os.open(partial, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(partial, path)
    except OSError as exc:
        raise InputError("address-file", f"cannot write {path}: {exc.strerror}") from None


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
        with campaign.local_cluster(args.workers, args.port, secure=not args.insecure,
                                    dashboard=args.dashboard) as cluster:
            address = cluster.scheduler_address
            if path is None:  # the credentials go somewhere only this user can read
                path = Path(tempfile.mkdtemp(prefix="xcheck-cluster-")) / "address"
            secret = "" if args.insecure else campaign.credentials(cluster.security)
            write_private(path, address + "\n" + secret)
            print(f"Dask cluster of {args.workers} workers at {address}; run campaigns with "
                  f"--dask {path}; Ctrl-C stops it", flush=True)
            try:
                while True:
                    time.sleep(3600)
            except KeyboardInterrupt:
                print("stopping the cluster", flush=True)
            finally:
                path.unlink(missing_ok=True)
                if args.address_file is None:
                    path.parent.rmdir()
    finally:
        signal.signal(signal.SIGTERM, previous)
    return EXIT_OK
