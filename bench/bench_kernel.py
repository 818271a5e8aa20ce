"""Where the compiled kernel's time goes: `analytic.kernels.solve_aligned` cut after each stage.

    .venv/bin/python bench/bench_kernel.py [N]      (default N = 1,000,000)

The kernel's own source is compiled again with `if stage < k: continue` inserted before stage
k (at the anchors of STAGES), so stage k's cost is the CPU time of the kernel run up to it
minus the run up to the stage before: a profile of the real code, not of a rewrite. One thread
(numba.set_num_threads(1)), CPU seconds (time.process_time, best of 3 interleaved rounds of 2
calls of every cut), outputs allocated once (page faults are not in these figures), on the
target-1 scenarios of bench_scaling (align, power with K = 0, keep-out; diagnostics off; no
array: the array stage costs 0 here). Each cut is compiled and
optimised on its own, so differences below about 20 ns are noise (negative ones too: cutting
later stages can change how LLVM lays out earlier ones); the whole kernel is timed as it is.
Nothing is asserted; an anchor missing from the source stops the benchmark (the kernel
changed: update STAGES).
"""

from __future__ import annotations

import importlib.util
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
from bench_scaling import DISTINCT, analytic_problem, basilisk_scenarios, tiled

import analytic as an
from analytic import kernels

STAGES = [
    ("input checks (finite, non-zero, in range, orthonormal, perpendicular)",
     "            err, det = dcm_defect(BN, "),
    ("Eq. (7) frame DN (align_frame)", "            h1 = _v(u_B, ia)\n"),
    ("sinusoid coefficients m, r per level", "            st[0], sp[0] = -PI, PI\n"),
    ("band half-widths, case, phase psi0 (if it matters) per level",
     "                widths = half_widths"),
    ("refine: band, intersection, least violation per level",
     "                n, conflict[s, j] = refine"),
    ("solution spaces written out per level (diagnostics only: none here)",
     "                st, nst, sp, nsp = "),
    ("tie-break: nearest psi, PRV, RN = PRV DN (tilted if power first misses)",
     "            case[s, ia], conflict[s, ia] = "),
    ("cosines, violations, margins", "            for j in range(L):\n                c = _dot"),
    ("alignment error", "            h1_N = _mtv(R, h1)\n"),
    ("quaternion and MRP", "            quaternion(R, q_RN, sigma_RN, s)\n"),
    ("incidence gamma and Section 5 array", "            if ip >= 0:\n"),
]
"""(stage, the source line it starts at), in the kernel's order; the last stage runs to the end
of the scenario loop. Before the first: the loop itself and the per-block workspaces."""


def staged_source() -> str:
    """The kernel module's source followed by solve_aligned as `staged(stage, ...)`: the
    scenario (or level) loop skips everything from STAGES[k] on when stage <= k, so staged(k)
    runs the first k stages. Raises RuntimeError naming a stage whose anchor is not in the
    kernel exactly once (the kernel changed: update STAGES)."""
    src = Path(kernels.__file__).read_text().replace("cache=True", "cache=False")
    start = src.rindex("\n@njit", 0, src.index("\ndef solve_aligned(")) + 1
    stop = src.index("\n@njit", start + 1)
    body = src[start:stop].replace("def solve_aligned(", "def staged(stage, ", 1)
    for k, (name, anchor) in enumerate(STAGES):
        if body.count(anchor) != 1:
            raise RuntimeError(f"anchor of stage {name!r} found {body.count(anchor)} times in "
                               "solve_aligned, not once: update bench_kernel.STAGES")
        indent = anchor[:len(anchor) - len(anchor.lstrip())]
        body = body.replace(anchor, f"{indent}if stage <= {k}:\n{indent}    continue\n{anchor}")
    return src[:stop] + "\n" + body + "\n"


def staged_kernel() -> object:
    """`staged(stage, *solve_aligned's arguments)`, compiled from staged_source()."""
    path = Path(tempfile.mkdtemp()) / "staged_kernel.py"
    path.write_text(staged_source())
    spec = importlib.util.spec_from_file_location("staged_kernel", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.staged


def kernel_arguments(n: int) -> tuple:
    """The arguments that analytic.reference passes to solve_aligned (or, below
    kernels.PARALLEL_MIN, to its one-thread compile: the same parameters) for n target-1
    scenarios (diagnostics=False, as target 1 is timed); nothing is solved."""
    captured = []
    real = kernels.solve_aligned, kernels.solve_aligned_serial

    def capture(*args: object) -> None:
        captured.append(args)

    kernels.solve_aligned = kernels.solve_aligned_serial = capture
    try:
        an.reference(*analytic_problem(tiled(basilisk_scenarios(DISTINCT), n)),
                     diagnostics=False)
    finally:
        kernels.solve_aligned, kernels.solve_aligned_serial = real
    return captured[-1]


def cpu_seconds(run: object, repeats: int = 5) -> float:
    """Least CPU seconds of `repeats` calls."""
    best = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        run()
        best = min(best, time.process_time() - start)
    return best


def stage_costs(n: int) -> dict[str, float]:
    """CPU ns per scenario of each stage (one thread), and of the whole kernel and one atan2."""
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return _stage_costs(n)
    finally:
        numba.set_num_threads(threads)


def _stage_costs(n: int, rounds: int = 3) -> dict[str, float]:
    args = kernel_arguments(n)
    staged = staged_kernel()
    runs = [lambda k=k: staged(k, *args) for k in range(len(STAGES) + 1)]
    runs.append(lambda: kernels.solve_aligned(*args))
    x = np.random.default_rng(0).uniform(-1, 1, n)
    runs.append(lambda: atan2_loop(x))
    for run in runs:
        run()  # compiles
    best = [float("inf")] * len(runs)
    for _ in range(rounds):  # interleaved: a slow spell of the machine hits every cut alike
        for i, run in enumerate(runs):
            best[i] = min(best[i], cpu_seconds(run, 2))
    ns = [t / n * 1e9 for t in best]
    out = {"scenario loop and workspaces": ns[0]}
    for k, (name, _) in enumerate(STAGES):
        out[name] = ns[k + 1] - ns[k]
    out["whole kernel (solve_aligned itself)"] = ns[-2]
    out["for scale: one atan2 per scenario"] = ns[-1]
    return out


@numba.njit
def atan2_loop(x: np.ndarray) -> float:
    total = 0.0
    for i in range(x.shape[0]):
        total += np.arctan2(x[i], 0.5)
    return total


if __name__ == "__main__":
    size = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    costs = stage_costs(size)
    print(f"solve_aligned by stage, {size:,} target-1 scenarios, one thread, CPU ns/scenario:")
    for name, ns in costs.items():
        print(f"  {name:72s} {ns:7.1f}")
