"""`xcheck run`: the default campaign (or the acceptance one), the paper's figures and the
Markdown report.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from comparisons.campaign import (
    ACCEPTANCE_RANDOM,
    ACCEPTANCE_SECTION3,
    DEFAULT_RANDOM,
    DEFAULT_SECTION3,
)
from comparisons.commands.campaign import campaign_exit, print_summary, write_campaign_report
from comparisons.commands.options import (
    SECTION3_HELP,
    add_execution,
    count,
    out_folder,
)
from comparisons.errors import InputError


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `run` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "run", help="the default campaign (random and edge cases) and its report",
        description="Run the default campaign: random scenarios plus the edge-case library, "
        "the analytic solver and Basilisk against the oracle, and the analytic solution "
        "spaces against the sampling oracle; write results, summary, reproducers, the "
        "paper's Figures 2, 4 and 5 and a Markdown report to runs/default/.",
    )
    p.add_argument("--random", type=count, default=None, metavar="N",
                   help="random scenarios of the general family (default: "
                   f"{DEFAULT_RANDOM})")
    p.add_argument("--section3", type=count, default=None, metavar="N",
                   help=f"{SECTION3_HELP} (default: {DEFAULT_SECTION3})")
    p.add_argument("--seed", type=int, default=0, help="seed of the random scenarios (0)")
    p.add_argument("--acceptance", action="store_true",
                   help=f"the acceptance campaign instead: {ACCEPTANCE_RANDOM} random, "
                   f"{ACCEPTANCE_SECTION3} section3 and the edge cases, into "
                   "runs/acceptance/ (about 10 minutes here)")
    p.add_argument("--no-figures", action="store_true",
                   help="leave the paper's Figures 2, 4 and 5 out of the report")
    add_execution(p)
    return p


def run(args: argparse.Namespace) -> int:
    """The default campaign and its report."""
    from comparisons import campaign

    if args.acceptance and (args.random is not None or args.section3 is not None):
        raise InputError("--acceptance", "has its own sizes: drop --random and --section3")
    spec = (campaign.acceptance_spec(args.seed) if args.acceptance
            else campaign.default_spec(args.random, args.seed, args.section3))
    directory = out_folder(args, spec.name)
    if args.fresh:
        campaign.clear_campaign(directory)
    result = campaign.run_campaign(spec, directory, workers=args.workers, dask=args.dask,
                                   progress=not args.quiet)
    print_summary(result, directory)
    pictures: list[Path] = []
    if not args.no_figures:
        from comparisons.report import figures

        drawn = figures.make_figures(directory / "figures", workers=args.workers)
        pictures = [p.relative_to(directory) for p in drawn]
    write_campaign_report(result, spec, directory, pictures)
    return campaign_exit(result)
