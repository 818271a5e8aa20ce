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
import inspect
import math
import os
import pstats
import sys
import time

import numba
import numpy as np
from bench_basilisk import random_problems
from common import (
    best_of,
    call_seconds,
    in_child,
    linear_fit,
    package_seconds,
    peak_rss_mb,
    top_functions,
)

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


def child_reference(n: int, repeats: int, full: bool = False) -> dict[str, object]:
    """(run in a child) analytic.reference on n scenarios as target 1 times it: diagnostics off
    (alignment, power, keep-out choice, RN, quaternion, MRP, psi, cosines, violations, margins,
    cases, incidence; the solution spaces and DN are not kept). Its best seconds of `repeats`
    calls and the seconds of each ("calls_s"), the first call's seconds and system CPU seconds
    (page faults of fresh memory), RSS (MB) before the call and the peak RSS of the process
    after it; as a floor, the best seconds of one numpy elementwise pass over the batch
    (x * y into an existing array of n float64).
    With `full`, also the whole Reference (diagnostics on): its best seconds and the peak RSS
    after it; and the same requirements with power first (Section 4's order, diagnostics off):
    its best seconds."""
    sc = basilisk_scenarios(DISTINCT)
    an.reference(*analytic_problem(tiled(sc, 1000)), diagnostics=False)
    BN, reqs = analytic_problem(tiled(sc, n))
    before = _rss_mb()
    times = os.times()

    def lean() -> object:
        return an.reference(BN, reqs, diagnostics=False).sigma_RN

    first = best_of(lean, 1)
    first_sys = os.times().system - times.system
    calls = [first, *call_seconds(lean, repeats - 1)]
    out = {"n": n, "seconds": min(calls), "calls_s": calls, "first_s": first,
           "first_sys_s": first_sys, "rss_before_mb": before, "peak_rss_mb": peak_rss_mb()}
    if full:
        out["full_s"] = best_of(lambda: an.reference(BN, reqs).sigma_RN, repeats)
        out["full_peak_rss_mb"] = peak_rss_mb()
        power_first = [reqs[1], reqs[0], *reqs[2:]]
        out["power_first_s"] = best_of(
            lambda: an.reference(BN, power_first, diagnostics=False).sigma_RN, repeats)
    x, y, z = (np.asarray(BN[:, 0, i]) * 1.0 for i in range(3))
    out["pass_s"] = best_of(lambda: np.multiply(x, y, out=z), 5)
    return out


def spaces_inputs(n: int) -> tuple[np.ndarray, ...]:
    """(A, B, C, K, D, E, F, Q) of Algorithms 2 and 3 on n target-1 scenarios: the Eq. (13)
    and Eq. (21) coefficients of their geometry on the aligned circle, K uniform in [0, 0.5],
    Q = cos(theta)."""
    sc = tiled(basilisk_scenarios(DISTINCT), n)
    DN = align_frame(sc["BN"], sc["h1_B"], sc["hR_N"])
    s_D = np.einsum("nij,nj->ni", DN, sc["s_N"])
    A, B, C = power_coefficients(sc["a1_B"], s_D, sc["h1_B"])
    D, E, F = keepout_coefficients(sc["h2_B"], s_D, sc["h1_B"])
    K = np.random.default_rng(3).uniform(0.0, 0.5, n)
    return A, B, C, K, D, E, F, np.cos(sc["theta"])


def spaces_parts(n: int) -> dict[str, float]:
    """Seconds of each part of target 2 on n scenarios (one run each, after a warm-up):
    power_space, keepout_space, their intersection, the Eq. (38) choice closest_to."""
    A, B, C, K, D, E, F, Q = spaces_inputs(n)
    an.power_space(A[:100], B[:100], C[:100], K[:100])
    out, start = {}, time.perf_counter()
    Psi = an.power_space(A, B, C, K)
    out["power_space"], start = time.perf_counter() - start, time.perf_counter()
    Theta = an.keepout_space(D, E, F, Q)
    out["keepout_space"], start = time.perf_counter() - start, time.perf_counter()
    Psi.intersection(Theta)
    out["intersection"], start = time.perf_counter() - start, time.perf_counter()
    closest_to(Psi, Theta)
    out["closest_to (Eq. 38)"] = time.perf_counter() - start
    return out


