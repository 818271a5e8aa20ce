"""`xcheck timeline FILE`: a timeline run written to runs/timeline-NAME/ (CSV, JSON Lines,
plots, Markdown); exit 1 when a step is a disagreement: the oracle finds the analytic reference
worse, or Basilisk is worse than it.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from comparisons.commands.options import EXIT_DISAGREE, EXIT_OK
from comparisons.errors import InputError
from comparisons.timeline.files import builtin_names
from comparisons.timeline.files import load as load_timeline
from comparisons.timeline.output import markdown_section, write_csv, write_jsonl
from comparisons.timeline.runner import TimelineResult, run_timeline


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `timeline FILE` to an argparse sub-parser collection; returns the sub-parser."""
    p = subparsers.add_parser(
        "timeline", help="a timeline campaign: reference, rates and checks over time",
        description="Follow the analytic reference along a timeline (TOML or CSV file, or a "
        f"built-in: {', '.join(builtin_names())}), check it step by step against the oracle "
        "and Basilisk, and write rows (CSV, JSON Lines), plots and a Markdown section.",
    )
    p.add_argument("file", help="timeline file or built-in name")
    p.add_argument("--out", type=Path, default=None, help="output folder (runs/timeline-NAME)")
    p.add_argument("--oracle-stride", type=int, default=1, metavar="N",
                   help="run the oracle every N steps (0: never; default 1)")
    p.add_argument("--no-basilisk", action="store_true", help="skip Basilisk")
    p.add_argument("--fd-step", type=float, default=None, metavar="S",
                   help="finite-difference step, s (default 1%% of the smallest sample step)")
    return p


def disagreements(result: TimelineResult) -> dict[str, int]:
    """Steps whose verdict is a disagreement (campaign.DISAGREEMENTS: `worse`,
    `solver_error`), per peer: the oracle judging the analytic reference, and Basilisk judged
    against that reference. An uncertified oracle step is reported, not counted."""
    from comparisons.campaign import DISAGREEMENTS

    checks = {"oracle": result.oracle or [],
              "basilisk": result.basilisk.checks if result.basilisk else []}
    return {name: sum(c.outcome in DISAGREEMENTS for c in steps)
            for name, steps in checks.items()}


def run(args: argparse.Namespace) -> int:
    """Run `xcheck timeline`: 1 when a step is a disagreement (`disagreements`: the oracle
    finds the analytic reference worse or failing, or Basilisk worse than it or failing),
    as `xcheck campaign` exits on its rows; else 0."""
    if args.oracle_stride < 0:
        raise InputError("--oracle-stride", f"must be >= 0, got {args.oracle_stride}")
    tl = load_timeline(args.file)
    result = run_timeline(tl, oracle_stride=args.oracle_stride or None,
                          basilisk=not args.no_basilisk, fd_step=args.fd_step)
    out = args.out or Path("runs") / f"timeline-{tl.name}"
    out.mkdir(parents=True, exist_ok=True)
    write_csv(result, out / "timeline.csv")
    write_jsonl(result, out / "timeline.jsonl")
    md = markdown_section(result, out)
    (out / "timeline.md").write_text(md, encoding="utf-8")
    print(md)
    bad = disagreements(result)
    print(f"{sum(bad.values())} disagreements (" + ", ".join(f"{k} {v}" for k, v in bad.items())
          + f"); results in {out}/")
    return EXIT_DISAGREE if any(bad.values()) else EXIT_OK
