"""`xcheck regress`: the fixed regression campaign against the committed baseline.
"""

from __future__ import annotations

import argparse
import json
import sys
from contextlib import redirect_stdout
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
    p.add_argument("--json", action="store_true",
                   help="print the verdicts changed and the metrics drifted as JSON on stdout "
                   "(schema: comparisons/schemas/regress-output.schema.json); the lines go "
                   "to stderr")
    add_execution(p, resumable=False)
    return p


def run(args: argparse.Namespace) -> int:
    """The regression campaign against the committed baseline."""
    from comparisons import regress

    spec = regress.REGRESSION_SPEC
    baseline = args.baseline if args.baseline is not None else regress.BASELINE
    directory = out_folder(args, spec.name)
    found = None
    with redirect_stdout(sys.stderr if args.json else sys.stdout):  # --json: stdout is JSON
        result = regress.run(directory, workers=args.workers, dask=args.dask,
                             progress=not args.quiet)
        if args.update:
            path = regress.save_baseline(regress.verdict_table(result.records), spec, baseline,
                                         regress.metric_table(result.records))
            print(f"baseline rewritten: {path} and {path.with_name(regress.METRICS_FILE)}")
            code = EXIT_OK
        else:
            found = regress.comparison(result.records, spec, baseline)
            changes, drifts = regress.comparison_lines(found)
            for line in changes + drifts:
                print(line)
            print(f"{len(changes)} verdicts changed, {len(drifts)} metrics drifted beyond "
                  f"their thresholds against {baseline}")
            code = EXIT_DISAGREE if changes or drifts else EXIT_OK
    if args.json:
        print(json.dumps(regress.output(found, directory, baseline, code), indent=2,
                         allow_nan=False))
    return code
