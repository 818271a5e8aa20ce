"""A campaign's `report.md`: what ran, with which code, the verdicts and what they mean, the
peers side by side, the disagreements, the unsupported reasons, ties, trades, covariance,
seconds per scenario and percentiles, then the figures.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from comparisons.report import explain
from comparisons.report.markdown import (
    REPORT,
    SCATTER,
    covariance_section,
    figure_section,
    peers_section,
    percentile_section,
    scatter_worst,
    verdict_section,
    worst_section,
)


def judged_scenarios(directory: Path) -> dict[str, Any] | None:
    """The scenarios the campaign in `directory` judged, by row id, as it stored them
    (campaign.read_scenarios); None for a folder without scenarios.jsonl."""
    from comparisons.campaign import SCENARIOS, read_scenarios

    return read_scenarios(directory) if (directory / SCENARIOS).exists() else None


def peer_campaign_section(summary: dict[str, Any], rows: Sequence[dict[str, Any]],
                          spec: dict[str, Any], folder: str) -> str:
    """The section of a peer campaign run beside the main one (in the sub-folder `folder`):
    its sources, verdicts, the side-by-side table and its worst disagreements."""
    reproducers = {k: f"{folder}/{v}" for k, v in summary.get("reproducers", {}).items()}
    peers = [s for s in spec["solvers"] if s != "analytic"]
    intro = (f"## Peers on two-vector problems\n\n{summary['scenarios']} scenarios, from\n"
             + "\n".join(explain.source_lines(spec))
             + f"\n\nCandidates: {', '.join(spec['solvers'])}; truth: {spec['truth']}; "
             f"results in `{folder}/`. "
             + ("The installed two-vector peers: " + ", ".join(peers) if peers else
                "No two-vector peer is installed (the `orekit` extra, `bsk`)") + ".")
    parts = [intro, verdict_section(summary).replace("## Verdicts", "### Verdicts"),
             peers_section(rows, spec["solvers"]).replace("## Side by side", "### Side by side"),
             worst_section(summary, reproducers, None).replace("## Worst disagreements",
                                                         "### Worst disagreements")]
    return "\n\n".join(p for p in parts if p)


def write_report(
    directory: Path,
    summary: dict[str, Any],
    rows: Sequence[dict[str, Any]],
    spec: dict[str, Any],
    reproducers: dict[str, str] | None = None,
    figures: Sequence[Path] = (),
    sections: Sequence[str] = (),
) -> Path:
    """Write report.md (and the scatter PNG, and the worst ties' scenario files) into
    `directory`; return the report's path.

    reproducers: "scenario|solver" -> reproducer file path relative to `directory`.
    figures: further PNG files to embed, relative to `directory`.
    sections: further Markdown sections, placed before the figures.
    """
    reproducers = reproducers or {}
    scatter_worst(rows, directory / SCATTER)
    head = "\n".join([
        f"# Campaign `{summary['campaign']}`",
        "",
        f"- scenarios: {summary['scenarios']}, from",
        *explain.source_lines(spec),
        f"- candidates: {', '.join(spec['solvers'])}"
        + (f"; solution spaces of {', '.join(spec['spaces'])} against the sampling oracle"
           if spec.get("spaces") else "") + f"; truth: {spec['truth']}",
        f"- complete: {'yes' if summary['complete'] else 'no (resume with the same command)'}",
        *([line] if (line := explain.code_line(directory)) else []),
    ])
    has_ties = any(r["verdict"]["outcome"] == "tie" for r in rows)
    scenarios = judged_scenarios(directory) if has_ties else None
    parts = [head, verdict_section(summary) + "\n\n" + explain.meanings_section(summary),
             peers_section(rows, spec["solvers"]), worst_section(summary, reproducers),
             explain.unsupported_section(rows), explain.ties_section(rows, directory, scenarios),
             explain.trades_section(rows), covariance_section(summary),
             explain.seconds_section(rows, spec["truth"]), percentile_section(summary),
             *sections]
    parts = [p for p in parts if p]
    if figures:
        parts.append(figure_section(directory, figures))
    path = directory / REPORT
    path.write_text("\n\n".join(parts) + "\n")
    return path

