"""`xcheck campaign`: a resumable campaign of the command line's sources and solvers;
also the campaign summary lines and report that `xcheck run` prints and writes.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from comparisons.commands.options import (
    EXIT_DISAGREE,
    EXIT_OK,
    add_execution,
    add_sources,
    count,
    out_folder,
    positive_int,
)
from comparisons.errors import InputError


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `campaign` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "campaign", help="a campaign of your choice, resumable",
        description="Run the chosen scenarios through the candidate solvers and judge them "
        "against the truth. Re-running the same command resumes where it stopped.",
    )
    p.add_argument("--name", default="campaign", help="campaign name (runs/<name>/)")
    add_sources(p)
    p.add_argument(
        "--solver", action="append", default=None, metavar="NAME",
        help="candidate solver: a built-in name (analytic, oracle, sampling, basilisk), with "
        "constructor options after a colon as NAME:key[=value],... (e.g. "
        "basilisk:max_power_for_k passes a power bound K > 0 as maximum power), or "
        "module:function; repeatable (default: analytic)",
    )
    p.add_argument("--truth", default="oracle", help="truth solver (default: oracle)")
    p.add_argument(
        "--spaces", action="append", default=[], metavar="NAME",
        help="also judge this candidate's solution spaces (arcs of psi) against the sampling "
        "oracle; repeatable",
    )
    p.add_argument("--chunk-size", type=positive_int, default=8,
                   help="scenarios per chunk (default 8, sized for the oracle; with a cheap "
                        "truth such as basilisk, 64 runs a campaign about a quarter faster)")
    p.add_argument("--max-chunks", type=count, default=None, metavar="N",
                   help="stop after N new chunks (resume later with the same command)")
    p.add_argument("--report", action="store_true", help="also write the Markdown report")
    p.add_argument("--shrink", type=count, default=0, metavar="N",
                   help="shrink every reproducer (fewer requirements, rounder numbers) while its "
                        "disagreement persists, solving at most N scenarios each; writes "
                        "NAME.min.toml beside it (default 0: no shrinking)")
    add_execution(p)
    return p


def run(args: argparse.Namespace) -> int:
    """A campaign from the command line's sources and solvers."""
    from comparisons import campaign

    spec = campaign.CampaignSpec(args.name, sources_of(args), tuple(args.solver or ["analytic"]),
                                 args.truth, args.chunk_size, tuple(args.spaces))
    directory = out_folder(args, args.name)
    result = campaign.run_campaign(spec, directory, workers=args.workers, dask=args.dask,
                                   max_chunks=args.max_chunks, progress=not args.quiet,
                                   fresh=args.fresh)
    print_summary(result, directory)
    if args.shrink:
        shrink_reproducers(result.summary.get("reproducers", {}), directory, spec.truth,
                           args.shrink)
    if args.report:
        write_campaign_report(result, spec, directory)
    return campaign_exit(result)


def print_summary(result: Any, directory: Path) -> None:
    """One line per solver: verdict counts; then where the files are."""
    for name, s in result.summary["solvers"].items():
        counts = ", ".join(f"{k} {n}" for k, n in s["verdicts"].items())
        print(f"{name}: {s['rows']} scenarios: {counts}")
    state = "complete" if result.complete else "partial (re-run the same command to resume)"
    print(f"{result.disagreements} disagreements; campaign {state}; results in {directory}/")


def shrink_reproducers(reproducers: dict[str, str], directory: Path, truth: str,
                       max_evals: int) -> None:
    """The shrunk form of every attitude reproducer ("scenario|solver" -> path), beside it."""
    from comparisons import shrink
    from comparisons.campaign import SPACES_SUFFIX

    for key, path in sorted(reproducers.items()):
        solver = key.split("|", 1)[1]
        if not solver.endswith(SPACES_SUFFIX):
            out = shrink.shrink_file(directory / path, solver, truth, max_evals=max_evals)
            if out is not None:
                print(f"shrunk: {out}")


def campaign_exit(result: Any) -> int:
    """1 when the campaign found disagreements, else 0."""
    return EXIT_DISAGREE if result.disagreements else EXIT_OK


def write_campaign_report(result: Any, spec: Any, directory: Path,
                          pictures: Sequence[Path] = ()) -> Path:
    """The campaign's Markdown report; prints where it is."""
    from comparisons import report

    path = report.write_report(directory, result.summary, result.records, spec.to_dict(),
                               result.summary.get("reproducers", {}), pictures)
    print(f"report: {path}")
    return path


def sources_of(args: argparse.Namespace) -> tuple[Any, ...]:
    """The campaign sources chosen on the command line."""
    from comparisons import scenario
    from comparisons.campaign import Source

    sources = []
    if args.degenerate is not None:
        sources.append(Source("degenerate", {"n": args.degenerate, "seed": args.seed}))
    if args.bsk_grid:
        sources.append(Source("bsk_grid"))
    if args.adversarial:
        from comparisons.generators import ADVERSARIAL_FAMILIES

        sources += [Source("random", {"n": args.adversarial, "seed": args.seed, "family": f})
                    for f in ADVERSARIAL_FAMILIES]
    if args.two_vector:
        sources.append(Source("two_vector", {"n": args.two_vector, "seed": args.seed}))
    if args.random:
        sources.append(Source("random", {"n": args.random, "seed": args.seed}))
    if args.section3:
        sources.append(Source("random", {"n": args.section3, "seed": args.seed,
                                         "family": "section3"}))
    if args.edge_cases:
        from comparisons.campaign import EDGE_FRAMES

        sources.append(Source("edge_cases", {"frames": EDGE_FRAMES}))
    if args.figure2:
        sources.append(Source("figure2", {"n_beta": args.figure2, "n_delta": args.figure2}))
    if args.k_sweep:
        try:
            A, B, C = (float(x) for x in args.k_sweep[:3])
            n = int(args.k_sweep[3])
        except ValueError:
            raise InputError("--k-sweep", f"expected A B C N numbers, got {args.k_sweep}") from None
        sources.append(Source("k_sweep", {"A": A, "B": B, "C": C, "n": n}))
    if args.scenario:
        sources.append(Source("files", {"paths": [scenario.source_name(p) for p in args.scenario]}))
    if not sources:
        raise InputError("scenarios", "choose some: --random N, --section3 N, --edge-cases, "
                         "--degenerate N, --adversarial N, --two-vector N, --bsk-grid, "
                         "--figure2 N, --k-sweep A B C N or --scenario FILE")
    if args.frames is not None:
        sources = [Source(s.kind, {**s.options, "frames": args.frames, "frames_seed": args.seed})
                   for s in sources]
    if args.ulps:
        sources = [Source(s.kind, {**s.options, "ulps": [1, -1, 2, -2]}) for s in sources]
    return tuple(sources)

