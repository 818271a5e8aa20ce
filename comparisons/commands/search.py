"""`xcheck search`: adversarial search for the scenario where a candidate is worst against the
truth (comparisons.search), resumable."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from comparisons.commands.options import EXIT_DISAGREE, EXIT_OK, add_execution, count, out_folder


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {value}")
    return value


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `search` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "search", help="search the scenario space for a candidate's largest disagreement",
        description="Differential evolution over a family of scenarios (alignment, power, a "
        "cone, singular geometry down to the last bit, generic frames), maximising the "
        "candidate's excess over the truth. Writes the worst scenarios as reproducers (with "
        "shrunk .min.toml forms), a JSON Lines log and a convergence plot into "
        "runs/search-NAME/. Re-running the same command resumes from the log.",
    )
    p.add_argument("--solver", required=True, metavar="NAME",
                   help="the candidate: a built-in name (e.g. basilisk) or module:function")
    p.add_argument("--truth", default="oracle", help="truth solver (default: oracle)")
    p.add_argument("--name", default=None, help="search name (default: the candidate's name "
                   "and the seed)")
    p.add_argument("--seed", type=int, default=0, help="seed of the optimiser (0)")
    p.add_argument("--family", choices=("auto", "general", "section3"), default="auto",
                   help="scenario family: general (any K, cones about any axis) or section3 "
                   "(K = 0, the cone about the Sun: what Basilisk expresses); auto: section3 "
                   "for a candidate that does not express the general family")
    p.add_argument("--population", type=count, default=32,
                   help="population of the optimiser (default 32)")
    p.add_argument("--method", choices=("de", "evolution"), default="de",
                   help="optimiser: de (scipy's differential evolution, default) or evolution "
                   "(a seeded mu + lambda loop); docs/search.md compares them")
    budget = p.add_argument_group("budget (at least one; the first reached stops)")
    budget.add_argument("--budget-evals", type=count, default=None, metavar="N",
                        help="stop after N evaluations in all (those of earlier runs count)")
    budget.add_argument("--budget-seconds", type=_positive_float, default=None, metavar="S",
                        help="stop after S more seconds")
    add_execution(p)
    return p


def _family(name: str, candidate: str) -> str:
    """The family `auto` stands for: general if the candidate expresses a general probe."""
    if name != "auto":
        return name
    from comparisons import search
    from comparisons.campaign.chunks import solver_by_name

    probe = search.scenario_of([0.3] * 17 + [0.1, 0.4] + [0.5] * 15)
    return "general" if solver_by_name(candidate).supports(probe) else "section3"


def run(args: argparse.Namespace) -> int:
    """Run (or resume) the search; exit 1 when it found a disagreement."""
    import shutil

    from comparisons import search

    config = search.SearchConfig(args.solver, args.truth, _family(args.family, args.solver),
                                 args.seed, args.population, method=args.method)
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in args.solver)
    directory = out_folder(args, f"search-{args.name or f'{safe}-{args.seed}'}")
    if args.fresh and directory.exists():
        shutil.rmtree(directory)

    def progress(evals: int, best: float) -> None:
        if not args.quiet:
            sys.stderr.write(f"\rsearch: {evals} evaluations, best excess {best:.3g}")

    result = search.run_search(config, directory, budget_evals=args.budget_evals,
                               budget_seconds=args.budget_seconds, workers=args.workers,
                               dask=args.dask, on_generation=progress)
    if not args.quiet:
        sys.stderr.write("\n")
    worst = result.worst()
    print(f"{args.solver} against {args.truth} ({config.family} family): "
          f"{len(result.evaluations)} evaluations, best excess "
          f"{worst[0]['excess'] if worst else 0.0:.3g}; results in {directory}/")
    for e in worst:
        print(f"  excess {e['excess']:.3g} ({e['outcome']}, level {e['level']})")
    return EXIT_DISAGREE if any(e["outcome"] in ("worse", "solver_error") for e in worst) \
        else EXIT_OK
