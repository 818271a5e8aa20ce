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
        "regress", help="compare a fixed campaign's verdicts and metrics with the committed "
        "baseline",
        description="Run the fixed regression campaign and compare every verdict and every "
        "row metric with tests/comparisons/baseline/ (verdicts.json, metrics.json; each "
        "metric's threshold in comparisons.regress.THRESHOLDS); exit 1 with one line per "
        "change or drift.",
    )
    p.add_argument("--update", action="store_true",
                   help="rewrite the baseline with the current verdicts and metrics "
                   "(deliberately)")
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
        path = regress.save_baseline(regress.verdict_table(result.records), spec, baseline,
                                     regress.metric_table(result.records))
        print(f"baseline rewritten: {path} and {path.with_name(regress.METRICS_FILE)}")
        return EXIT_OK
    changes, drifts = regress.compare_all(result.records, spec, baseline)
    for line in changes + drifts:
        print(line)
    print(f"{len(changes)} verdicts changed, {len(drifts)} metrics drifted beyond their "
          f"thresholds against {baseline}")
    return EXIT_DISAGREE if changes or drifts else EXIT_OK
