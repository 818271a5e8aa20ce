"""Erratum 12, the open part: generic cones after a constant power level on the surface.

`surface_generic_cones.py N SEED`: the scenario power-first-two-parallel-pairs.toml (a = h1,
s = hR1 exactly: the attitudes of least alignment error are a surface) with N random cones
(random axes, half-angles 0.3 to 2.8 rad, keep-in and keep-out in turn) and random current
attitudes; the analytic solver against the best point of a 361 x 361 grid of the surface
(tests/comparisons/brute_force.relaxed_truth, scipy only). Prints how often the cone is worse
than that witness, and how often the cone is held by both but the attitude is farther from BN.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from comparisons import metrics
from comparisons.scenario import Requirement, Scenario, load
from comparisons.solvers.analytic import AnalyticSolver

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tests" / "comparisons"))
import brute_force  # noqa: E402


def main() -> None:
    """Print the counts and the largest differences."""
    n, seed = (int(sys.argv[1]), int(sys.argv[2])) if len(sys.argv) > 2 else (20, 1)
    rng = np.random.default_rng(seed)
    power, align = load(HERE / "power-first-two-parallel-pairs.toml").requirements
    cone_worse, farther, rows = 0, 0, []
    for k in range(n):
        sigma = tuple(float(x) for x in Rotation.random(random_state=rng).as_mrp())
        u, v = (x / np.linalg.norm(x) for x in rng.normal(size=(2, 3)))
        kind = "keep_out" if k % 2 else "keep_in"
        cone = Requirement(kind, tuple(u), tuple(v), theta=float(rng.uniform(0.3, 2.8)))
        s = Scenario(f"surface-generic-{k}", sigma, (power, align, cone))
        m = metrics.evaluate(s, AnalyticSolver().solve([s])[0].RN)
        m_t = metrics.evaluate(s, brute_force.relaxed_truth(s, n_surface=361))
        dv, ds = m["violations"][2] - m_t["violations"][2], m["slew_rad"] - m_t["slew_rad"]
        cone_worse += dv > 1e-9
        farther += abs(dv) <= 1e-9 and m_t["violations"][2] <= 1e-12 and ds > 1e-6
        rows.append((dv, ds))
    print(f"{n} generic cones on the surface: cone worse than the grid witness in {cone_worse}, "
          f"farther from BN (cone held by both) in {farther}; largest cone excess "
          f"{max(r[0] for r in rows):.3g}, largest extra slew {max(r[1] for r in rows):.3g} rad")


if __name__ == "__main__":
    main()
