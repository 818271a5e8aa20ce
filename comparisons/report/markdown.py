"""Markdown reports of campaigns: verdict tables, percentiles, worst cases and their scatter."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from comparisons.campaign import PERCENTILES

REPORT = "report.md"
SCATTER = "worst-disagreements.png"
KEY_METRICS_SHOWN = 8


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A GitHub-flavoured Markdown table (numbers in short scientific notation)."""
    def cell(v: Any) -> str:
        if isinstance(v, float):
            return "-" if not math.isfinite(v) else f"{v:.3g}"
        return str(v).replace("|", "\\|")

    lines = ["| " + " | ".join(map(cell, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(cell, r)) + " |" for r in rows]
    return "\n".join(lines)


def verdict_section(summary: dict[str, Any]) -> str:
    """Counts of each verdict kind per solver."""
    kinds = sorted({k for s in summary["solvers"].values() for k in s["verdicts"]})
    rows = [
        [name, s["rows"], *(s["verdicts"].get(k, 0) for k in kinds), s["disagreements"]]
        for name, s in summary["solvers"].items()
    ]
    return "## Verdicts\n\n" + markdown_table(["solver", "rows", *kinds, "disagreements"], rows)


def percentile_section(summary: dict[str, Any]) -> str:
    """Percentiles of every metric, one table per solver."""
    parts = ["## Metric percentiles"]
    for name, s in summary["solvers"].items():
        rows = [[m, *(v[f"p{p}"] for p in PERCENTILES)] for m, v in s["percentiles"].items()]
        parts.append(f"### {name}\n\n" + markdown_table(
            ["metric", *(f"p{p}" if p < 100 else "max" for p in PERCENTILES)], rows))
    return "\n\n".join(parts)


def covariance_section(summary: dict[str, Any]) -> str:
    """Per solver, the spread of its answers over the generic-frame variants of a scenario."""
    rows = [[name, c["scenarios"], c["violation_max"], c["attitude_max_rad"],
             len(c["frame_dependent"]), ", ".join(f"`{x}`" for x in c["frame_dependent"][:5])]
            for name, s in summary["solvers"].items()
            if (c := s.get("covariance", {})).get("scenarios")]
    if not rows:
        return ""
    return ("## Covariance over generic frames\n\nThe largest spread of a level's violation "
            "(cosine; rad for the alignment) and of the attitude (rad, rotations undone) over "
            "each scenario and its frame variants; frame-dependent: a violation spread above "
            "1e-8.\n\n" + markdown_table(
                ["solver", "scenarios", "violation spread", "attitude spread (rad)",
                 "frame-dependent", "first of them"], rows))


def peers_section(rows: Sequence[dict[str, Any]], solvers: Sequence[str]) -> str:
    """Side by side, on the scenarios every candidate expresses (comparisons.peers.peer_table):
    verdict counts, the worst `worse` amount per level, seconds per call. Only for two or
    more candidates with such scenarios in common."""
    from comparisons import peers

    candidates = [s for s in solvers if "/" not in s]
    if len(candidates) < 2:
        return ""
    table = peers.peer_table(rows, candidates)
    if not table["scenarios"]:
        return ""
    outcomes = [k for k in table["rows"][0]["counts"]
                if any(r["counts"][k] for r in table["rows"])]
    header = ["solver", *outcomes, "worst worse (per level)", "median s per call"]
    body = [[r["solver"], *(r["counts"][k] for k in outcomes),
             ", ".join(f"{k} {v:.3g}" for k, v in r["worst_by_level"].items()) or "-",
             "-" if r["median_seconds"] is None else f"{r['median_seconds']:.3g}"]
            for r in table["rows"]]
    return (f"## Side by side\n\nThe {table['scenarios']} scenarios every candidate expresses.\n\n"
            + markdown_table(header, body))


def worst_section(summary: dict[str, Any], reproducers: dict[str, str],
                  scatter: str | None = SCATTER) -> str:
    """The worst disagreements of each solver, with their reproducer files (and the scatter
    image `scatter` below them, unless None)."""
    rows = [
        [name, w["scenario"], w["verdict"], w["level"], w["severity"], w["reason"],
         reproducers.get(f"{w['scenario']}|{name}", "")]
        for name, s in summary["solvers"].items()
        for w in s["worst"]
    ]
    if not rows:
        return "## Worst disagreements\n\nNone: every verdict agrees."
    table = markdown_table(["solver", "scenario", "verdict", "level", "severity", "reason",
                            "reproducer"], rows)
    image = f"\n\n![worst disagreements]({scatter})" if scatter else ""
    return f"## Worst disagreements\n\n{table}{image}"


def _level_kind(row: dict[str, Any]) -> str:
    name = row["verdict"].get("level_name") or ""
    return name if name in ("tie-break", "array") else "requirement"


def scatter_worst(rows: Sequence[dict[str, Any]], path: Path) -> bool:
    """Scatter of every disagreement's severity against its scenario index: colour by solver,
    marker by the level that decides (a requirement, the array angle, the tie-break); the
    worst of each solver is labelled. Returns False (drawing nothing) without disagreements."""
    from comparisons.campaign import worst_first

    bad = [r for r in rows if r["disagreement"]]
    if not bad:
        return False
    markers = {"requirement": "o", "array": "s", "tie-break": "^"}
    fig, ax = plt.subplots(figsize=(9, 5))
    for c, solver in enumerate(sorted({r["solver"] for r in bad})):
        mine = [r for r in bad if r["solver"] == solver]
        for kind, marker in markers.items():
            pts = [r for r in mine if _level_kind(r) == kind]
            if pts:
                ax.scatter([int(r["scenario"].split("-", 1)[0]) for r in pts],
                           [max(float(r.get("severity", 0.0)), 1e-18) for r in pts],
                           marker=marker, color=f"C{c}", alpha=0.75,
                           label=f"{solver}: {kind} ({len(pts)})")
        top = min(mine, key=worst_first)
        ax.annotate(top["scenario"], (int(top["scenario"].split("-", 1)[0]),
                                      max(float(top.get("severity", 0.0)), 1e-18)),
                    fontsize=7, xytext=(4, 4 + 10 * c), textcoords="offset points",
                    color=f"C{c}")
    ax.set_yscale("log")
    ax.set_xlabel("scenario index in the campaign")
    ax.set_ylabel("amount worse at the deciding level\n(cosine; rad for align, array, tie-break)")
    ax.set_title("Disagreements with the truth (worst of each solver labelled)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


FIGURE_CAPTIONS = {
    "figure2": "Paper Figure 2: best Sun incidence over (beta, delta) from the analytic "
    "reference, from Eq. (23) and from the oracle, and their differences. Expect a central "
    "plateau gamma = 0 and four corner regions up to 90 deg.",
    "figure4": "Paper Figure 4: Psi against K at A = 0.777, B = -1.112, C = -0.826 "
    "(Delta >= 0: two points at K = 0), the oracle's arc boundaries as crosses.",
    "figure5": "Paper Figure 5: Psi against K at A = -0.863, B = -0.216, C = -0.483 "
    "(Delta < 0: one point up to K1- = 0.454, the whole circle from K2- = 0.891).",
}


def figure_section(directory: Path, figures: Sequence[Path]) -> str:
    """The figures with captions and, from figures.json beside them, the agreement numbers."""
    import json

    parts = ["## Figures"]
    numbers_path = directory / figures[0].parent / "figures.json"
    numbers = json.loads(numbers_path.read_text()) if numbers_path.exists() else {}
    for f in figures:
        parts.append(f"![{f.stem}]({f.as_posix()})\n\n{FIGURE_CAPTIONS.get(f.stem, '')}")
        scalars = {k: v for k, v in numbers.get(f.stem, {}).items()
                   if isinstance(v, int | float | dict) and not isinstance(v, bool)}
        if scalars:
            rows = [[k, json.dumps(v) if isinstance(v, dict) else v] for k, v in scalars.items()]
            parts.append(markdown_table(["measured", "value"], rows))
    return "\n\n".join(parts)
