"""The `xcheck` command: run, solve, campaign, figures, experiment, regress, cluster,
timeline.

Exit codes: 0 when every verdict agrees (or the command has no verdicts), 1 when disagreements
were found, 2 for bad input or usage (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from comparisons.campaign import (
    ACCEPTANCE_RANDOM,
    ACCEPTANCE_SECTION3,
    DEFAULT_RANDOM,
    DEFAULT_SECTION3,
)
from comparisons.errors import InputError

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
    g.add_argument("--edge-cases", action="store_true", help="the whole edge-case library")
    g.add_argument(
        "--figure2", type=positive_int, metavar="N",
        help="the N x N (beta, delta) grid of the paper's Figure 2",
    )
    g.add_argument(
        "--k-sweep", nargs=4, metavar=("A", "B", "C", "N"),
        help="N scenarios with power coefficients A, B, C and K from 0 to 1",
    )
    g.add_argument("--scenario", action="append", type=Path, default=[], metavar="FILE",
                   help="a scenario file (TOML or JSON); repeatable")


def build_parser() -> Parser:
    """The argument parser of `xcheck` and its sub-commands."""
    root = Parser(
        prog="xcheck",
        description="Check the closed-form attitude reference (and other solvers, Basilisk "
        "first) against a certified numerical oracle.",
        epilog="Exit codes: 0 all agree, 1 disagreements found, 2 bad input or usage.",
    )
    sub = root.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True

    run = sub.add_parser(
        "run", help="the default campaign (random and edge cases) and its report",
        description="Run the default campaign: random scenarios plus the edge-case library, "
        "the analytic solver and Basilisk against the oracle, and the analytic solution "
        "spaces against the sampling oracle; write results, summary, reproducers, the "
        "paper's Figures 2, 4 and 5 and a Markdown report to runs/default/.",
    )
    run.add_argument("--random", type=count, default=None, metavar="N",
                     help="random scenarios of the general family (default: "
                     f"{DEFAULT_RANDOM})")
    run.add_argument("--section3", type=count, default=None, metavar="N",
                     help=f"{SECTION3_HELP} (default: {DEFAULT_SECTION3})")
    run.add_argument("--seed", type=int, default=0, help="seed of the random scenarios (0)")
    run.add_argument("--acceptance", action="store_true",
                     help=f"the acceptance campaign instead: {ACCEPTANCE_RANDOM} random, "
                     f"{ACCEPTANCE_SECTION3} section3 and the edge cases, into "
                     "runs/acceptance/ (about 10 minutes here)")
    run.add_argument("--no-figures", action="store_true",
                     help="leave the paper's Figures 2, 4 and 5 out of the report")
    add_execution(run)

    solve = sub.add_parser(
        "solve", help="print the analytic reference of a scenario",
        description="Solve one scenario with the analytic solver and print the reference "
        "attitude (DCM, MRP, scalar-first quaternion), psi, the solution spaces, the "
        "incidence and the violations.",
    )
    solve.add_argument("file", nargs="?", type=Path,
                       help="scenario file (TOML or JSON); default: the built-in example")
    solve.add_argument("--json", action="store_true", help="print JSON instead of text")

    camp = sub.add_parser(
        "campaign", help="a campaign of your choice, resumable",
        description="Run the chosen scenarios through the candidate solvers and judge them "
        "against the truth. Re-running the same command resumes where it stopped.",
    )
    camp.add_argument("--name", default="campaign", help="campaign name (runs/<name>/)")
    add_sources(camp)
    camp.add_argument(
        "--solver", action="append", default=None, metavar="NAME",
        help="candidate solver: a built-in name (analytic, oracle, sampling, basilisk), with "
        "constructor options after a colon as NAME:key[=value],... (e.g. "
        "basilisk:max_power_for_k passes a power bound K > 0 as maximum power), or "
        "module:function; repeatable (default: analytic)",
    )
    camp.add_argument("--truth", default="oracle", help="truth solver (default: oracle)")
    camp.add_argument(
        "--spaces", action="append", default=[], metavar="NAME",
        help="also judge this candidate's solution spaces (arcs of psi) against the sampling "
        "oracle; repeatable",
    )
    camp.add_argument("--chunk-size", type=positive_int, default=8,
                      help="scenarios per chunk (default 8, sized for the oracle; with a cheap "
                           "truth such as basilisk, 64 runs a campaign about a quarter faster)")
    camp.add_argument("--max-chunks", type=count, default=None, metavar="N",
                      help="stop after N new chunks (resume later with the same command)")
    camp.add_argument("--report", action="store_true", help="also write the Markdown report")
    add_execution(camp)

    figs = sub.add_parser(
        "figures", help="the paper's Figures 2, 4 and 5 with the oracle overlaid",
        description="Draw the paper's Figure 2 (best incidence over beta, delta: analytic, "
        "Eq. 23, oracle and differences) and Figures 4 and 5 (Psi against K with the "
        "oracle's boundary points) as PNG files.",
    )
    figs.add_argument("--out", type=Path, help="output folder (default: runs/figures/)")
    figs.add_argument("--which", nargs="+", choices=("2", "4", "5"), default=["2", "4", "5"])
    figs.add_argument("--grid", type=positive_int, default=181,
                      help="analytic grid points per axis of Figure 2 (181)")
    figs.add_argument("--oracle-grid", type=positive_int, default=13,
                      help="oracle grid points per axis of Figure 2 (13)")
    figs.add_argument("--oracle-k", type=positive_int, default=21,
                      help="oracle K values in Figures 4 and 5 (21)")
    figs.add_argument("--truth", default="sampling", choices=("sampling", "oracle"),
                      help="oracle of Figure 2: the sampling check (default) or IPOPT")
    figs.add_argument("--workers", type=count, default=None,
                      help="local worker processes for the oracle (0: in this process)")

    exp = sub.add_parser(
        "experiment", help="the same scenarios under several priority orders",
        description="Solve the same scenarios under permutations of their requirements' "
        "priority order and tabulate, per order, how often each requirement holds and the "
        "spread of incidence, keep margin and alignment error.",
    )
    exp.add_argument("--name", default="experiment")
    exp.add_argument("--random", type=positive_int, default=24, metavar="N",
                     help="random scenarios (24)")
    exp.add_argument("--seed", type=int, default=0)
    exp.add_argument("--scenario", action="append", type=Path, default=[], metavar="FILE",
                     help="use these scenario files instead of random ones; repeatable")
    exp.add_argument("--solver", default="oracle", help="solver of every order (oracle)")
    exp.add_argument(
        "--order", action="append", default=None, metavar="KINDS",
        help="a priority order as comma-separated requirement labels of the scenarios, e.g. "
        "power,align,keep_out; repeatable (default: every permutation)",
    )
    add_execution(exp, resumable=False)

    reg = sub.add_parser(
        "regress", help="compare a fixed campaign's verdicts with the committed baseline",
        description="Run the fixed regression campaign and compare every verdict with "
        "tests/comparisons/baseline/; exit 1 with a diff when any changed.",
    )
    reg.add_argument("--update", action="store_true",
                     help="rewrite the baseline with the current verdicts (deliberately)")
    reg.add_argument("--baseline", type=Path, default=None, help="baseline folder")
    add_execution(reg, resumable=False)

    clu = sub.add_parser(
        "cluster", help="keep a local Dask cluster up for many campaigns",
        description="Start a local Dask cluster (one thread per worker process, the workers' "
        "settings of local:N) and keep it up until Ctrl-C or SIGTERM. Campaigns run on it with "
        "--dask ADDRESS: they skip the cluster's start (a second or two), and after the first "
        "one the workers have their imports done and their solvers built.",
    )
    clu.add_argument("--workers", type=positive_int, default=2,
                     help="worker processes (default 2)")
    clu.add_argument("--port", type=count, default=8786,
                     help="the scheduler's port on 127.0.0.1 (default 8786, Dask's; 0: any free)")
    clu.add_argument("--address-file", type=Path, metavar="FILE",
                     help="also write the scheduler's address to FILE (in one rename, so a script "
                     "polling for FILE reads it whole; removed at the stop)")

    from comparisons import timeline

    timeline.add_parser(sub)
    return root


def _out(args: argparse.Namespace, name: str) -> Path:
    return args.out if args.out is not None else RUNS / name


def _print_summary(result: Any, directory: Path) -> None:
    """One line per solver: verdict counts; then where the files are."""
    for name, s in result.summary["solvers"].items():
        counts = ", ".join(f"{k} {n}" for k, n in s["verdicts"].items())
        print(f"{name}: {s['rows']} scenarios: {counts}")
    state = "complete" if result.complete else "partial (re-run the same command to resume)"
    print(f"{result.disagreements} disagreements; campaign {state}; results in {directory}/")


def _campaign_exit(result: Any) -> int:
    return EXIT_DISAGREE if result.disagreements else EXIT_OK


def _report(result: Any, spec: Any, directory: Path, pictures: Sequence[Path] = ()) -> Path:
    from comparisons import report

    path = report.write_report(directory, result.summary, result.records, spec.to_dict(),
                               result.summary.get("reproducers", {}), pictures)
    print(f"report: {path}")
    return path


def cmd_run(args: argparse.Namespace) -> int:
    """The default campaign and its report."""
    from comparisons import campaign

    if args.acceptance and (args.random is not None or args.section3 is not None):
        raise InputError("--acceptance", "has its own sizes: drop --random and --section3")
    spec = (campaign.acceptance_spec(args.seed) if args.acceptance
            else campaign.default_spec(args.random, args.seed, args.section3))
    directory = _out(args, spec.name)
    if args.fresh:
        campaign.clear_campaign(directory)
    result = campaign.run_campaign(spec, directory, workers=args.workers, dask=args.dask,
                                   progress=not args.quiet)
    _print_summary(result, directory)
    pictures: list[Path] = []
    if not args.no_figures:
        from comparisons import figures

        drawn = figures.make_figures(directory / "figures", grid=121, oracle_grid=7,
                                     oracle_k=11, workers=args.workers)
        pictures = [p.relative_to(directory) for p in drawn]
    _report(result, spec, directory, pictures)
    return _campaign_exit(result)


def cmd_solve(args: argparse.Namespace) -> int:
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


def describe(sc: Any, solution: Any) -> dict[str, Any]:
    """The reference of a solved scenario as plain data (attitude three ways, metrics)."""
    import numpy as np

    from comparisons import frames, metrics

    RN = np.asarray(solution.RN)
    m = metrics.evaluate(sc, RN, solution.alpha)
    return {
        "scenario": sc.name,
        "order": list(sc.order),
        "RN": RN.tolist(),
        "sigma_RN": frames.dcm_to_mrp(RN).tolist(),
        "q_RN": frames.dcm_to_quat(RN).tolist(),
        "psi_rad": solution.psi,
        "alpha_rad": solution.alpha,
        "spaces": solution.spaces,
        "requirements": [
            {k: d[k] for k in ("kind", "cosine", "violation", "margin_rad") if k in d}
            | {"holds": d["violation"] <= sc.tolerances.violation}
            for d in m["requirements"]
        ],
        "incidence_rad": m["incidence_rad"],
        "slew_rad": m["slew_rad"],
        "case": solution.extra.get("case"),
    }


def format_reference(d: dict[str, Any]) -> str:
    """Readable text of `describe`'s output (angles also in degrees)."""
    import math

    def deg(x: float | None) -> str:
        return "-" if x is None else f"{x:.9g} rad ({math.degrees(x):.6g} deg)"

    def vec(v: Sequence[float]) -> str:
        return "[" + ", ".join(f"{x: .12f}" for x in v) + "]"

    lines = [f"scenario  {d['scenario']}  (priority: {' > '.join(d['order'])})"]
    if d["case"] is not None:
        case = d["case"]
        lines.append("branches  " + (" > ".join(map(str, case)) if isinstance(case, list)
                                     else str(case)))
    lines.append("RN        " + "\n          ".join(vec(row) for row in d["RN"]))
    lines += [f"sigma_RN  {vec(d['sigma_RN'])}", f"q_RN      {vec(d['q_RN'])}  (scalar first)",
              f"psi       {deg(d['psi_rad'])}", f"alpha     {deg(d['alpha_rad'])}",
              f"incidence {deg(d['incidence_rad'])}", f"slew      {deg(d['slew_rad'])}"]
    if d["spaces"]:
        for i, arcs in enumerate(d["spaces"], start=1):
            text = ", ".join(f"[{lo:.6f}, {hi:.6f}]" for lo, hi in arcs) or "(empty)"
            lines.append(f"space {i}   {text}")
    lines.append("requirement  cosine           violation   margin (deg)  holds")
    for r in d["requirements"]:
        margin = r.get("margin_rad")
        m = "-" if margin is None else f"{math.degrees(margin):.6g}"
        lines.append(f"{r['kind']:<12} {r['cosine']: .12f}  {r['violation']:.3e}   {m:<13} "
                     f"{'yes' if r['holds'] else 'NO'}")
    return "\n".join(lines)


