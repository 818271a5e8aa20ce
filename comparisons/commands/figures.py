"""`xcheck figures`: the paper's Figures 2, 4 and 5 with the oracle overlaid.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from comparisons.commands.options import (
    EXIT_OK,
    RUNS,
    count,
    positive_int,
)


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `figures` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "figures", help="the paper's Figures 2, 4 and 5 with the oracle overlaid",
        description="Draw the paper's Figure 2 (best incidence over beta, delta: analytic, "
        "Eq. 23, oracle and differences) and Figures 4 and 5 (Psi against K with the "
        "oracle's boundary points) as PNG files.",
    )
    p.add_argument("--out", type=Path, help="output folder (default: runs/figures/)")
    p.add_argument("--which", nargs="+", choices=("2", "4", "5"), default=["2", "4", "5"])
    p.add_argument("--grid", type=positive_int,
                   help="analytic grid points per axis of Figure 2 (default 181, as in the "
                   "report of `xcheck run`)")
    p.add_argument("--oracle-grid", type=positive_int,
                   help="oracle grid points per axis of Figure 2 (default 13, as in the "
                   "report of `xcheck run`)")
    p.add_argument("--oracle-k", type=positive_int,
                   help="oracle K values in Figures 4 and 5 (default 21, as in the report "
                   "of `xcheck run`)")
    p.add_argument("--truth", default="sampling", choices=("sampling", "oracle"),
                   help="oracle of Figure 2: the sampling check (default) or IPOPT")
    p.add_argument("--workers", type=count, default=None,
                   help="local worker processes for the oracle (0: in this process)")
    return p


def run(args: argparse.Namespace) -> int:
    """The paper's Figures 2, 4 and 5 with the oracle overlaid."""
    from comparisons.report import figures

    directory = args.out if args.out is not None else RUNS / "figures"
    sizes = {name: value for name in ("grid", "oracle_grid", "oracle_k")
             if (value := getattr(args, name)) is not None}
    figures.make_figures(directory, args.which, truth=args.truth, workers=args.workers,
                         log=sys.stdout, **sizes)
    return EXIT_OK
