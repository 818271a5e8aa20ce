"""The performance benchmark of issue 5: every target measured in one run against baselines
measured in the same run, printed as a table; exit status 1 when a target is missed.

    .venv/bin/python bench/run.py [--quick] [--json PATH]

--quick shrinks every size (the whole run takes a few minutes) so its figures are indicative
only; --json also writes every measurement to PATH. After the table come the profiles: the
analytic batch by stage, the solution spaces by part, one oracle verdict split into IPOPT,
cvxpy and Python glue, and a census of the second level's bare IPOPT runs.
Baselines: Basilisk's oneAxisSolarArrayPoint per call on the same scenarios (target 1), one
bare IPOPT solve of the same NLP (bench_oracle.bare_solve; targets 3 and 4), the 1-worker
campaign (target 5) and the oracle's own time per scenario (runner overhead).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import bench_campaign
import bench_kernel
import bench_scaling
import numpy as np
from bench_basilisk import time_scenarios
from common import Row, in_child, table

FULL = {"batch": 1_000_000, "growth": [10**k for k in range(3, 8)], "growth_m": 6,
        "verdicts": 10, "campaign": 2000, "campaign_rounds": 3, "profile_batch": 200_000,
        "repeats": 5, "reference_calls": 8, "census": 80}
QUICK = {"batch": 200_000, "growth": [10**k for k in range(3, 7)], "growth_m": 2,
         "verdicts": 4, "campaign": 160, "campaign_rounds": 1, "profile_batch": 50_000,
         "repeats": 2, "reference_calls": 2, "census": 40}
ROUNDS = 5
"""Target 1: rounds of (Basilisk, analytic child) measured alternately; the best of each."""
BASILISK_REFERENCE_US = 7.0
"""Issue 5's figure for one Basilisk call on "this machine" (the hosts measured 11.5 to 52 us)."""
TARGETS = {"speedup_basilisk": 35.0, "reference_rate": 5e6, "peak_mb": 2000.0,
           "spaces_rate": 2e6, "linearity": 1.25, "verdict_bare": 6.0, "workers": 1.8,
           "runner": 0.05, "xcheck_s": 120.0}


