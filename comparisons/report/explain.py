"""The report's explanations: what the campaign ran (sources in words, the code it ran with),
what each verdict means, why candidates were `unsupported` (reasons counted), how large the
ties are (the extra slew, the worst ties with reproducer files), the trades, and the seconds
per scenario.
"""

from __future__ import annotations

import json
import math
import re
from collections import Counter, defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from comparisons.campaign import SPACES_SUFFIX, percentile
from comparisons.report.markdown import markdown_table

TIES_SHOWN = 5
"""Worst ties per solver listed (and written as reproducer files) in the report."""
TIES_FOLDER = "ties"
"""The worst ties' scenario files go to reproducers/<solver>/ties/ (beside the solver's
disagreements; `--fresh` removes them with the reproducers)."""
ATTITUDE_RAD = 1e-6
"""Attitudes this close are the same attitude (scenario.Tolerances.attitude_rad's default):
a tie whose extra slew is below it is two answers equally near the current attitude."""

VERDICT_MEANINGS = (
    ("agree", "the same violation at every level (within tolerance) and the same attitude"),
    ("tie", "the same violation at every level, a different attitude, and the least-slew "
     "tie-break does not separate them (see Ties)"),
    ("trade", "the candidate gave part of an earlier level, within its tolerance, to gain at "
     "a later one; the truth holding the candidate's values confirms the gain (see Trades)"),
    ("worse", "lexicographically worse than the truth at the level named: a disagreement"),
    ("truth_uncertified", "the oracle could not certify its answer, or the candidate beat it: "
     "nothing is concluded about the candidate"),
    ("solver_error", "the candidate failed or returned no attitude: a disagreement"),
    ("unsupported", "the candidate cannot express the scenario (see Unsupported)"),
)


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def describe_source(kind: str, options: dict[str, Any]) -> str:
    """One campaign source in words (its kind and options, comparisons.campaign.Source)."""
    o = options
    seed = f"seed {o.get('seed', 0)}"
    if kind == "random":
        family = o.get("family", "general")
        if family == "general":
            text = f"{o['n']} random scenarios of the general family ({seed})"
        elif family == "section3":
            text = (f"{o['n']} random scenarios of the paper's Section 3 problem (K = 0, cones "
                    f"about the Sun; {seed})")
        else:
            text = f"{o['n']} adversarial scenarios of the `{family}` family ({seed})"
    elif kind == "edge_cases":
        stride = int(o.get("stride", 1))
        text = "the edge-case library" + (f" (every {stride}th case)" if stride > 1 else "")
    elif kind == "degenerate":
        text = f"{o.get('n') or 'all'} singular geometries of the degenerate library ({seed})"
    elif kind == "bsk_grid":
        text = "Basilisk's unit-test grid"
    elif kind == "two_vector":
        text = f"{o['n']} random two-vector problems ({seed})" + (
            ", and the degenerate two-vector cases" if o.get("degenerate", True) else "")
    elif kind == "figure2":
        text = f"the Figure 2 grid of {o['n_beta']} x {o.get('n_delta', o['n_beta'])} (beta, delta)"
    elif kind == "k_sweep":
        text = f"{o['n']} values of K over [0, 1] at A = {o['A']}, B = {o['B']}, C = {o['C']}"
    elif kind == "files":
        paths = [str(p) for p in o.get("paths", [])]
        shown = ", ".join(f"`{p}`" for p in paths[:3]) + (", ..." if len(paths) > 3 else "")
        text = f"{_plural(len(paths), 'scenario file')}: {shown}"
    else:
        text = f"{kind} {o}"
    if o.get("frames"):
        text += f", each also in {o['frames']} generic frames"
    if o.get("ulps"):
        text += ", with each scenario's neighbours at " + ", ".join(
            f"{k:+d}" for k in o["ulps"]) + " ulp"
    return text


def source_lines(spec: dict[str, Any]) -> list[str]:
    """Markdown list items: each source in words with the number of scenarios it gave."""
    from comparisons.campaign import CampaignSpec, Source, build_campaign

    out = []
    for s in spec["sources"]:
        one = CampaignSpec(spec["name"], (Source(s["kind"], s["options"]),), ("analytic",))
        count = len(build_campaign(one)[0])
        out.append(f"  - {describe_source(s['kind'], s['options'])}: "
                   f"{_plural(count, 'scenario')}")
    return out


