"""CPU seconds of compiling each analytic kernel on a fresh numba cache, and of the one-thread
`solve_aligned` compiled from copies of `analytic/kernels.py` with fewer IR-level inlines.

    .venv/bin/python bench/bench_compile.py [--threaded] [--inline]

Each figure is the CPU time (getrusage, this process) of a kernel's first call in a child
process whose NUMBA_CACHE_DIR is a fresh directory, kernels in the order a first run meets
them: the one-thread `solve_aligned_serial` (a batch of two), `solve_one` (one scenario; it
links the former), then every `kernels.Threaded` kernel's one-thread copy. --threaded adds the
threaded copies (`parallel=True`: `solve_aligned` on kernels.PARALLEL_MIN scenarios, the small
kernels on PARALLEL_MIN rows). --inline compiles the one-thread kernel from copies of the
module source with `inline="always"` kept only on the helpers listed in INLINE_VARIANTS
(cache off; the one-thread copies follow the decorators), and times the result on 200,000
target-1 scenarios (CPU ns per scenario, best of 5). CPU time is less disturbed by other load
than wall time; nothing is asserted.
"""

from __future__ import annotations

import importlib.util
import re
import resource
import sys
import tempfile
import time
from pathlib import Path

from common import in_child

ARRAY_HELPERS = ("_cut", "band", "intersect", "contains", "nearest", "points", "least_violating",
                 "refine", "_v", "_matrix_row", "_m9", "_store9", "quaternion", "array_reference",
                 "_row", "_unit_row", "dcm_defect", "distance")
"""The inline helpers of analytic/kernels.py that take arrays."""
SCALAR_HELPERS = ("wrap", "small_atan2", "_acos_clipped", "finite", "violation_of", "bounds",
                  "half_widths")
INLINE_VARIANTS = {"all (as in the threaded kernel)": None,
                   "those taking arrays (as shipped in the one-thread copies)": ARRAY_HELPERS,
                   "those taking arrays and scalar ones": ARRAY_HELPERS + SCALAR_HELPERS,
                   "none": ()}
"""Helpers kept `inline="always"` in each variant (None: every helper the module marks)."""
ONE_THREAD_RULE = ' and _takes_arrays(f)'
"""The clause of kernels._serial that keeps only the helpers taking arrays inlined in the
one-thread copies; a variant drops it, so that the copies follow the decorators it edits."""


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def child_compile_costs(threaded: bool) -> dict[str, float]:
    """(run in a child with a fresh NUMBA_CACHE_DIR) CPU seconds of each kernel's first call."""
    import numpy as np
    from bench_scaling import analytic_problem, basilisk_scenarios, tiled

    import analytic as an
    from analytic import kernels

    sc = basilisk_scenarios(2)
    small = {  # each kernel's smallest call: (its arguments for a flat batch of n rows)
        "sinusoid": lambda n: (*np.zeros((6, n)),),
        "solution_space": lambda n: (*np.zeros((5, n)), np.zeros((n, 4)), np.zeros((n, 4)),
                                     np.zeros(n, np.int64)),
        "closest_to": lambda n: (*(np.zeros((n, 4), t) for t in (float, float, bool) * 2),
                                 np.zeros(n)),
        "intersection": lambda n: (*(np.zeros((n, 4), t) for t in (float, float, bool) * 2),
                                   np.zeros((n, 16)), np.zeros((n, 16)), np.zeros(n, np.int64)),
        "compact": lambda n: (np.zeros((n, 4)), np.zeros((n, 4)), np.zeros(n, np.int64),
                              np.zeros((n, 4)), np.zeros((n, 4)), np.zeros((n, 4), bool)),
        "unit_rows": lambda n: (np.ones((n, 3)), np.zeros((n, 3))),
        "dcm_defects": lambda n: (np.zeros((n, 3, 3)),),
    }
    out = {}

    def timed(name: str, run: object) -> None:
        start = _cpu()
        run()
        out[name] = _cpu() - start

    timed("solve_aligned_serial", lambda: an.reference(*analytic_problem(tiled(sc, 2)),
                                                       diagnostics=False))
    timed("solve_one", lambda: an.reference(*analytic_problem({k: v[0] for k, v in sc.items()})))
    for name, args in small.items():
        kernel = getattr(kernels, name)
        timed(f"{name} (one thread)", lambda k=kernel, a=args: k.serial(*a(4)))
    if threaded:
        n = kernels.PARALLEL_MIN
        timed("solve_aligned (threads)", lambda: an.reference(
            *analytic_problem(tiled(sc, n)), diagnostics=False))
        for name, args in small.items():
            kernel = getattr(kernels, name)
            timed(f"{name} (threads)", lambda k=kernel, a=args: k.parallel(*a(n)))
    return out


def variant_source(keep: tuple[str, ...] | None) -> str:
    """analytic/kernels.py with the cache off and `inline="always"` only on `keep` (None: on
    every helper the module marks), in the one-thread copies too."""
    from analytic import kernels

    src = Path(kernels.__file__).read_text().replace("cache=True", "cache=False")
    if ONE_THREAD_RULE not in src:
        raise RuntimeError(f"kernels._serial no longer has {ONE_THREAD_RULE!r}")
    src = src.replace(ONE_THREAD_RULE, "")
    if keep is None:
        return src
    lines = src.split("\n")
    for i, line in enumerate(lines[:-1]):
        if line == '@njit(cache=False, inline="always")':
            name = re.match(r"def (\w+)", lines[i + 1]).group(1)
            if name not in keep:
                lines[i] = "@njit(cache=False)"
    return "\n".join(lines)


def child_inline_variant(label: str, n: int = 200_000) -> dict[str, float]:
    """(run in a child) compile CPU seconds and CPU ns per scenario of one INLINE_VARIANTS."""
    from bench_kernel import cpu_seconds, kernel_arguments

    args = kernel_arguments(n)
    path = Path(tempfile.mkdtemp()) / "kernels_variant.py"
    path.write_text(variant_source(INLINE_VARIANTS[label]))
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    start = _cpu()
    module.solve_aligned_serial(*args)
    first = _cpu() - start
    run = cpu_seconds(lambda: module.solve_aligned_serial(*args), 5)
    return {"compile_s": first - run, "kernel_ns": run / n * 1e9}


def main(argv: list[str]) -> int:
    with tempfile.TemporaryDirectory(prefix="bench-compile-cache-") as cache:
        costs = in_child("bench_compile", "child_compile_costs", "--threaded" in argv,
                         env={"NUMBA_CACHE_DIR": cache})
    print("first-call CPU seconds on a fresh numba cache:")
    for name, seconds in costs.items():
        print(f"  {name:40s} {seconds:7.2f}")
    if "--inline" in argv:
        print("one-thread solve_aligned from copies of kernels.py, helpers kept inline:")
        for label in INLINE_VARIANTS:
            start = time.perf_counter()
            r = in_child("bench_compile", "child_inline_variant", label)
            print(f"  {label:40s} compile {r['compile_s']:6.1f} s CPU, kernel "
                  f"{r['kernel_ns']:5.0f} ns/scenario ({time.perf_counter() - start:.0f} s wall)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
