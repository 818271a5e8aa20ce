"""What every `xcheck` command shares: the exit codes, the one-line usage errors, the
argument types and the option groups of commands that run chunks or choose scenarios."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EXIT_OK, EXIT_DISAGREE, EXIT_INPUT = 0, 1, 2
RUNS = Path("runs")


class Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and InputError-style exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message} (see --help)\n")
        raise SystemExit(EXIT_INPUT)


def _int_at_least(text: str, low: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {value}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    return _int_at_least(text, 1)


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def count(text: str) -> int:
    """argparse type: an integer >= 0."""
    return _int_at_least(text, 0)


SECTION3_HELP = ("N random scenarios of the paper's Section 3 problem, which Basilisk's modules "
                 "express: align and maximum power (K = 0) in either order, optionally one "
                 "keep-in or keep-out cone about the Sun line")


def add_execution(p: argparse.ArgumentParser, resumable: bool = True) -> None:
    """Options shared by every command that runs chunks (--fresh where a re-run resumes)."""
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
    g.add_argument("--solver-timeout", type=positive_float, metavar="SECONDS",
                   help="time limit per scenario of a module:function solver, which runs in a "
                   "process of its own (default 300); past it the solver is stopped and its "
                   "scenarios get solver_error rows")
    if resumable:
        g.add_argument("--fresh", action="store_true",
                       help="delete the output folder's previous campaign first (default: resume)")


def add_sources(p: argparse.ArgumentParser) -> None:
    """Options that choose a campaign's scenarios."""
    g = p.add_argument_group("scenarios (combine freely)")
    g.add_argument("--random", type=count, default=0, metavar="N", help="N random scenarios")
    g.add_argument("--section3", type=count, default=0, metavar="N",
                   help=SECTION3_HELP)
    g.add_argument("--seed", type=int, default=0, help="seed of the random scenarios (0)")
    g.add_argument("--edge-cases", action="store_true",
                   help="the whole edge-case library, each case also in 12 seeded generic "
                        "body and inertial frames (--frames sets how many)")
    g.add_argument("--degenerate", type=count, default=None, metavar="N",
                   help="N scenarios of the singular-geometry library (0: all of it): parallel and "
                        "anti-parallel pairs of the problem's vectors, tangencies and critical K, "
                        "exactly, at +-1 and +-4 ulp and at 1e-16 to 1e-3 rad, alone and in pairs, "
                        "both priority orders, seeded by --seed")
    g.add_argument("--adversarial", type=count, default=0, metavar="N",
                   help="N scenarios of each adversarial truth family (seeded by --seed): "
                        "near_tangent (a band missing the aligned circle by 1e-15 to 1e-6, both "
                        "signs), nearly_flat (a requirement varying by 1e-15 to 1e-6), two_arcs "
                        "(two narrow disjoint arcs), near_parallel_cone (a cone axis nearly on "
                        "the aligned axis), power_first_miss (power first, the band just "
                        "missing the circle)")
    g.add_argument("--two-vector", type=count, default=0, metavar="N",
                   help="the two-vector problems the peers express (align, then a secondary "
                        "as near as possible): N random ones plus the exactly and nearly "
                        "parallel and anti-parallel pairs, in generic frames")
    g.add_argument("--bsk-grid", action="store_true",
                   help="Basilisk's oneAxisSolarArrayPoint unit-test grid (5 x 5 angles, both "
                        "orders)")
    g.add_argument("--frames", type=count, default=None, metavar="N",
                   help="also run every scenario in N seeded random body and inertial frames and "
                        "report each candidate's covariance (default: 12 for the edge cases, "
                        "0 otherwise)")
    g.add_argument("--ulps", action="store_true",
                   help="also run every scenario with each component of each inertial vector "
                        "and of the attitude's MRP moved by +-1 and +-2 ulp, one at a time")
    g.add_argument(
        "--figure2", type=positive_int, metavar="N",
        help="the N x N (beta, delta) grid of the paper's Figure 2",
    )
    g.add_argument(
        "--k-sweep", nargs=4, metavar=("A", "B", "C", "N"),
        help="N scenarios with power coefficients A, B, C and K from 0 to 1",
    )
    g.add_argument("--scenario", action="append", type=Path, default=[], metavar="FILE",
                   help="a scenario file (TOML or JSON) or a built-in scenario's name "
                   "(xcheck scenarios lists them); repeatable")


def out_folder(args: argparse.Namespace, name: str) -> Path:
    """The command's --out, else runs/<name>/."""
    return args.out if args.out is not None else RUNS / name
