"""`xcheck campaign`: a resumable campaign of the command line's sources and solvers, of a
spec file (`--spec`), or a replay of one from its manifest (`--replay`); also the campaign
summary lines and report that `xcheck run` prints and writes.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from comparisons.commands.options import (
    EXIT_DISAGREE,
    EXIT_OK,
    RUNS,
    add_execution,
    add_sources,
    count,
    positive_int,
)
from comparisons.errors import InputError


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `campaign` to the sub-commands of `xcheck`; returns its parser."""
    p = subparsers.add_parser(
        "campaign", help="a campaign of your choice, resumable",
        description="Run the chosen scenarios through the candidate solvers and judge them "
        "against the truth. Re-running the same command resumes where it stopped. The "
        "campaign comes from the options below, from a spec file (--spec) or from a "
        "campaign folder's manifest (--replay); docs/campaigns.md.",
    )
    p.add_argument("--name", default=None, help="campaign name (runs/<name>/; default campaign)")
    p.add_argument("--spec", type=Path, metavar="FILE",
                   help="the campaign as a TOML file (sources, solvers, truth, tolerances, "
                   "dispersions, seed, out); no other option then says what to run")
    p.add_argument("--replay", type=Path, metavar="DIR",
                   help="re-run the campaign of folder DIR from its manifest into --out "
                   "(default DIR-replay) and report whether the rows equal; exit 1 if not")
    add_sources(p)
    p.add_argument("--disperse", action="append", type=Path, default=[], metavar="FILE",
                   help="dispersions of your scenario as a TOML file (or a built-in one's "
                   "name: xcheck scenarios --dispersions lists them): per field a "
                   "distribution, a count and a seed (default --seed); repeatable")
    p.add_argument(
        "--solver", action="append", default=None, metavar="NAME",
        help="candidate solver: a built-in name (analytic, oracle, sampling, basilisk), with "
        "constructor options after a colon as NAME:key[=value],... (e.g. "
        "basilisk:max_power_for_k passes a power bound K > 0 as maximum power), or "
        "module:function; repeatable (default: analytic)",
    )
    p.add_argument("--truth", default=None, help="truth solver (default: oracle)")
    p.add_argument(
        "--spaces", action="append", default=[], metavar="NAME",
        help="also judge this candidate's solution spaces (arcs of psi) against the sampling "
        "oracle; repeatable",
    )
    p.add_argument("--tolerance", action="append", default=[], metavar="NAME=VALUE",
                   help="a verdict tolerance for every scenario of the campaign (violation, "
                   "alignment_rad, attitude_rad, psi_rad, alpha_rad, extremum, tangency); "
                   "repeatable; recorded in the manifest")
    p.add_argument("--chunk-size", type=positive_int, default=None,
                   help="scenarios per chunk (default 8, sized for the oracle; with a cheap "
                        "truth such as basilisk, 64 runs a campaign about a quarter faster)")
    p.add_argument("--max-chunks", type=count, default=None, metavar="N",
                   help="stop after N new chunks (resume later with the same command)")
    p.add_argument("--allow-unsupported", action="store_true",
                   help="exit 0 even when a candidate supports none of the scenarios (by "
                   "default that is a failed check: it checked nothing)")
    p.add_argument("--json", action="store_true",
                   help="print the summary as JSON on stdout (schema: comparisons/schemas/"
                   "campaign-output.schema.json); the summary lines go to stderr")
    p.add_argument("--report", action="store_true", help="also write the Markdown report")
    p.add_argument("--shrink", type=count, default=0, metavar="N",
                   help="shrink every reproducer (fewer requirements, rounder numbers) while its "
                        "disagreement persists, solving at most N scenarios each; writes "
                        "NAME.min.toml beside it (default 0: no shrinking)")
    add_execution(p)
    return p


