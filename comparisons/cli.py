"""The `xcheck` command: run, solve, campaign, figures, experiment, regress.

Exit codes: 0 when every verdict agrees (or the command has no verdicts), 1 when disagreements
were found, 2 for bad input or usage (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from comparisons.errors import InputError

EXIT_OK, EXIT_DISAGREE, EXIT_INPUT = 0, 1, 2
RUNS = Path("runs")


class Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and InputError-style exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message} (see --help)\n")
        raise SystemExit(EXIT_INPUT)


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


def count(text: str) -> int:
    """argparse type: an integer >= 0."""
    value = int(text) if text.lstrip("-").isdigit() else -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return value


def add_execution(p: argparse.ArgumentParser) -> None:
    """Options shared by every command that runs a campaign."""
    g = p.add_argument_group("execution")
    g.add_argument("--out", type=Path, help="output folder (default: runs/<name>/)")
    g.add_argument(
        "--workers", type=count, default=None,
        help="local worker processes (default: one per core; 0: run in this process)",
    )
    g.add_argument(
        "--dask", metavar="ADDRESS",
        help="run chunks on a Dask cluster: a scheduler address, or local:N for a local "
        "cluster of N worker processes",
    )
    g.add_argument("--quiet", action="store_true", help="no progress bar")


def add_sources(p: argparse.ArgumentParser) -> None:
    """Options that choose a campaign's scenarios."""
    g = p.add_argument_group("scenarios (combine freely)")
    g.add_argument("--random", type=count, default=0, metavar="N", help="N random scenarios")
    g.add_argument("--seed", type=int, default=0, help="seed of the random scenarios (0)")
    g.add_argument("--edge-cases", action="store_true", help="the whole edge-case library")
    g.add_argument(
        "--figure2", type=positive_int, metavar="N",
        help="the N x N (beta, delta) grid of the paper's Figure 2",
    )
    g.add_argument(
        "--k-sweep", nargs=4, metavar=("A", "B", "C", "N"),
        help="N scenarios with power coefficients A, B, C and K from 0 to 1",
    )
    g.add_argument("--scenario", action="append", type=Path, default=[], metavar="FILE",
                   help="a scenario file (TOML or JSON); repeatable")


def build_parser() -> Parser:
    """The argument parser of `xcheck` and its sub-commands."""
    root = Parser(
        prog="xcheck",
        description="Check the closed-form attitude reference (and other solvers, Basilisk "
        "first) against a certified numerical oracle.",
        epilog="Exit codes: 0 all agree, 1 disagreements found, 2 bad input or usage.",
    )
    sub = root.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True

    run = sub.add_parser(
        "run", help="the default campaign (random and edge cases) and its report",
        description="Run the default campaign: random scenarios plus the edge-case library, "
        "the analytic solver and Basilisk against the oracle; write results, summary, "
        "reproducers and a Markdown report with figures to runs/default/.",
    )
    run.add_argument("--random", type=count, default=None, metavar="N",
                     help="random scenarios (default: the default campaign's size)")
    run.add_argument("--seed", type=int, default=0, help="seed of the random scenarios (0)")
    add_execution(run)

    solve = sub.add_parser(
        "solve", help="print the analytic reference of a scenario",
        description="Solve one scenario with the analytic solver and print the reference "
        "attitude (DCM, MRP, scalar-first quaternion), psi, the solution spaces, the "
        "incidence and the violations.",
    )
    solve.add_argument("file", nargs="?", type=Path,
                       help="scenario file (TOML or JSON); default: the built-in example")
    solve.add_argument("--json", action="store_true", help="print JSON instead of text")

    camp = sub.add_parser(
        "campaign", help="a campaign of your choice, resumable",
        description="Run the chosen scenarios through the candidate solvers and judge them "
        "against the truth. Re-running the same command resumes where it stopped.",
    )
    camp.add_argument("--name", default="campaign", help="campaign name (runs/<name>/)")
    add_sources(camp)
    camp.add_argument(
        "--solver", action="append", default=None, metavar="NAME",
        help="candidate solver: a built-in name or module:function; repeatable "
        "(default: analytic)",
    )
    camp.add_argument("--truth", default="oracle", help="truth solver (default: oracle)")
    camp.add_argument("--chunk-size", type=positive_int, default=8, help="scenarios per chunk")
    camp.add_argument("--max-chunks", type=count, default=None, metavar="N",
                      help="stop after N new chunks (resume later with the same command)")
    camp.add_argument("--report", action="store_true", help="also write the Markdown report")
    add_execution(camp)

    figs = sub.add_parser(
        "figures", help="the paper's Figures 2, 4 and 5 with the oracle overlaid",
        description="Draw the paper's Figure 2 (best incidence over beta, delta: analytic, "
        "Eq. 23, oracle and differences) and Figures 4 and 5 (Psi against K with the "
        "oracle's boundary points) as PNG files.",
    )
    figs.add_argument("--out", type=Path, help="output folder (default: runs/figures/)")
    figs.add_argument("--which", nargs="+", choices=("2", "4", "5"), default=["2", "4", "5"])
    figs.add_argument("--grid", type=positive_int, default=181,
                      help="analytic grid points per axis of Figure 2 (181)")
    figs.add_argument("--oracle-grid", type=positive_int, default=13,
                      help="oracle grid points per axis of Figure 2 (13)")
    figs.add_argument("--oracle-k", type=positive_int, default=21,
                      help="oracle K values in Figures 4 and 5 (21)")

    exp = sub.add_parser(
        "experiment", help="the same scenarios under several priority orders",
        description="Solve the same scenarios under permutations of their requirements' "
        "priority order and tabulate, per order, how often each requirement holds and the "
        "spread of incidence, keep margin and alignment error.",
    )
    exp.add_argument("--name", default="experiment")
    exp.add_argument("--random", type=positive_int, default=24, metavar="N",
                     help="random scenarios (24)")
    exp.add_argument("--seed", type=int, default=0)
    exp.add_argument("--scenario", action="append", type=Path, default=[], metavar="FILE",
                     help="use these scenario files instead of random ones; repeatable")
    exp.add_argument("--solver", default="oracle", help="solver of every order (oracle)")
    add_execution(exp)

    reg = sub.add_parser(
        "regress", help="compare a fixed campaign's verdicts with the committed baseline",
        description="Run the fixed regression campaign and compare every verdict with "
        "tests/comparisons/baseline/; exit 1 with a diff when any changed.",
    )
    reg.add_argument("--update", action="store_true",
                     help="rewrite the baseline with the current verdicts (deliberately)")
    reg.add_argument("--baseline", type=Path, default=None, help="baseline folder")
    add_execution(reg)
    return root


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `xcheck`; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    from comparisons import commands

    try:
        return getattr(commands, args.command)(args)
    except InputError as exc:
        sys.stderr.write(f"xcheck {args.command}: error: {exc}\n")
        return EXIT_INPUT
