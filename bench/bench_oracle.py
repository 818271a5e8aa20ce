"""Cost of one certified oracle verdict in units of one bare IPOPT solve, and the acceptance run.

    .venv/bin/python bench/bench_oracle.py [N]            # speed, N seeded problems (200)
    .venv/bin/python bench/bench_oracle.py --acceptance   # 1000 apk, 200 pak, 200 apkk

Speed: for N seeded align-power-keep_out problems, times `oracle.solve` (every level with its
convex bound, multistart where uncertified, the tie-break) and, as the baseline measured in
the same run, one bare IPOPT solve of the same NLP: the keep-out level with the alignment and
the power requirement held, from the current attitude. Prints both and their ratio (target:
at most 2), overall and per problem (median, 90th percentile); each time is the best
of three runs, to damp the noise of a shared machine.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from oracle import acceptance, solve
from oracle.attitude import quaternion_from_dcm
from oracle.lexicographic import alignment_rows, effective_row, exact_rows
from oracle.nlp import solve_level


def bare_solve(problem) -> None:
    """One IPOPT run of the last level's NLP (alignment and power held) from q_BN."""
    align, power, keep_out = problem.requirements
    rows = alignment_rows(align.u_B, align.v_N) + exact_rows(power)
    solve_level(quaternion_from_dcm(problem.BN), rows, effective_row(keep_out))


def timed(fn, problem, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn(problem)
        best = min(best, time.perf_counter() - t)
    return best


def speed(n: int) -> None:
    rng = np.random.default_rng([2026, 0])
    problems = [acceptance.random_problem(rng, "apk") for _ in range(n)]
    solve(problems[0])  # build the cached IPOPT and conic problems first
    bare_solve(problems[0])
    bare = np.array([timed(bare_solve, p, 3) for p in problems])
    verdict = np.array([timed(solve, p, 3) for p in problems])
    sols = [solve(p) for p in problems]
    full = np.array([s.certified and (s.tie_break is None or s.tie_break.certified)
                     for s in sols])
    ratio = verdict / bare
    print(f"{n} align-power-keep_out problems")
    print(f"  bare IPOPT solve       {1e3 * bare.mean():8.3f} ms (mean), "
          f"{1e3 * np.median(bare):.3f} ms (median)")
    print(f"  certified verdict      {1e3 * verdict.mean():8.3f} ms (mean), "
          f"{1e3 * np.median(verdict):.3f} ms (median)")
    print(f"  ratio of means         {verdict.mean() / bare.mean():8.2f}  (target <= 2)")
    print(f"  per-problem ratio      median {np.median(ratio):.2f}, "
          f"90th percentile {np.percentile(ratio, 90):.2f}")
    print(f"  fully certified        {full.sum()}/{n} (every level and the tie-break)")
    print(f"  ratio of means, fully certified only  "
          f"{verdict[full].mean() / bare[full].mean():.2f}")
    print(f"  IPOPT runs per verdict {np.mean([s.solves for s in sols]):.2f} (mean)")


def full_acceptance() -> None:
    for family, n in (("apk", 1000), ("pak", 200), ("apkk", 200)):
        t = time.perf_counter()
        fig = acceptance.run(family, n)
        print(fig, f"[{time.perf_counter() - t:.0f} s]")
        for i, why in fig.failures:
            print(f"    flagged: seed index {i}: {why}")


if __name__ == "__main__":
    if "--acceptance" in sys.argv[1:]:
        full_acceptance()
    else:
        speed(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
