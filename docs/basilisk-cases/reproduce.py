"""Reproduce the figures of docs/basilisk.md: each case file here, through Basilisk and through
a dense sampling of the circle of aligned attitudes (the truth, independent of Basilisk).

    .venv/bin/python docs/basilisk-cases/reproduce.py             # every case file
    .venv/bin/python docs/basilisk-cases/reproduce.py --campaign 2000
    .venv/bin/python docs/basilisk-cases/reproduce.py --state
    .venv/bin/python docs/basilisk-cases/reproduce.py --degenerate
    .venv/bin/python docs/basilisk-cases/reproduce.py --power-bound 500
    .venv/bin/python docs/basilisk-cases/reproduce.py --aligned 2000
    .venv/bin/python docs/basilisk-cases/reproduce.py --explore

The truth for (align, power with K = 0[, one cone]): the zeros of a . RN(psi) s on
RN(psi) = PRV(h1, psi) R0 by sampling and bisection (or the minimiser of |a . RN s| when there
is no zero, or the whole circle when a . RN s vanishes identically), then the smallest cone
violation, then the contract's tie-break, the attitude nearest the current one.
"""

from __future__ import annotations

import dataclasses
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


def power_psi(h1, R0, a, s, K: float = 0.0) -> tuple[np.ndarray, str]:
    """The psi of the power level's optimal set on the circle, and which case that was: for
    K = 0 the smallest |a . RN s|; for K > 0 the samples with |a . RN s| <= K."""
    f = on_circle(h1, R0, a, s)
    psi = -math.pi + 0.1234567 + np.linspace(0.0, 2 * math.pi, SAMPLES)
    fs = f(psi)
    if np.max(np.abs(fs)) - np.min(np.abs(fs)) < TIE:
        return psi, "|a . s| constant on the circle"
    if K > 0.0 and np.any(np.abs(fs) <= K):
        return psi[np.abs(fs) <= K], f"arcs of |a . s| <= K = {K:.4g}, sampled"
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
    psi, case = power_psi(h1, R0, np.asarray(power.body_B), np.asarray(power.inertial_N), power.K)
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


def best_incidence(h1_B, hR_N, a_B, s_N) -> float:
    """Smallest Sun incidence (rad) with h1 on hR: the paper's Eq. (23) written in one line."""
    beta, delta = frames.vector_angle(a_B, h1_B), frames.vector_angle(s_N, hR_N)
    return max(0.0, abs(math.pi / 2 - beta) + abs(math.pi / 2 - delta) - math.pi / 2)


def _pct(x: list[float]) -> str:
    return str(np.percentile(np.degrees(x), [50, 90, 100]).round(2)) if x else "-"