def child_spaces(n: int, repeats: int) -> dict[str, float]:
    """(run in a child) Algorithms 2 and 3, their intersection and the Eq. (38) choice on n
    scenarios (spaces_inputs), after a warm-up on 1000: best seconds of `repeats`, RSS before
    and peak RSS (MB)."""
    A, B, C, K, D, E, F, Q = spaces_inputs(n)

    def spaces(k: int = n) -> None:
        Psi = an.power_space(A[:k], B[:k], C[:k], K[:k])
        Theta = an.keepout_space(D[:k], E[:k], F[:k], Q[:k])
        Psi.intersection(Theta)
        closest_to(Psi, Theta)

    spaces(1000)  # loads the compiled kernels before timing
    before = _rss_mb()
    seconds = best_of(spaces, repeats)
    return {"n": n, "seconds": seconds, "rss_before_mb": before, "peak_rss_mb": peak_rss_mb()}


def _available_mb() -> float:
    with open("/proc/meminfo") as fh:
        info = dict(line.split(":", 1) for line in fh)
    return int(info["MemAvailable"].split()[0]) / 1024.0


def batch_growth(sizes: list[int]) -> dict:
    """analytic.reference seconds (as target 1 times it) against batch size (one child per
    size, ascending; best of 7 up to 1e5, of 4 above: the first calls of a 1e7 batch fault in
    gigabytes of memory new to the process, which this virtual machine backs slowly, in system
    time that falls from call to call) and the line fit
    seconds = fixed + per_scenario * n. A size whose peak memory, extrapolated
    linearly from the previous one, exceeds 60 % of the memory available now is skipped (the
    machine is shared) and listed in `skipped`."""
    runs, skipped = [], []
    for n in sorted(sizes):
        if runs and runs[-1]["peak_rss_mb"] * n / runs[-1]["n"] > 0.6 * _available_mb():
            skipped.append(n)
            continue
        repeats = 7 if n <= 100_000 else 4
        runs.append(in_child("bench_scaling", "child_reference", n, repeats))
    fixed, per = linear_fit([r["n"] for r in runs], [r["seconds"] for r in runs])
    return {"runs": runs, "skipped": skipped, "fixed_s": fixed, "per_scenario_s": per}


STAGES = {
    "compiled kernel (analytic.kernels, alignment to choice)": ("solve_aligned",),
    "inputs (validation, normalisation, broadcast)": (
        "dcm", "_bounds", "unit_vectors", "_array_inputs", "flat", "_order_of", "_parse",
        "_flat_input", "matrix_array", "vector_array", "as_float", "_batch"),
    "alignment (Eq. 7 frame, aligned attitude)": ("align_frame", "aligned_attitude", "_tilt"),
    "coefficients (m, p, q)": ("circle_coefficients",),
    "spaces (bands, intersections, Eq. 38 subsets)": ("refine", "_shape_case", "circle"),
    "choice (nearest point, tie-break)": ("nearest",),
    "array and incidence": ("array_reference", "incidence"),
    "evaluation (cosines, violations, errors)": (
        "violation", "alignment_error", "einsum", "stack", "full", "broadcast_to"),
    "conversions and gathering (quaternion, MRP, concatenation)": (
        "dcm_to_quat", "quat_to_mrp", "cat", "concatenate", "reshape", "_arcset"),
}


