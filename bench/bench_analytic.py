"""Benchmark of analytic.reference on random scenarios: scenarios per second and peak memory.

Run: .venv/bin/python bench/bench_analytic.py [N] [--profile] [--basilisk M]
     .venv/bin/python bench/bench_analytic.py --one [CALLS] [--rounds R]
(default N = 1,000,000, M = 20,000 Basilisk calls). --one: one scenario at a time
(`one_scenario`, the ratio to Basilisk's module cycle measured alongside; default 2000 calls,
3 rounds; then `one_scenario_stages`, where the time goes; exit 1 on a missed target).
Otherwise prints the first-call (JIT compile or
cache load) time separately, then rates of warm calls (best of 2), ratios to the targets
(reference 5e6/s, spaces 2e6/s), to a baseline measured in the same run (numpy's batched 3x3
matmul over N) and to Basilisk's oneAxisSolarArrayPoint per call
(bench.bench_basilisk.basilisk_rate, target >= 35x), and the peak traced memory. Nothing is
asserted.
"""

from __future__ import annotations

import cProfile
import pstats
import sys
import time
import tracemalloc

import numpy as np

import analytic as an
from analytic.alignment import perpendicular
from analytic.choice import closest_to

TARGET_REFERENCE = 5e6
TARGET_SPACES = 2e6
TARGET_ONE = 1.0
"""One scenario through analytic.reference (diagnostics off): at most this many Basilisk
module cycles (inputs written, Reset, UpdateState, output read)."""
TARGET_ONE_DIAGNOSTICS = 1.5
"""The same with diagnostics on."""


def _units(rng: np.random.Generator, n: int) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def scenarios(n: int, seed: int = 1) -> tuple:
    rng = np.random.default_rng(seed)
    BN = an.frames.quat_to_dcm(rng.normal(size=(n, 4)))
    a = _units(rng, n)
    reqs = [an.Align(_units(rng, n), _units(rng, n)),
            an.Power(a, _units(rng, n), rng.uniform(0, 0.5, n)),
            an.KeepOut(_units(rng, n), _units(rng, n), rng.uniform(0.2, 2.0, n))]
    return BN, reqs, an.ArrayGeometry(perpendicular(a), rng.uniform(-3, 3, n),
                                      rng.uniform(0.5, 1.5, n))


def timed(fn, *args) -> tuple[float, float]:
    """(seconds: best of 2 untraced calls, peak traced MB of a third call)."""
    best = float("inf")
    for _ in range(2):
        t0 = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t0)
    tracemalloc.start()
    fn(*args)
    peak = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    return best, peak


def first_call(fn, *args) -> float:
    """Seconds of one call (the first: JIT compilation, or loading numba's on-disk cache)."""
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


def main(n: int, n_basilisk: int) -> None:
    BN, reqs, array = scenarios(n)
    t_jit = first_call(an.reference, *scenarios(1000))
    t_jit_sp = first_call(an.power_space, *np.zeros((3, 10)), np.zeros(10))
    t_base, _ = timed(lambda: BN @ BN)
    t_ref, peak = timed(an.reference, BN, reqs, array)
    t_lean, peak_lean = timed(lambda: an.reference(BN, reqs, array, diagnostics=False))
    rng = np.random.default_rng(2)
    A, B, C, D, E, F = rng.uniform(-1, 1, (6, n))
    K, Q = rng.uniform(0, 0.5, n), rng.uniform(-1, 1, n)

    def spaces() -> None:
        Psi = an.power_space(A, B, C, K)
        Theta = an.keepout_space(D, E, F, Q)
        Psi.intersection(Theta)
        closest_to(Psi, Theta)

    t_sp, peak_sp = timed(spaces)
    print(f"N = {n:,} scenarios (align, power, keep-out, array)")
    print(f"first call (JIT compile or cache load): reference {t_jit:.2f} s, "
          f"spaces {t_jit_sp:.2f} s (not in the rates)")
    print(f"baseline batched 3x3 matmul : {n / t_base:14,.0f} /s")
    for name, t, mb in (("analytic.reference          ", t_ref, peak),
                        ("  diagnostics=False         ", t_lean, peak_lean)):
        print(f"{name}: {n / t:14,.0f} /s  = {n / t / TARGET_REFERENCE:.3f} x target 5e6/s, "
              f"{t / t_base:.0f} x baseline time; peak {mb:,.0f} MB (target < 2000)")
    print(f"spaces + intersection + Eq38: {n / t_sp:14,.0f} /s  "
          f"= {n / t_sp / TARGET_SPACES:.3f} x target 2e6/s; peak {peak_sp:,.0f} MB")
    if n_basilisk > 0:
        from bench_basilisk import basilisk_rate

        rate_bsk = basilisk_rate(n_basilisk)
        print(f"Basilisk oneAxisSolarArrayPoint: {rate_bsk:14,.0f} /s ({1e6 / rate_bsk:.2f} us a "
              f"call, {n_basilisk:,} calls); analytic.reference = "
              f"{n / t_ref / rate_bsk:.1f} x Basilisk, {n / t_lean / rate_bsk:.1f} x without "
              "diagnostics (target >= 35)")