def campaign(n: int, solver: BasiliskSolver, seed: int = 1) -> None:
    """Random geometry: the agreement figures, how often Basilisk's attitude is not the nearest
    of the equally good ones (and by how much), the a2Hat_B and h2Hat_B selections."""
    rng = np.random.default_rng(seed)
    worst = {
        "align-first alignment 1 - c": 0.0,
        "align-first |a.s| - sin(gamma*)": 0.0,
        "power-first |a.s|": 0.0,
        "power-first alignment excess, rad": 0.0,
    }
    two = farther = both_hold = both_farther = keep_wrong = h2_cases = h2_wrong = 0
    extra_slew: list[float] = []
    extra_slew_keep: list[float] = []
    for i in range(n):
        h1, hR, a, s, u, h2 = (rng.normal(size=3) for _ in range(6))
        h1, hR, a, s, u, h2 = (v / np.linalg.norm(v) for v in (h1, hR, a, s, u, h2))
        sigma = tuple(rng.uniform(-0.6, 0.6, 3))
        base = (Requirement("align", h1, hR), Requirement("power", a, s))
        plain = Scenario(f"c{i}", sigma, base)
        RN = solver.solve([plain])[0].RN
        worst["align-first alignment 1 - c"] = max(
            worst["align-first alignment 1 - c"], 1.0 - h1 @ RN @ hR
        )
        key = "align-first |a.s| - sin(gamma*)"
        worst[key] = max(worst[key], abs(abs(a @ RN @ s) - math.sin(best_incidence(h1, hR, a, s))))
        first = Scenario(f"p{i}", sigma, base[::-1])
        RP = solver.solve([first])[0].RN
        worst["power-first |a.s|"] = max(worst["power-first |a.s|"], abs(a @ RP @ s))
        excess = frames.vector_angle(h1, RP @ hR) - power_first_alignment_error(h1, hR, a, s)
        key = "power-first alignment excess, rad"
        worst[key] = max(worst[key], abs(excess))
        R0 = aligned_R0(h1, hR)
        psi, _ = power_psi(h1, R0, a, s)
        cands = [frames.prv(h1, p) @ R0 for p in psi]
        if len(cands) != 2:
            continue
        two += 1
        slews = [metrics.attitude_distance(R, plain.BN) for R in cands]
        if metrics.attitude_distance(RN, plain.BN) > min(slews) + 1e-9:
            farther += 1
            extra_slew.append(metrics.attitude_distance(RN, plain.BN) - min(slews))
        cone = Requirement("keep_out", u, s, theta=math.radians(30))
        keep = Scenario(f"k{i}", sigma, (*base, cone))
        RK = solver.solve([keep])[0].RN
        cosines = [u @ R @ s for R in cands]
        if u @ RK @ s > min(cosines) + 1e-9:
            keep_wrong += 1
        if max(cosines) <= math.cos(cone.theta):
            both_hold += 1
            if metrics.attitude_distance(RK, keep.BN) > min(slews) + 1e-9:
                both_farther += 1
                extra_slew_keep.append(metrics.attitude_distance(RK, keep.BN) - min(slews))
        psi2, _ = power_psi(h2, aligned_R0(h2, hR), a, s)
        if len(psi2) == 2:
            h2_cases += 1
            both = cands + [frames.prv(h2, p) @ aligned_R0(h2, hR) for p in psi2]
            att = solver.attitude
            att.h2Hat_B = h2.tolist()  # not used by the adapter: driven directly here
            att.a2Hat_B = (-u).tolist()
            att.Reset(0)
            att.UpdateState(0)
            RH = frames.mrp_to_dcm(np.array(att.attRefOutMsg.read().sigma_RN))
            if u @ RH @ s > min(u @ R @ s for R in both) + 1e-9:
                h2_wrong += 1
    print(f"campaign of {n} random geometries (seed {seed})")
    for label, value in worst.items():
        print(f"  worst {label}: {value:.3g}")
    print(f"  {two} with two max-power attitudes")
    print(
        f"  (align, power): Basilisk returns the farther one in {farther} "
        f"({100 * farther / two:.1f} %); extra slew deg [median, p90, max] {_pct(extra_slew)}"
    )
    print(
        f"  + keep_out(u, s, 30 deg): a2 = -u not the smaller u.s in {keep_wrong} of {two}; "
        f"held by both in {both_hold}, Basilisk the farther in {both_farther} "
        f"({100 * both_farther / max(both_hold, 1):.1f} %); extra slew deg {_pct(extra_slew_keep)}"
    )
    print(
        f"  h2Hat_B set ({h2_cases} with two attitudes for h1 and for h2): result not the "
        f"smallest u.s of the four in {h2_wrong}"
    )


def state(solver: BasiliskSolver) -> None:
    """Two UpdateState calls at one time stamp without a Reset: the finite-difference rates."""
    att = solver.attitude
    att.h1Hat_B, att.hHat_N, att.a1Hat_B = [0.0, 0.0, 1.0], [0.6, 0.8, 0.0], [0.0, 1.0, 0.0]
    att.a2Hat_B = att.h2Hat_B = [0.0, 0.0, 0.0]
    att.Reset(0)
    att.UpdateState(0)
    att.hHat_N = [0.0, 0.8, 0.6]
    att.UpdateState(0)
    out = att.attRefOutMsg.read()
    print(f"same time stamp, no Reset: omega_RN_N {out.omega_RN_N}, domega_RN_N {out.domega_RN_N}")
    att.Reset(0)
    att.UpdateState(0)
    print(f"after Reset: omega_RN_N {att.attRefOutMsg.read().omega_RN_N}")


def degenerate(solver: BasiliskSolver, seed: int = 0) -> None:
    """B3/B4: Basilisk's answer on a circle of equally good attitudes, against 1-ulp changes
    of the Sun vector; and where it puts a1 at random conjunctions (documented: closest to +Z)."""
    for name in ("b3-conjunction", "b4-constant-power"):
        sc = loads_toml((HERE / f"{name}.toml").read_text())
        slews = []
        for k in range(40):
            s_N = np.array(sc.requirements[1].inertial_N)
            if k:
                s_N[k % 3] = np.nextafter(s_N[k % 3], np.inf if k % 2 else -np.inf)
            power = dataclasses.replace(sc.requirements[1], inertial_N=tuple(s_N))
            one = dataclasses.replace(sc, requirements=(sc.requirements[0], power))
            RN = solver.solve([one])[0].RN
            slews.append(round(math.degrees(metrics.attitude_distance(RN, one.BN)), 3))
        counts = {x: slews.count(x) for x in sorted(set(slews))}
        print(f"{name}: slew deg -> count over the Sun vector and 39 one-ulp changes: {counts}")
    rng = np.random.default_rng(seed)
    print("random conjunctions (hR = s, h1 perpendicular to a1):")
    for i in range(8):
        a, hs = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
        h1 = np.cross(a, rng.normal(size=3))
        h1 /= np.linalg.norm(h1)
        reqs = (Requirement("align", h1, hs), Requirement("power", a, hs))
        sc = Scenario(f"j{i}", tuple(rng.uniform(-0.6, 0.6, 3)), reqs)
        RN = solver.solve([sc])[0].RN
        reach = math.sqrt(1.0 - hs[2] ** 2)  # a1_N sweeps the great circle normal to hR
        print(
            f"  a1_N . z = {(RN.T @ a)[2]:+.4f} in [-{reach:.4f}, {reach:.4f}], "
            f"slew {math.degrees(metrics.attitude_distance(RN, sc.BN)):.4f} deg"
        )


