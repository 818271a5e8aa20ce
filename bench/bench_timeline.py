"""Benchmark of the timeline reference: comparisons.timeline.analytic_timeline (one vectorised
analytic solve over all steps, the continuity policy, a second vectorised solve, exact rates
and the order-4 acceleration) against a baseline measured in the same run: one
analytic.reference call per step with the previous reference as the current attitude (the
same policy, step by step, without rates). Also prints the largest attitude difference
between the two (rad) up to the first tie (at a tie each may take the other branch, and
then follows it).

Run: .venv/bin/python bench/bench_timeline.py [N]   (default N = 2000 steps). Nothing is
asserted.
"""

from __future__ import annotations

import sys
import time

import numpy as np

import analytic
from comparisons import metrics
from comparisons import timeline as T


def sequential(tl: T.Timeline) -> np.ndarray:
    """RN (n, 3, 3) by one analytic.reference per step, BN = the previous reference."""
    H = tl.headings()
    reqs = T.step_requirements(tl, H)
    out = np.empty((len(tl.t), 3, 3))
    prev = tl.base.BN
    for k in range(len(tl.t)):
        step = [type(r)(*(np.asarray(x)[k] if np.ndim(x) else x for x in vars(r).values()))
                for r in reqs]
        prev = out[k] = analytic.reference(prev, step).RN
    return out


def main(n: int) -> None:
    for tl in (T.gimbal_sweep(n=n), T.psyche_spiral(n=n)):
        start = time.perf_counter()
        base = sequential(tl)
        t_base = time.perf_counter() - start
        start = time.perf_counter()
        ref = T.analytic_timeline(tl)
        t_tl = time.perf_counter() - start
        first_tie = min((e.step for e in ref.events if e.kind == "tie"), default=n)
        diff = max((metrics.attitude_distance(a, b)
                    for a, b in zip(base[:first_tie], ref.RN[:first_tie], strict=True)),
                   default=0.0)
        print(f"{tl.name:14s} n={n}: baseline (per step) {t_base:.3f} s, timeline "
              f"{t_tl:.3f} s, ratio baseline/timeline {t_base / t_tl:.2f}; "
              f"{n / t_tl:.0f} steps/s; largest attitude difference {diff:.2e} rad before step "
              f"{first_tie}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
