"""Shared helpers of the benchmarks: timing, peak memory of a child process, line fits,
profile attribution and the result table.

Nothing here asserts: the benchmarks print figures next to a baseline measured in the same run.
"""

from __future__ import annotations

import json
import math
import os
import resource
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent


def call_seconds(run: Callable[[], object], repeats: int) -> list[float]:
    """Wall time (s) of each of `repeats` calls of `run`."""
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        seconds.append(time.perf_counter() - start)
    return seconds


def best_of(run: Callable[[], object], repeats: int) -> float:
    """Smallest wall time (s) of `repeats` calls of `run` (the least disturbed by other load)."""
    return min(call_seconds(run, repeats), default=math.inf)


def peak_rss_mb() -> float:
    """Peak resident set size (MB) of this process so far (Linux reports ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def in_child(module: str, function: str, *args: object, env: dict | None = None) -> dict:
    """Run `module.function(*args)` (a bench/ module) in a fresh interpreter, with `env` added
    to its environment; its JSON result.

    A fresh process gives a peak RSS that belongs to that call alone and returns its memory.
    """
    code = (f"import json, sys; sys.path[:0] = [{str(BENCH)!r}, {str(ROOT)!r}]; "
            f"import {module}; print(json.dumps({module}.{function}(*{list(args)!r})))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=False, cwd=ROOT, env={**os.environ, **(env or {})})
    if out.returncode != 0:
        raise RuntimeError(f"{module}.{function}{args} failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def linear_fit(n: Sequence[float], seconds: Sequence[float]) -> tuple[float, float]:
    """(fixed s, s per item) of seconds = fixed + per_item * n, least squares in relative
    error (weights 1/seconds), so that every decade of n counts alike."""
    n, t = np.asarray(n, dtype=float), np.asarray(seconds, dtype=float)
    w = 1.0 / t
    A = np.stack([w, w * n], -1)
    (fixed, per_item), *_ = np.linalg.lstsq(A, w * t, rcond=None)
    return float(fixed), float(per_item)


def edge_seconds(stats: dict, parents: Iterable[tuple[str, str]]
                 ) -> dict[tuple[str, str], float]:
    """Cumulative seconds of every function called directly from one of `parents`.

    stats: `pstats.Stats(...).stats`; parents: (file name, function name) pairs, e.g.
    ("reference.py", "_solve"). Keys are (file name, function name). Only the parent-to-callee
    edge is counted, so a callee that also calls another listed callee is not counted twice.
    """
    parents = set(parents)
    out: dict[tuple[str, str], float] = {}
    for (file, _line, name), (_cc, _nc, _tt, _ct, callers) in stats.items():
        for (pfile, _pl, pname), edge in callers.items():
            if (Path(pfile).name, pname) in parents:
                key = (Path(file).name, name)
                out[key] = out.get(key, 0.0) + edge[3]
    return out


def package_seconds(stats: dict, inside: str, caller: str) -> tuple[int, float]:
    """(calls, seconds) of the calls from code whose file path contains `caller` (e.g. the
    oracle package's folder) into code whose file path contains `inside` (e.g. "/casadi/"):
    the time spent in a library on behalf of that code."""
    calls, seconds = 0, 0.0
    for (file, _line, _name), (*_, callers) in stats.items():
        if inside not in file:
            continue
        for (pfile, _pl, _pn), edge in callers.items():
            if caller in pfile and inside not in pfile:
                calls, seconds = calls + edge[1], seconds + edge[3]
    return calls, seconds


def top_functions(stats: dict, k: int) -> list[tuple[str, float]]:
    """The k functions with the most own time: ("file:function", seconds)."""
    own = sorted(((v[2], f"{Path(f).name}:{name}") for (f, _l, name), v in stats.items()),
                 reverse=True)
    return [(name, seconds) for seconds, name in own[:k]]


def self_seconds(stats: dict, functions: Iterable[tuple[str, str]]) -> float:
    """Own time (excluding callees) of (file name, function name) `functions`: the numpy work
    written inline there."""
    functions = set(functions)
    return sum(v[2] for (f, _l, name), v in stats.items() if (Path(f).name, name) in functions)


@dataclass(frozen=True)
class Row:
    """One figure of the table: measured value, baseline of the same run, their ratio, and the
    target with the direction the figure must go (`>=`, `<=`, or `` for information only)."""

    figure: str
    value: float
    unit: str
    baseline: float | None = None
    baseline_unit: str = ""
    ratio: float | None = None
    target: float | None = None
    sense: str = ""
    target_on: str = "ratio"
    """Which number the target applies to: "ratio" or "value"."""

    @property
    def met(self) -> bool | None:
        """Whether the target is met (None: an information row)."""
        if self.target is None or not self.sense:
            return None
        x = self.ratio if self.target_on == "ratio" else self.value
        if x is None or not math.isfinite(x):
            return False
        return x >= self.target if self.sense == ">=" else x <= self.target


def fmt(x: float | None) -> str:
    """Four significant digits, '-' for None."""
    if x is None:
        return "-"
    if x != 0 and (abs(x) >= 1e5 or abs(x) < 1e-3):
        return f"{x:.3e}"
    return f"{x:.4g}"


def table(rows: Sequence[Row]) -> str:
    """The rows as a Markdown table: figure, measured, baseline, ratio, target, met."""
    head = ["figure", "measured", "baseline (same run)", "ratio", "target", "met"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        target = "-" if r.met is None else f"{r.target_on} {r.sense} {fmt(r.target)}"
        base = "-" if r.baseline is None else f"{fmt(r.baseline)} {r.baseline_unit}".strip()
        met = "-" if r.met is None else ("yes" if r.met else "NO")
        lines.append(f"| {r.figure} | {fmt(r.value)} {r.unit} | {base} | {fmt(r.ratio)} | "
                     f"{target} | {met} |")
    return "\n".join(lines)