def code_line(directory: Path) -> str:
    """The code the campaign ran with, from its manifest.json ("" without one)."""
    path = directory / "manifest.json"
    if not path.exists():
        return ""
    code = json.loads(path.read_text()).get("code", {})
    versions = ", ".join(f"{k} {v}" for k, v in code.items() if v and k != "git")
    commit = f" (git {code['git']})" if code.get("git") else ""
    return f"- code: {versions}{commit}"


def meanings_section(summary: dict[str, Any]) -> str:
    """What each verdict that occurs in the campaign means."""
    seen = {k for s in summary["solvers"].values() for k, n in s["verdicts"].items() if n}
    rows = [[k, text] for k, text in VERDICT_MEANINGS if k in seen]
    return ("Each row judges one candidate's answer on one scenario against the truth, level "
            "by level in the scenario's priority order (violations in cosine units, the "
            "alignment and the array angle in rad):\n\n" + markdown_table(["verdict", "meaning"],
                                                                       rows))


_NUMBER = r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w.])"


def reason_pattern(message: str) -> str:
    """An unsupported reason with its numbers replaced by `x`, so that reasons differing only
    in a value (`power K = 0.951 > 0: ...`) count together."""
    return re.sub(_NUMBER, "x", message.strip()) or "(no reason given)"


def unsupported_section(rows: Sequence[dict[str, Any]]) -> str:
    """Per solver, the reasons it gave for `unsupported`, counted (numbers folded, one
    example with its values)."""
    groups: dict[tuple[str, str], list[str]] = defaultdict(list)
    for r in rows:
        if r["verdict"]["outcome"] == "unsupported":
            why = r.get("message") or r["verdict"].get("reason", "")
            groups[(r["solver"], reason_pattern(why))].append(why)
    if not groups:
        return ""
    table = sorted(groups.items(), key=lambda kv: (kv[0][0], -len(kv[1]), kv[0][1]))
    body = [[solver, len(examples), pattern, examples[0] if pattern != examples[0] else ""]
            for (solver, pattern), examples in table]
    return ("## Unsupported\n\nWhy candidates could not express scenarios (numbers in a reason "
            "shown as x; one example with its values):\n\n"
            + markdown_table(["solver", "rows", "reason", "example"], body))


def _tie_kind(r: dict[str, Any]) -> str:
    d = r["verdict"].get("details", {})
    excess = abs(float(d.get("slew_excess_rad", 0.0)))
    if excess <= ATTITUDE_RAD:
        return "equally near"
    if excess <= ATTITUDE_RAD + float(d.get("rounding_spread_rad", 0.0)) + float(
            d.get("tie_break_figure_rad", 0.0)):
        return "within rounding"
    return "beyond"


def write_tie_reproducers(directory: Path, ties: dict[str, list[dict[str, Any]]],
                          scenarios: dict[str, Any]) -> dict[str, str]:
    """The scenario file of each listed tie under reproducers/<solver>/ties/, the verdict in
    its notes;
    returns "scenario|solver" -> path relative to `directory`."""
    from dataclasses import replace

    from comparisons import verdict
    from comparisons.userfiles import path_component

    fields = verdict.Verdict.__dataclass_fields__
    written = {}
    for solver, mine in ties.items():
        for r in mine:
            if r["scenario"] not in scenarios:
                continue
            known = {k: r["verdict"][k] for k in fields if k in r["verdict"]}
            v = verdict.Verdict(**{**known, "scenario": r["scenario"]})
            sc = replace(scenarios[r["scenario"]], name=r["scenario"])
            folder = directory / "reproducers" / path_component(solver) / TIES_FOLDER
            path = verdict.write_reproducer(sc, v, folder)
            written[f"{r['scenario']}|{solver}"] = str(path.relative_to(directory))
    return written


