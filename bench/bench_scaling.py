"""Cost of the analytic reference and of the oracle: rates, growth with the problem size, and
where the time goes (profiles).

    .venv/bin/python bench/bench_scaling.py [--quick]

Analytic batches run in a fresh child process each (bench.common.in_child), so the reported
peak memory is the peak resident set size (ru_maxrss) of a process that holds only that batch:
interpreter, numpy, the inputs and everything `analytic.reference` allocates. The scenarios
are Basilisk's (bench_basilisk.random_problems: h1_B, hR_N, a1_B, s_B, sigma_BN) plus a
keep-out cone on the Sun, tiled to the batch size, so the analytic solver and Basilisk see
the same scenarios.
"""

from __future__ import annotations

import cProfile
import math
import os
import pstats
import sys
import time

import numpy as np
from bench_basilisk import random_problems
from common import best_of, edge_seconds, in_child, linear_fit, peak_rss_mb, self_seconds

import analytic as an
from analytic.alignment import align_frame
from analytic.choice import closest_to
from analytic.coefficients import keepout_coefficients, power_coefficients

DISTINCT = 20_000
"""Distinct scenarios behind every analytic batch (Basilisk's sample, tiled)."""


# --- analytic ---------------------------------------------------------------------------------


def basilisk_scenarios(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Basilisk's n random problems as arrays, with BN, the Sun in N and a keep-out cone.

    Keys: h1_B, hR_N, a1_B, s_B, sigma_BN (Basilisk's inputs), BN, s_N (= BN^T s_B), h2_B (a
    random body unit vector kept off the Sun), theta (cone half-angle in [0.2, 1.0] rad).
    """
    h1_B, hR_N, a1_B, s_B, sigma_BN = (np.array(x) for x in zip(*random_problems(n, seed),
                                                                strict=True))
    BN = an.frames.mrp_to_dcm(sigma_BN)
    rng = np.random.default_rng([seed, 1])
    h2_B = rng.normal(size=(n, 3))
    h2_B /= np.linalg.norm(h2_B, axis=-1, keepdims=True)
    return dict(h1_B=h1_B, hR_N=hR_N, a1_B=a1_B, s_B=s_B, sigma_BN=sigma_BN, BN=BN,
                s_N=np.einsum("nji,nj->ni", BN, s_B), h2_B=h2_B,
                theta=rng.uniform(0.2, 1.0, n))


def tiled(scenarios: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """The scenarios repeated to a batch of n."""
    reps = -(-n // len(scenarios["theta"]))
    return {k: np.concatenate([v] * reps)[:n] for k, v in scenarios.items()}


def analytic_problem(sc: dict[str, np.ndarray]) -> tuple[np.ndarray, list]:
    """(BN, requirements) of target 1: align h1 on hR, most power on a1 (K = 0), keep-out."""
    return sc["BN"], [an.Align(sc["h1_B"], sc["hR_N"]), an.Power(sc["a1_B"], sc["s_N"], 0.0),
                      an.KeepOut(sc["h2_B"], sc["s_N"], sc["theta"])]


def _rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def child_reference(n: int, repeats: int) -> dict[str, float]:
    """(run in a child) analytic.reference on n scenarios: best seconds of `repeats`, RSS (MB)
    before the call and peak RSS of the process, the reference DCM and MRP included."""
    sc = basilisk_scenarios(DISTINCT)
    an.reference(*analytic_problem(tiled(sc, 1000)))
    BN, reqs = analytic_problem(tiled(sc, n))
    before = _rss_mb()
    seconds = best_of(lambda: an.reference(BN, reqs).sigma_RN, repeats)
    return {"n": n, "seconds": seconds, "rss_before_mb": before, "peak_rss_mb": peak_rss_mb()}


def child_spaces(n: int, repeats: int) -> dict[str, float]:
    """(run in a child) Algorithms 2 and 3, their intersection and the Eq. (38) choice on n
    scenarios, from the coefficients of the target-1 geometry (K uniform in [0, 0.5])."""
    sc = tiled(basilisk_scenarios(DISTINCT), n)
    DN = align_frame(sc["BN"], sc["h1_B"], sc["hR_N"])
    s_D = np.einsum("nij,nj->ni", DN, sc["s_N"])
    A, B, C = power_coefficients(sc["a1_B"], s_D, sc["h1_B"])
    D, E, F = keepout_coefficients(sc["h2_B"], s_D, sc["h1_B"])
    K = np.random.default_rng(3).uniform(0.0, 0.5, n)
    Q = np.cos(sc["theta"])

    def spaces() -> None:
        Psi = an.power_space(A, B, C, K)
        Theta = an.keepout_space(D, E, F, Q)
        Psi.intersection(Theta)
        closest_to(Psi, Theta)

    before = _rss_mb()
    seconds = best_of(spaces, repeats)
    return {"n": n, "seconds": seconds, "rss_before_mb": before, "peak_rss_mb": peak_rss_mb()}


def batch_growth(sizes: list[int]) -> dict:
    """analytic.reference seconds against batch size (one child per size) and the line fit
    seconds = fixed + per_scenario * n."""
    runs = [in_child("bench_scaling", "child_reference", n, 3 if n <= 100_000 else 1)
            for n in sizes]
    fixed, per = linear_fit([r["n"] for r in runs], [r["seconds"] for r in runs])
    return {"runs": runs, "fixed_s": fixed, "per_scenario_s": per}


STAGES = {
    "inputs (validation, normalisation, broadcast)": (
        "dcm", "_bounds", "unit_vectors", "_array_inputs", "flat", "_order"),
    "alignment (Eq. 7 frame, aligned attitude)": ("align_frame", "aligned_attitude", "_tilt"),
    "coefficients (m, p, q)": ("circle_coefficients",),
    "spaces (bands, intersections, Eq. 38 subsets)": ("refine", "_shape_case", "circle"),
    "choice (nearest point, tie-break)": ("nearest", "nearest_psi"),
    "array and incidence": ("array_reference", "incidence"),
    "evaluation (cosines, violations, errors)": (
        "violation", "alignment_error", "einsum", "stack", "full", "broadcast_to"),
    "conversions and gathering (quaternion, MRP, concatenation)": (
        "dcm_to_quat", "quat_to_mrp", "cat", "concatenate", "reshape"),
}


def analytic_profile(n: int) -> dict[str, float]:
    """Seconds per stage of analytic.reference on n target-1 scenarios (cProfile, the edges
    from `reference` and `_solve` to their callees, plus their own numpy work)."""
    BN, reqs = analytic_problem(tiled(basilisk_scenarios(DISTINCT), n))
    an.reference(BN, reqs)
    prof = cProfile.Profile()
    start = time.perf_counter()
    prof.runcall(an.reference, BN, reqs)
    total = time.perf_counter() - start
    stats = pstats.Stats(prof).stats
    parents = (("reference.py", "reference"), ("reference.py", "_solve"))
    edges = {k: v for k, v in edge_seconds(stats, parents).items() if k[1] != "_solve"}
    out = {stage: sum(v for (_f, name), v in edges.items() if name in names)
           for stage, names in STAGES.items()}
    named = {name for names in STAGES.values() for name in names}
    out["other callees"] = sum(v for (_f, name), v in edges.items() if name not in named)
    out["own numpy lines of reference/_solve"] = self_seconds(stats, parents)
    out["total (profiled)"] = total
    return out


# --- oracle -----------------------------------------------------------------------------------

ORDER = ("align", "power", "keep_out", "keep_in", "keep_out", "keep_in")
"""Requirements of the k-requirement problems (the first k)."""


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _requirement(kind: str, rng: np.random.Generator) -> object:
    import oracle

    u, v = _unit(rng), _unit(rng)
    if kind == "align":
        return oracle.Requirement.align(u, v)
    if kind == "power":
        return oracle.Requirement.power(u, v, rng.uniform(0.0, 0.5))
    if kind == "keep_out":
        return oracle.Requirement.keep_out(u, v, rng.uniform(0.3, 1.2))
    return oracle.Requirement.keep_in(u, v, rng.uniform(1.5, 2.5))


def oracle_problems(k: int, m: int, seed: int = 0) -> list:
    """m random oracle problems with the first k requirements of ORDER (k in 1..6):
    K in [0, 0.5], keep-out half-angles in [0.3, 1.2] rad, keep-in in [1.5, 2.5] rad."""
    import oracle

    out = []
    for i in range(m):
        rng = np.random.default_rng([seed, k, i])
        reqs = [_requirement(kind, rng) for kind in ORDER[:k]]
        out.append(oracle.Problem(reqs, an.frames.quat_to_dcm(rng.normal(size=4))))
    return out


def verdict_problems(m: int, seed: int = 0) -> list:
    """The oracle problems of m campaign scenarios (align, power, keep-out: three levels)."""
    from comparisons.generators import random_scenarios
    from comparisons.solvers.oracle import oracle_problem

    return [oracle_problem(s) for s in random_scenarios(m, seed)]


def bare_ipopt_seconds(problem: object, repeats: int) -> float:
    """One IPOPT solve of the problem's second level (its power or cone violation with the
    alignment held), from the aligned attitude nearest BN, on the already built solver."""
    from oracle.solve import alignment_rows, effective_row

    from oracle.attitude import aligned_quaternion
    from oracle.nlp import solve_level

    align, second = problem.requirements[:2]
    q0 = aligned_quaternion(align.u_B, align.v_N, problem.BN)
    rows, current = alignment_rows(align.u_B, align.v_N), effective_row(second)
    solve_level(q0, rows, current)
    return best_of(lambda: solve_level(q0, rows, current), repeats)


def verdict_seconds(problems: list, repeats: int) -> dict:
    """Best seconds of oracle.solve per problem, the bare IPOPT seconds of the same NLP, the
    IPOPT runs spent and whether the verdict is certified."""
    import oracle

    oracle.solve(problems[0])  # builds the CasADi solvers and cvxpy problems of this process
    out = []
    for p in problems:
        solution = oracle.solve(p)
        out.append({"verdict_s": best_of(lambda p=p: oracle.solve(p), repeats),
                    "bare_s": bare_ipopt_seconds(p, max(3, repeats)),
                    "solves": solution.solves, "certified": bool(solution.certified)})
    return {"problems": out, "verdict_s": sum(r["verdict_s"] for r in out),
            "bare_s": sum(r["bare_s"] for r in out)}


def requirement_growth(counts: list[int], m: int) -> list[dict]:
    """Mean seconds of oracle.solve on m problems of k requirements, k in counts, and the mean
    IPOPT runs, with one bare IPOPT solve of the same run as the unit."""
    import oracle

    unit = bare_ipopt_seconds(verdict_problems(1)[0], 5)
    rows = []
    for k in counts:
        problems = oracle_problems(k, m)
        oracle.solve(problems[0])
        start = time.perf_counter()
        solutions = [oracle.solve(p) for p in problems]
        seconds = (time.perf_counter() - start) / m
        rows.append({"k": k, "seconds": seconds, "bare_s": unit,
                     "solves": float(np.mean([s.solves for s in solutions])),
                     "certified": float(np.mean([s.certified for s in solutions]))})
    return rows


def oracle_profile(problems: list) -> dict[str, float]:
    """Where the time of oracle.solve goes on these problems (warm process): IPOPT (the CasADi
    solver calls), cvxpy (canonicalisation and the conic solvers' own time) and Python glue."""
    import oracle

    oracle.solve(problems[0])
    prof = cProfile.Profile()
    start = time.perf_counter()
    solutions = [prof.runcall(oracle.solve, p) for p in problems]
    total = time.perf_counter() - start
    stats = pstats.Stats(prof).stats
    ipopt = edge_seconds(stats, [("nlp.py", "solve_level")]).get(("casadi.py", "__call__"), 0.0)
    cvxpy = edge_seconds(stats, [("bound.py", "_solve")]).get(("problem.py", "solve"), 0.0)
    conic = sum(v[3] for (f, _l, name), v in stats.items()
                if name == "solve_via_data" and "conic_solvers" in f)
    relaxations = sum(v[1] for (f, _l, name), v in stats.items()
                      if name == "_solve" and f.endswith(os.path.join("oracle", "bound.py")))
    m = len(problems)
    return {"verdicts": m, "seconds_per_verdict": total / m,
            "ipopt_s": ipopt / m, "cvxpy_s": cvxpy / m, "conic_solver_s": conic / m,
            "cvxpy_canonicalisation_s": (cvxpy - conic) / m,
            "glue_s": (total - ipopt - cvxpy) / m,
            "ipopt_solves": float(np.mean([s.solves for s in solutions])),
            "relaxations": relaxations / m}


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    sizes = [10**k for k in range(3, 6 if quick else 8)]
    growth = batch_growth(sizes)
    for r in growth["runs"]:
        print(f"n = {r['n']:>10,}  {r['seconds']:9.4f} s  {r['n'] / r['seconds']:12,.0f} /s  "
              f"peak RSS {r['peak_rss_mb']:8.1f} MB")
    print(f"fit: {growth['fixed_s'] * 1e3:.3f} ms + {growth['per_scenario_s'] * 1e6:.3f} us/n")
    for stage, s in analytic_profile(20_000 if quick else 200_000).items():
        print(f"{stage:60s} {s:8.4f} s")
    for r in requirement_growth([1, 2, 3, 4, 5, 6], 2 if quick else 6):
        print(f"k = {r['k']}  {r['seconds']:.3f} s = {r['seconds'] / r['bare_s']:.1f} bare "
              f"IPOPT solves; {r['solves']:.1f} IPOPT runs, certified {r['certified']:.0%}")
    print(oracle_profile(verdict_problems(3 if quick else 10)))
    return 0 if math.isfinite(growth["per_scenario_s"]) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
