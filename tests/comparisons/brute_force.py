"""Brute-force truths for the singular-geometry tests, built with scipy and numpy only (no
`analytic`, no `oracle`).

- `aligned_truth`: the alignment first. Dense psi sampling of the circle of aligned attitudes
  (scipy rotations about h1 of an attitude that aligns h1 with hR1), with each level's local
  minimisers refined (golden-section search), filtered level by level, then the sample
  nearest the current attitude. Any attitude it returns is a real witness: it can be better
  than a candidate only if the candidate is not optimal.
- `relaxed_alignment`: power first. The least alignment error rho* = min angle(w, h1) over the
  body directions w of hR1 for which some attitude holds the power bound, searched on a
  (rho, chi) grid of w with bisection in rho and refinement in chi. For a given w the Sun s_B
  lies on the circle of radius delta = angle(s, hR1) about w, on which angle(a, s_B) takes
  every value in [|alpha - delta|, min(alpha + delta, 2 pi - alpha - delta)], alpha =
  angle(a, w) (spherical triangle inequality): w is feasible when that range meets
  [pi/2 - gamma, pi/2 + gamma], gamma = arcsin K.
- `relaxed_truth`: power first, the power band missing the aligned circle, with a along h1 or
  the Sun along hR1 (the power constant on the circle): the attitudes of least alignment error
  are built from the geometry (a circle about h1, about the body's hR1, or the surface of h1
  at arccos K from hR1), and the later levels are solved on them as `aligned_truth` solves the
  aligned circle (the surface by a (psi1, psi2) grid: a witness, not an optimum).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from comparisons import degenerate, metrics, verdict
from comparisons.scenario import Scenario
from comparisons.solvers import Solution
from comparisons.solvers.analytic import AnalyticSolver

N_PSI = 20001


def golden(f, lo: float, hi: float, iters: int = 80) -> float:
    """A local minimiser of f on [lo, hi] by golden-section search to rounding (scipy's
    bounded Brent stops at sqrt(eps) relative, too coarse for tangencies)."""
    g = 0.5 * (math.sqrt(5.0) - 1.0)
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(iters):
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = f(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = f(x2)
    return x1 if f1 <= f2 else x2


def _angle(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.arctan2(np.linalg.norm(np.cross(x, y), axis=-1), np.sum(x * y, axis=-1))


def circle(s: Scenario, psi: np.ndarray) -> np.ndarray:
    """RN(psi) (n, 3, 3): attitudes with h1 on hR1 (the first align), rotated about h1."""
    top = next(r for r in s.requirements if r.kind == "align")
    h1, hR1 = np.array(top.body_B), np.array(top.inertial_N)
    R0 = Rotation.align_vectors(h1[None], hR1[None])[0].as_matrix()  # R0 hR1 = h1
    return Rotation.from_rotvec(np.asarray(psi)[:, None] * h1).as_matrix() @ R0


def _violations(s: Scenario, RN: np.ndarray, j: int) -> np.ndarray:
    r = s.requirements[j]
    c = np.clip(np.einsum("i,nij,j->n", np.array(r.body_B), RN, np.array(r.inertial_N)), -1, 1)
    lo, hi = r.bounds
    return np.maximum(0.0, np.maximum(lo - c, c - hi))


def _slew(s: Scenario, RN: np.ndarray) -> np.ndarray:
    M = RN @ s.BN.T
    return np.arccos(np.clip((np.trace(M, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0))


def _lexicographic(s: Scenario, RN: np.ndarray, levels: list[int]) -> np.ndarray:
    """The attitude of RN (n, 3, 3) least violating each level in turn (ties within 1e-15),
    then nearest the current attitude."""
    keep = np.ones(RN.shape[0], bool)
    for j in levels:
        v = _violations(s, RN, j)
        keep &= v <= v[keep].min() + 1e-15
    i = np.flatnonzero(keep)
    return RN[i[np.argmin(_slew(s, RN[i]))]]


def circle_truth(s: Scenario, attitudes, levels: list[int], n: int = N_PSI) -> np.ndarray:
    """The best attitude found on the circle attitudes(psi) (psi (m,) -> (m, 3, 3)), by the
    given levels in order then slew: dense psi, each level's local minimisers refined."""
    psi = np.linspace(-math.pi, math.pi, n)
    extra = []
    for j in levels:  # each level's local minimisers, refined
        v = _violations(s, attitudes(psi), j)
        for k in np.argsort(v)[:4]:
            h = 2 * math.pi / (n - 1)
            extra.append(golden(lambda x, j=j: float(_violations(s, attitudes(np.array([x])),
                                                                   j)[0]), psi[k] - h, psi[k] + h))
    return _lexicographic(s, attitudes(np.concatenate([psi, extra])), levels)