def one_scenario(calls: int = 2000, rounds: int = 3, seed: int = 0) -> dict[str, float]:
    """One scenario per call, analytic.reference against Basilisk's oneAxisSolarArrayPoint cycle
    through Python (bench_basilisk.cycle_seconds with Reset), on the same `calls` scenarios
    (bench_scaling.basilisk_scenarios: align h1 on hR, full Sun on a1 with K = 0, a keep-out
    cone on the Sun: the target-1 requirements), each call timed on its own. The three are
    measured in turn, `rounds` times (a slow spell of the shared machine hits all alike); each
    figure is the median of all its calls (us) and the ratios are to Basilisk's median."""
    from bench_basilisk import cycle_seconds, random_problems
    from bench_scaling import analytic_problem, basilisk_scenarios

    sc = basilisk_scenarios(calls, seed)
    problems = [analytic_problem({k: v[i] for k, v in sc.items()}) for i in range(calls)]
    bsk_problems = random_problems(calls, seed)
    an.reference(*problems[0])  # the kernels loaded before the clock
    an.reference(*problems[0], diagnostics=False)
    clock = time.perf_counter
    times: dict[str, list[float]] = {"basilisk": [], "lean": [], "full": []}
    for _ in range(rounds):
        times["basilisk"] += cycle_seconds(bsk_problems)
        for key, diagnostics in (("lean", False), ("full", True)):
            for BN, reqs in problems:
                t0 = clock()
                an.reference(BN, reqs, diagnostics=diagnostics)
                times[key].append(clock() - t0)
    bsk, lean, full = (float(np.median(times[k])) * 1e6 for k in ("basilisk", "lean", "full"))
    return {"calls": calls, "rounds": rounds, "basilisk_us": bsk, "reference_us": lean,
            "reference_diagnostics_us": full, "ratio": lean / bsk,
            "ratio_diagnostics": full / bsk, "target": TARGET_ONE,
            "target_diagnostics": TARGET_ONE_DIAGNOSTICS}


