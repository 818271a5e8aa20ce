"""The benchmarks' own instruments still fit the code they measure (bench/ is not run in CI: a
full run takes minutes; these checks take a second)."""

from __future__ import annotations

import inspect
import re
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import bench_kernel
import bench_scaling

from analytic import kernels


def test_kernel_profile_cuts_the_real_kernel_once_per_stage_in_order() -> None:
    src = bench_kernel.staged_source()
    compile(src, "staged_kernel.py", "exec")  # the inserted cuts keep the source valid
    body = src[src.index("def staged(stage, "):]
    cuts = [body.index(f"if stage <= {k}:\n") for k in range(len(bench_kernel.STAGES))]
    assert all(body.count(f"if stage <= {k}:\n") == 1 for k in range(len(cuts)))
    assert cuts == sorted(cuts), "STAGES are not in the kernel's order"
    # a profile of the real code: without the cuts, staged is solve_aligned line for line
    kernel = src[src.index("def solve_aligned("):src.index("def staged(stage, ")]
    uncut = re.sub(r"\n *if stage <= \d+:\n *continue\n", "\n", body)
    assert uncut.replace("def staged(stage, ", "def solve_aligned(", 1).strip() == \
        kernel[:kernel.rindex("\n@njit")].strip()


def test_kernel_profile_names_a_stage_whose_anchor_is_gone(monkeypatch) -> None:
    monkeypatch.setattr(bench_kernel, "STAGES",
                        [*bench_kernel.STAGES, ("a stage the kernel lost", "no such line\n")])
    with pytest.raises(RuntimeError, match="a stage the kernel lost"):
        bench_kernel.staged_source()


def test_floor_pass_reads_every_requirement_and_writes_every_output_the_kernel_writes() -> None:
    n = 1000
    named = dict(zip(inspect.signature(kernels.solve_aligned.py_func).parameters,
                     bench_kernel.kernel_arguments(n), strict=True))
    L = named["kind"].shape[0]
    outputs = ("RN", "q_RN", "sigma_RN", "psi", "cosine", "violation", "margin", "case",
               "alignment_error", "gamma")
    written = {k: named[k] for k in outputs}
    for k, x in written.items():  # every output the kernel writes without diagnostics
        assert x.size >= n, k
        x[...] = np.nan if x.dtype.kind == "f" else -1
    U, V, PAR = (named[k][:L] for k in ("U", "V", "PAR"))
    total = bench_scaling.floor_pass(named["BN"], U, V, PAR, *written.values())
    assert np.isfinite(total)
    for k, x in written.items():
        assert np.all(x >= 0) if x.dtype.kind == "i" else np.isfinite(x).all(), k
    # every requirement's inputs reach the result: change one K/theta, the checksum moves
    PAR[-1][0, 0] += 0.25
    assert bench_scaling.floor_pass(named["BN"], U, V, PAR, *written.values()) != total


def test_compile_variants_keep_inline_exactly_the_helpers_they_name() -> None:
    import bench_compile

    def inlined(src: str) -> set[str]:
        return set(re.findall(r'@njit\(cache=False, inline="always"\)\ndef (\w+)\(', src))

    every = inlined(bench_compile.variant_source(None))
    named = set(bench_compile.ARRAY_HELPERS + bench_compile.SCALAR_HELPERS)
    assert named <= every, named - every  # a renamed helper would leave a variant unchanged
    for label, keep in bench_compile.INLINE_VARIANTS.items():
        src = bench_compile.variant_source(keep)
        assert inlined(src) == (every if keep is None else set(keep)), label
        assert "cache=True" not in src
        assert bench_compile.ONE_THREAD_RULE not in src  # the copies follow the decorators
