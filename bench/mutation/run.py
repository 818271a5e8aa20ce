"""The mutation job (docs/mutation.md): a seeded uniform sample of each module's mutants, run
against focused test selections, counted per module with a confidence interval.

    nice -n 15 python bench/mutation/run.py --sample 200 --seed 20261222

Modules: `analytic` (analytic/*.py but the kernel, the printed forms and the package's
re-exports), `lexicographic` (oracle/lexicographic.py) and `verdict` (comparisons/verdict.py)
by mutmut ([tool.mutmut] in pyproject.toml); `kernels` (analytic/kernels.py) by cosmic-ray
(bench/mutation/kernels.toml) in a copy of the tree under out/mutation/kernels, its tests run
with the JIT off (bench/mutation/nojit.py) so that every mutant runs without a compile.

--mutants FILE re-runs the named mutants (one per line, as survivors-TAG.txt lists them)
instead of a sample. Results: mutants/ (mutmut's own store), out/mutation/kernels-TAG/
session.sqlite (cosmic-ray's, remade by each run that includes the kernel), and this
script's out/mutation/results-TAG.json and survivors-TAG.txt (--tag, default `sample`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
OUT = ROOT / "out" / "mutation"
KERNEL_TREE = OUT / "kernels-sample"
"""The kernel job's copy of the tree (kernels-TAG: one per run, --tag)."""
BIN = Path(sys.executable).parent
MUTMUT_MODULES = {"analytic": "analytic.", "lexicographic": "oracle.lexicographic.",
                  "verdict": "comparisons.verdict."}
"""Module name -> prefix of its mutmut mutant names."""
MODULES = (*MUTMUT_MODULES, "kernels")
KERNEL_COPY = ("analytic", "oracle", "comparisons", "tests", "scenarios", "docs",
               "pyproject.toml")
ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
"""One process, one thread: the host is shared."""
MUTMUT = [sys.executable, "-c", "import sys; from mutmut.__main__ import cli; sys.exit(cli())"]
"""mutmut's command line, as its console script runs it, with this interpreter."""
GENERATE = """
import os
from mutmut.__main__ import create_mutants, store_lines_covered_by_tests
from mutmut.configuration import config, get_mutants_dir
from mutmut.mutation.trampoline import set_mutant_under_test
from mutmut.utils.file_utils import copy_also_copy_files, copy_src_dir, setup_source_paths
set_mutant_under_test("mutant_generation")
config()
os.makedirs(get_mutants_dir(), exist_ok=True)
copy_src_dir(); copy_also_copy_files(); setup_source_paths(); store_lines_covered_by_tests()
create_mutants(1)
"""
"""mutmut's own generation step of `mutmut run` (mutmut 3.10), without running any test, so
that the population is known before the sample is drawn."""
STATUS = {1: "killed", 3: "killed", 0: "survived", -24: "timeout", 24: "timeout",
          152: "timeout", 255: "timeout", 36: "timeout", 5: "no tests", 33: "no tests"}
"""mutmut's exit codes (mutmut.stats.status_by_exit_code); any other is `undecided`."""


def environment() -> dict[str, str]:
    return {**os.environ, **ENV, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}


def mutmut_meta() -> dict[str, tuple[int | None, float | None]]:
    """Every generated mutmut mutant -> (exit code or None, duration s or None)."""
    out = {}
    for meta in sorted((ROOT / "mutants").rglob("*.py.meta")):
        data = json.loads(meta.read_text())
        durations = data.get("durations_by_key", {})
        for name, code in data.get("exit_code_by_key", {}).items():
            out[name] = (code, durations.get(name))
    return out


def module_of(name: str) -> str:
    return next(m for m, prefix in MUTMUT_MODULES.items() if name.startswith(prefix))


def kernel_key(item: object) -> str:
    """A cosmic-ray work item's stable name: operator, occurrence, line (job ids are random)."""
    m = item.mutations[0]
    return f"kernels:{m.operator_name}:{m.occurrence}:{m.start_pos[0]}"


