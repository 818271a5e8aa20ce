"""Regression: a committed baseline of a fixed small campaign's verdicts, and its diff.

The baseline (tests/comparisons/baseline/verdicts.json) maps every scenario x solver of the
fixed campaign `REGRESSION_SPEC` to its verdict kind (and the level a `worse` verdict names).
Any solver change that alters one of them shows up as a readable line of `diff`; `xcheck
regress --update` rewrites the baseline deliberately.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from comparisons.campaign import (
    CampaignResult,
    CampaignSpec,
    Source,
    clear_campaign,
    run_campaign,
)
from comparisons.errors import InputError

BASELINE = Path(__file__).resolve().parents[1] / "tests" / "comparisons" / "baseline"
BASELINE_FILE = "verdicts.json"

REGRESSION_SPEC = CampaignSpec(
    name="regression",
    sources=(Source("edge_cases", {"stride": 6}), Source("random", {"n": 8, "seed": 2026})),
    solvers=("analytic", "basilisk"),
    truth="oracle",
    chunk_size=8,
    spaces=("analytic",),
)


def verdict_table(rows: Sequence[dict[str, Any]]) -> dict[str, dict[str, str]]:
    """{scenario id: {solver: verdict label}} of campaign rows; the label is the verdict kind,
    with `@level` appended when the verdict names a level."""
    table: dict[str, dict[str, str]] = {}
    for r in rows:
        level = r["verdict"].get("level")
        label = r["verdict"]["outcome"] + (f"@{level}" if level is not None else "")
        table.setdefault(r["scenario"], {})[r["solver"]] = label
    return table


def diff(baseline: dict[str, dict[str, str]], current: dict[str, dict[str, str]]) -> list[str]:
    """One line per scenario x solver whose verdict changed, appeared or disappeared."""
    lines = []
    for sid in sorted(baseline.keys() | current.keys()):
        old, new = baseline.get(sid, {}), current.get(sid, {})
        for solver in sorted(old.keys() | new.keys()):
            a, b = old.get(solver, "(absent)"), new.get(solver, "(absent)")
            if a != b:
                lines.append(f"{sid} [{solver}]: {a} -> {b}")
    return lines


def load_baseline(directory: Path = BASELINE) -> dict[str, Any]:
    """The committed baseline: {"spec": ..., "verdicts": {scenario: {solver: label}}}."""
    path = directory / BASELINE_FILE
    if not path.exists():
        raise InputError("baseline", f"{path} does not exist; run `xcheck regress --update`")
    try:
        data = json.loads(path.read_text())
        return {"spec": data["spec"], "verdicts": data["verdicts"]}
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise InputError("baseline", f"{path} is not a verdict baseline ({exc})") from None


def save_baseline(
    table: dict[str, dict[str, str]], spec: CampaignSpec, directory: Path = BASELINE
) -> Path:
    """Write the baseline file (sorted, one scenario per line for readable git diffs)."""
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / BASELINE_FILE
    body = ",\n".join(
        f"    {json.dumps(sid)}: {json.dumps(table[sid], sort_keys=True)}" for sid in sorted(table)
    )
    spec_text = json.dumps(spec.to_dict(), sort_keys=True)
    path.write_text(f'{{\n  "spec": {spec_text},\n  "verdicts": {{\n{body}\n  }}\n}}\n')
    return path


def compare(
    rows: Sequence[dict[str, Any]], spec: CampaignSpec, directory: Path = BASELINE
) -> list[str]:
    """The diff of a campaign's rows against the baseline (empty when every verdict holds)."""
    baseline = load_baseline(directory)
    if baseline["spec"] != spec.to_dict():
        return ["the baseline was recorded for another campaign spec; run `xcheck regress "
                "--update` deliberately"]
    return diff(baseline["verdicts"], verdict_table(rows))


def run(
    directory: Path, *, workers: int | None = None, dask: str | None = None,
    progress: bool = False,
) -> CampaignResult:
    """Run REGRESSION_SPEC afresh into `directory` (never resumed: the point is to see what
    the solvers say now). A previous campaign folder there is removed first."""
    clear_campaign(directory)
    return run_campaign(REGRESSION_SPEC, directory, workers=workers, dask=dask,
                        progress=progress)