def analytic_profile(n: int) -> tuple[dict[str, float], list[tuple[str, float]]]:
    """Seconds per stage of analytic.reference on n target-1 scenarios (diagnostics off, as
    target 1 is timed), and the functions with the most own time (cProfile).

    The functions of analytic/reference.py that are not stages themselves (reference, _solve,
    the chunk loop) are orchestrators: each call they make is counted, by its cumulative time,
    in the stage of the callee (STAGES, by name; "other callees" otherwise), and their own
    time (numpy written inline) in a row of its own. Nothing is counted twice."""
    BN, reqs = analytic_problem(tiled(basilisk_scenarios(DISTINCT), n))
    an.reference(BN, reqs, diagnostics=False)
    prof = cProfile.Profile()
    start = time.perf_counter()
    prof.runcall(an.reference, BN, reqs, diagnostics=False)
    total = time.perf_counter() - start
    stats = pstats.Stats(prof).stats
    stage_of = {name: stage for stage, names in STAGES.items() for name in names}
    here = os.path.join("analytic", "reference.py")
    out = dict.fromkeys([*STAGES, "other callees", "own numpy lines of reference.py"], 0.0)
    for (file, _line, name), (_cc, _nc, own, _ct, callers) in stats.items():
        if file.endswith(here) and name not in stage_of:
            out["own numpy lines of reference.py"] += own
            continue
        for (pfile, _pl, pname), edge in callers.items():
            if pfile.endswith(here) and pname not in stage_of:
                out[stage_of.get(name, "other callees")] += edge[3]
    out["total (profiled)"] = total
    return out, top_functions(stats, 12)


@numba.njit
def floor_pass(BN, U, V, PAR, RN, q, sigma_RN, psi, cosine, violation, margin, case,
               alignment_error, gamma):
    """The floor of target 2 for a batch of L-requirement scenarios (L = len(U)): read every
    input the kernel reads (BN, each requirement's u_B, v_N and K or theta), make the five
    transcendental calls a target-1 scenario cannot do without (atan2 for the power
    sinusoid's phase psi0, acos for the keep-out band's half-width, cos and sin of psi for the
    rotation about the aligned axis, atan2 for the incidence), and write every output the
    kernel writes without diagnostics. Each call takes its argument from this scenario's
    inputs, so none is hoisted out of the loop; returns a checksum so nothing is dropped."""
    total = 0.0
    for s in range(RN.shape[0]):
        x = 0.0
        for i in range(3):
            for j in range(3):
                x += BN[s, i, j]
        y = 0.0
        for level in range(len(U)):
            u, v, par = U[level], V[level], PAR[level]
            r = min(s, u.shape[0] - 1)
            y += u[r, 0] * v[r, 0] + u[r, 1] * v[r, 1] + u[r, 2] * v[r, 2]
            y += par[min(s, par.shape[0] - 1), 0]
        psi0 = math.atan2(x, 1.5 + y)
        half = math.acos(min(max(0.1 * y, -1.0), 1.0))
        c, sn = math.cos(psi0 + half), math.sin(psi0 + half)
        g = math.atan2(sn, 2.0 + c)
        for i in range(3):
            for j in range(3):
                RN[s, i, j] = c * BN[s, i, j] + sn
        for i in range(4):
            q[s, i] = c + i * sn
        for i in range(3):
            sigma_RN[s, i] = sn + i * c
        psi[s] = psi0 + half
        for level in range(cosine.shape[1]):
            cosine[s, level] = c
            violation[s, level] = sn
            margin[s, level] = g
            case[s, level] = level
        alignment_error[s] = g
        if gamma.shape[0]:
            gamma[s] = half
        total += g
    return total


