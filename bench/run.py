"""The performance benchmark: every target measured in one run against a baseline measured
in the same run, printed as a table of ratios; exit status 1 when a target is missed.

    .venv/bin/python bench/run.py [--quick] [--json PATH]

--quick shrinks every size and skips the profiles, so its figures are indicative only (the
cold `xcheck run` of target 3 takes most of its time); --json also writes every measurement
to PATH. A full run prints the profiles after the table: the analytic batch by stage, the
compiled kernel by stage, the solution spaces by part, one oracle verdict split into IPOPT,
cvxpy and Python glue, and a census of the second level's bare IPOPT runs.

Targets and their baselines: one scenario through `analytic.reference` against Basilisk's
oneAxisSolarArrayPoint module cycle through Python (target 1); the analytic batch against
Basilisk's call on the same scenarios, and the kernel's CPU against a floor pass over the same
arrays (target 2); the first `xcheck run` on an empty kernel cache against the second on the
same cache (target 3); 2 workers of a Dask cluster started once against 1 worker of it, and
the runner's own work against the oracle's (target 4); one certified verdict against a bare
IPOPT solve of the same NLP (target 5).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import bench_analytic
import bench_campaign
import bench_kernel
import bench_scaling
import numpy as np
from bench_basilisk import time_scenarios
from common import Row, in_child, table

FULL = {"one_calls": 2000, "one_rounds": 3, "batch": 1_000_000, "rounds": 5,
        "reference_calls": 8, "floor_batch": 1_000_000, "verdicts": 10, "repeats": 5,
        "campaign": 2000, "campaign_rounds": 3, "profile_batch": 200_000, "census": 80}
QUICK = {"one_calls": 500, "one_rounds": 2, "batch": 200_000, "rounds": 2,
         "reference_calls": 2, "floor_batch": 200_000, "verdicts": 4, "repeats": 2,
         "campaign": 160, "campaign_rounds": 1}
TARGETS = {"one": bench_analytic.TARGET_ONE,
           "one_diagnostics": bench_analytic.TARGET_ONE_DIAGNOSTICS, "speedup_basilisk": 50.0,
           "floor": 3.0, "cold_warm": 2.0, "workers": 1.8, "runner": 0.05, "verdict_bare": 2.0}


def one_rows(size: dict, out: dict) -> list[Row]:
    """Target 1: one scenario at a time, against Basilisk's module cycle, in a fresh process."""
    one = in_child("bench_analytic", "one_scenario", size["one_calls"], size["one_rounds"])
    out["one_scenario"] = one
    calls = f"medians of {one['calls'] * one['rounds']:,} calls in {one['rounds']} rounds"
    return [
        Row(f"1. one scenario through analytic.reference, diagnostics off ({calls})",
            one["reference_us"], "us", one["basilisk_us"], "us Basilisk module cycle",
            one["ratio"], TARGETS["one"], "<="),
        Row("1. the same, diagnostics on (solution spaces and DN)",
            one["reference_diagnostics_us"], "us", one["basilisk_us"],
            "us Basilisk module cycle", one["ratio_diagnostics"], TARGETS["one_diagnostics"],
            "<="),
    ]


def batch_rows(size: dict, out: dict) -> list[Row]:
    """Target 2: the analytic batch against Basilisk, and the kernel against its floor."""
    n, rounds = size["batch"], size["rounds"]
    bsk_rounds, ref_rounds = [], []
    for _ in range(rounds):  # interleaved: a slow spell of the shared machine hits both alike
        bsk_rounds.append(time_scenarios(bench_scaling.DISTINCT))
        ref_rounds.append(in_child("bench_scaling", "child_reference", n,
                                   size["reference_calls"], True))
    bsk = min(bsk_rounds)
    ref = min(ref_rounds, key=lambda r: r["seconds"])
    full = min(ref_rounds, key=lambda r: r["full_s"])
    floor = bench_scaling.kernel_floor(size["floor_batch"])
    out.update(basilisk_rounds_s=bsk_rounds, reference_rounds=ref_rounds, floor=floor)
    per = ref["seconds"] / n
    rounds_ref = ", ".join(f"{r['seconds'] / n * 1e6:.3g}" for r in ref_rounds)
    rounds_bsk = ", ".join(f"{b * 1e6:.3g}" for b in bsk_rounds)
    return [
        Row(f"2. analytic batch of {n:,} (diagnostics off), per scenario, best of {rounds} "
            f"rounds interleaved with Basilisk's ({rounds_ref} us; {rounds_bsk} us)",
            per * 1e6, "us", bsk * 1e6, "us Basilisk/call", bsk / per,
            TARGETS["speedup_basilisk"], ">="),
        Row(f"2. the whole Reference (diagnostics on), per scenario (peak RSS "
            f"{full['full_peak_rss_mb']:.0f} MB; {ref['peak_rss_mb']:.0f} MB off)",
            full["full_s"] / n * 1e6, "us", bsk * 1e6, "us Basilisk/call",
            bsk * n / full["full_s"]),
        Row(f"2. kernel CPU per scenario, one thread, {floor['n']:,} scenarios (floor: read "
            "every input, five libm calls, write every output)", floor["kernel_ns"], "ns",
            floor["floor_ns"], "ns floor", floor["kernel_ns"] / floor["floor_ns"],
            TARGETS["floor"], "<="),
    ]