def sources_of(args: argparse.Namespace) -> tuple[Any, ...]:
    """The campaign sources chosen on the command line."""
    from comparisons import scenario
    from comparisons.campaign import Source

    sources = []
    if args.random:
        sources.append(Source("random", {"n": args.random, "seed": args.seed}))
    if args.section3:
        sources.append(Source("random", {"n": args.section3, "seed": args.seed,
                                         "family": "section3"}))
    if args.edge_cases:
        sources.append(Source("edge_cases"))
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
        sources.append(Source("files", {"paths": [scenario.source_path(p) for p in args.scenario]}))
    if not sources:
        raise InputError("scenarios", "choose some: --random N, --section3 N, --edge-cases, "
                         "--figure2 N, --k-sweep A B C N or --scenario FILE")
    return tuple(sources)


def cmd_campaign(args: argparse.Namespace) -> int:
    """A campaign from the command line's sources and solvers."""
    from comparisons import campaign

    spec = campaign.CampaignSpec(args.name, sources_of(args), tuple(args.solver or ["analytic"]),
                                 args.truth, args.chunk_size, tuple(args.spaces))
    directory = _out(args, args.name)
    if args.fresh:
        campaign.clear_campaign(directory)
    result = campaign.run_campaign(spec, directory, workers=args.workers, dask=args.dask,
                                   max_chunks=args.max_chunks, progress=not args.quiet)
    _print_summary(result, directory)
    if args.report:
        _report(result, spec, directory)
    return _campaign_exit(result)