def kernel_floor(n: int, repeats: int = 3) -> dict[str, float]:
    """Target 2: CPU ns per scenario (one thread, best of `repeats` interleaved rounds) of the
    compiled kernel `analytic.kernels.solve_aligned` on n target-1 scenarios with the
    arguments analytic.reference gives it (diagnostics off), and of `floor_pass` on the same
    arrays."""
    from bench_kernel import cpu_seconds, kernel_arguments

    from analytic import kernels

    args = kernel_arguments(n)
    named = dict(zip(inspect.signature(kernels.solve_aligned.py_func).parameters, args,
                     strict=True))
    L = named["kind"].shape[0]
    floor_args = (named["BN"], *(named[k][:L] for k in ("U", "V", "PAR")),
                  *(named[k] for k in ("RN", "q_RN", "sigma_RN", "psi", "cosine", "violation",
                                       "margin", "case", "alignment_error", "gamma")))
    floor_pass(*floor_args)  # compiles
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    kernel, floor = math.inf, math.inf
    try:
        for _ in range(repeats):  # interleaved: a slow spell of the machine hits both alike
            kernel = min(kernel, cpu_seconds(lambda: kernels.solve_aligned(*args), 1))
            floor = min(floor, cpu_seconds(lambda: floor_pass(*floor_args), 1))
    finally:
        numba.set_num_threads(threads)
    return {"n": n, "kernel_ns": kernel / n * 1e9, "floor_ns": floor / n * 1e9}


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


def verdict_scenarios(m: int, seed: int = 0) -> list:
    """m campaign scenarios (comparisons.generators: align, power, keep-out: three levels)."""
    from comparisons.generators import random_scenarios

    return random_scenarios(m, seed)


def verdict_problems(scenarios: list) -> list:
    """The oracle problems of these scenarios (through the harness's adapter)."""
    from comparisons.solvers.oracle import oracle_problem

    return [oracle_problem(s) for s in scenarios]


_BARE: list = []


def _cosine(q: object, u: object, v: object) -> object:
    """u . C(q) v for the scalar-first quaternion q, C = (q0^2 - |e|^2) I + 2 e e^T - 2 q0 [e~]
    (symbolic, CasADi)."""
    import casadi as ca

    q0, e = q[0], q[1:]
    return ((q0**2 - ca.dot(e, e)) * ca.dot(u, v) + 2 * ca.dot(u, e) * ca.dot(e, v)
            - 2 * q0 * ca.dot(u, ca.cross(e, v)))


def _bare_solver() -> object:
    """IPOPT on the second level of a problem, written here from scratch: x = (q, s), minimise
    s with q.q = 1, the alignment u1 . C v1 = 1 in its regular form (p1 . C v1 = p2 . C v1 = 0,
    u1 . C v1 >= 0, p1, p2 perpendicular to u1) and lo - s <= u2 . C v2 <= hi + s, s >= 0."""
    import casadi as ca

    if not _BARE:
        x, p = ca.SX.sym("x", 5), ca.SX.sym("p", 18)
        q, s = x[:4], x[4]
        p1, p2, u1, v1, u2, v2 = (p[3 * i:3 * i + 3] for i in range(6))
        c2 = _cosine(q, u2, v2)
        g = ca.vertcat(ca.dot(q, q), _cosine(q, p1, v1), _cosine(q, p2, v1), _cosine(q, u1, v1),
                       c2 + s, c2 - s)
        opts = {"print_time": False, "error_on_fail": False,
                "ipopt": {"print_level": 0, "sb": "yes", "tol": 1e-12, "acceptable_tol": 1e-9,
                          "max_iter": 300,
                          "bound_relax_factor": 0.0}}
        _BARE.append(ca.nlpsol("bare_level", "ipopt", {"x": x, "p": p, "f": s, "g": g}, opts))
    return _BARE[0]


def _level_args(scenario: object) -> tuple[dict, float]:
    """Arguments of _bare_solver for the scenario's second level, from the aligned attitude
    nearest BN (Eq. 7, from analytic) with s started at the violation there plus 1e-3; and
    that violation (cosine units)."""
    r1, r2 = scenario.requirements[:2]
    u1, v1, u2, v2 = (np.asarray(x, dtype=float) for x in (r1.body_B, r1.inertial_N, r2.body_B,
                                                           r2.inertial_N))
    p1 = np.cross(u1, np.eye(3)[int(np.argmin(np.abs(u1)))])
    p1 /= np.linalg.norm(p1)
    lo, hi = {"power": (-r2.K, r2.K), "keep_in": (np.cos(r2.theta), np.inf),
              "keep_out": (-np.inf, np.cos(r2.theta))}[r2.kind]
    DN = align_frame(scenario.BN, u1, v1)
    c0 = u2 @ DN @ v2
    violation = max(lo - c0, c0 - hi, 0.0)
    return {"x0": np.append(an.frames.dcm_to_quat(DN), violation + 1e-3),
            "p": np.concatenate([p1, np.cross(u1, p1), u1, v1, u2, v2]),
            "lbx": [-np.inf] * 4 + [0.0], "ubx": [np.inf] * 5,
            "lbg": [1.0, 0.0, 0.0, 0.0, lo, -np.inf],
            "ubg": [1.0, 0.0, 0.0, np.inf, np.inf, hi]}, float(violation)


