"""`xcheck scenarios`: the built-in scenarios, listed, or one printed as a starting TOML file.
"""

from __future__ import annotations

import argparse
from typing import Any

from comparisons.commands.options import EXIT_OK


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `scenarios` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "scenarios", help="list the built-in scenarios, or print one as a TOML file",
        description="Without NAME, list the built-in scenarios (their names work wherever a "
        "scenario file does: xcheck solve NAME, xcheck campaign --scenario NAME). With NAME, "
        "print that scenario's TOML file, a starting point for your own: "
        "xcheck scenarios psyche-cruise > mine.toml",
    )
    p.add_argument("name", nargs="?", help="the built-in scenario to print")
    p.add_argument("--dispersions", action="store_true",
                   help="the built-in dispersion files instead (xcheck campaign --disperse): "
                   "listed, or NAME printed as a starting file")
    return p


def listing() -> list[str]:
    """One line per built-in scenario: its name, priority order and the first line of its
    notes."""
    from comparisons.scenario import builtin, builtin_names

    lines = []
    for name in builtin_names():
        sc = builtin(name)
        first = next((line.strip() for line in sc.notes.splitlines() if line.strip()), "")
        summary = first.split(":")[0]
        lines.append(f"{name:<16} {' > '.join(sc.order):<28} {summary}")
    return lines


def run(args: argparse.Namespace) -> int:
    """List the built-ins, or print one."""
    from comparisons.scenario import builtin_text

    if args.dispersions:
        from comparisons import dispersions

        print(dispersions.builtin_text(args.name) if args.name else
              "\n".join(dispersions.builtin_names()), end="" if args.name else "\n")
        return EXIT_OK
    if args.name is None:
        print("\n".join(listing()))
    else:
        print(builtin_text(args.name), end="")
    return EXIT_OK
