"""Chunks of scenarios and what a worker does with one: solve it with the truth and every
candidate (a solver's exception costs its rows, not the campaign), judge each candidate, and
turn the verdicts into JSON-safe rows (metrics in radians, names ending in `_rad`; timings
in seconds); then one reproducer file per disagreement.

A scenario's generic-frame variants (spec.Frame) travel in the chunk of their base: their
truth is the base's truth rotated covariantly ([R'N'] = Q_B [RN] Q_N^T, the same violations),
and each candidate's answers over the base and its variants give the base row's `covariance`
metrics (comparisons.variants.covariance).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from comparisons.campaign.executors import map_chunks
from comparisons.campaign.spec import SPACES_SUFFIX, CampaignSpec, Frame, row_solvers
from comparisons.campaign.worker import SOLVED_ALONE, load_kernels
from comparisons.schemas import SCHEMA_VERSION


@dataclass(frozen=True)
class ChunkTask:
    """One unit of work shipped to a worker: a slice of scenarios and the solver names."""

    index: int
    scenario_ids: tuple[str, ...]
    scenarios: tuple[Any, ...]
    solvers: tuple[str, ...]
    truth: str
    spaces: tuple[str, ...] = ()
    frames: tuple[Frame | None, ...] = ()
    """Per scenario the Frame it is a variant of (its base's position in this chunk), or
    None; empty: no variants."""

    @property
    def row_solvers(self) -> tuple[str, ...]:
        """The solver column of the rows of each scenario."""
        return row_solvers(self.solvers, self.spaces)


def scenario_ids(scenarios: Sequence[Any]) -> list[str]:
    """Stable ids: position in the campaign and the scenario's name."""
    return [f"{i:05d}-{s.name}" for i, s in enumerate(scenarios)]


def chunk_starts(n: int, k: int, frames: Sequence[Frame | None] = ()) -> list[int]:
    """Where chunks of about k scenarios start: every k-th scenario, moved on past the
    variants of a base so that a base and its variants share a chunk."""
    starts, i = [], 0
    while i < n:
        starts.append(i)
        i += k
        while frames and i < n and frames[i] is not None:
            i += 1
    return starts


def _local(frame: Frame | None, start: int) -> Frame | None:
    return None if frame is None else Frame(frame.base - start, frame.Q_B, frame.Q_N)


def make_tasks(spec: CampaignSpec, scenarios: Sequence[Any],
               frames: Sequence[Frame | None] = ()) -> list[ChunkTask]:
    """Cut the scenarios into chunks of `spec.chunk_size` (longer where a base scenario's
    frame variants, `frames` of spec.build_campaign, would otherwise be split off)."""
    ids = scenario_ids(scenarios)
    starts = chunk_starts(len(scenarios), spec.chunk_size, frames)
    ends = [*starts[1:], len(scenarios)]
    return [
        ChunkTask(
            index=j,
            scenario_ids=tuple(ids[i:e]),
            scenarios=tuple(scenarios[i:e]),
            solvers=spec.solvers,
            truth=spec.truth,
            spaces=spec.spaces,
            frames=tuple(_local(f, i) for f in frames[i:e]) if any(frames[i:e]) else (),
        )
        for j, (i, e) in enumerate(zip(starts, ends, strict=True))
    ]


def expected_keys(tasks: Sequence[ChunkTask]) -> dict[int, set[tuple[str, str]]]:
    """The (scenario, solver) pairs each chunk must produce."""
    return {t.index: {(s, v) for s in t.scenario_ids for v in t.row_solvers} for t in tasks}


DISAGREEMENTS = ("worse", "solver_error")
_SOLVERS: dict[str, Any] = {}


def solver_by_name(name: str) -> Any:
    """The solver called `name` (built-in or module:function), built once per process."""
    if name not in _SOLVERS:
        from comparisons.solvers import registry

        _SOLVERS[name] = registry.get(name)
    return _SOLVERS[name]


def solve_safely(name: str, scenarios: list[Any]) -> list[Any]:
    """Solve with the named solver; an exception becomes a failed Solution per scenario."""
    from comparisons.solvers import Solution

    try:
        solutions = list(solver_by_name(name).solve(scenarios))
    except Exception as exc:  # a solver bug must cost its rows, not the campaign
        return [Solution("failed", message=f"{type(exc).__name__}: {exc}") for _ in scenarios]
    if len(solutions) != len(scenarios):
        message = f"{name} returned {len(solutions)} solutions for {len(scenarios)} scenarios"
        return [Solution("failed", message=message) for _ in scenarios]
    return solutions


def _solve_indexed(task: tuple[str, int, tuple[Any, ...]]) -> list[Any]:
    name, _, scenarios = task
    return solve_safely(name, list(scenarios))


def solve_parallel(
    name: str,
    scenarios: Sequence[Any],
    *,
    workers: int | None = None,
    dask: str | None = None,
    chunk_size: int = 8,
) -> list[Any]:
    """Solutions of the named solver for every scenario, in order, solved chunk by chunk on
    the local pool or a Dask cluster (see map_chunks)."""
    tasks = [(name, i, tuple(scenarios[i : i + chunk_size]))
             for i in range(0, len(scenarios), chunk_size)]
    done = dict((t[1], sols) for t, sols in map_chunks(_solve_indexed, tasks, workers=workers,
                                                         dask=dask))
    return [s for i in sorted(done) for s in done[i]]


def row_metrics(candidate: Any, truth: Any, m_c: dict[str, Any] | None,
                m_t: dict[str, Any] | None) -> dict[str, float]:
    """The candidate's alignment error, incidence, keep margin, slew and array error (rad),
    and its incidence excess over the truth's and distance to it, from the solution_metrics
    of both (m_c, m_t; None: no valid attitude)."""
    from comparisons import metrics

    if m_c is None:
        return {}
    keep = [d["margin_rad"] for d in m_c["requirements"] if d["kind"] in ("keep_in", "keep_out")]
    out = {
        "alignment_rad": m_c["alignment_rad"],
        "incidence_rad": m_c["incidence_rad"],
        "keep_margin_rad": min(keep) if keep else None,
        "slew_rad": m_c["slew_rad"],
        "array_error_rad": m_c.get("array_error_rad"),
    }
    if m_t is not None and m_c["incidence_rad"] is not None:
        out["incidence_excess_rad"] = m_c["incidence_rad"] - m_t["incidence_rad"]
        out["distance_to_truth_rad"] = metrics.attitude_distance(candidate.RN, truth.RN)
    return {k: v for k, v in out.items() if v is not None}


def verdict_row(sid: str, solver: str, v: Any, metrics: dict[str, float],
                seconds: float, truth_seconds: float, message: str) -> dict[str, Any]:
    """One results row (the runner adds the chunk index)."""
    return {
        "schema_version": SCHEMA_VERSION,
        "scenario": sid,
        "solver": solver,
        "verdict": {**v.to_dict(), "scenario": sid},  # one id for the row and its verdict
        "disagreement": v.outcome in DISAGREEMENTS,
        "severity": abs(v.amount) if v.amount is not None else 0.0,
        "metrics": metrics,
        "seconds": float(seconds),
        "truth_seconds": float(truth_seconds),
        "message": message,
    }


def space_metrics(v: Any) -> dict[str, float]:
    """Worst Hausdorff distance and symmetric difference (rad) over a spaces verdict's levels."""
    levels = v.details.get("levels", [])
    out = {}
    for key in ("hausdorff_rad", "symmetric_difference_rad", "extremum_error"):
        values = [d[key] for d in levels if isinstance(d.get(key), int | float)]
        if values:
            out[key] = max(values)
    return out


def rotated_solution(s: Any, frame: Frame) -> Any:
    """A solution of a base scenario written in its variant's frames: [R'N'] = Q_B [RN] Q_N^T
    (the array angle and the evidence unchanged; psi and the arcs are on the base's circle,
    so they are dropped)."""
    from comparisons.solvers import Solution

    if s.RN is None:
        return s
    RN = np.asarray(frame.Q_B) @ np.asarray(s.RN) @ np.asarray(frame.Q_N).T
    return Solution(s.status, RN, s.alpha, certified=s.certified, message=s.message,
                    seconds=0.0, extra=s.extra)


def solve_truth(name: str, scenarios: list[Any], frames: Sequence[Frame | None]) -> list[Any]:
    """The truth of every scenario: solved for the base scenarios, rotated for the variants."""
    if not frames:
        return solve_safely(name, scenarios)
    bases = [i for i, f in enumerate(frames) if f is None]
    solved = dict(zip(bases, solve_safely(name, [scenarios[i] for i in bases]), strict=True))
    return [solved[i] if f is None else rotated_solution(solved[f.base], f)
            for i, f in enumerate(frames)]


def covariance_metrics(scenarios: Sequence[Any], solutions: Sequence[Any],
                       frames: Sequence[Frame | None]) -> dict[int, dict[str, float]]:
    """Per base scenario with variants (its position), the spread of the candidate's answers
    over the base and its variants: `covariance_violation` (cosine; the alignment in rad) and
    `covariance_rad` (attitude, after undoing the rotations). Only scenarios where every
    variant has an attitude."""
    from comparisons import variants

    groups: dict[int, list[tuple[Any, Any]]] = {}
    for i, f in enumerate(frames):
        if f is not None:
            groups.setdefault(f.base, []).append(
                (variants.Variant(scenarios[i], np.asarray(f.Q_B), np.asarray(f.Q_N),
                                  scenarios[f.base].name), solutions[i]))
    out = {}
    for base, members in groups.items():
        members = [(variants.identity(scenarios[base]), solutions[base]), *members]
        if all(s.status == "ok" and s.RN is not None for _, s in members):
            c = variants.covariance([v for v, _ in members], [s.RN for _, s in members])
            out[base] = {"covariance_violation": c.violation, "covariance_rad": c.attitude_rad}
    return out


def evaluate_chunk(task: ChunkTask) -> list[dict[str, Any]]:
    """Solve a chunk with the truth and every candidate; one row per scenario x candidate,
    plus one per scenario x candidate of `task.spaces` judging its arcs against sampling.
    A base scenario's rows carry the candidate's covariance over its frame variants."""
    from comparisons import verdict, verdict_spaces

    scenarios = list(task.scenarios)
    truths = solve_truth(task.truth, scenarios, task.frames)
    m_truths = [verdict.solution_metrics(sc, t) for sc, t in zip(scenarios, truths, strict=True)]
    sampled = solve_safely("sampling", scenarios) if task.spaces else []
    rows = []
    for name in task.solvers:
        if name in SOLVED_ALONE:
            load_kernels()
            solutions = [solve_safely(name, [s])[0] for s in scenarios]
        else:
            solutions = solve_safely(name, scenarios)
        spread = covariance_metrics(scenarios, solutions, task.frames)
        for i, (sid, sc, cand) in enumerate(zip(task.scenario_ids, scenarios, solutions,
                                                 strict=True)):
            m_c, m_t = verdict.solution_metrics(sc, cand), m_truths[i]
            v = verdict.judge_metrics(sc, cand, truths[i], m_c, m_t)
            measured = {**row_metrics(cand, truths[i], m_c, m_t), **spread.get(i, {})}
            rows.append(verdict_row(sid, name, v, measured, cand.seconds, truths[i].seconds,
                                    cand.message))
            if name in task.spaces:
                v = verdict_spaces.judge_spaces(sc, cand, sampled[i])
                rows.append(verdict_row(sid, name + SPACES_SUFFIX, v, space_metrics(v),
                                        cand.seconds, sampled[i].seconds, cand.message))
    return [sanitise(r) for r in rows]


def sanitise(value: Any) -> Any:
    """JSON-safe copy: non-finite floats become None (JSON has no NaN)."""
    if isinstance(value, dict):
        return {k: sanitise(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [sanitise(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_reproducers(
    directory: Path, rows: Sequence[dict[str, Any]], scenarios: dict[str, Any]
) -> dict[str, str]:
    """One scenario file per disagreement under reproducers/<solver>/, named by scenario id;
    `scenarios` by id are those the rows were judged on (store.read_scenarios).

    Returns "scenario|solver" -> path relative to `directory`.
    """
    from dataclasses import replace

    from comparisons import verdict
    from comparisons.userfiles import path_component

    fields_of = verdict.Verdict.__dataclass_fields__
    written = {}
    for r in rows:
        if not r["disagreement"]:
            continue
        known = {k: r["verdict"][k] for k in fields_of if k in r["verdict"]}
        v = verdict.Verdict(**{**known, "scenario": r["scenario"]})
        scenario = replace(scenarios[r["scenario"]], name=r["scenario"])
        folder = directory / "reproducers" / path_component(r["solver"])
        path = verdict.write_reproducer(scenario, v, folder)
        written[f"{r['scenario']}|{r['solver']}"] = str(path.relative_to(directory))
    return written