def bare_ipopt_seconds(scenario: object, repeats: int) -> tuple[float, bool]:
    """(best seconds, success) of one bare IPOPT solve of the scenario's second level (power
    or cone violation with the alignment held) from the aligned attitude (_level_args), on a
    solver built once."""
    args, _ = _level_args(scenario)
    solver = _bare_solver()
    solver(**args)
    success = bool(solver.stats()["success"])
    return best_of(lambda: solver(**args), repeats), success


def level_census(m: int) -> dict[str, float]:
    """On m campaign scenarios: how often the aligned warm start already meets the second
    requirement (violation 0: that level is solved before any solve), and the bare IPOPT
    solve of that level from there: failures, iterations and seconds of converged and
    failed runs (medians; 95th percentile of the converged iterations)."""
    solver = _bare_solver()
    met, ok, bad = 0, [], []
    for sc in verdict_scenarios(m):
        args, violation = _level_args(sc)
        met += violation == 0.0
        start = time.perf_counter()
        solver(**args)
        stats = solver.stats()
        (ok if stats["success"] else bad).append((stats["iter_count"],
                                                 time.perf_counter() - start))
    it_ok = [i for i, _ in ok]
    return {"scenarios": m, "warm_start_meets": met, "failed": len(bad),
            "iterations_median": float(np.median(it_ok)) if ok else math.nan,
            "iterations_p95": float(np.percentile(it_ok, 95)) if ok else math.nan,
            "converged_s_median": float(np.median([t for _, t in ok])) if ok else math.nan,
            "failed_s_median": float(np.median([t for _, t in bad])) if bad else math.nan}


def verdict_seconds(scenarios: list, repeats: int) -> dict:
    """Per scenario, best of `repeats`: oracle.solve, the oracle team's bare IPOPT solve of
    the same NLP (bench_oracle.bare_solve: the keep-out level with the alignment and power
    held, from the current attitude) and this module's bare solve of the second level from
    the aligned attitude (with its success); the oracle's IPOPT runs and certificate.
    Summary: mean verdict, mean team bare solve (the unit of target 4) and the median
    successful second-level solve."""
    from bench_oracle import bare_solve

    import oracle

    problems = verdict_problems(scenarios)
    oracle.solve(problems[0])  # builds the CasADi solvers and cvxpy problems of this process
    bare_solve(problems[0])
    out = []
    for sc, p in zip(scenarios, problems, strict=True):
        solution = oracle.solve(p)
        level, success = bare_ipopt_seconds(sc, max(3, repeats))
        out.append({"verdict_s": best_of(lambda p=p: oracle.solve(p), repeats),
                    "bare_s": best_of(lambda p=p: bare_solve(p), max(3, repeats)),
                    "level_s": level, "level_success": success,
                    "solves": solution.solves, "certified": bool(solution.certified)})
    ok = [r["level_s"] for r in out if r["level_success"]]
    return {"problems": out, "verdict_s": float(np.mean([r["verdict_s"] for r in out])),
            "unit_s": float(np.mean([r["bare_s"] for r in out])),
            "level_s": float(np.median(ok)) if ok else float("nan")}