def ties_section(rows: Sequence[dict[str, Any]], directory: Path | None = None,
                 scenarios: dict[str, Any] | None = None) -> str:
    """How large the ties are: per solver the extra slew over the truth's (median, p90, max),
    why they are ties, and the worst ones (with reproducer files when `scenarios` maps the
    campaign's scenario ids to scenarios and `directory` is given)."""
    by_solver: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        if r["verdict"]["outcome"] == "tie" and not r["solver"].endswith(SPACES_SUFFIX):
            by_solver[r["solver"]].append(r)
    if not by_solver:
        return ""

    def excess(r: dict[str, Any]) -> float:
        return float(r["verdict"].get("details", {}).get("slew_excess_rad", 0.0))

    summary, worst = [], {}
    for solver, mine in sorted(by_solver.items()):
        extra = [excess(r) for r in mine]
        kinds = Counter(_tie_kind(r) for r in mine)
        summary.append([solver, len(mine), *(math.degrees(percentile(extra, p))
                                             for p in (50, 90, 100)),
                        kinds["equally near"], kinds["within rounding"], kinds["beyond"]])
        worst[solver] = sorted(mine, key=excess, reverse=True)[:TIES_SHOWN]
    paths = (write_tie_reproducers(directory, worst, scenarios)
             if directory is not None and scenarios else {})
    listed = [[solver, r["scenario"], math.degrees(excess(r)),
               math.degrees(float(r["metrics"].get("distance_to_truth_rad", math.nan))),
               paths.get(f"{r['scenario']}|{solver}", "")]
              for solver, mine in worst.items() for r in mine]
    return (
        "## Ties\n\nA tie is an answer with the truth's violation at every level (within "
        "tolerance) at a different attitude. The contract breaks such ties by the least slew "
        "from the current attitude; extra slew is the candidate's slew minus the truth's "
        "(deg; negative: the candidate is nearer). *Equally near*: both within "
        f"{ATTITUDE_RAD:g} rad of the same slew (two optima equally near). *Within rounding*: "
        "the difference is inside what rounding at an ill-conditioned level moves the optimal "
        "set (the row's `rounding_spread_rad`, and `tie_break_figure_rad` when the truth's "
        "tie-break is ill-conditioned). *Beyond*: larger; the candidate declares no "
        "least-slew tie-break (Basilisk's modules, Orekit, the two-body law and the Wahba "
        "baseline say so), so a different optimum is not held against it.\n\n"
        + markdown_table(["solver", "ties", "extra slew median (deg)", "p90", "max",
                          "equally near", "within rounding", "beyond"], summary)
        + "\n\nThe largest extra slews:\n\n"
        + markdown_table(["solver", "scenario", "extra slew (deg)", "distance to the truth "
                          "(deg)", "reproducer"], listed))


def trades_section(rows: Sequence[dict[str, Any]]) -> str:
    """The trades: the level given at, the amount given, the level gained at and the gain."""
    trades = [r for r in rows if r["verdict"]["outcome"] == "trade"]
    if not trades:
        return ""
    body = []
    for r in sorted(trades, key=lambda r: (r["solver"], r["scenario"])):
        v = r["verdict"]
        d = v.get("details", {})
        body.append([r["solver"], r["scenario"], v.get("level_name") or v.get("level"),
                     v.get("amount"), d.get("gainedlevel_name", ""), d.get("gained")])
    return ("## Trades\n\nThe candidate spent part of its tolerance at one level to gain at a "
            "later one (amounts in cosine units; rad for the alignment, the array angle and "
            "the tie-break's slew):\n\n"
            + markdown_table(["solver", "scenario", "gave at", "amount given", "gained at",
                              "amount gained"], body))


def seconds_section(rows: Sequence[dict[str, Any]], truth: str) -> str:
    """Seconds per scenario of every candidate and of the truth (median, p90, max)."""
    per: dict[str, list[float]] = defaultdict(list)
    truth_s: list[float] = []
    seen: set[str] = set()
    for r in rows:
        if r["solver"].endswith(SPACES_SUFFIX) or r["verdict"]["outcome"] == "unsupported":
            continue
        per[r["solver"]].append(float(r.get("seconds", 0.0)))
        if r["scenario"] not in seen and float(r.get("truth_seconds", 0.0)) > 0.0:
            seen.add(r["scenario"])
            truth_s.append(float(r["truth_seconds"]))
    if not per:
        return ""
    body = [[name, len(v), *(percentile(v, p) for p in (50, 90, 100))]
            for name, v in sorted(per.items())]
    if truth_s:
        body.append([f"{truth} (truth)", len(truth_s), *(percentile(truth_s, p)
                                                         for p in (50, 90, 100))])
    return ("## Seconds per scenario\n\nWall time of each scenario's own solve, unsupported "
            "rows left out: the analytic solver is called once per scenario, the others time "
            "each call themselves (a `module:function` solver that reports no time: its "
            "batch's mean); the kernels are compiled or loaded before the first timed call. The "
            "truth on the scenarios it solved (a frame variant's truth is its base's, "
            "rotated).\n\n"
            + markdown_table(["solver", "scenarios", "median (s)", "p90 (s)", "max (s)"], body))
