"""Running a campaign: the missing chunks of a spec's scenarios through an executor into the
store, then the summary and the reproducers.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from comparisons.campaign.chunks import (
    ChunkTask,
    evaluate_chunk,
    expected_keys,
    make_tasks,
    scenario_ids,
    solver_by_name,
    write_reproducers,
)
from comparisons.campaign.executors import map_chunks, warm_kernels
from comparisons.campaign.progress import Progress
from comparisons.campaign.spec import CampaignSpec, Frame, build_campaign
from comparisons.campaign.store import (
    RESULTS,
    append_rows,
    campaign_lock,
    check_manifest,
    clear_campaign,
    prepare_folder,
    read_results,
    read_scenarios,
    resume_rows,
    scenario_lines,
    sort_rows,
    write_scenarios,
)
from comparisons.campaign.summary import summarise, write_summary
from comparisons.solvers import registry


@dataclass
class CampaignResult:
    """What a campaign run leaves behind (rows sorted by chunk, then scenario, then solver)."""

    directory: Path
    records: list[dict[str, Any]]
    summary: dict[str, Any]
    complete: bool

    @property
    def disagreements(self) -> int:
        """Rows whose verdict is a disagreement."""
        return sum(1 for r in self.records if r["disagreement"])


def execute(
    spec: CampaignSpec,
    scenarios: Sequence[Any],
    directory: Path,
    fn: Callable[[ChunkTask], list[dict[str, Any]]],
    *,
    workers: int | None = None,
    dask: str | None = None,
    max_chunks: int | None = None,
    progress: bool = False,
    frames: Sequence[Frame | None] = (),
) -> tuple[list[dict[str, Any]], bool]:
    """Run the missing chunks of a campaign into `directory`; return (rows, complete).

    `fn` maps a ChunkTask to its rows (each with at least scenario and solver); the runner
    adds the chunk index. `max_chunks` stops after that many new chunks (a partial run).
    `frames`: per scenario the Frame it is a variant of (spec.build_campaign), or empty.
    """
    spec.validate()
    prepare_folder(directory)
    with campaign_lock(directory):
        return _execute(spec, scenarios, directory, fn, workers=workers, dask=dask,
                        max_chunks=max_chunks, progress=progress, frames=frames)


def _execute(spec: CampaignSpec, scenarios: Sequence[Any], directory: Path,
             fn: Callable[[ChunkTask], list[dict[str, Any]]], *, workers: int | None,
             dask: str | None, max_chunks: int | None, progress: bool,
             frames: Sequence[Frame | None]) -> tuple[list[dict[str, Any]], bool]:
    check_manifest(directory, spec)
    ids = scenario_ids(scenarios)
    write_scenarios(directory, scenario_lines(
        ids, scenarios, [ids[f.base] if f is not None else None for f in frames] if frames
        else [None] * len(ids)))
    tasks = make_tasks(spec, scenarios, frames)
    expected = expected_keys(tasks)
    path = directory / RESULTS
    done, damaged = resume_rows(path, expected)
    if damaged:
        sys.stderr.write(f"campaign: {damaged} damaged line(s) in {path} dropped; their chunks "
                         "run again\n")
    pending = [t for t in tasks if t.index not in done]
    if max_chunks is not None:
        pending = pending[: max(0, max_chunks)]
    warm_kernels(workers, dask, sys.stderr if progress else None)
    total = sum(len(t.scenarios) for t in tasks)
    initial = sum(len(t.scenarios) for t in tasks if t.index in done)
    with Progress(total, initial, progress) as bar:
        for task, rows in map_chunks(fn, pending, workers=workers, dask=dask, check=partial(
                registry.unavailable, (spec.truth, *spec.solvers), solver_by_name)):
            append_rows(path, [{**r, "chunk": task.index} for r in rows])
            done.add(task.index)
            bar.update(len(task.scenarios))
    rows, _ = read_results(path)
    return sort_rows(rows), len(done) == len(tasks)


def run_campaign(
    spec: CampaignSpec,
    directory: Path,
    *,
    workers: int | None = None,
    dask: str | None = None,
    max_chunks: int | None = None,
    progress: bool = False,
    fresh: bool = False,
) -> CampaignResult:
    """Run (or resume; `fresh`: start over) a campaign into `directory`: results, summary,
    reproducers. The folder is locked meanwhile (store.campaign_lock)."""
    spec.validate()
    for name in (spec.truth, *spec.solvers):
        solver_by_name(name)  # unknown names fail here, before any work
    scenarios, frames = build_campaign(spec)
    prepare_folder(directory)
    with campaign_lock(directory):
        if fresh:
            clear_campaign(directory)
        rows, complete = execute(spec, scenarios, directory, evaluate_chunk, workers=workers,
                                 dask=dask, max_chunks=max_chunks, progress=progress,
                                 frames=frames)
        summary = summarise(rows, spec, complete)
        judged = read_scenarios(directory) if any(r["disagreement"] for r in rows) else {}
        summary["reproducers"] = write_reproducers(directory, rows, judged)
        write_summary(directory, summary)
    return CampaignResult(directory, rows, summary, complete)