def cmd_figures(args: argparse.Namespace) -> int:
    """The paper's Figures 2, 4 and 5 with the oracle overlaid."""
    from comparisons import figures

    directory = args.out if args.out is not None else RUNS / "figures"
    for path in figures.make_figures(directory, args.which, grid=args.grid,
                                     oracle_grid=args.oracle_grid, oracle_k=args.oracle_k,
                                     truth=args.truth, workers=args.workers):
        print(path)
    return EXIT_OK


def cmd_experiment(args: argparse.Namespace) -> int:
    """The same scenarios under every priority order."""
    from comparisons import experiment, generators, scenario

    if args.scenario:
        scenarios = [scenario.load(p) for p in args.scenario]
    else:
        scenarios = generators.random_scenarios(args.random, seed=args.seed)
    orders = None
    if args.order and scenarios:
        labels = experiment.requirement_labels(scenarios[0])
        orders = [experiment.parse_order(text, labels) for text in args.order]
    result = experiment.run_experiment(scenarios, args.solver, orders, workers=args.workers,
                                       dask=args.dask)
    paths = experiment.write_outputs(result, _out(args, args.name))
    print(paths["md"].read_text().split("\n\n")[1])
    print(f"written: {', '.join(str(p) for p in paths.values())}")
    return EXIT_OK