def power_bound(n: int, solver: BasiliskSolver, seed: int = 2) -> None:
    """(align, power K > 0, keep_out of the Sun) with max_power_for_k: how much worse the cone
    level is when the module spends the K margin on nothing."""
    rng = np.random.default_rng(seed)
    worse: list[float] = []
    for i in range(n):
        h1, hR, a, s, u = (v / np.linalg.norm(v) for v in rng.normal(size=(5, 3)))
        K = float(rng.uniform(0.05, 0.5))
        reqs = (
            Requirement("align", h1, hR),
            Requirement("power", a, s, K=K),
            Requirement("keep_out", u, s, theta=math.radians(60)),
        )
        sc = Scenario(f"k{i}", tuple(rng.uniform(-0.6, 0.6, 3)), reqs)
        RT, _ = truth(sc)
        vb = metrics.evaluate(sc, solver.solve([sc])[0].RN)["violations"][2]
        vt = metrics.evaluate(sc, RT)["violations"][2]
        if vb > vt + 1e-8:
            worse.append(vb - vt)
    print(f"{n} random (align, power K in [0.05, 0.5], keep_out(u, s, 60 deg)), max power for K:")
    print(
        f"  cone level worse than the truth in {len(worse)} ({100 * len(worse) / n:.1f} %); "
        f"excess violation (cosine) [median, p90, max] "
        f"{np.percentile(worse, [50, 90, 100]).round(4) if worse else '-'}"
    )


def already_aligned(n: int, solver: BasiliskSolver, seed: int = 5) -> None:
    """B13: random geometry with the current attitude already putting h1 on hR (optionally a
    small offset): the module's alignment angle error and the incidence error it causes."""
    rng = np.random.default_rng(seed)
    for offset in (0.0, 1e-12, 1e-9, 1e-8, 1e-7, 1e-6, 1e-4):
        align_err, inc_err, over = 0.0, 0.0, 0
        for i in range(n):
            sigma = rng.uniform(-0.6, 0.6, 3)
            h1, a, s, w = (v / np.linalg.norm(v) for v in rng.normal(size=(4, 3)))
            hR = frames.mrp_to_dcm(sigma).T @ h1
            hR = hR + offset * np.cross(hR, w) / np.linalg.norm(np.cross(hR, w))
            reqs = (Requirement("align", h1, hR), Requirement("power", a, s))
            sc = Scenario(f"a{i}", tuple(sigma), reqs)
            RN = solver.solve([sc])[0].RN
            hR = np.asarray(sc.requirements[0].inertial_N)
            align_err = max(align_err, frames.vector_angle(h1, RN @ hR))
            e = abs(abs(a @ RN @ s) - math.sin(best_incidence(h1, hR, a, s)))
            inc_err = max(inc_err, e)
            over += e > 1e-8
        print(
            f"offset {offset:.0e} rad: worst alignment {align_err:.2e} rad, worst incidence "
            f"error {inc_err:.2e} (|a.s| - sin gamma*), above 1e-8 in {over} of {n}"
        )


def _array_theta(solver: BasiliskSolver, a_B, b_B, s_R, current: float) -> float:
    """solarArrayReference alone: identity attitudes, the Sun s_R, current angle (rad)."""
    from Basilisk.architecture import messaging

    nav = messaging.NavAttMsgPayload()
    nav.vehSunPntBdy = list(s_R)
    ref = messaging.AttRefMsgPayload()
    hinge = messaging.HingedRigidBodyMsgPayload()
    hinge.theta = current
    msgs = [
        messaging.NavAttMsg().write(nav),
        messaging.AttRefMsg().write(ref),
        messaging.HingedRigidBodyMsg().write(hinge),
    ]
    arr = solver.array
    arr.attNavInMsg.subscribeTo(msgs[0])
    arr.attRefInMsg.subscribeTo(msgs[1])
    arr.hingedRigidBodyInMsg.subscribeTo(msgs[2])
    arr.a1Hat_B, arr.a2Hat_B = list(a_B), list(b_B)
    arr.Reset(0)
    arr.UpdateState(0)
    return arr.hingedRigidBodyRefOutMsg.read().theta


