"""Erratum 12 on the surface: generic cones after a constant power level, power first.

`surface_generic_cones.py N SEED [--variants]`: the scenario power-first-two-parallel-pairs.toml
(a = h1, s = hR1 exactly: the attitudes of least alignment error are a surface) with N random
cones (random axes, half-angles 0.3 to 2.8 rad, keep-in and keep-out in turn) and random
current attitudes; with --variants each also at +-1 and +-4 ulp of one component of a and of s
(ULPS) and in two random body and inertial frames (comparisons.variants). Both paths of the
analytic solver (compiled kernel and numpy) against the best point of a 361 x 361 grid of the
surface
(tests/comparisons/brute_force.relaxed_truth, scipy only). Prints, per path, how often the cone
is worse than that witness, and how often both hold the cone but the analytic attitude is
farther from BN, with the largest of each.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import analytic
from analytic.reference import _reference
from comparisons import metrics, variants
from comparisons.scenario import Requirement, Scenario, load

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tests" / "comparisons"))
import brute_force  # noqa: E402

HOLD = 1e-12
"""A cone holds when its violation is at most this (cosine)."""


ULPS = (1, -1, 4, -4)
"""The neighbours: a and s each moved by this many units in the last place (of one component)."""


def _ulp(v: tuple, i: int, k: int) -> tuple:
    """v with component i moved by k units in the last place."""
    w = list(v)
    for _ in range(abs(k)):
        w[i] = float(np.nextafter(w[i], np.copysign(np.inf, k)))
    return tuple(w)


def cases(n: int, seed: int, variants_too: bool = False) -> list[Scenario]:
    """The N random generic-cone scenarios (module doc), with their variants if asked."""
    rng = np.random.default_rng(seed)
    power, align = load(HERE / "power-first-two-parallel-pairs.toml").requirements
    out = []
    for k in range(n):
        sigma = tuple(float(x) for x in Rotation.random(random_state=rng).as_mrp())
        u, v = (x / np.linalg.norm(x) for x in rng.normal(size=(2, 3)))
        kind = "keep_out" if k % 2 else "keep_in"
        cone = Requirement(kind, tuple(u), tuple(v), theta=float(rng.uniform(0.3, 2.8)))
        s = Scenario(f"surface-generic-{k}", sigma, (power, align, cone))
        out.append(s)
        if variants_too:
            for u in ULPS:
                nudged = Requirement("power", _ulp(power.body_B, (k + u) % 3, u),
                                     _ulp(power.inertial_N, (k + u + 1) % 3, -u), K=power.K)
                out.append(Scenario(f"{s.name}-ulp{u:+d}", sigma, (nudged, align, cone)))
            out += [x.scenario for x in variants.frame_variants(s, 2, seed=k)]
    return out


def _requirements(s: Scenario) -> list:
    """The scenario's requirements as analytic.reference takes them."""
    kinds = {"align": analytic.Align, "power": analytic.Power, "keep_in": analytic.KeepIn,
             "keep_out": analytic.KeepOut}
    return [kinds[r.kind](np.array(r.body_B), np.array(r.inertial_N), *(
        [r.K] if r.kind == "power" else [] if r.kind == "align" else [r.theta]))
        for r in s.requirements]


def compare(s: Scenario) -> dict[bool, dict]:
    """Per path (compiled True or False): power violation, alignment error (rad), the cone's
    excess over the grid witness and, where both hold the cone, the extra slew over it (rad)."""
    m_t = metrics.evaluate(s, brute_force.relaxed_truth(s, n_surface=361))
    out = {}
    for compiled in (True, False):
        m = metrics.evaluate(s, _reference(s.BN[None], _requirements(s), None,
                                           compiled=compiled).RN[0])
        held = m["violations"][2] <= HOLD and m_t["violations"][2] <= HOLD
        out[compiled] = dict(power=m["violations"][0], alignment=m["alignment_rad"],
                             cone_excess=m["violations"][2] - m_t["violations"][2],
                             slew_excess=m["slew_rad"] - m_t["slew_rad"] if held else 0.0)
    return out


def main() -> None:
    """Print the counts and the largest differences for both paths."""
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    n, seed = (int(args[0]), int(args[1])) if len(args) > 1 else (20, 1)
    both = [compare(s) for s in cases(n, seed, "--variants" in sys.argv)]
    for compiled in (True, False):
        rows = [b[compiled] for b in both]
        worse = sum(r["cone_excess"] > 1e-9 for r in rows)
        farther = sum(r["slew_excess"] > 1e-6 for r in rows)
        power = max(r["power"] for r in rows)
        align = max(abs(r["alignment"] - np.pi / 2) for r in rows)
        print(f"{'kernel' if compiled else 'numpy '}: {len(rows)} scenarios, cone worse than the "
              f"grid witness in {worse}, farther from BN (cone held by both) in {farther}; "
              f"largest cone excess {max(r['cone_excess'] for r in rows):.3g}, largest extra "
              f"slew {max(r['slew_excess'] for r in rows):.3g} rad; power violation <= "
              f"{power:.1e}, |alignment - 90 deg| <= {align:.1e} rad")


if __name__ == "__main__":
    main()
