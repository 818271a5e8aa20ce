"""A Basilisk case file across its ulp neighbourhood.

`neighbourhood.py FILE`: every component of each inertial vector and of sigma_BN moved by +-1
and +-2 ulp, one at a time (the case and 48 neighbours for three requirements); Basilisk
against the analytic solver, the first level where they differ by more than the scenario's
tolerance (rad for the alignment, cosine otherwise), per level: rows and the range of
Basilisk's excess. Prints the figures of the B14 and B15 rows of docs/basilisk.md.
"""

from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np

from comparisons import metrics
from comparisons.campaign.chunks import solve_safely
from comparisons.scenario import Scenario, load

ULPS = (1, -1, 2, -2)


def nudged(v: tuple[float, ...], k: int, i: int) -> tuple[float, ...]:
    """v with component i moved by k units in the last place."""
    out = list(v)
    for _ in range(abs(k)):
        out[i] = float(np.nextafter(out[i], np.copysign(np.inf, k)))
    return tuple(out)


def neighbours(s: Scenario) -> list[Scenario]:
    """The scenario and its one-component ulp neighbours."""
    out = [s]
    for i in range(3):
        for k in ULPS:
            for j, r in enumerate(s.requirements):
                reqs = list(s.requirements)
                reqs[j] = replace(r, inertial_N=nudged(r.inertial_N, k, i))
                out.append(replace(s, requirements=tuple(reqs)))
            out.append(replace(s, sigma_BN=nudged(s.sigma_BN, k, i)))
    return out


def first_differences(cases: list[Scenario]) -> dict[str, list[float]]:
    """Per first differing level ("LEVEL:kind", or "none"), Basilisk's excess over the analytic
    solver there (for "none": its extra slew, rad)."""
    out: dict[str, list[float]] = {}
    for s, b, x in zip(cases, solve_safely("basilisk", cases), solve_safely("analytic", cases),
                       strict=True):
        mb, mx = metrics.evaluate(s, b.RN), metrics.evaluate(s, x.RN)
        for level, r in enumerate(s.requirements):
            if r.kind == "align":
                d, tol = mb["alignment_rad"] - mx["alignment_rad"], s.tolerances.alignment_rad
            else:
                d = mb["violations"][level] - mx["violations"][level]
                tol = s.tolerances.violation
            if abs(d) > tol:
                out.setdefault(f"{level}:{r.kind}", []).append(d)
                break
        else:
            out.setdefault("none", []).append(mb["slew_rad"] - mx["slew_rad"])
    return out


def main() -> None:
    """Print the neighbourhood figures of the case file given."""
    cases = neighbours(load(sys.argv[1]))
    print(f"{sys.argv[1]}: the case and {len(cases) - 1} ulp neighbours")
    for level, d in first_differences(cases).items():
        d = np.array(d)
        print(f"  first differing level {level}: {d.size} rows, Basilisk's excess {d.min():.3g} "
              f"to {d.max():.3g}, above 0.1 in {int(np.sum(d > 0.1))}")


if __name__ == "__main__":
    main()
