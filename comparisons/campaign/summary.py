"""A campaign's summary: verdict counts per solver, metric percentiles, the worst cases, as
`summary.json` and `summary.csv`.
"""

from __future__ import annotations

import csv
import json
import math
from collections import Counter, defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from comparisons.campaign.spec import CampaignSpec
from comparisons.schemas import SCHEMA_VERSION

PERCENTILES = (50, 90, 99, 100)
WORST_PER_SOLVER = 5
COVARIANCE_TOL = 1e-8
"""Spread of a level over a scenario's frame variants (cosine; rad for the alignment) above
which a candidate counts as frame-dependent there: the verdict's violation tolerance."""


def percentile(values: Sequence[float], p: float) -> float:
    """The p-th percentile (linear interpolation between order statistics)."""
    ordered = sorted(values)
    if not ordered:
        return math.nan
    pos = (len(ordered) - 1) * p / 100.0
    lo, hi = math.floor(pos), math.ceil(pos)
    return ordered[lo] + (ordered[hi] - ordered[lo]) * (pos - lo)


def numeric_metrics(metrics: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """Flatten the finite numeric scalars of a (nested) metrics dict to dotted names."""
    flat: dict[str, float] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(numeric_metrics(value, name + "."))
        elif isinstance(value, int | float) and not isinstance(value, bool):
            if math.isfinite(value):
                flat[name] = float(value)
    return flat


def worst_first(row: dict[str, Any]) -> tuple[bool, int, float]:
    """Sort key of disagreements: a higher-priority level first (the tie-break and the array
    angle after every requirement), then the larger amount."""
    v = row["verdict"]
    tie_break = v.get("level_name") == "tie-break"
    level = v.get("level")
    rank = -1 if level is None or tie_break else level
    return tie_break, rank, -float(row.get("severity", 0.0))


def covariance_summary(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Over the rows that carry covariance metrics: how many, the largest spreads, and the
    scenarios whose violation spread exceeds COVARIANCE_TOL (frame-dependent answers)."""
    spread = [(r["metrics"]["covariance_violation"], r["metrics"].get("covariance_rad", 0.0),
               r["scenario"]) for r in rows if "covariance_violation" in r.get("metrics", {})]
    return {
        "scenarios": len(spread),
        "violation_max": max((v for v, _, _ in spread), default=None),
        "attitude_max_rad": max((a for _, a, _ in spread), default=None),
        "frame_dependent": sorted(sid for v, _, sid in spread if v > COVARIANCE_TOL),
    }


def summarise(
    rows: Sequence[dict[str, Any]], spec: CampaignSpec, complete: bool
) -> dict[str, Any]:
    """Verdict counts per solver, metric percentiles per solver, and the worst cases.

    The worst cases of a solver are its disagreements ranked by `worst_first`.
    """
    by_solver: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        by_solver[r["solver"]].append(r)
    solvers = {}
    for solver in spec.row_solvers:
        mine = by_solver.get(solver, [])
        values: dict[str, list[float]] = defaultdict(list)
        for r in mine:
            for name, v in numeric_metrics(r.get("metrics", {})).items():
                values[name].append(v)
            values["seconds"].append(float(r.get("seconds", 0.0)))
        worst = sorted((r for r in mine if r["disagreement"]), key=worst_first)[:WORST_PER_SOLVER]
        solvers[solver] = {
            "rows": len(mine),
            "verdicts": dict(sorted(Counter(r["verdict"]["outcome"] for r in mine).items())),
            "disagreements": sum(1 for r in mine if r["disagreement"]),
            "covariance": covariance_summary(mine),
            "percentiles": {
                name: {f"p{p}": percentile(v, p) for p in PERCENTILES}
                for name, v in sorted(values.items())
            },
            "worst": [
                {
                    "scenario": r["scenario"],
                    "verdict": r["verdict"]["outcome"],
                    "severity": r.get("severity", 0.0),
                    "level": r["verdict"].get("level_name", ""),
                    "reason": r["verdict"].get("reason", ""),
                }
                for r in worst
            ],
        }
    return {
        "schema_version": SCHEMA_VERSION,
        "campaign": spec.name,
        "complete": complete,
        "scenarios": len({r["scenario"] for r in rows}),
        "rows": len(rows),
        "solvers": solvers,
    }


def unchecked(summary: dict[str, Any]) -> list[str]:
    """The solvers of a summary that support none of the campaign's scenarios (every row of
    theirs `unsupported`): a campaign of them checked nothing."""
    return [name for name, s in summary["solvers"].items()
            if s["rows"] and s["verdicts"].get("unsupported", 0) == s["rows"]]


def write_summary(directory: Path, summary: dict[str, Any]) -> None:
    """summary.json (everything) and summary.csv (one line per solver and verdict kind)."""
    (directory / "summary.json").write_text(
        json.dumps(summary, indent=2, sort_keys=True, default=_json_default) + "\n"
    )
    kinds = sorted({k for s in summary["solvers"].values() for k in s["verdicts"]})
    metric_names = sorted({m for s in summary["solvers"].values() for m in s["percentiles"]})
    header = ["solver", "rows", "disagreements", *kinds]
    header += [f"{m}.p{p}" for m in metric_names for p in PERCENTILES]
    with (directory / "summary.csv").open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for solver, s in summary["solvers"].items():
            line = [solver, s["rows"], s["disagreements"]]
            line += [s["verdicts"].get(k, 0) for k in kinds]
            line += [
                s["percentiles"].get(m, {}).get(f"p{p}", "") for m in metric_names
                for p in PERCENTILES
            ]
            writer.writerow(line)


def _json_default(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