def cold_rows(out: dict) -> list[Row]:
    """Target 3: `xcheck run` on an empty kernel cache against the same run warm."""
    cold = bench_campaign.cold_start()
    out["cold_start"] = cold
    notice = "compile notice printed" if cold["notice"] else "NO compile notice"
    load = ", ".join(f"{x:.1f}" for x in cold["load_before"])
    return [Row(f"3. xcheck run, empty kernel cache (exit {cold['cold_exit']}; "
                f"{len(cold['index_files'])} kernel index files; {notice}; load average {load} "
                "before each)", cold["cold_s"], "s", cold["warm_s"],
                "s warm (same cache, next run)", cold["cold_s"] / cold["warm_s"],
                TARGETS["cold_warm"], "<="),
            Row("3. the same runs' CPU, all their processes (what the host's load does not "
                "change; cores delivered: cold "
                f"{cold['cold_cpu_s'] / cold['cold_s']:.2f}, warm "
                f"{cold['warm_cpu_s'] / cold['warm_s']:.2f})", cold["cold_cpu_s"], "s",
                cold["warm_cpu_s"], "s warm", cold["cold_cpu_s"] / cold["warm_cpu_s"])]


def oracle_rows(size: dict, out: dict) -> list[Row]:
    """Target 5: one certified verdict against bare IPOPT solves of the same NLP."""
    verdicts = bench_scaling.verdict_seconds(bench_scaling.verdict_scenarios(size["verdicts"]),
                                             size["repeats"] + 1)
    out["verdicts"] = verdicts
    probs = verdicts["problems"]
    m = len(probs)
    certified = sum(p["certified"] for p in probs)
    median = float(np.median([p["verdict_s"] / p["bare_s"] for p in probs]))
    return [Row(f"5. certified 3-level verdict, mean of {m} campaign scenarios ({certified} "
                f"certified, {sum(p['solves'] for p in probs) / m:.1f} IPOPT runs; per-problem "
                f"median ratio {median:.2f})", verdicts["verdict_s"] * 1e3, "ms",
                verdicts["unit_s"] * 1e3, "ms bare IPOPT (mean)",
                verdicts["verdict_s"] / verdicts["unit_s"], TARGETS["verdict_bare"], "<=")]


def campaign_rows(size: dict, out: dict) -> list[Row]:
    """Target 4: 2 against 1 worker of a started Dask cluster, runner overhead, start cost."""
    n = size["campaign"]
    best = bench_campaign.started_rounds(n, size["campaign_rounds"])
    one, two = best["one"], best["two"]
    oracle_per = one["oracle_s"] / n
    over = bench_campaign.runner_overhead(one["rows"], n)
    runner = sum(over.values())
    start = min(best["start_s"])
    out.update(campaign={k: {x: y for x, y in r.items() if x != "rows"}
                         for k, r in best.items() if k != "start_s"},
               cluster_start_s=best["start_s"], runner=over)
    share = bench_campaign.share
    return [
        Row(f"4. campaign of {n} on 2 workers of a Dask cluster started once ({share(two)}; "
            f"1 worker: {share(one)})", two["wall_s"], "s", one["wall_s"],
            "s 1 worker, same cluster", one["wall_s"] / two["wall_s"], TARGETS["workers"], ">="),
        Row("4. runner overhead per scenario (chunks, pickling, files)", runner * 1e6, "us",
            oracle_per * 1e3, "ms oracle/scenario", runner / oracle_per, TARGETS["runner"],
            "<="),
        Row("4. chunk time outside the oracle per scenario (the analytic candidate, verdicts, "
            "row metrics; 1 worker)", (one["work_s"] - one["oracle_s"]) / n * 1e3, "ms",
            oracle_per * 1e3, "ms oracle/scenario", (one["work_s"] - one["oracle_s"]) /
            one["oracle_s"]),
        Row("4. start of a local Dask cluster of 2 workers (`local:2` pays it per campaign; "
            "best of " + ", ".join(f"{s:.2f}" for s in best["start_s"]) + " s)", start, "s",
            one["wall_s"], "s 1-worker campaign", start / one["wall_s"]),
    ]


