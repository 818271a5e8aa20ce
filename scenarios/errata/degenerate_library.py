"""The whole singular-geometry library against the analytic solver, with a cheap exact truth.

`degenerate_library.py [SIZE|all] [CHUNK]`: `brute_force.disagreements` (its tolerances and
truths: the aligned circle and the circles or surface of least alignment error, sampled and
refined) over `comparisons.degenerate.family(size=SIZE)` (all: the 3410 scenarios, both
orders, one random-frame variant of each case), CHUNK scenarios at a time with a progress
line each, except that the least alignment error of the power-first rows is the closed form
`least_alignment_error` instead of brute_force.relaxed_alignment's (rho, chi) search, which
took most of the time. Prints the disagreements and the largest difference per family.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from comparisons import degenerate
from comparisons.scenario import Scenario

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "comparisons"))
import brute_force


def _angle(x: np.ndarray, y: np.ndarray) -> float:
    return math.atan2(float(np.linalg.norm(np.cross(x, y))), float(x @ y))


def least_alignment_error(s: Scenario) -> float:
    """rho* (rad) of a power-first scenario in closed form. brute_force.relaxed_alignment's
    condition: hR1's body direction w admits an attitude holding |a . s_B| <= sin(gamma) iff
    [|alpha - delta|, min(alpha + delta, 2 pi - alpha - delta)] (alpha = angle(a, w), delta =
    angle(s, hR1)) meets [pi/2 - gamma, pi/2 + gamma], i.e. iff alpha lies in [lo, pi - lo],
    lo = |pi/2 - delta| - gamma. The nearest such w to h1 (beta = angle(a, h1) from a) is
    max(0, lo - min(beta, pi - beta)) away: |pi/2 - beta| + |pi/2 - delta| - pi/2 - gamma."""
    power = s.requirements[0]
    align = next(r for r in s.requirements if r.kind == "align")
    beta = _angle(np.array(power.body_B), np.array(align.body_B))
    delta = _angle(np.array(power.inertial_N), np.array(align.inertial_N))
    gap = abs(0.5 * math.pi - beta) + abs(0.5 * math.pi - delta) - 0.5 * math.pi
    return max(0.0, gap - math.asin(power.K))


def main() -> None:
    """Run the library in chunks and print the counts (`brute_force.report`)."""
    arg = sys.argv[1] if len(sys.argv) > 1 else "all"
    chunk = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    brute_force.report(degenerate.family(size=None if arg == "all" else int(arg)), chunk,
                       least_error=least_alignment_error)


if __name__ == "__main__":
    main()