def aligned_truth(s: Scenario, n: int = N_PSI) -> np.ndarray:
    """The best attitude found on the aligned circle, lexicographically: align first, or power
    first when its band meets the circle (the alignment, constant there, is skipped)."""
    levels = [j for j, r in enumerate(s.requirements) if r.kind != "align"]
    return circle_truth(s, lambda psi: circle(s, psi), levels, n)


PARALLEL = 1e-12
"""|x cross y| (unit vectors) at or below which `relaxed_truth` takes x and y as parallel."""


def _about(axis: np.ndarray, R0: np.ndarray):
    """psi -> Rotation(psi about the body axis) R0: a circle of attitudes through R0."""
    return lambda psi: Rotation.from_rotvec(np.asarray(psi)[:, None] * axis).as_matrix() @ R0


def _least_error_attitude(a: np.ndarray, sun: np.ndarray, h1: np.ndarray, hR1: np.ndarray,
                          gamma: float) -> np.ndarray:
    """An attitude of least alignment error holding |a . s_B| <= sin gamma, a along +-h1:
    h1, hR1's body direction x and the Sun's s_B in one plane, x at rho from h1 and s_B at
    pi/2 -+ gamma from it (the near edge of the band), delta = angle(s, hR1) apart."""
    delta = float(_angle(sun, hR1))
    p = np.cross(h1, [0.3, 0.5, 0.7])
    p /= np.linalg.norm(p)
    if delta < 0.5 * math.pi - gamma:
        rho, to_sun = 0.5 * math.pi - gamma - delta, 0.5 * math.pi - gamma
        x = math.cos(rho) * h1 + math.sin(rho) * p
    else:
        rho, to_sun = delta - 0.5 * math.pi - gamma, 0.5 * math.pi + gamma
        x = math.cos(rho) * h1 - math.sin(rho) * p
    s_B = math.cos(to_sun) * h1 + math.sin(to_sun) * p
    return Rotation.align_vectors(np.stack([x, s_B]), np.stack([hR1, sun]))[0].as_matrix()


def relaxed_truth(s: Scenario, n: int = N_PSI, n_surface: int = 721) -> np.ndarray | None:
    """The best attitude found, lexicographically over every level (power held), of a
    power-first scenario whose power band misses the aligned circle with a along +-h1 or the
    Sun along +-hR1 (within PARALLEL); None for any other scenario.

    Sun along hR1 only: s_B = +-x, so the least error puts hR1's body direction x at the point
    of the band |a . x| <= K nearest h1 (in the plane of h1 and a), and every rotation about x
    keeps it: a circle. a along h1 only: `_least_error_attitude` turned about h1. Both: every
    attitude with h1 . x = K holds power and none nearer does: x on a cone about h1 and any
    turn about x, sampled on an n_surface x n_surface grid."""
    power = s.requirements[0]
    if power.kind != "power" or s.requirements[1].kind != "align":
        return None
    a, sun = np.array(power.body_B), np.array(power.inertial_N)
    h1, hR1 = np.array(s.requirements[1].body_B), np.array(s.requirements[1].inertial_N)
    gamma = math.asin(power.K)
    a_h1 = np.linalg.norm(np.cross(a, h1)) <= PARALLEL
    s_hR1 = np.linalg.norm(np.cross(sun, hR1)) <= PARALLEL
    levels = [0, *range(2, len(s.requirements))]
    if not (a_h1 or s_hR1) or _excess(a, h1[None], float(_angle(sun, hR1)), gamma)[0] <= 0:
        return None
    if a_h1 and s_hR1:
        phi = math.acos(power.K)
        p = np.cross(h1, [0.3, 0.5, 0.7])
        p /= np.linalg.norm(p)
        x0 = math.cos(phi) * h1 + math.sin(phi) * p
        R0 = Rotation.align_vectors(x0[None], hR1[None])[0].as_matrix()
        g = np.linspace(-math.pi, math.pi, n_surface)
        p1, p2 = (x.ravel() for x in np.meshgrid(g, g))
        RN = (Rotation.from_rotvec(p1[:, None] * h1) * Rotation.from_rotvec(
            p2[:, None] * x0)).as_matrix() @ R0
        return _lexicographic(s, RN, levels)
    if s_hR1:
        beta = float(_angle(a, h1))
        to_a = min(max(beta, 0.5 * math.pi - gamma), 0.5 * math.pi + gamma)
        w = h1 - (h1 @ a) * a
        x = math.cos(to_a) * a + math.sin(to_a) * w / np.linalg.norm(w)
        R0 = Rotation.align_vectors(x[None], hR1[None])[0].as_matrix()
        return circle_truth(s, _about(x, R0), levels, n)
    return circle_truth(s, _about(h1, _least_error_attitude(a, sun, h1, hR1, gamma)), levels, n)


