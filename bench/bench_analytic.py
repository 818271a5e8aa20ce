"""Benchmark of analytic.reference on random scenarios: scenarios per second and peak memory.

Run: .venv/bin/python bench/bench_analytic.py [N] [--profile] [--basilisk M]
(default N = 1,000,000, M = 20,000 Basilisk calls). Prints the first-call (JIT compile or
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