def prepare_kernel_tree() -> None:
    """A fresh copy of the sources and tests (cosmic-ray mutates files in place), and a fresh
    session of every kernel mutant, the filtered operators marked skipped."""
    if KERNEL_TREE.exists():
        shutil.rmtree(KERNEL_TREE)
    KERNEL_TREE.mkdir(parents=True)
    for name in KERNEL_COPY:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, KERNEL_TREE / name,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(src, KERNEL_TREE / name)
    for name in ("kernels.toml", "nojit.py"):
        shutil.copy2(HERE / name, KERNEL_TREE / name)
    for command in (["cosmic-ray", "init", "kernels.toml", "session.sqlite"],
                    ["cr-filter-operators", "session.sqlite", "kernels.toml"]):
        subprocess.run(command, cwd=KERNEL_TREE, env=environment(), check=True)


def kernel_items() -> dict[str, tuple[str, object]]:
    """key -> (job id, result or None) of every kernel mutant not filtered out."""
    from cosmic_ray.work_db import WorkDB, use_db

    with use_db(str(KERNEL_TREE / "session.sqlite"), WorkDB.Mode.open) as db:
        results = dict(db.results)
        out = {}
        for item in db.work_items:
            result = results.get(item.job_id)
            if result is not None and result.worker_outcome == "skipped" \
                    and result.output == "Filtered operator":
                continue
            out[kernel_key(item)] = (item.job_id, result)
        return out


def skip_kernel_mutants(keep: set[str]) -> None:
    """Mark every pending kernel mutant outside `keep` skipped, so that exec runs only `keep`."""
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import WorkerOutcome, WorkResult

    with use_db(str(KERNEL_TREE / "session.sqlite"), WorkDB.Mode.open) as db:
        skip = [item.job_id for item in db.pending_work_items if kernel_key(item) not in keep]
        db.set_multiple_results(skip, WorkResult(output="not in the sample",
                                                 worker_outcome=WorkerOutcome.SKIPPED))


def kernel_status(result: object) -> str:
    if result is None or result.worker_outcome == "skipped":
        return "not run"
    if result.worker_outcome != "normal":
        return "undecided"
    if result.test_outcome == "killed":
        return "timeout" if result.output == "timeout" else "killed"
    return "survived" if result.test_outcome == "survived" else "undecided"


def draw(population: list[str], n: int, seed: int, module: str) -> list[str]:
    """A seeded uniform sample without replacement (all of them when n >= the population)."""
    rng = random.Random(f"{seed}:{module}")
    return sorted(rng.sample(sorted(population), min(n, len(population))))


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k / n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def run_mutmut(names: list[str], jobs: int) -> float:
    start = time.monotonic()
    if names:
        subprocess.run(["nice", "-n", "15", *MUTMUT, "run", "--max-children", str(jobs), *names],
                       cwd=ROOT, env=environment(), check=False)
    return time.monotonic() - start


def run_kernels(keys: list[str], timeout: float | None) -> float:
    if timeout is not None:
        config = (KERNEL_TREE / "kernels.toml").read_text()
        (KERNEL_TREE / "kernels.toml").write_text(
            "\n".join(f"timeout = {timeout}" if line.startswith("timeout =") else line
                      for line in config.splitlines()) + "\n")
    skip_kernel_mutants(set(keys))
    start = time.monotonic()
    subprocess.run(["nice", "-n", "15", "cosmic-ray", "exec", "kernels.toml", "session.sqlite"],
                   cwd=KERNEL_TREE, env=environment(), check=False)
    return time.monotonic() - start


