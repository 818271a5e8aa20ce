"""The benchmarks' own instruments still fit the code they measure (bench/ is not run in CI: a
full run takes minutes; these checks take a second)."""

from __future__ import annotations

import itertools
import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import bench_campaign
import bench_kernel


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


def test_campaign_rounds_put_every_configuration_in_every_place_never_twice_in_a_row() -> None:
    names = list(bench_campaign.CONFIGS)
    order = bench_campaign.round_order(len(names))
    assert sorted(order) == sorted(names * len(names))
    rounds = [order[i:i + len(names)] for i in range(0, len(order), len(names))]
    assert all(sorted(r) == sorted(names) for r in rounds)  # each round runs each once
    for place in range(len(names)):
        assert {r[place] for r in rounds} == set(names)
    assert all(a != b for a, b in itertools.pairwise(order))