SPEC_OPTIONS = ("name", "random", "section3", "seed", "edge_cases", "degenerate", "adversarial",
                "two_vector", "bsk_grid", "frames", "ulps", "figure2", "k_sweep", "scenario",
                "disperse", "solver", "truth", "spaces", "tolerance", "chunk_size")
"""The options that say what a campaign runs: none of them goes with --spec or --replay."""


def refuse_campaign_options(args: argparse.Namespace, field: str, source: str) -> None:
    """InputError naming the first of SPEC_OPTIONS given along with --spec or --replay."""
    given = [name for name in SPEC_OPTIONS if getattr(args, name) not in (None, 0, False, [])]
    if given:
        raise InputError(field, f"{source} says what to run; drop "
                         f"--{given[0].replace('_', '-')}")


def parse_tolerances(items: Sequence[str]) -> dict[str, float]:
    """`NAME=VALUE` items of --tolerance as a dict, checked (InputError naming the item)."""
    from comparisons.campaign.spec import check_tolerances

    out: dict[str, Any] = {}
    for item in items:
        name, eq, value = item.partition("=")
        name = name.strip()
        if not eq or not name:
            raise InputError("--tolerance", f"expected NAME=VALUE, got {item!r}")
        try:
            out[name] = float(value)
        except ValueError:
            raise InputError(f"--tolerance {name}", f"expected a number, got {value!r}") from None
    try:
        return check_tolerances(out)
    except InputError as err:
        raise InputError(f"--tolerance {err.field.removeprefix('tolerances.')}",
                         err.problem) from None


def spec_of(args: argparse.Namespace) -> tuple[Any, Path | None]:
    """The campaign the command line says (CampaignSpec) and the spec file's `out`, if any:
    from --spec FILE, or from the source and solver options."""
    from comparisons import campaign

    if args.spec is not None:
        refuse_campaign_options(args, "--spec", "the spec file")
        return campaign.load_spec(args.spec)
    def given(value: Any, default: Any) -> Any:
        return default if value is None else value

    spec = campaign.CampaignSpec(
        given(args.name, "campaign"), sources_of(args), tuple(given(args.solver, ["analytic"])),
        given(args.truth, "oracle"), given(args.chunk_size, 8), tuple(args.spaces),
        parse_tolerances(args.tolerance))
    spec.validate()
    return spec, None


def run(args: argparse.Namespace) -> int:
    """A campaign from the command line, a spec file, or a replay of a campaign folder."""
    from comparisons import campaign

    if args.replay is not None:
        return replay(args)
    spec, out = spec_of(args)
    directory = args.out or out or RUNS / spec.name
    result = campaign.run_campaign(spec, directory, workers=args.workers, dask=args.dask,
                                   max_chunks=args.max_chunks, progress=not args.quiet,
                                   fresh=args.fresh)
    return finish(args, spec, result, directory)


def finish(args: argparse.Namespace, spec: Any, result: Any, directory: Path,
           replayed: dict[str, Any] | None = None) -> int:
    """Print the summary (and a replay's comparison), shrink, report; the exit code, and with
    --json the summary as JSON on stdout."""
    from contextlib import redirect_stdout

    from comparisons.campaign.replay import replay_lines

    lines = sys.stderr if args.json else sys.stdout
    with redirect_stdout(lines):  # with --json, stdout holds the JSON alone
        print_summary(result, directory)
        if args.shrink:
            shrink_reproducers(result.summary.get("reproducers", {}), directory, spec.truth,
                               args.shrink)
        if args.report:
            write_campaign_report(result, spec, directory)
    code = campaign_exit(result, args.allow_unsupported)
    if replayed is not None:
        print("\n".join(replay_lines(replayed, args.replay)), file=lines)
        code = code if replayed["equal"] else EXIT_DISAGREE
    if args.json:
        print(json.dumps(campaign_output(result, directory, code, replayed), indent=2,
                         allow_nan=False))
    return code


