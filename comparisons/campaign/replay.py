"""Replaying a campaign from its manifest: the spec it pins, checked against its input files
(`replay_spec`), and the rows of the replay compared with the original's (`compare_runs`):
the same scenario inputs, the same verdicts, the same metrics.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from comparisons.campaign.spec import CampaignSpec
from comparisons.campaign.store import (
    MANIFEST,
    RESULTS,
    SCENARIOS,
    campaign_inputs,
    read_results,
    read_scenarios,
)
from comparisons.errors import InputError

METRIC_RTOL = 1e-9
METRIC_ATOL = 1e-12
"""Metrics (rad, cosine) and verdict amounts of a replayed row equal the original's within
METRIC_ATOL + METRIC_RTOL |x|: a campaign run in another order of chunks (another pool) may
warm-start an iterative solver differently; the largest difference is reported as found."""
SHOWN = 10
"""Differing rows listed, first in campaign order."""


def read_manifest(directory: Path) -> dict[str, Any]:
    """A campaign folder's manifest, checked against its schema (InputError naming the
    folder when it has none or a damaged one)."""
    from comparisons.schemas import errors

    path = directory / MANIFEST
    if not path.is_file():
        raise InputError("--replay", f"{directory} holds no campaign ({MANIFEST} is missing)")
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise InputError("--replay", f"{path} is not valid JSON ({err})") from None
    problems = errors("manifest", manifest)
    if problems:
        raise InputError("--replay", f"{path} is not a campaign manifest ({problems[0]})")
    return manifest


def replay_spec(manifest: dict[str, Any]) -> CampaignSpec:
    """The spec a manifest pins, refused (InputError naming the file) when one of its input
    files changed since: a replay must solve the same scenarios."""
    spec = CampaignSpec.from_dict(manifest["spec"])
    spec.validate()
    for path, digest in campaign_inputs(spec).items():
        if manifest["inputs"].get(path) != digest:
            raise InputError("inputs", f"{path} changed since the campaign ran; a replay "
                             "would solve other scenarios")
    return spec


def _key(row: dict[str, Any]) -> tuple[str, str]:
    return row["scenario"], row["solver"]


def _numbers(row: dict[str, Any]) -> dict[str, float | None]:
    from comparisons.campaign.summary import numeric_metrics

    out: dict[str, float | None] = dict(numeric_metrics(row.get("metrics", {})))
    out["verdict.amount"] = row["verdict"].get("amount")
    return out


def _verdict(row: dict[str, Any]) -> tuple[Any, ...]:
    v = row["verdict"]
    return v["outcome"], v.get("level"), v.get("level_name")


def row_differences(old: dict[str, Any], new: dict[str, Any]) -> tuple[str | None, float]:
    """What differs between a row and its replay (None: equal) and the largest metric
    difference found (0.0 when none)."""
    if _verdict(old) != _verdict(new):
        return f"verdict {'/'.join(map(str, _verdict(old)))} -> " \
               f"{'/'.join(map(str, _verdict(new)))}", 0.0
    a, b = _numbers(old), _numbers(new)
    if a.keys() != b.keys():
        return f"metrics {sorted(a.keys() ^ b.keys())} present in one only", 0.0
    largest, worst = 0.0, None
    for name in sorted(a):
        x, y = a[name], b[name]
        if x is None or y is None:
            if x is not y:
                worst = worst or f"{name} {x} -> {y}"
            continue
        d = abs(x - y)
        largest = max(largest, d)
        if d > METRIC_ATOL + METRIC_RTOL * abs(x) and worst is None:
            worst = f"{name} {x!r} -> {y!r}"
    return worst, largest


def compare_runs(original: Path, replay: Path) -> dict[str, Any]:
    """The replay's rows and scenario inputs against the original campaign's: counts of equal
    rows and scenarios, the largest metric difference, the first differing rows."""
    old, _ = read_results(original / RESULTS)
    new, _ = read_results(replay / RESULTS)
    by_key = {_key(r): r for r in new}
    shown, equal, largest = [], 0, 0.0
    for row in sorted(old, key=lambda r: (r["chunk"], *_key(r))):
        other = by_key.pop(_key(row), None)
        what, d = ("missing from the replay", 0.0) if other is None else \
            row_differences(row, other)
        largest = max(largest, d)
        if what is None:
            equal += 1
        elif len(shown) < SHOWN:
            shown.append(f"{row['scenario']} [{row['solver']}]: {what}")
    shown += [f"{s} [{v}]: only in the replay" for s, v in sorted(by_key)][: SHOWN - len(shown)]
    same_inputs, n_scenarios = _same_scenarios(original, replay)
    return {"rows": len(old), "rows_equal": equal, "extra_rows": len(by_key),
            "scenarios": n_scenarios, "scenarios_equal": same_inputs,
            "largest_metric_difference": largest, "differences": shown,
            "equal": equal == len(old) and not by_key and same_inputs == n_scenarios}


def _same_scenarios(original: Path, replay: Path) -> tuple[int, int]:
    """(scenarios whose id and inputs are the same in both, scenarios of the original; 0, 0
    for a campaign folder written before scenarios.jsonl existed)."""
    if not (original / SCENARIOS).exists():
        return 0, 0
    old, new = read_scenarios(original), read_scenarios(replay)
    return sum(1 for sid, sc in old.items() if new.get(sid) == sc), len(old)


def replay_lines(comparison: dict[str, Any], original: Path) -> Sequence[str]:
    """The replay's verdict in a few lines: equal or not, counts, the first differences."""
    c = comparison
    head = "replay equals" if c["equal"] else "replay DIFFERS from"
    lines = [f"{head} {original}: rows equal {c['rows_equal']}/{c['rows']} (verdicts, and "
             f"metrics within {METRIC_ATOL:g} + {METRIC_RTOL:g}|x|; largest difference "
             f"{c['largest_metric_difference']:.3g}), scenario inputs equal "
             f"{c['scenarios_equal']}/{c['scenarios']}"]
    return lines + [f"  {d}" for d in c["differences"]]