def rows(selection: dict[str, list[str]]) -> dict[str, dict]:
    """Per module: its population, and the status and duration of each selected mutant."""
    meta = mutmut_meta()
    kernels = kernel_items() if (KERNEL_TREE / "session.sqlite").exists() else {}
    out = {}
    for module in selection:
        if module == "kernels":
            status = {k: kernel_status(kernels[k][1]) for k in selection[module]}
            population, seconds = len(kernels), None
        else:
            status = {k: STATUS.get(meta[k][0], "undecided") if meta[k][0] is not None
                      else "not run" for k in selection[module]}
            population = sum(module_of(k) == module for k in meta)
            seconds = sum(meta[k][1] or 0.0 for k in selection[module])
        out[module] = {"population": population, "status": status, "mutant_seconds": seconds}
    return out


def table(result: dict[str, dict]) -> str:
    """The figures per module, the kill rate over the decided (killed, survived, and no test
    reaching the mutant: a survivor too) with its Wilson interval."""
    lines = ["| module | mutants | run | killed | survived | no test reaches it | timed out | "
             "undecided | killed of decided (95 % CI) |", "|---|---|---|---|---|---|---|---|---|"]
    for module, r in result.items():
        counts = {s: sum(v == s for v in r["status"].values())
                  for s in ("killed", "survived", "no tests", "timeout")}
        other = len(r["status"]) - sum(counts.values())
        decided = counts["killed"] + counts["survived"] + counts["no tests"]
        lo, hi = wilson(counts["killed"], decided)
        rate = f"{counts['killed'] / decided:.1%} ({lo:.1%} to {hi:.1%})" if decided else "-"
        lines.append(f"| {module} | {r['population']} | {len(r['status'])} | {counts['killed']} "
                     f"| {counts['survived']} | {counts['no tests']} | {counts['timeout']} "
                     f"| {other} | {rate} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sample", type=int, default=200, help="mutants per module")
    parser.add_argument("--seed", type=int, default=20261222)
    parser.add_argument("--only", default=",".join(MODULES), help="modules, comma-separated")
    parser.add_argument("--mutants", type=Path, help="re-run these mutants instead of a sample")
    parser.add_argument("--kernel-timeout", type=float, help="seconds per kernel mutant")
    parser.add_argument("--tag", default="sample", help="name of this run's result files")
    parser.add_argument("--jobs", type=int, default=1, help="mutmut mutants run at once")
    args = parser.parse_args(argv)
    modules = [m for m in args.only.split(",") if m]
    global KERNEL_TREE
    KERNEL_TREE = OUT / f"kernels-{args.tag}"
    OUT.mkdir(parents=True, exist_ok=True)
    if any(m in MUTMUT_MODULES for m in modules):
        subprocess.run(["nice", "-n", "15", sys.executable, "-c", GENERATE], cwd=ROOT,
                       env=environment(), check=True)
    if "kernels" in modules:
        prepare_kernel_tree()
    wanted = set(args.mutants.read_text().split()) if args.mutants else None
    meta = mutmut_meta()
    kernels = kernel_items() if "kernels" in modules else {}
    selection = {}
    for module in modules:
        population = list(kernels) if module == "kernels" else \
            [k for k in meta if module_of(k) == module]
        selection[module] = sorted(k for k in population if k in wanted) if wanted \
            else draw(population, args.sample, args.seed, module)
    walls = {"mutmut": run_mutmut([k for m in modules if m in MUTMUT_MODULES
                                   for k in selection[m]], args.jobs)}
    if "kernels" in modules:
        walls["kernels"] = run_kernels(selection["kernels"], args.kernel_timeout)
    result = rows(selection)
    for module in result:
        result[module]["wall_seconds"] = round(walls["kernels" if module == "kernels"
                                                     else "mutmut"])
    (OUT / f"results-{args.tag}.json").write_text(json.dumps(result, indent=1))
    survivors = [k for r in result.values() for k, s in r["status"].items() if s != "killed"]
    (OUT / f"survivors-{args.tag}.txt").write_text("".join(f"{k}\n" for k in survivors))
    print("wall seconds:", {k: round(v) for k, v in walls.items()})
    print(table(result))
    for r in result.values():
        for k, s in r["status"].items():
            if s != "killed":
                print(f"{s:10} {k}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