def explore(seed: int = 0) -> None:
    """The figures marked "explored" in docs/basilisk.md: a2Hat_B with a unique optimum, the
    independence from the current attitude (B1), the B3 to B3b jump, the heading messages,
    the array angle at the drive axis (B7) and near 0 and pi (B12)."""
    solver = BasiliskSolver()  # its array module is rewired below: a fresh solver
    rng = np.random.default_rng(seed)
    unit = lambda v: v / np.linalg.norm(v)  # noqa: E731
    att = solver.attitude
    moved, n = 0.0, 0
    while n < 200:
        h1, hR, a, s, a2 = (unit(v) for v in rng.normal(size=(5, 3)))
        sc = Scenario(
            "u",
            tuple(rng.uniform(-0.6, 0.6, 3)),
            (Requirement("align", h1, hR), Requirement("power", a, s)),
        )
        if len(power_psi(h1, aligned_R0(h1, hR), a, s)[0]) != 1:
            continue
        n += 1
        plain = solver.solve([sc])[0].extra["sigma_RN"]
        att.a2Hat_B = a2.tolist()
        att.Reset(0)
        att.UpdateState(0)
        moved = max(
            moved, float(np.max(np.abs(np.subtract(att.attRefOutMsg.read().sigma_RN, plain))))
        )
    print(f"a2Hat_B with a unique max-power attitude, {n} scenarios: max |d sigma_RN| {moved}")
    b1 = loads_toml((HERE / "b1-tie-without-cone.toml").read_text())
    answers = {
        tuple(
            np.round(
                solver.solve([dataclasses.replace(b1, sigma_BN=tuple(x))])[0].extra["sigma_RN"], 12
            )
        )
        for x in rng.uniform(-0.6, 0.6, (8, 3))
    }
    print(f"B1 with 8 random current attitudes: {len(answers)} distinct Basilisk answer(s)")
    b3 = loads_toml((HERE / "b3-conjunction.toml").read_text())
    R3 = solver.solve([b3])[0].RN
    hs = np.asarray(b3.requirements[1].inertial_N)
    for off in (1e-12, 1e-9, 1e-6, 1e-3):
        s_N = unit(hs + off * unit(np.cross(hs, [1.0, -1.0, 0.3])))
        power = dataclasses.replace(b3.requirements[1], inertial_N=tuple(s_N))
        R = solver.solve([dataclasses.replace(b3, requirements=(b3.requirements[0], power))])[0]
        jump = math.degrees(metrics.attitude_distance(R.RN, R3))
        print(f"B3 with the Sun {off:.0e} rad off: {jump:.4f} deg from Basilisk's B3 answer")
    a, b = np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0])
    for s_R in ([0.0, 1.0, 0.0], [0.0, -1.0, 0.0]):
        print(
            f"B7 Sun exactly on the drive axis {s_R}: theta {_array_theta(solver, a, b, s_R, 0.7)}"
            " (current 0.7)"
        )
    for off in (1e-14, 1e-12, 1e-10, 1e-8):
        s_R = unit(a + off * np.array([0.3, 0.0, 1.0]))
        exact = math.atan2(np.cross(b, s_R) @ a, b @ s_R)
        print(
            f"B7 Sun {off:.0e} off the axis: theta - exact "
            f"{_array_theta(solver, a, b, s_R, 0.7) - exact:.2e} rad"
        )
    for base in (0.0, math.pi):
        for e in (1e-9, 1e-8, 1e-7, 1e-6, 1e-4):
            alpha = base + e
            b_R = math.cos(alpha) * b + math.sin(alpha) * np.cross(a, b)
            theta = _array_theta(solver, a, b, unit(b_R + 0.3 * a), base)
            print(
                f"B12 alpha = {base:.4f} + {e:.0e}: |theta - alpha| "
                f"{abs(math.remainder(theta - alpha, 2 * math.pi)):.2e} rad"
            )


def main(argv: list[str]) -> int:
    solver = BasiliskSolver(max_power_for_k=True)  # identical to the default for K = 0
    if "--campaign" in argv:
        campaign(int(argv[argv.index("--campaign") + 1]), solver)
        return 0
    if "--power-bound" in argv:
        power_bound(int(argv[argv.index("--power-bound") + 1]), solver)
        return 0
    if "--explore" in argv:
        explore()
        return 0
    if "--aligned" in argv:
        already_aligned(int(argv[argv.index("--aligned") + 1]), solver)
        return 0
    if "--degenerate" in argv:
        degenerate(solver)
        return 0
    if "--state" in argv:
        state(solver)
        return 0
    for path in sorted(HERE.glob("*.toml")):
        report(loads_toml(path.read_text()), solver)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