def replay(args: argparse.Namespace) -> int:
    """Re-run the campaign of folder args.replay from its manifest into a new folder and
    compare the rows (exit 1 when they differ)."""
    from comparisons import campaign
    from comparisons.campaign import replay as replaying
    from comparisons.versions import code_version

    if args.spec is not None:
        raise InputError("--replay", "the manifest says what to run; drop --spec")
    refuse_campaign_options(args, "--replay", "the manifest")
    original = args.replay
    manifest = replaying.read_manifest(original)
    spec = replaying.replay_spec(manifest)
    directory = args.out or original.with_name(f"{original.name}-replay")
    if directory.resolve() == original.resolve():
        raise InputError("--out", "a replay needs a folder of its own, not the original's")
    now = code_version()
    changed = [f"{k} {manifest['code'].get(k) or '-'} -> {v or '-'}" for k, v in now.items()
               if manifest["code"].get(k) != v]
    if changed:
        sys.stderr.write(f"replay: the code differs from the campaign's: {', '.join(changed)}\n")
    result = campaign.run_campaign(spec, directory, workers=args.workers, dask=args.dask,
                                   max_chunks=args.max_chunks, progress=not args.quiet,
                                   fresh=args.fresh)
    return finish(args, spec, result, directory, replaying.compare_runs(original, directory))


def campaign_output(result: Any, directory: Path, code: int,
                    replayed: dict[str, Any] | None) -> dict[str, Any]:
    """What `xcheck campaign --json` prints (schema campaign-output): the folder, the exit
    code, the solvers that checked nothing, the summary, a replay's comparison."""
    from comparisons.campaign import sanitise
    from comparisons.campaign.summary import unchecked
    from comparisons.schemas import SCHEMA_VERSION

    return sanitise({"schema_version": SCHEMA_VERSION, "directory": str(directory),
                     "exit_code": code, "unchecked": unchecked(result.summary),
                     "summary": result.summary, "replay": replayed})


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


def campaign_exit(result: Any, allow_unsupported: bool = False) -> int:
    """1 when the campaign found disagreements, or (unless allow_unsupported) when a complete
    campaign has a candidate that supports none of its scenarios (one line on stderr says
    so: it checked nothing); else 0."""
    from comparisons.campaign.summary import unchecked

    idle = unchecked(result.summary) if result.complete and not allow_unsupported else []
    for name in idle:
        rows = result.summary["solvers"][name]["rows"]
        why = next((r["message"] or r["verdict"]["reason"] for r in result.records
                    if r["solver"] == name), "")
        sys.stderr.write(f"campaign: {name} supports none of the {rows} scenarios, so nothing "
                         f"was checked ({' '.join(why.split())[:160]}); --allow-unsupported "
                         "accepts that\n")
    return EXIT_DISAGREE if result.disagreements or idle else EXIT_OK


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
    files = [p for p in args.scenario if str(p) != scenario.STDIN]
    if files:
        sources.append(Source("files", {"paths": [scenario.source_name(p) for p in files]}))
    if len(files) < len(args.scenario):
        if len(args.scenario) - len(files) > 1:
            raise InputError("--scenario", "standard input (-) can be read only once")
        stdin = scenario.to_dict(scenario.Scenario.load(scenario.STDIN))
        sources.append(Source("inline", {"scenarios": [stdin]}))
    for path in args.disperse:
        from comparisons import dispersions

        sources.append(Source("disperse", dispersions.options_from_file(path, args.seed)))
    if not sources:
        raise InputError("scenarios", "choose some: --random N, --section3 N, --edge-cases, "
                         "--degenerate N, --adversarial N, --two-vector N, --bsk-grid, "
                         "--figure2 N, --k-sweep A B C N, --scenario FILE, --disperse FILE, "
                         "or give a --spec FILE")
    if args.frames is not None:
        sources = [Source(s.kind, {**s.options, "frames": args.frames, "frames_seed": args.seed})
                   for s in sources]
    if args.ulps:
        sources = [Source(s.kind, {**s.options, "ulps": [1, -1, 2, -2]}) for s in sources]
    return tuple(sources)

