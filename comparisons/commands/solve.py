"""`xcheck solve`: the analytic reference of one scenario, as text or JSON.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from comparisons.commands.options import (
    EXIT_DISAGREE,
    EXIT_INPUT,
    EXIT_OK,
)
from comparisons.report.reference import describe, format_reference


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `solve` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "solve", help="print the analytic reference of a scenario",
        description="Solve one scenario with the analytic solver and print the reference "
        "attitude (DCM, MRP, scalar-first quaternion), psi, the solution spaces, the "
        "incidence and the violations.",
    )
    p.add_argument("file", nargs="?", type=Path,
                   help="scenario file (TOML or JSON); default: the built-in example")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    return p


def run(args: argparse.Namespace) -> int:
    """The analytic reference of one scenario, as text or JSON."""
    import json

    from comparisons import scenario
    from comparisons.campaign import sanitise, solve_safely

    sc = scenario.load(args.file) if args.file is not None else scenario.default_scenario()
    (solution,) = solve_safely("analytic", [sc])
    if solution.status != "ok":
        sys.stderr.write(f"xcheck solve: {sc.name}: analytic solver {solution.status}: "
                         f"{solution.message}\n")
        return EXIT_INPUT if solution.status == "unsupported" else EXIT_DISAGREE
    data = sanitise(describe(sc, solution))
    print(json.dumps(data, indent=2) if args.json else format_reference(data))
    return EXIT_OK
