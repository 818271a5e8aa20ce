"""`xcheck experiment`: the same scenarios under several priority orders.
"""

from __future__ import annotations

import argparse
import json
import sys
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
                   help="use these scenario files (or built-in names, or - for standard "
                   "input) instead of random ones; repeatable")
    p.add_argument("--solver", default="oracle", help="solver of every order (oracle)")
    p.add_argument(
        "--order", action="append", default=None, metavar="KINDS",
        help="a priority order as comma-separated requirement labels of the scenarios, e.g. "
        "power,align,keep_out; repeatable (default: every permutation)",
    )
    p.add_argument(
        "--wahba", action="store_true",
        help="instead of priority orders: the Wahba weighted-least-squares baseline against "
        "the prioritised truth (--solver, default oracle) on --random N two-vector "
        "scenarios, one row per weight ratio (how far weights are from priorities)",
    )
    p.add_argument("--json", action="store_true",
                   help="print the table as JSON on stdout (schema: comparisons/schemas/"
                   "experiment-output.schema.json); the text goes to stderr")
    add_execution(p, resumable=False)
    return p


def experiment_output(kind: str, solver: str, table: list[dict[str, Any]],
                      paths: dict[str, Path]) -> dict[str, Any]:
    """What `xcheck experiment --json` prints (schema experiment-output): the experiment, its
    solver, one table line per order (or weight ratio), the files written."""
    from comparisons.campaign import sanitise
    from comparisons.schemas import SCHEMA_VERSION
    from comparisons.versions import code_version

    return sanitise({"schema_version": SCHEMA_VERSION, "code": code_version(),
                     "experiment": kind, "solver": solver, "table": table,
                     "files": {k: str(v) for k, v in paths.items()}})


def _report(args: argparse.Namespace, kind: str, table: list[dict[str, Any]],
            paths: dict[str, Path]) -> int:
    text = sys.stderr if args.json else sys.stdout
    print(paths["md"].read_text().split("\n\n")[1], file=text)
    print(f"written: {', '.join(str(p) for p in paths.values())}", file=text)
    if args.json:
        print(json.dumps(experiment_output(kind, args.solver, table, paths), indent=2,
                         allow_nan=False))
    return EXIT_OK


def run(args: argparse.Namespace) -> int:
    """The same scenarios under every priority order."""
    from comparisons import experiment, generators, scenario

    if args.wahba:
        result = experiment.weight_experiment(args.random, seed=args.seed, truth=args.solver)
        paths = experiment.write_weight_outputs(result, out_folder(args, args.name))
        return _report(args, "weights", json.loads(paths["json"].read_text())["rows"], paths)
    if args.scenario:
        scenarios = [scenario.Scenario.load(p) for p in args.scenario]
    else:
        scenarios = generators.random_scenarios(args.random, seed=args.seed)
    orders = None
    if args.order and scenarios:
        labels = experiment.requirement_labels(scenarios[0])
        orders = [experiment.parse_order(text, labels) for text in args.order]
    result = experiment.run_experiment(scenarios, args.solver, orders, workers=args.workers,
                                       dask=args.dask)
    paths = experiment.write_outputs(result, out_folder(args, args.name))
    return _report(args, "orders", experiment.tabulate(result), paths)
