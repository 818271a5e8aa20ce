"""Reproduce the figures of docs/basilisk.md: each case file here, through Basilisk and through
a dense sampling of the circle of aligned attitudes (the truth, independent of Basilisk).

    .venv/bin/python docs/basilisk-cases/reproduce.py             # every case file
    .venv/bin/python docs/basilisk-cases/reproduce.py --campaign 2000

The truth for (align, power with K = 0[, one cone]): the zeros of a . RN(psi) s on
RN(psi) = PRV(h1, psi) R0 by sampling and bisection (or the minimiser of |a . RN s| when there
is no zero, or the whole circle when a . RN s vanishes identically), then the smallest cone
violation, then the contract's tie-break, the attitude nearest the current one.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from comparisons import frames, metrics
from comparisons.scenario import Requirement, Scenario, loads_toml
from comparisons.solvers.basilisk import BasiliskSolver

HERE = Path(__file__).parent
SAMPLES = 20001
TIE = 1e-12
"""Cosine differences below this count as equal (a tie)."""


def aligned_R0(h1_B: np.ndarray, hR_N: np.ndarray) -> np.ndarray:
    """An attitude with R0 hR = h1; the circle is RN(psi) = PRV(h1, psi) R0."""

    def triad(x: np.ndarray) -> np.ndarray:
        t = np.array([1.0, 0, 0]) if abs(x[0]) < 0.9 else np.array([0, 1.0, 0])
        y = np.cross(x, t) / np.linalg.norm(np.cross(x, t))
        return np.column_stack([x, y, np.cross(x, y)])

    return triad(h1_B) @ triad(hR_N).T


def on_circle(h1: np.ndarray, R0: np.ndarray, u: np.ndarray, v: np.ndarray):
    """psi -> u . PRV(h1, psi) R0 v, vectorised over psi."""
    x = R0 @ v
    p, m, q = u @ x, (h1 @ x) * (u @ h1), -u @ np.cross(h1, x)
    return lambda psi: np.cos(psi) * p + (1.0 - np.cos(psi)) * m + np.sin(psi) * q


def max_power_psi(h1, R0, a, s) -> tuple[np.ndarray, str]:
    """The psi of the smallest |a . RN s| on the circle, and which case that was."""
    f = on_circle(h1, R0, a, s)
    psi = -math.pi + 0.1234567 + np.linspace(0.0, 2 * math.pi, SAMPLES)
    fs = f(psi)
    if np.max(np.abs(fs)) - np.min(np.abs(fs)) < TIE:
        return psi, "|a . s| constant on the circle"
    change = np.flatnonzero(fs[:-1] * fs[1:] < 0)
    if change.size:
        roots = [brentq(f, psi[i], psi[i + 1], xtol=1e-15) for i in change]
        return np.array(roots), f"{len(roots)} max-power attitudes"
    i = int(np.argmin(np.abs(fs)))
    best = minimize_scalar(
        lambda p: abs(f(p)),
        bounds=(psi[i - 1], psi[i + 1]),
        method="bounded",
        options={"xatol": 1e-13},
    )
    return np.array([best.x]), "unique best attitude (no zero of a . RN s)"


def truth(scenario: Scenario) -> tuple[np.ndarray, str]:
    """Lexicographic optimum with the nearest-attitude tie-break, over the sampled circle."""
    align, power = scenario.requirements[0], scenario.requirements[1]
    h1 = np.asarray(align.body_B)
    R0 = aligned_R0(h1, np.asarray(align.inertial_N))
    psi, case = max_power_psi(h1, R0, np.asarray(power.body_B), np.asarray(power.inertial_N))
    if len(scenario.requirements) == 3:
        keep = scenario.requirements[2]
        lo, hi = keep.bounds
        c = on_circle(h1, R0, np.asarray(keep.body_B), np.asarray(keep.inertial_N))(psi)
        violation = np.maximum(0.0, np.maximum(lo - c, c - hi))
        psi = psi[violation <= violation.min() + TIE]
    M = R0 @ scenario.BN.T  # trace(PRV(h1, psi) M), the closeness to the current attitude
    closeness = (
        np.cos(psi) * np.trace(M)
        + (1.0 - np.cos(psi)) * (h1 @ M @ h1)
        - np.sin(psi) * np.trace(frames.tilde(h1) @ M)
    )
    return frames.prv(h1, psi[int(np.argmax(closeness))]) @ R0, case


def power_first_alignment_error(h1_B, hR_N, a_B, s_N) -> float:
    """Smallest angle (rad) between h1 and hR once a . RN s = 0: in R, hR lies within
    min(delta, pi - delta) of the plane normal to a, and h1 sits |pi/2 - beta| from that plane."""
    delta = frames.vector_angle(hR_N, s_N)
    beta = frames.vector_angle(a_B, h1_B)
    return max(0.0, abs(math.pi / 2 - beta) - min(delta, math.pi - delta))


def _deg(x: float) -> str:
    return f"{math.degrees(x):.4f} deg"


def report(scenario: Scenario, solver: BasiliskSolver) -> None:
    sol = solver.solve([scenario])[0]
    print(
        f"\n== {scenario.name}: {scenario.notes.strip().splitlines()[0] if scenario.notes else ''}"
    )
    if sol.status != "ok":
        print(f"   Basilisk: {sol.status}: {sol.message}")
        return
    mb = metrics.evaluate(scenario, sol.RN, sol.alpha)
    print(f"   Basilisk  violations {np.array(mb['violations'])}  slew {_deg(mb['slew_rad'])}")
    if scenario.order[0] == "align":
        RT, case = truth(scenario)
        mt = metrics.evaluate(scenario, RT)
        print(
            f"   truth     violations {np.array(mt['violations'])}  slew {_deg(mt['slew_rad'])}"
            f" ({case})"
        )
        d = metrics.attitude_distance(sol.RN, RT)
        print(f"   attitude difference {math.degrees(d):.6f} deg")
    if scenario.order[0] == "power":
        power, align = scenario.requirements[0], scenario.requirements[1]
        error = power_first_alignment_error(
            *(
                np.asarray(v)
                for v in (align.body_B, align.inertial_N, power.body_B, power.inertial_N)
            )
        )
        print(
            f"   truth     |a . s| = 0, alignment {error:.15f} rad (closed form); Basilisk "
            f"|a . s| = {abs(mb['requirements'][0]['cosine']):.3g}, alignment "
            f"{mb['alignment_rad']:.15f} rad, shortfall {mb['alignment_rad'] - error:.3g} rad"
        )
    if sol.alpha is not None:
        a = np.asarray(scenario.power.body_B)
        b = np.asarray(scenario.array.zero_B)
        s_R = sol.RN @ np.asarray(scenario.power.inertial_N)
        b_R = s_R - (a @ s_R) * a
        signed = math.atan2(np.cross(b, b_R) @ a, b @ b_R)
        unsigned = math.acos(max(-1.0, min(1.0, (b @ b_R) / np.linalg.norm(b_R))))
        print(
            f"   array: Basilisk theta {sol.alpha:.9f} rad, current {scenario.array.angle:.6f}, "
            f"signed Eq. (39)-(40) {signed:.9f}, Eq. (40) arccos {unsigned:.9f}, |s_R x a| = "
            f"{np.linalg.norm(np.cross(a, s_R)):.3g}, array Sun angle excess "
            f"{mb['array_error_rad']:.3g} rad"
        )


def campaign(n: int, solver: BasiliskSolver, seed: int = 1) -> None:
    """Random (align, power) and (align, power, keep_out of the Sun): how often Basilisk's
    attitude differs from the nearest of the equally good ones, and by how much."""
    rng = np.random.default_rng(seed)
    unit = lambda v: v / np.linalg.norm(v)  # noqa: E731
    two = farther = both_hold = both_farther = 0
    extra_slew, extra_slew_keep = [], []
    for i in range(n):
        h1, hR, a, s, u = (unit(rng.normal(size=3)) for _ in range(5))
        sigma = tuple(rng.uniform(-0.6, 0.6, 3))
        base = (Requirement("align", h1, hR), Requirement("power", a, s))
        plain = Scenario(f"c{i}", sigma, base)
        R0 = aligned_R0(h1, hR)
        psi, _ = max_power_psi(h1, R0, a, s)
        cands = [frames.prv(h1, p) @ R0 for p in psi]
        if len(cands) != 2:
            continue
        two += 1
        slews = [metrics.attitude_distance(R, plain.BN) for R in cands]
        RN = solver.solve([plain])[0].RN
        mine = metrics.attitude_distance(RN, plain.BN)
        if mine > min(slews) + 1e-9:
            farther += 1
            extra_slew.append(mine - min(slews))
        keep = Scenario(
            f"k{i}", sigma, (*base, Requirement("keep_out", u, s, theta=math.radians(30)))
        )
        if all(metrics.evaluate(keep, R)["violations"][2] == 0.0 for R in cands):
            both_hold += 1
            RK = solver.solve([keep])[0].RN
            mine = metrics.attitude_distance(RK, keep.BN)
            if mine > min(slews) + 1e-9:
                both_farther += 1
                extra_slew_keep.append(mine - min(slews))
    pct = lambda x: np.percentile(np.degrees(x), [50, 90, 100]).round(2) if x else []  # noqa: E731
    print(f"\ncampaign of {n}: {two} with two max-power attitudes")
    print(
        f"  (align, power): Basilisk returns the farther one in {farther} "
        f"({100 * farther / two:.1f} %); "
        f"extra slew deg [median, p90, max] {pct(extra_slew)}"
    )
    print(
        f"  + keep_out(u, s, 30 deg) held by both: {both_hold}; Basilisk farther in {both_farther} "
        f"({100 * both_farther / max(both_hold, 1):.1f} %); extra slew deg {pct(extra_slew_keep)}"
    )


def main(argv: list[str]) -> int:
    solver = BasiliskSolver()
    if "--campaign" in argv:
        campaign(int(argv[argv.index("--campaign") + 1]), solver)
        return 0
    for path in sorted(HERE.glob("*.toml")):
        report(loads_toml(path.read_text()), solver)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
