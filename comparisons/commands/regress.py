"""`xcheck regress`: the fixed regression campaign against the committed baseline.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from comparisons.commands.options import (
    EXIT_DISAGREE,
    EXIT_OK,
    add_execution,
    out_folder,
)


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `regress` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "regress", help="compare a fixed campaign's verdicts with the committed baseline",
        description="Run the fixed regression campaign and compare every verdict with "
        "tests/comparisons/baseline/; exit 1 with a diff when any changed.",
    )
    p.add_argument("--update", action="store_true",
                   help="rewrite the baseline with the current verdicts (deliberately)")
    p.add_argument("--baseline", type=Path, default=None, help="baseline folder")
    add_execution(p, resumable=False)
    return p


def run(args: argparse.Namespace) -> int:
    """The regression campaign against the committed baseline."""
    from comparisons import regress

    spec = regress.REGRESSION_SPEC
    baseline = args.baseline if args.baseline is not None else regress.BASELINE
    directory = out_folder(args, spec.name)
    result = regress.run(directory, workers=args.workers, dask=args.dask,
                         progress=not args.quiet)
    if args.update:
        path = regress.save_baseline(regress.verdict_table(result.records), spec, baseline)
        print(f"baseline rewritten: {path}")
        return EXIT_OK
    changes = regress.compare(result.records, spec, baseline)
    for line in changes:
        print(line)
    print(f"{len(changes)} verdicts changed against {baseline}")
    return EXIT_DISAGREE if changes else EXIT_OK
