"""Running a campaign: the missing chunks of a spec's scenarios through an executor into the
store, then the summary and the reproducers.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from comparisons.campaign.chunks import (
    ChunkTask,
    evaluate_chunk,
    expected_keys,
    make_tasks,
    solver_by_name,
    write_reproducers,
)
from comparisons.campaign.executors import map_chunks
from comparisons.campaign.spec import CampaignSpec, Frame, build_campaign
from comparisons.campaign.store import (
    RESULTS,
    append_rows,
    check_manifest,
    read_results,
    resume_rows,
    sort_rows,
)
from comparisons.campaign.summary import summarise, write_summary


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


def progress_bar(total: int, initial: int, enabled: bool):
    """A tqdm bar over chunks on stderr (silent when disabled)."""
    from tqdm import tqdm

    return tqdm(
        total=total, initial=initial, unit="chunk", disable=not enabled, file=sys.stderr,
        desc="campaign",
    )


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
    directory.mkdir(parents=True, exist_ok=True)
    check_manifest(directory, spec)
    tasks = make_tasks(spec, scenarios, frames)
    expected = expected_keys(tasks)
    path = directory / RESULTS
    done = resume_rows(path, expected)
    pending = [t for t in tasks if t.index not in done]
    if max_chunks is not None:
        pending = pending[: max(0, max_chunks)]
    with progress_bar(len(tasks), len(done), progress) as bar:
        for task, rows in map_chunks(fn, pending, workers=workers, dask=dask):
            append_rows(path, [{**r, "chunk": task.index} for r in rows])
            done.add(task.index)
            bar.update(1)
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
) -> CampaignResult:
    """Run (or resume) a campaign into `directory`: results, summary, reproducers."""
    spec.validate()
    for name in (spec.truth, *spec.solvers):
        solver_by_name(name)  # unknown names fail here, before any work
    scenarios, frames = build_campaign(spec)
    rows, complete = execute(spec, scenarios, directory, evaluate_chunk, workers=workers,
                             dask=dask, max_chunks=max_chunks, progress=progress, frames=frames)
    summary = summarise(rows, spec, complete)
    summary["reproducers"] = write_reproducers(directory, rows, scenarios)
    write_summary(directory, summary)
    return CampaignResult(directory, rows, summary, complete)