def cmd_regress(args: argparse.Namespace) -> int:
    """The regression campaign against the committed baseline."""
    from comparisons import regress

    spec = regress.REGRESSION_SPEC
    baseline = args.baseline if args.baseline is not None else regress.BASELINE
    directory = _out(args, spec.name)
    result = regress.run(directory, workers=args.workers, dask=args.dask,
                         progress=not args.quiet)
    if args.update:
        path = regress.save_baseline(regress.verdict_table(result.records), spec, baseline)
        print(f"baseline rewritten: {path}")
        return EXIT_OK
    changes = regress.compare(result.records, spec, baseline)
    for line in changes:
        print(line)
    print(f"{len(changes)} verdicts changed against {baseline}")
    return EXIT_DISAGREE if changes else EXIT_OK


def cmd_cluster(args: argparse.Namespace) -> int:
    """Keep a local Dask cluster up until SIGINT or SIGTERM (campaign.local_cluster)."""
    from comparisons import campaign

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    path = args.address_file
    if path is not None and not path.parent.is_dir():
        raise InputError("address-file", f"no such folder: {path.parent}")
    previous = signal.signal(signal.SIGTERM, stop)
    try:
        with campaign.local_cluster(args.workers, args.port) as cluster:
            address = cluster.scheduler_address
            if path is not None:
                try:  # whole or absent for a script that polls for it
                    partial = path.with_name(path.name + ".partial")
                    partial.write_text(address + "\n", encoding="utf-8")
                    os.replace(partial, path)
                except OSError as exc:
                    raise InputError("address-file", f"cannot write {path}: {exc.strerror}") \
                        from None
            print(f"Dask cluster of {args.workers} workers at {address}; run campaigns with "
                  f"--dask {address}; Ctrl-C stops it", flush=True)
            try:
                while True:
                    time.sleep(3600)
            except KeyboardInterrupt:
                print("stopping the cluster", flush=True)
            finally:
                if path is not None:
                    path.unlink(missing_ok=True)
    finally:
        signal.signal(signal.SIGTERM, previous)
    return EXIT_OK


def cmd_timeline(args: argparse.Namespace) -> int:
    """A timeline campaign (comparisons.timeline.run)."""
    from comparisons import timeline

    return timeline.run(args)


COMMANDS = {"run": cmd_run, "solve": cmd_solve, "campaign": cmd_campaign,
            "figures": cmd_figures, "experiment": cmd_experiment, "regress": cmd_regress,
            "cluster": cmd_cluster, "timeline": cmd_timeline}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `xcheck`; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        return COMMANDS[args.command](args)
    except InputError as exc:
        sys.stderr.write(f"xcheck {args.command}: error: {exc}\n")
        return EXIT_INPUT
    except BrokenPipeError:  # the reader (`| head`) left: silence the flush at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_DISAGREE
    except KeyboardInterrupt:
        sys.stderr.write(f"xcheck {args.command}: interrupted (a campaign resumes when the same "
                         "command runs again)\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
