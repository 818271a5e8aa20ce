"""Regression: a committed baseline of a fixed small campaign, its verdicts and its metrics,
and the diff against it (the conventions of pytest-regressions and syrupy: a baseline file
per check, compared on every run, rewritten only on request with `xcheck regress --update`).

- `verdicts.json` maps every scenario x solver of the fixed campaign `REGRESSION_SPEC` to its
  verdict kind (and the level a verdict names); any change is a line of `diff`.
- `metrics.json` holds every row's metrics (rad, cosine; see docs/outputs.md); a metric
  drifts when |new - old| > atol + rtol |old| (numpy.isclose's rule, as pytest-regressions'
  `num_regression` applies it) with the metric's THRESHOLDS; each drift is a line of
  `drift`. Seconds are not compared (timings are not regressions of the answer).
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
METRICS_FILE = "metrics.json"

THRESHOLDS: dict[str, tuple[float, float]] = {
    "alignment_rad": (1e-12, 1e-6),
    "array_error_rad": (1e-12, 1e-6),
    "incidence_rad": (1e-10, 1e-9),
    "keep_margin_rad": (1e-10, 1e-9),
    "slew_rad": (1e-10, 1e-9),
    "incidence_excess_rad": (1e-9, 1e-6),
    "distance_to_truth_rad": (1e-7, 1e-3),
    "covariance_violation": (1e-12, 1e-6),
    "covariance_rad": (1e-7, 1e-3),
    "hausdorff_rad": (1e-9, 1e-6),
    "symmetric_difference_rad": (1e-9, 1e-6),
    "extremum_error": (1e-10, 1e-6),
}
"""(atol, rtol) per metric of a row. A candidate's own quantities (alignment error, array
error, incidence, margins, slew, covariance of its violations) come from closed forms and
Basilisk's arithmetic and repeat to the last bits: their absolute thresholds sit four or more
orders below the verdict tolerances (alignment 1e-7 rad, violation 1e-8) and far above
rounding (1e-16). Quantities measured against the truth (incidence excess, distance to the
truth, attitude spread over frames, arc distances to the sampling oracle) carry the oracle's
own convergence (IPOPT's tolerance, the sampling resolution 2e-13 rad): an absolute
threshold of 1e-9 rad, 1e-7 rad for attitudes (a tenth of attitude_rad)."""
DEFAULT_THRESHOLD = (1e-9, 1e-6)
"""(atol, rtol) of a metric not in THRESHOLDS (a solver's new metric)."""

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


def verdict_changes(baseline: dict[str, dict[str, str]],
                    current: dict[str, dict[str, str]]) -> list[dict[str, Any]]:
    """Every scenario x solver whose verdict changed, appeared or disappeared, in order:
    {"scenario", "solver", "baseline", "current"} (a label, None where absent)."""
    out = []
    for sid in sorted(baseline.keys() | current.keys()):
        old, new = baseline.get(sid, {}), current.get(sid, {})
        for solver in sorted(old.keys() | new.keys()):
            a, b = old.get(solver), new.get(solver)
            if a != b:
                out.append({"scenario": sid, "solver": solver, "baseline": a, "current": b})
    return out


def diff(baseline: dict[str, dict[str, str]], current: dict[str, dict[str, str]]) -> list[str]:
    """One line per scenario x solver whose verdict changed, appeared or disappeared."""
    return [change_line(c) for c in verdict_changes(baseline, current)]


def change_line(change: dict[str, Any]) -> str:
    """A verdict change as one line: `scenario [solver]: old -> new`."""
    a, b = (change[k] if change[k] is not None else "(absent)" for k in ("baseline", "current"))
    return f"{change['scenario']} [{change['solver']}]: {a} -> {b}"


def metric_table(rows: Sequence[dict[str, Any]]) -> dict[str, dict[str, dict[str, float]]]:
    """{scenario id: {solver: {metric: value}}} of campaign rows (finite numbers only)."""
    from comparisons.campaign import numeric_metrics

    table: dict[str, dict[str, dict[str, float]]] = {}
    for r in rows:
        table.setdefault(r["scenario"], {})[r["solver"]] = numeric_metrics(r.get("metrics", {}))
    return table


def drifted(metric: str, old: float, new: float) -> bool:
    """Whether `new` is beyond the metric's threshold from `old`: |new - old| > atol + rtol
    |old| (THRESHOLDS; DEFAULT_THRESHOLD for another metric)."""
    atol, rtol = THRESHOLDS.get(metric, DEFAULT_THRESHOLD)
    return abs(new - old) > atol + rtol * abs(old)


def metric_drifts(baseline: dict[str, dict[str, dict[str, float]]],
                  current: dict[str, dict[str, dict[str, float]]]) -> list[dict[str, Any]]:
    """Every scenario x solver x metric that drifted beyond its threshold, appeared or
    disappeared (a scenario or solver missing altogether is a verdict change), in order:
    {"scenario", "solver", "metric", "baseline", "current", "atol", "rtol"} (None where
    absent)."""
    out = []
    for sid in sorted(baseline.keys() & current.keys()):
        for solver in sorted(baseline[sid].keys() & current[sid].keys()):
            old, new = baseline[sid][solver], current[sid][solver]
            for name in sorted(old.keys() | new.keys()):
                a, b = old.get(name), new.get(name)
                if a is None or b is None or drifted(name, a, b):
                    atol, rtol = THRESHOLDS.get(name, DEFAULT_THRESHOLD)
                    out.append({"scenario": sid, "solver": solver, "metric": name,
                                "baseline": a, "current": b, "atol": atol, "rtol": rtol})
    return out


def drift_line(d: dict[str, Any]) -> str:
    """A metric drift as one line: the values to 17 digits, the drift and the threshold."""
    a, b = d["baseline"], d["current"]
    head = f"{d['scenario']} [{d['solver']}] {d['metric']}: {_value(a)} -> {_value(b)}"
    if a is None or b is None:
        return head
    return f"{head} (drift {b - a:.3g}, threshold {d['atol']:g} + {d['rtol']:g} x |old|)"


def _value(x: float | None) -> str:
    return "(absent)" if x is None else f"{x:.17g}"


def load_baseline(directory: Path = BASELINE) -> dict[str, Any]:
    """The committed baseline: {"spec": ..., "verdicts": {scenario: {solver: label}},
    "metrics": {scenario: {solver: {metric: value}}} or None without a metrics file}."""
    path = directory / BASELINE_FILE
    if not path.exists():
        raise InputError("baseline", f"{path} does not exist; run `xcheck regress --update`")
    try:
        data = json.loads(path.read_text())
        out = {"spec": data["spec"], "verdicts": data["verdicts"], "metrics": None}
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise InputError("baseline", f"{path} is not a verdict baseline ({exc})") from None
    metrics_path = directory / METRICS_FILE
    if not metrics_path.exists():
        return out
    try:
        data = json.loads(metrics_path.read_text())
        if data["spec"] != out["spec"]:
            raise InputError("baseline", f"{metrics_path} was recorded for another campaign "
                             f"spec than {path}; run `xcheck regress --update`")
        out["metrics"] = data["metrics"]
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise InputError("baseline", f"{metrics_path} is not a metric baseline ({exc})") from None
    return out


def _write_table(path: Path, key: str, table: dict[str, Any], spec: CampaignSpec) -> Path:
    """{"spec": ..., key: table} sorted, one scenario per line for readable git diffs."""
    body = ",\n".join(
        f"    {json.dumps(sid)}: {json.dumps(table[sid], sort_keys=True)}" for sid in sorted(table)
    )
    spec_text = json.dumps(spec.to_dict(), sort_keys=True)
    path.write_text(f'{{\n  "spec": {spec_text},\n  "{key}": {{\n{body}\n  }}\n}}\n')
    return path


def save_baseline(
    table: dict[str, dict[str, str]], spec: CampaignSpec, directory: Path = BASELINE,
    metrics: dict[str, dict[str, dict[str, float]]] | None = None,
) -> Path:
    """Write the verdict baseline file (and, given `metrics`, the metric one beside it);
    returns the verdict file's path."""
    directory.mkdir(parents=True, exist_ok=True)
    if metrics is not None:
        _write_table(directory / METRICS_FILE, "metrics", metrics, spec)
    return _write_table(directory / BASELINE_FILE, "verdicts", table, spec)


def compare(
    rows: Sequence[dict[str, Any]], spec: CampaignSpec, directory: Path = BASELINE
) -> list[str]:
    """The diff of a campaign's verdicts against the baseline (empty when every verdict
    holds)."""
    return compare_all(rows, spec, directory)[0]


SPEC_CHANGED = ("the baseline was recorded for another campaign spec; run `xcheck regress "
                "--update` deliberately")


def comparison(
    rows: Sequence[dict[str, Any]], spec: CampaignSpec, directory: Path = BASELINE
) -> dict[str, Any]:
    """A campaign's rows against the baseline: {"spec_matches", "verdicts_changed" (of
    verdict_changes), "metrics_drifted" (of metric_drifts; empty without a metrics file)}.
    Nothing is compared when the baseline holds another spec."""
    baseline = load_baseline(directory)
    if baseline["spec"] != spec.to_dict():
        return {"spec_matches": False, "verdicts_changed": [], "metrics_drifted": []}
    metrics = baseline["metrics"]
    return {"spec_matches": True,
            "verdicts_changed": verdict_changes(baseline["verdicts"], verdict_table(rows)),
            "metrics_drifted": metric_drifts(metrics, metric_table(rows))
            if metrics is not None else []}


def comparison_lines(found: dict[str, Any]) -> tuple[list[str], list[str]]:
    """(verdict diff, metric drift) lines of a comparison; a spec mismatch is one change."""
    if not found["spec_matches"]:
        return [SPEC_CHANGED], []
    return ([change_line(c) for c in found["verdicts_changed"]],
            [drift_line(d) for d in found["metrics_drifted"]])


def output(found: dict[str, Any] | None, directory: Path, baseline: Path,
           exit_code: int) -> dict[str, Any]:
    """What `xcheck regress --json` prints (schema regress-output): the code version, the
    campaign folder, the baseline folder, the exit code, whether the baseline was rewritten
    (`found` None: `--update`, so nothing was compared) and the comparison."""
    from comparisons.campaign import sanitise
    from comparisons.schemas import SCHEMA_VERSION
    from comparisons.versions import code_version

    compared = found or {"spec_matches": True, "verdicts_changed": [], "metrics_drifted": []}
    return sanitise({"schema_version": SCHEMA_VERSION, "code": code_version(),
                     "directory": str(directory), "baseline": str(baseline),
                     "exit_code": exit_code, "updated": found is None, **compared})


def compare_all(
    rows: Sequence[dict[str, Any]], spec: CampaignSpec, directory: Path = BASELINE
) -> tuple[list[str], list[str]]:
    """(verdict diff, metric drift) of a campaign's rows against the baseline; the drift is
    empty without a metrics file."""
    return comparison_lines(comparison(rows, spec, directory))


def run(
    directory: Path, *, workers: int | None = None, dask: str | None = None,
    progress: bool = False,
) -> CampaignResult:
    """Run REGRESSION_SPEC afresh into `directory` (never resumed: the point is to see what
    the solvers say now). A previous campaign folder there is removed first."""
    clear_campaign(directory)
    return run_campaign(REGRESSION_SPEC, directory, workers=workers, dask=dask,
                        progress=progress)