def analytic_rows(size: dict, out: dict) -> list[Row]:
    """Targets 1 to 3 (analytic): speed against Basilisk, rates, memory, growth."""
    n = size["batch"]
    bsk_rounds, ref_rounds = [], []
    for _ in range(ROUNDS):  # interleaved: a slow spell of the shared machine hits both alike
        bsk_rounds.append(time_scenarios(bench_scaling.DISTINCT))
        ref_rounds.append(in_child("bench_scaling", "child_reference", n,
                                   size["reference_calls"], True))
    bsk = min(bsk_rounds)
    ref = min(ref_rounds, key=lambda r: r["seconds"])
    full = min(ref_rounds, key=lambda r: r["full_s"])  # its own best round
    power_first = min(r["power_first_s"] for r in ref_rounds)
    out.update(basilisk_rounds_s=bsk_rounds, reference_rounds_s=[r["seconds"] for r in ref_rounds])
    rounds_ref = ", ".join(f"{r['seconds'] / n * 1e6:.3g}" for r in ref_rounds)
    median = float(np.median([s for r in ref_rounds for s in r["calls_s"]])) / n
    rounds_bsk = ", ".join(f"{b * 1e6:.3g}" for b in bsk_rounds)
    spaces = in_child("bench_scaling", "child_spaces", n, size["repeats"])
    growth = bench_scaling.batch_growth(size["growth"])
    out.update(basilisk_s=bsk, reference=ref, spaces=spaces, growth=growth)
    per = ref["seconds"] / n
    per_n = {r["n"]: r["seconds"] / r["n"] for r in growth["runs"]}
    run_of = {r["n"]: r for r in growth["runs"]}
    n_max = max(per_n)
    return [
        Row(f"1. analytic reference, {n:,} scenarios, per scenario (best of {ROUNDS} rounds "
            f"interleaved with Basilisk's: {rounds_ref} us; {rounds_bsk} us)", per * 1e6, "us",
            bsk * 1e6, "us Basilisk/call", bsk / per, TARGETS["speedup_basilisk"], ">="),
        Row(f"1. analytic reference rate (one call; the median of all {ROUNDS} x "
            f"{size['reference_calls']} calls: {1.0 / median:.3g}/s)", n / ref["seconds"], "/s",
            1.0 / bsk, "/s Basilisk", None, TARGETS["reference_rate"], ">=", "value"),
        Row(f"1. the rate on a host where Basilisk takes {BASILISK_REFERENCE_US:g} us a call (the "
            "issue's figure; this rate scaled by Basilisk's time here: both codes assumed to "
            "slow alike with the host; for reading only)",
            n / ref["seconds"] * bsk / (BASILISK_REFERENCE_US * 1e-6), "/s", bsk * 1e6,
            "us Basilisk/call"),
        Row("1. the whole Reference (diagnostics: solution spaces and DN too), per scenario "
            f"(peak RSS {full['full_peak_rss_mb']:.0f} MB)", full["full_s"] / n * 1e6, "us",
            bsk * 1e6, "us Basilisk/call", bsk * n / full["full_s"]),
        Row("1. the same requirements with power first (Section 4's order, Basilisk's other "
            "priority; best of all rounds), per scenario", power_first / n * 1e6, "us",
            bsk * 1e6, "us Basilisk/call", bsk * n / power_first),
        Row("1. analytic reference in numpy elementwise passes over the batch",
            ref["seconds"] / ref["pass_s"], "passes", ref["pass_s"] * 1e3, "ms one pass"),
        Row("1. peak RSS of the child process (inputs included)", ref["peak_rss_mb"], "MB",
            ref["rss_before_mb"], "MB before the call", ref["peak_rss_mb"] / ref["rss_before_mb"],
            TARGETS["peak_mb"], "<=", "value"),
        Row(f"2. spaces (Alg. 2, 3, intersection, Eq. 38), {n:,}", n / spaces["seconds"], "/s",
            None, "", None, TARGETS["spaces_rate"], ">=", "value"),
        Row(f"3. batch {min(per_n):,}..{n_max:,}"
            + (f" ({', '.join(f'{k:,}' for k in growth['skipped'])} skipped: memory)"
               if growth["skipped"] else "") + ": fixed overhead (line fit)",
            growth["fixed_s"] * 1e3, "ms"),
        Row("3. per-scenario cost (line fit)", growth["per_scenario_s"] * 1e6, "us"),
        Row(f"3. linearity: cost per scenario at {n_max:,} / at 100,000 (first call at "
            f"{n_max:,}: {run_of[n_max]['first_s'] / n_max * 1e6:.3g} us, "
            f"{run_of[n_max]['first_sys_s']:.3g} s system time)", per_n[n_max] * 1e6,
            "us", per_n[100_000] * 1e6, "us", per_n[n_max] / per_n[100_000],
            TARGETS["linearity"], "<="),
    ]


def oracle_rows(size: dict, out: dict) -> list[Row]:
    """Targets 3 (oracle growth) and 4 (verdict against bare IPOPT solves)."""
    verdicts = bench_scaling.verdict_seconds(bench_scaling.verdict_scenarios(size["verdicts"]),
                                             size["repeats"] + 1)
    growth = bench_scaling.requirement_growth([1, 2, 3, 4, 5, 6], size["growth_m"],
                                              verdicts["unit_s"])
    out.update(oracle_growth=growth, verdicts=verdicts)
    rows = [Row(f"3. oracle, {g['k']} requirement(s) ({g['solves']:.1f} IPOPT runs)",
                g["seconds"] * 1e3, "ms", g["bare_s"] * 1e3, "ms bare IPOPT (mean)",
                g["seconds"] / g["bare_s"]) for g in growth]
    probs = verdicts["problems"]
    m = len(probs)
    certified = sum(p["certified"] for p in probs)
    failed = sum(not p["level_success"] for p in probs)
    median = float(np.median([p["verdict_s"] / p["bare_s"] for p in probs]))
    rows.append(Row(f"4. 3-level verdict, mean of {m} ({certified} certified, "
                    f"{sum(p['solves'] for p in probs) / m:.1f} IPOPT runs; per-problem "
                    f"median ratio {median:.2f})",
                    verdicts["verdict_s"] * 1e3, "ms", verdicts["unit_s"] * 1e3,
                    "ms bare IPOPT (mean)", verdicts["verdict_s"] / verdicts["unit_s"],
                    TARGETS["verdict_bare"], "<="))
    rows.append(Row(f"4. bare IPOPT, level 2 from the aligned attitude ({failed} of {m} "
                    "failed; median of the others)", verdicts["level_s"] * 1e3, "ms",
                    verdicts["unit_s"] * 1e3, "ms bare IPOPT (mean)",
                    verdicts["level_s"] / verdicts["unit_s"]))
    return rows


