"""The `xcheck` command: run, solve, scenarios, campaign, search, figures, experiment, regress,
cluster, timeline.

Every sub-command is a module with an `add_parser(subparsers)`, `run(args) -> exit code` pair
(comparisons.commands, and comparisons.timeline.command), registered in `COMMANDS`.
Exit codes: 0 when every verdict agrees (or the command has no verdicts), 1 when disagreements
were found, 2 for bad input or usage or a file-system error (one line on stderr, no
traceback), 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import Any

from comparisons.commands import (
    campaign,
    cluster,
    experiment,
    figures,
    regress,
    run,
    scenarios,
    search,
    solve,
)
from comparisons.commands.options import EXIT_DISAGREE, EXIT_INPUT, EXIT_OK, Parser
from comparisons.errors import InputError
from comparisons.timeline import command as timeline

__all__ = ["COMMANDS", "EXIT_DISAGREE", "EXIT_INPUT", "EXIT_OK", "build_parser", "main"]

COMMANDS: dict[str, ModuleType] = {
    "run": run, "solve": solve, "scenarios": scenarios, "campaign": campaign, "search": search,
    "figures": figures,
    "experiment": experiment, "regress": regress, "cluster": cluster, "timeline": timeline,
}
"""Each sub-command's module, in the order `xcheck --help` lists them."""


class VersionAction(argparse.Action):
    """`--version`: comparisons.versions.code_version, one `name version` per line, exit 0."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *args: Any) -> None:
        from comparisons.versions import version_lines

        print("\n".join(version_lines()))
        parser.exit(EXIT_OK)


def build_parser() -> Parser:
    """The argument parser of `xcheck` and its sub-commands."""
    root = Parser(
        prog="xcheck",
        description="Check the closed-form attitude reference (and other solvers, Basilisk "
        "first) against a certified numerical oracle.",
        epilog="Exit codes: 0 all agree, 1 disagreements found, 2 bad input or usage.",
    )
    root.add_argument("--version", action=VersionAction,
                      help="print the versions of this package and the libraries it runs on")
    sub = root.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for command in COMMANDS.values():
        command.add_parser(sub)
    return root


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `xcheck`; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    if getattr(args, "solver_timeout", None):  # inherited by the worker processes
        from comparisons.solvers.isolated import TIMEOUT_ENV

        os.environ[TIMEOUT_ENV] = repr(args.solver_timeout)
    try:
        return COMMANDS[args.command].run(args)
    except InputError as exc:
        sys.stderr.write(f"xcheck {args.command}: error: {exc}\n")
        return EXIT_INPUT
    except BrokenPipeError:  # the reader (`| head`) left: silence the flush at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_DISAGREE
    except OSError as exc:  # no space, read-only, a file where a folder should be, a long name
        where = f"{exc.filename}: " if exc.filename else ""
        reason = exc.strerror or type(exc).__name__
        sys.stderr.write(f"xcheck {args.command}: error: {where}{reason} (nothing is lost: a "
                         "campaign resumes when the same command runs again)\n")
        return EXIT_INPUT
    except KeyboardInterrupt:
        sys.stderr.write(f"xcheck {args.command}: interrupted (a campaign resumes when the same "
                         "command runs again)\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