def _excess(a: np.ndarray, w: np.ndarray, delta: float, gamma: float) -> np.ndarray:
    """How far (rad) the range of angle(a, s_B) over the Sun's circle about w misses
    [pi/2 - gamma, pi/2 + gamma]; <= 0 where some attitude with hR1 on w holds power."""
    alpha = _angle(a, w)
    lo = np.abs(alpha - delta)
    hi = np.minimum(alpha + delta, 2 * math.pi - alpha - delta)
    return np.maximum(lo - (0.5 * math.pi + gamma), (0.5 * math.pi - gamma) - hi)


TOUCH = 1e-12
"""A ray whose excess reaches this close to 0 touches the feasible set (rad)."""


def relaxed_alignment(s: Scenario, n_chi: int = 181, n_rho: int = 2001) -> float:
    """rho* (rad): the least alignment error of an attitude that holds the first (power)
    requirement of a power-first scenario."""
    power = s.requirements[0]
    align = next(r for r in s.requirements if r.kind == "align")
    a, sun = np.array(power.body_B), np.array(power.inertial_N)
    h1, hR1 = np.array(align.body_B), np.array(align.inertial_N)
    delta, gamma = float(_angle(sun, hR1)), math.asin(power.K)
    e1 = np.cross(h1, [0.3, 0.5, 0.7])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(h1, e1)
    if _excess(a, h1[None], delta, gamma)[0] <= 0:
        return 0.0

    def excess(rho: np.ndarray | float, chi: float) -> np.ndarray:
        rho = np.atleast_1d(rho)
        w = (np.cos(rho)[:, None] * h1 + np.sin(rho)[:, None] * (math.cos(chi) * e1
                                                                 + math.sin(chi) * e2))
        return _excess(a, w, delta, gamma)

    rho = np.linspace(0.0, math.pi, n_rho)

    def least_rho(chi: float) -> float:
        """The first rho of the ray chi where the excess reaches 0 (bisection), or touches 0
        at a local minimum (refined)."""
        f = excess(rho, chi)
        down = np.flatnonzero(f <= 0)
        dips = 1 + np.flatnonzero((f[1:-1] <= f[:-2]) & (f[1:-1] <= f[2:]))
        for k in sorted({*dips[:4].tolist(), *down[:1].tolist()}):
            if k in down[:1]:
                lo, hi = rho[k - 1], rho[k]
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (lo, mid) if excess(mid, chi)[0] <= 0 else (mid, hi)
                return float(hi)
            x = golden(lambda r: float(excess(r, chi)[0]), rho[k - 1], rho[k + 1])
            if excess(x, chi)[0] <= TOUCH:
                return float(x)
        return math.pi

    chis = np.linspace(-math.pi, math.pi, n_chi)
    r = np.array([least_rho(c) for c in chis])
    best = float(r.min())
    step = chis[1] - chis[0]
    for k in np.argsort(r)[:3]:
        best = min(best, least_rho(golden(least_rho, chis[k] - step, chis[k] + step)))
    return best


ROUNDING_STEPS = 33


