"""Campaigns: scenarios x solvers judged against a truth solver, in chunks, as JSON Lines.

A campaign directory holds
- `.xcheck-campaign`: the marker of a campaign's folder; `.xcheck-campaign.lock`, held by the
  process running it, and `.xcheck-campaign.holder`, who that is,
- `manifest.json`: the campaign spec; a re-run resumes only into the same spec,
- `scenarios.jsonl`: one line per scenario, its id and its inputs (the scenario as a file
  holds it), written before the first chunk: what the rows were judged on; reproducers and
  reports are written from it (store.read_scenarios), and a resume that would regenerate
  other scenarios is refused (store.write_scenarios),
- `results.jsonl`: one line per scenario x solver (chunk, scenario, solver, verdict, metrics,
  seconds), appended chunk by chunk, flushed and fsynced after each chunk,
- `summary.json`, `summary.csv`: verdict counts per solver, worst cases, metric percentiles,
- `reproducers/<solver>/`: one scenario file per disagreement (the solver's name made a safe
  file name, userfiles.path_component).

The modules, in the order data flows through a run: `spec` (what to run, the scenarios),
`chunks` (cutting the scenarios into tasks, solving and judging one, the rows),
`executors` (where tasks run: in-process, process pool, Dask; `worker` sets up the worker
processes), `store` (the folder: manifest, results file, resume), `summary` (counts,
percentiles, worst cases) and `runner` (`run_campaign`, tying them together; `progress`
reports on stderr).

Examples
--------
A campaign of two edge cases, the analytic solver judged against the Basilisk-free sampling
oracle, run in this process:

>>> import tempfile
>>> from pathlib import Path
>>> spec = CampaignSpec("doc", (Source("edge_cases", {"stride": 40}),), ("analytic",),
...                     truth="sampling")
>>> with tempfile.TemporaryDirectory() as folder:
...     result = run_campaign(spec, Path(folder), workers=0)
...     sorted(p.name for p in Path(folder).iterdir() if not p.name.startswith("."))
['manifest.json', 'results.jsonl', 'scenarios.jsonl', 'summary.csv', 'summary.json']
>>> result.complete, result.summary["rows"] == len(result.records)
(True, True)
"""

from comparisons.campaign.chunks import (
    DISAGREEMENTS,
    ChunkTask,
    chunk_starts,
    covariance_metrics,
    evaluate_chunk,
    expected_keys,
    make_tasks,
    rotated_solution,
    row_metrics,
    sanitise,
    scenario_ids,
    solve_parallel,
    solve_safely,
    solve_truth,
    solver_by_name,
    space_metrics,
    verdict_row,
    write_reproducers,
)
from comparisons.campaign.executors import (
    DASK_BATCH,
    DASK_CONFIG,
    WORKER_ENV,
    client_security,
    credentials,
    dask_batches,
    local_cluster,
    map_chunks,
    parse_dask,
    scheduler_of,
    worker_environment,
)
from comparisons.campaign.runner import CampaignResult, execute, run_campaign
from comparisons.campaign.spec import (
    ACCEPTANCE_RANDOM,
    ACCEPTANCE_SECTION3,
    DEFAULT_RANDOM,
    DEFAULT_SECTION3,
    EDGE_FRAMES,
    RUN_EDGE_FRAMES,
    SOURCE_OPTIONS,
    SPACES_SUFFIX,
    CampaignSpec,
    Frame,
    Source,
    acceptance_spec,
    build_campaign,
    build_scenarios,
    check_tolerances,
    default_spec,
    load_spec,
    row_solvers,
    spec_from_data,
    tolerance_names,
)
from comparisons.campaign.store import (
    HOLDER,
    LOCK,
    MANIFEST,
    MARKER,
    RESULTS,
    ROW_SCHEMA,
    SCENARIOS,
    append_rows,
    campaign_inputs,
    campaign_lock,
    check_manifest,
    clear_campaign,
    complete_chunks,
    decode_row,
    prepare_folder,
    read_results,
    read_scenarios,
    resume_rows,
    rewrite_rows,
    row_checksum,
    scan_results,
    scenario_lines,
    sort_rows,
    write_scenarios,
)
from comparisons.campaign.summary import (
    PERCENTILES,
    WORST_PER_SOLVER,
    numeric_metrics,
    percentile,
    summarise,
    unchecked,
    worst_first,
    write_summary,
)
from comparisons.userfiles import path_component

__all__ = [
    "ACCEPTANCE_RANDOM",
    "ACCEPTANCE_SECTION3",
    "DASK_BATCH",
    "DASK_CONFIG",
    "DEFAULT_RANDOM",
    "DEFAULT_SECTION3",
    "DISAGREEMENTS",
    "EDGE_FRAMES",
    "HOLDER",
    "LOCK",
    "MANIFEST",
    "MARKER",
    "PERCENTILES",
    "RESULTS",
    "ROW_SCHEMA",
    "RUN_EDGE_FRAMES",
    "SCENARIOS",
    "SOURCE_OPTIONS",
    "SPACES_SUFFIX",
    "WORKER_ENV",
    "WORST_PER_SOLVER",
    "CampaignResult",
    "CampaignSpec",
    "ChunkTask",
    "Frame",
    "Source",
    "acceptance_spec",
    "append_rows",
    "build_campaign",
    "build_scenarios",
    "campaign_inputs",
    "campaign_lock",
    "check_manifest",
    "check_tolerances",
    "chunk_starts",
    "clear_campaign",
    "client_security",
    "complete_chunks",
    "covariance_metrics",
    "credentials",
    "dask_batches",
    "decode_row",
    "default_spec",
    "evaluate_chunk",
    "execute",
    "expected_keys",
    "load_spec",
    "local_cluster",
    "make_tasks",
    "map_chunks",
    "numeric_metrics",
    "parse_dask",
    "path_component",
    "percentile",
    "prepare_folder",
    "read_results",
    "read_scenarios",
    "resume_rows",
    "rewrite_rows",
    "rotated_solution",
    "row_checksum",
    "row_metrics",
    "row_solvers",
    "run_campaign",
    "sanitise",
    "scan_results",
    "scenario_ids",
    "scenario_lines",
    "scheduler_of",
    "solve_parallel",
    "solve_safely",
    "solve_truth",
    "solver_by_name",
    "sort_rows",
    "space_metrics",
    "spec_from_data",
    "summarise",
    "tolerance_names",
    "unchecked",
    "verdict_row",
    "worker_environment",
    "worst_first",
    "write_reproducers",
    "write_scenarios",
    "write_summary",
]
