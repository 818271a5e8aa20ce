"""`xcheck run`: the default campaign (or the acceptance one), the two-vector peers that are
installed on a small two-vector campaign beside it, the paper's figures and the Markdown
report.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from comparisons.campaign import (
    ACCEPTANCE_RANDOM,
    ACCEPTANCE_SECTION3,
    DEFAULT_RANDOM,
    DEFAULT_SECTION3,
)
from comparisons.commands.campaign import print_summary
from comparisons.commands.options import (
    EXIT_DISAGREE,
    EXIT_OK,
    SECTION3_HELP,
    add_execution,
    count,
    out_folder,
)
from comparisons.errors import InputError

PEERS = ("orekit", "basilisk-twobody", "wahba-baseline")
"""The two-vector peers (comparisons.peers) `xcheck run` compares when they are installed."""
RUN_TWO_VECTOR = 12
"""Random two-vector problems of `xcheck run`'s peer campaign. The degenerate two-vector cases
(`xcheck campaign --two-vector N`) are left out: the oracle took 93 % of that campaign's time
on them (620 of 668 s of truth on a host at load 22, 25 scenarios against 12 random)."""
PEERS_FOLDER = "peers"
"""The peer campaign's folder inside the run's."""


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `run` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "run", help="the default campaign (random and edge cases) and its report",
        description="Run the default campaign: random scenarios plus the edge-case library, "
        "the analytic solver and Basilisk against the oracle, and the analytic solution "
        "spaces against the sampling oracle; then the installed two-vector peers (Orekit, "
        "Basilisk's two-body law, the Wahba baseline) beside the analytic solver on a small "
        "two-vector campaign; write results, summary, reproducers, the paper's Figures 2, 4 "
        "and 5 and a Markdown report to runs/default/.",
    )
    p.add_argument("--random", type=count, default=None, metavar="N",
                   help="random scenarios of the general family (default: "
                   f"{DEFAULT_RANDOM})")
    p.add_argument("--section3", type=count, default=None, metavar="N",
                   help=f"{SECTION3_HELP} (default: {DEFAULT_SECTION3})")
    p.add_argument("--two-vector", type=count, default=RUN_TWO_VECTOR, metavar="N",
                   help="random two-vector problems of the peer campaign (default: "
                   f"{RUN_TWO_VECTOR})")
    p.add_argument("--seed", type=int, default=0, help="seed of the random scenarios (0)")
    p.add_argument("--acceptance", action="store_true",
                   help=f"the acceptance campaign instead: {ACCEPTANCE_RANDOM} random, "
                   f"{ACCEPTANCE_SECTION3} section3 and the edge cases, into "
                   "runs/acceptance/ (about 10 minutes here)")
    p.add_argument("--no-peers", action="store_true",
                   help="leave the two-vector peer campaign out")
    p.add_argument("--no-figures", action="store_true",
                   help="leave the paper's Figures 2, 4 and 5 out of the report")
    add_execution(p)
    return p


def installed_peers() -> list[str]:
    """The PEERS whose packages are installed (a peer without them says why_not)."""
    from comparisons.solvers import registry

    return [name for name in PEERS if not getattr(registry.get(name), "why_not", "")]


def peers_spec(n_random: int, seed: int) -> Any:
    """The peer campaign: random two-vector problems (comparisons.peers.library without its
    degenerate cases), the analytic solver and the installed peers against the oracle."""
    from comparisons.campaign import CampaignSpec, Source

    source = Source("two_vector", {"n": n_random, "seed": seed, "degenerate": False})
    return CampaignSpec("default-peers", (source,), ("analytic", *installed_peers()))


def run(args: argparse.Namespace) -> int:
    """The default campaign, the peer campaign, the figures and the report."""
    from comparisons import campaign, report

    if args.acceptance and (args.random is not None or args.section3 is not None):
        raise InputError("--acceptance", "has its own sizes: drop --random and --section3")
    spec = (campaign.acceptance_spec(args.seed) if args.acceptance
            else campaign.default_spec(args.random, args.seed, args.section3))
    directory = out_folder(args, spec.name)
    options = {"workers": args.workers, "dask": args.dask, "progress": not args.quiet,
               "fresh": args.fresh}
    result = campaign.run_campaign(spec, directory, **options)
    print_summary(result, directory)
    sections, disagreements = [], result.disagreements
    if not args.no_peers:
        p_spec = peers_spec(args.two_vector, args.seed)
        print(f"peers: {', '.join(p_spec.solvers[1:]) or 'none installed'} beside analytic on "
              "two-vector problems", flush=True)
        p_result = campaign.run_campaign(p_spec, directory / PEERS_FOLDER, **options)
        print_summary(p_result, directory / PEERS_FOLDER)
        sections.append(report.peer_campaign_section(p_result.summary, p_result.records,
                                                     p_spec.to_dict(), PEERS_FOLDER))
        disagreements += p_result.disagreements
    pictures: list[Path] = []
    if not args.no_figures:
        from comparisons.report import figures

        drawn = figures.make_figures(directory / "figures", workers=args.workers,
                                     log=None if args.quiet else sys.stdout)
        pictures = [p.relative_to(directory) for p in drawn]
    path = report.write_report(directory, result.summary, result.records, spec.to_dict(),
                               result.summary.get("reproducers", {}), pictures, sections)
    print(f"report: {path}")
    return EXIT_DISAGREE if disagreements else EXIT_OK
