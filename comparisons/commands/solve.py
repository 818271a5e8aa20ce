"""`xcheck solve`: the reference of one scenario by one solver (analytic by default), as text
or JSON (comparisons/schemas/solve.schema.json).
"""

from __future__ import annotations

import argparse
import sys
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
        "solve", help="print the reference attitude of a scenario",
        description="Solve one scenario and print the reference attitude (DCM, MRP, "
        "scalar-first quaternion), psi and the DN it is measured from, the solution spaces, "
        "the incidence and each requirement's violation.",
    )
    p.add_argument("file", nargs="?", default=None,
                   help="scenario file (TOML or JSON), a built-in scenario's name (xcheck "
                   "scenarios lists them) or - for standard input; default: psyche-cruise")
    p.add_argument("--solver", default="analytic",
                   help="a registered solver name or module:function (default: analytic)")
    p.add_argument("--json", action="store_true",
                   help="print JSON (schema: comparisons/schemas/solve.schema.json)")
    return p


def solve_document(sc: Any, solver: str, solution: Any) -> dict[str, Any]:
    """What `xcheck solve --json` prints: the schema version, the code version, the solver and
    describe()'s reference of the solved scenario, JSON-safe."""
    from comparisons.campaign import sanitise
    from comparisons.schemas import SCHEMA_VERSION
    from comparisons.versions import code_version

    return sanitise({"schema_version": SCHEMA_VERSION, "code": code_version(),
                     "solver": solver} | describe(sc, solution))


def run(args: argparse.Namespace) -> int:
    """The reference of one scenario, as text or JSON."""
    import json

    from comparisons.scenario import Scenario, default_scenario

    sc = Scenario.load(args.file) if args.file is not None else default_scenario()
    solution = sc.solve(args.solver)
    if solution.status != "ok":
        sys.stderr.write(f"xcheck solve: {sc.name}: {args.solver} solver {solution.status}: "
                         f"{solution.message}\n")
        return EXIT_INPUT if solution.status == "unsupported" else EXIT_DISAGREE
    data = solve_document(sc, args.solver, solution)
    print(json.dumps(data, indent=2) if args.json else format_reference(data))
    return EXIT_OK