def profiles(size: dict, out: dict) -> str:
    """The analytic batch by stage and the oracle verdict by component, as text."""
    stages, top = bench_scaling.analytic_profile(size["profile_batch"])
    verdict = bench_scaling.oracle_profile(
        bench_scaling.verdict_problems(bench_scaling.verdict_scenarios(size["verdicts"])))
    parts = bench_scaling.spaces_parts(size["profile_batch"])
    kernel = bench_kernel.stage_costs(size["profile_batch"])
    census = bench_scaling.level_census(size["census"])
    out.update(analytic_profile=stages, analytic_top=top, oracle_profile=verdict,
               spaces_parts=parts, level_census=census, kernel_stages_ns=kernel)
    total = stages["total (profiled)"]
    lines = [f"analytic.reference on {size['profile_batch']:,} scenarios (cProfile):"]
    lines += [f"  {k:62s} {v:8.4f} s {v / total:6.1%}" for k, v in stages.items()]
    lines.append("  functions with the most own time:")
    lines += [f"    {k:60s} {v:8.4f} s {v / total:6.1%}" for k, v in top]
    lines.append(f"the compiled kernel by stage (bench_kernel.py), {size['profile_batch']:,} "
                 "scenarios, one thread, CPU ns per scenario:")
    lines += [f"  {k:72s} {v:7.1f}" for k, v in kernel.items()]
    spaces_total = sum(parts.values())
    lines.append(f"solution spaces (target 2) on {size['profile_batch']:,} scenarios, by part:")
    lines += [f"  {k:62s} {v:8.4f} s {v / spaces_total:6.1%}" for k, v in parts.items()]
    per = verdict["seconds_per_verdict"]
    lines.append(f"oracle.solve, mean of {verdict['verdicts']} three-level verdicts (cProfile):")
    for key in ("seconds_per_verdict", "ipopt_s", "cvxpy_s", "cvxpy_overhead_s",
                "conic_solver_s", "glue_s"):
        lines.append(f"  {key:62s} {verdict[key] * 1e3:8.2f} ms {verdict[key] / per:6.1%}")
    lines.append(f"  {'IPOPT runs (oracle count) / calls into CasADi / into cvxpy':62s} "
                 f"{verdict['ipopt_solves']:.1f} / {verdict['casadi_calls']:.1f} / "
                 f"{verdict['cvxpy_calls']:.1f}")
    lines.append("  functions with the most own time:")
    lines += [f"    {k:60s} {v * 1e3 / verdict['verdicts']:8.2f} ms" for k, v in verdict["top"]]
    lines.append(f"second level of {census['scenarios']} campaign scenarios, bare IPOPT from the "
                 f"aligned attitude: warm start already meets it in {census['warm_start_meets']}, "
                 f"{census['failed']} runs failed; converged runs: median "
                 f"{census['iterations_median']:.0f} iterations (95th percentile "
                 f"{census['iterations_p95']:.0f}), {census['converged_s_median'] * 1e3:.2f} ms; "
                 f"failed runs: {census['failed_s_median'] * 1e3:.1f} ms (medians)")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="smaller sizes, no profiles; figures indicative")
    parser.add_argument("--json", type=Path, metavar="PATH", help="write every measurement here")
    args = parser.parse_args(argv[1:])
    quick, path = args.quick, args.json
    size = QUICK if quick else FULL
    out: dict = {"quick": quick, "size": size}

    def save() -> None:
        if path is not None:
            path.write_text(json.dumps(out, indent=1, default=float) + "\n")

    start = time.perf_counter()
    rows = (one_rows(size, out) + batch_rows(size, out) + cold_rows(out) + campaign_rows(size, out)
            + oracle_rows(size, out))
    out["rows"] = [{**vars(r), "met": r.met} for r in rows]
    out["seconds"] = time.perf_counter() - start
    print(table(rows), flush=True)  # before the profiles: a failing profile loses no figure
    save()
    if not quick:
        print()
        print(profiles(size, out))
        save()
    missed = [r.figure for r in rows if r.met is False]
    print(f"\n{len(missed)} of {sum(r.met is not None for r in rows)} targets missed"
          + ("" if not quick else " (--quick: indicative sizes)")
          + f"; the table took {out['seconds']:.0f} s")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