def rounding_connected(s: Scenario, R_c: np.ndarray, R_t: np.ndarray) -> bool:
    """Whether every attitude on the shortest path from R_c to R_t keeps every level within
    comparisons.verdict.ROUNDING of its value at R_c: then rounding cannot tell the two apart
    at any level, and which of them is "nearer" is a choice of tolerance, not a fault (e.g. a
    band of half-width ~1e-16 / r about a root of a level whose amplitude r is 1e-12)."""
    path = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([R_c, R_t])))(
        np.linspace(0.0, 1.0, ROUNDING_STEPS)).as_matrix()
    base = metrics.evaluate(s, R_c)["violations"]
    return all(abs(x - y) <= verdict.ROUNDING for R in path
               for x, y in zip(metrics.evaluate(s, R)["violations"], base, strict=True))


def disagreements(scenarios: list[Scenario], n_psi: int = N_PSI,
                  least_error=None) -> tuple[list, dict]:
    """(name, what, size) of every disagreement of the analytic solver with the truths, and
    the largest difference per family (cosine, rad for the alignment). The harness's Tolerances
    (comparisons.scenario): align first, and power first where its band meets the aligned
    circle, no `worse` verdict against `aligned_truth` (comparisons.verdict.judge; a tie-break
    loss counts unless `rounding_connected`); power first otherwise, the power requirement
    held to `violation` (0 is always reachable), the alignment error within `alignment_rad` of
    `relaxed_alignment` (or `least_error(s)`, a closed form of it), and where `relaxed_truth`
    applies no `worse` verdict against it."""
    out, worst = [], {}
    for s, sol in zip(scenarios, AnalyticSolver().solve(scenarios), strict=True):
        tol = s.tolerances
        m = metrics.evaluate(s, sol.RN)
        fam = "-".join(s.name.split("@")[0].split("-")[1:3]) + (
            ":pair" if "," in s.name else ":one")
        truth = None
        if s.order[0] == "power":
            rho = (least_error or relaxed_alignment)(s)
            gap = m["alignment_rad"] - rho
            worst[fam] = max(worst.get(fam, 0.0), m["violations"][0], abs(gap))
            if m["violations"][0] > tol.violation or abs(gap) > tol.alignment_rad:
                out.append((s.name, "power first", m["violations"][0], gap))
                continue
            truth = relaxed_truth(s, n_psi) if rho > 0.0 else aligned_truth(s, n_psi)
            if truth is None:
                continue
        truth = aligned_truth(s, n_psi) if truth is None else truth
        m_t = metrics.evaluate(s, truth)
        v = verdict.judge(s, sol, Solution("ok", RN=truth, certified=True))
        worst[fam] = max(worst.get(fam, 0.0), *(abs(x - y) for x, y in zip(
            m["violations"], m_t["violations"], strict=True)))
        if v.outcome == "worse" and (v.level < len(s.requirements)
                                     or not rounding_connected(s, sol.RN, truth)):
            out.append((s.name, v.level_name, v.amount))
    return out, worst


def report(scenarios: list[Scenario], chunk: int | None = None, least_error=None) -> None:
    """`disagreements` over scenarios (n_psi = 4001), `chunk` at a time with a progress line
    each (None: at once); prints the counts by order, every disagreement and the largest
    difference per family."""
    bad, worst, start = [], {}, time.perf_counter()
    step = chunk or len(scenarios) or 1
    for i in range(0, len(scenarios), step):
        b, w = disagreements(scenarios[i:i + step], n_psi=4001, least_error=least_error)
        bad += b
        for fam, x in w.items():
            worst[fam] = max(worst.get(fam, 0.0), x)
        if chunk:
            print(f"{min(i + step, len(scenarios))}/{len(scenarios)} scenarios, {len(bad)} "
                  f"disagreements, {time.perf_counter() - start:.0f} s", flush=True)
    orders = {o: sum(s.order[0] == o for s in scenarios) for o in degenerate.ORDERS}
    print(f"{len(scenarios)} scenarios ({orders['align']} align first, {orders['power']} power "
          f"first), {len(bad)} disagreements")
    for row in bad:
        print("  ", *row)
    for fam, x in sorted(worst.items()):
        print(f"{fam:24s} max difference {x:.2e}")


def main() -> None:
    """`brute_force.py [SIZE|all]`: `report` on the default selection of
    degenerate.DEFAULT_SIZE scenarios, or on all of them."""
    arg = sys.argv[1] if len(sys.argv) > 1 else str(degenerate.DEFAULT_SIZE)
    report(degenerate.family(size=None if arg == "all" else int(arg)))


if __name__ == "__main__":
    main()