def requirement_growth(counts: list[int], m: int, unit_s: float) -> list[dict]:
    """Mean seconds of oracle.solve on m problems of k requirements, k in counts, the mean
    IPOPT runs and certified fraction; unit_s (a bare IPOPT solve of this run) is kept with
    each row."""
    import oracle

    rows = []
    for k in counts:
        problems = oracle_problems(k, m)
        oracle.solve(problems[0])
        start = time.perf_counter()
        solutions = [oracle.solve(p) for p in problems]
        seconds = (time.perf_counter() - start) / m
        rows.append({"k": k, "seconds": seconds, "bare_s": unit_s,
                     "solves": float(np.mean([s.solves for s in solutions])),
                     "certified": float(np.mean([s.certified for s in solutions]))})
    return rows


def oracle_profile(problems: list) -> dict[str, float]:
    """Where the time of oracle.solve goes on these problems (each solved once before, so no
    first-time construction is profiled), per verdict:
    IPOPT (calls from oracle/ into CasADi), cvxpy (calls from oracle/ into cvxpy:
    canonicalisation, parameter updates, result inversion, and the conic solvers' own
    `solve_via_data`), Python glue (the rest); the IPOPT runs (the oracle's count) and the
    calls from oracle/ into CasADi and cvxpy."""
    import oracle

    for p in problems:  # every conic problem shape and IPOPT solver built before profiling
        oracle.solve(p)
    prof = cProfile.Profile()
    start = time.perf_counter()
    solutions = [prof.runcall(oracle.solve, p) for p in problems]
    total = time.perf_counter() - start
    stats = pstats.Stats(prof).stats
    home = os.path.dirname(oracle.__file__) + os.sep
    n_casadi, ipopt = package_seconds(stats, f"{os.sep}casadi{os.sep}", home)
    n_cvxpy, cvxpy = package_seconds(stats, f"{os.sep}cvxpy{os.sep}", home)
    conic = sum(v[3] for (f, _l, name), v in stats.items()
                if name == "solve_via_data" and "conic_solvers" in f)
    m = len(problems)
    return {"verdicts": m, "seconds_per_verdict": total / m,
            "ipopt_s": ipopt / m, "cvxpy_s": cvxpy / m, "conic_solver_s": conic / m,
            "cvxpy_overhead_s": (cvxpy - conic) / m,
            "glue_s": (total - ipopt - cvxpy) / m,
            "ipopt_solves": float(np.mean([s.solves for s in solutions])),
            "casadi_calls": n_casadi / m, "cvxpy_calls": n_cvxpy / m,
            "top": top_functions(stats, 12)}


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    sizes = [10**k for k in range(3, 6 if quick else 8)]
    growth = batch_growth(sizes)
    for r in growth["runs"]:
        print(f"n = {r['n']:>10,}  {r['seconds']:9.4f} s  {r['n'] / r['seconds']:12,.0f} /s  "
              f"peak RSS {r['peak_rss_mb']:8.1f} MB")
    print(f"fit: {growth['fixed_s'] * 1e3:.3f} ms + {growth['per_scenario_s'] * 1e6:.3f} us/n")
    stages, top = analytic_profile(20_000 if quick else 200_000)
    for stage, s in [*stages.items(), *top]:
        print(f"{stage:60s} {s:8.4f} s")
    verdicts = verdict_seconds(verdict_scenarios(3 if quick else 10), 1 if quick else 3)
    print(f"verdict {verdicts['verdict_s'] * 1e3:.1f} ms = "
          f"{verdicts['verdict_s'] / verdicts['unit_s']:.1f} bare IPOPT solves")
    for r in requirement_growth([1, 2, 3, 4, 5, 6], 2 if quick else 6, verdicts["unit_s"]):
        print(f"k = {r['k']}  {r['seconds']:.3f} s = {r['seconds'] / r['bare_s']:.1f} bare "
              f"IPOPT solves; {r['solves']:.1f} IPOPT runs, certified {r['certified']:.0%}")
    print(oracle_profile(verdict_problems(verdict_scenarios(3 if quick else 10))))
    return 0 if math.isfinite(growth["per_scenario_s"]) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