def campaign_rows(size: dict, out: dict) -> list[Row]:
    """Targets 5 (campaign throughput, runner overhead) and 6 (xcheck run)."""
    n = size["campaign"]
    best = bench_campaign.best_rounds(n, size["campaign_rounds"])
    one, two, dask, started = best["one"], best["two"], best["dask"], best["started"]
    oracle_per = one["oracle_s"] / n
    over = bench_campaign.runner_overhead(one["rows"], n)
    runner = sum(over.values())
    outside_oracle = (one["work_s"] - one["oracle_s"]) / n
    xcheck_s, xcheck_code = bench_campaign.xcheck_run_seconds()
    out.update(campaign={k: {x: y for x, y in r.items() if x != "rows"}
                         for k, r in best.items()},
               runner=over, xcheck_s=xcheck_s, xcheck_exit=xcheck_code)
    share = bench_campaign.share
    return [
        Row(f"5. campaign {n} scenarios, 2 local workers ({share(two)}; 1 worker: {share(one)})",
            two["wall_s"], "s", one["wall_s"], "s 1 worker", one["wall_s"] / two["wall_s"],
            TARGETS["workers"], ">="),
        Row(f"5. campaign {n} scenarios, Dask local:2 ({share(dask)})", dask["wall_s"], "s",
            one["wall_s"], "s 1 worker", one["wall_s"] / dask["wall_s"], TARGETS["workers"],
            ">="),
        Row(f"5. campaign {n} scenarios, Dask cluster started once (as `xcheck cluster` keeps "
            "one: started before the clock, a first campaign done; for reading only, as the "
            "1-worker baseline pays the start and first solver builds that this cluster has "
            f"done; {share(started)})", started["wall_s"], "s", one["wall_s"], "s 1 worker",
            one["wall_s"] / started["wall_s"]),
        Row("5. runner overhead per scenario (chunks, pickling, files)", runner * 1e6, "us",
            oracle_per * 1e3, "ms oracle/scenario", runner / oracle_per, TARGETS["runner"],
            "<="),
        Row("5. chunk time outside the oracle per scenario (the analytic candidate, verdicts, "
            "row metrics; 1 worker)", outside_oracle * 1e3, "ms", oracle_per * 1e3,
            "ms oracle/scenario", outside_oracle / oracle_per),
        Row("5. 1-worker wall time not spent in chunks (pool start, IPC)",
            one["wall_s"] - one["work_s"], "s", one["wall_s"], "s wall",
            (one["wall_s"] - one["work_s"]) / one["wall_s"]),
        Row(f"6. xcheck run end to end (exit {xcheck_code})", xcheck_s, "s", None, "", None,
            TARGETS["xcheck_s"], "<=", "value"),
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
    parser.add_argument("--quick", action="store_true", help="smaller sizes, figures indicative")
    parser.add_argument("--json", type=Path, metavar="PATH", help="write every measurement here")
    args = parser.parse_args(argv[1:])
    quick, path = args.quick, args.json
    size = QUICK if quick else FULL
    out: dict = {"quick": quick, "size": size}

    def save() -> None:
        if path is not None:
            path.write_text(json.dumps(out, indent=1, default=float) + "\n")

    rows = analytic_rows(size, out) + oracle_rows(size, out) + campaign_rows(size, out)
    out["rows"] = [{**vars(r), "met": r.met} for r in rows]
    print(table(rows), flush=True)  # before the profiles: a failing profile loses no figure
    save()
    print()
    print(profiles(size, out))
    save()
    missed = [r.figure for r in rows if r.met is False]
    print(f"\n{len(missed)} of {sum(r.met is not None for r in rows)} targets missed"
          + ("" if not quick else " (--quick: indicative sizes)"))
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