def one_scenario_stages(calls: int = 2000, seed: int = 0) -> dict[str, float]:
    """Where one scenario's time goes (diagnostics off), medians (us) of `calls` timed calls of
    each stage of analytic.reference on the same first scenario: the order check, the inputs
    packed (kernels.solve_one's input array), the packed kernel alone, the same scenario through
    the 36 parameters of the one-thread kernel (what the packing saves), the Reference made
    from its fields."""
    import importlib

    from bench_scaling import analytic_problem, basilisk_scenarios

    from analytic import kernels

    ref_mod = importlib.import_module("analytic.reference")
    sc = basilisk_scenarios(1, seed)
    BN, reqs = analytic_problem({k: v[0] for k, v in sc.items()})
    kinds = tuple(r.kind for r in reqs)
    out, _, _ = ref_mod._solve_compiled(BN, reqs, 0, None, False)
    x = ref_mod._single_inputs(BN, reqs, None)
    codes, o = ref_mod._one_plan(kinds, 0, 1, False, False, False, ref_mod.SPACE_CAPACITY)
    buffers = (np.empty(o[-1]), np.empty(len(reqs) + 1, np.int8),
               np.empty(2 * len(reqs) + (len(reqs) - 1) * ref_mod.SPACE_CAPACITY, bool),
               np.empty(len(reqs) - 1, np.int64))
    L, pad = len(reqs), kernels.MAX_LEVELS - len(reqs)
    rows = [BN[None]] + [y for r in reqs for y in (r.u_B[None], r.v_N[None], np.zeros((1, 1)))]
    fresh = ref_mod._outputs(1, L, 1, False, False, ref_mod.SPACE_CAPACITY)
    args = (rows[0], tuple(rows[1::3]) + (ref_mod._PAD[(3,)],) * pad,
            tuple(rows[2::3]) + (ref_mod._PAD[(3,)],) * pad,
            tuple(rows[3::3]) + (ref_mod._PAD[(1,)],) * pad, ref_mod._kind_codes(kinds), 0, 1,
            False, ref_mod._PAD[(3,)], ref_mod._PAD[(1,)][0], ref_mod._PAD[(1,)][0], False,
            8 + 6 * L, ref_mod._TOLERANCES, False, *(fresh[k] for k in kernels.OUTPUTS))
    stages = {
        "whole call": lambda: an.reference(BN, reqs, diagnostics=False),
        "order check": lambda: ref_mod._order_of(tuple(map(type, reqs))),
        "inputs packed": lambda: ref_mod._single_inputs(BN, reqs, None),
        "packed kernel (kernels.solve_one)": lambda: kernels.solve_one(x, codes, *buffers),
        "for scale: the 36-parameter one-thread kernel": lambda: kernels.solve_aligned_serial(
            *args),
        "Reference made from its fields": lambda: ref_mod._fields_set(an.Reference, out),
    }
    clock, medians = time.perf_counter, {}
    for name, run in stages.items():
        run()
        seconds = []
        for _ in range(calls):
            t0 = clock()
            run()
            seconds.append(clock() - t0)
        medians[name] = float(np.median(seconds)) * 1e6
    return medians


def print_one_scenario(f: dict[str, float]) -> bool:
    """Print `one_scenario`'s figures; whether both targets are met."""
    met = f["ratio"] <= f["target"] and f["ratio_diagnostics"] <= f["target_diagnostics"]
    print(f"one scenario at a time, medians of {f['calls'] * f['rounds']:,} calls "
          f"({f['rounds']} rounds):")
    print(f"  Basilisk module cycle (write, Reset, UpdateState, read): {f['basilisk_us']:7.2f} us")
    print(f"  analytic.reference, diagnostics off: {f['reference_us']:7.2f} us = "
          f"{f['ratio']:.2f} x Basilisk (target <= {f['target']:g})")
    print(f"  analytic.reference, diagnostics on:  {f['reference_diagnostics_us']:7.2f} us = "
          f"{f['ratio_diagnostics']:.2f} x Basilisk (target <= {f['target_diagnostics']:g})")
    return met


def profile(n: int) -> None:
    """Where the time of analytic.reference goes: the 15 most expensive functions (own time)."""
    BN, reqs, array = scenarios(n)
    prof = cProfile.Profile()
    prof.runcall(an.reference, BN, reqs, array)
    pstats.Stats(prof).sort_stats("tottime").print_stats(15)


if __name__ == "__main__":
    if "--help" in sys.argv or "-h" in sys.argv:
        print(__doc__)
        sys.exit(0)
    argv = sys.argv[1:]
    if "--one" in argv:
        argv.remove("--one")
        n_rounds = 3
        if "--rounds" in argv:
            i = argv.index("--rounds")
            n_rounds = int(argv[i + 1])
            del argv[i:i + 2]
        n_calls = int(argv[0]) if argv else 2000
        ok = print_one_scenario(one_scenario(n_calls, n_rounds))
        print("  by stage, medians (us):")
        for stage, us in one_scenario_stages(n_calls).items():
            print(f"    {stage:44s} {us:7.2f}")
        sys.exit(0 if ok else 1)
    n_bsk = 20_000
    if "--basilisk" in argv:
        i = argv.index("--basilisk")
        n_bsk = int(argv[i + 1])
        del argv[i:i + 2]
    args = [a for a in argv if a != "--profile"]
    size = int(args[0]) if args else 1_000_000
    main(size, n_bsk)
    if "--profile" in sys.argv:
        profile(size)
