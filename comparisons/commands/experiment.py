"""`xcheck experiment`: the same scenarios under several priority orders.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from comparisons.commands.options import (
    EXIT_OK,
    add_execution,
    out_folder,
    positive_int,
)


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `experiment` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "experiment", help="the same scenarios under several priority orders",
        description="Solve the same scenarios under permutations of their requirements' "
        "priority order and tabulate, per order, how often each requirement holds and the "
        "spread of incidence, keep margin and alignment error.",
    )
    p.add_argument("--name", default="experiment")
    p.add_argument("--random", type=positive_int, default=24, metavar="N",
                   help="random scenarios (24)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--scenario", action="append", type=Path, default=[], metavar="FILE",
                   help="use these scenario files instead of random ones; repeatable")
    p.add_argument("--solver", default="oracle", help="solver of every order (oracle)")
    p.add_argument(
        "--order", action="append", default=None, metavar="KINDS",
        help="a priority order as comma-separated requirement labels of the scenarios, e.g. "
        "power,align,keep_out; repeatable (default: every permutation)",
    )
    add_execution(p, resumable=False)
    return p


def run(args: argparse.Namespace) -> int:
    """The same scenarios under every priority order."""
    from comparisons import experiment, generators, scenario

    if args.scenario:
        scenarios = [scenario.load(p) for p in args.scenario]
    else:
        scenarios = generators.random_scenarios(args.random, seed=args.seed)
    orders = None
    if args.order and scenarios:
        labels = experiment.requirement_labels(scenarios[0])
        orders = [experiment.parse_order(text, labels) for text in args.order]
    result = experiment.run_experiment(scenarios, args.solver, orders, workers=args.workers,
                                       dask=args.dask)
    paths = experiment.write_outputs(result, out_folder(args, args.name))
    print(paths["md"].read_text().split("\n\n")[1])
    print(f"written: {', '.join(str(p) for p in paths.values())}")
    return EXIT_OK
