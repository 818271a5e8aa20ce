"""A timeline run's outputs: one row per step (CSV, JSON Lines) and the Markdown section with
its two plots (`timeline-NAME.png`, `convergence-NAME.png`), which the campaign report can
include.
"""

from __future__ import annotations

import csv
import json
from collections import Counter
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np

from comparisons.report import markdown_table
from comparisons.timeline.rates import ACTIVE, sample_rate, sample_rate_gap
from comparisons.timeline.runner import TimelineResult

RULES = (
    "Two rules. The attitudes (`sigma_RN`, psi, alpha, margins) are samples of the branch "
    "policy: at each step the optimum nearest the previous sample. `omega_RN_N` and "
    "`domega_RN_N` are the continuous rule at each sampled attitude: the rate of the reference "
    "that keeps the step's active condition (free: the smallest rotation keeping the "
    "alignment, omega . h1 = 0). `omega_samples_RN_N` is the rate the samples themselves "
    "follow (three-point difference across samples); in the free regime it differs from "
    "`omega_RN_N` at first order in the sample step, about the thrust axis."
)
"""What each column of a timeline's rows follows (in the Markdown section and docs/timeline.md)."""


def rows(result: TimelineResult) -> list[dict[str, Any]]:
    """One JSON-serialisable dict per step: time, attitude, angles, margins, rates, checks.

    Two rules (see RULES): `sigma_RN` (and psi, alpha, margins) are the sampled attitudes of
    the branch policy; `omega_RN_N`, `domega_RN_N` the continuous rule's rates at them;
    `omega_samples_RN_N` the rate the samples follow (rates.sample_rate; nulls at the ends)."""
    ref = result.reference
    tl = ref.timeline
    oracle = {c.step: c for c in result.oracle or []}
    bsk = {c.step: c for c in (result.basilisk.checks if result.basilisk else [])}
    names = [f"{j}:{r.kind}" + (f" {r.name}" if r.name else "")
             for j, r in enumerate(tl.base.requirements)]
    events: dict[int, list[str]] = {}
    for e in ref.events:
        events.setdefault(e.step, []).append(e.kind)
    sampled = sample_rate(ref.t, ref.RN)
    out = []
    for k in range(len(tl.t)):
        d: dict[str, Any] = {
            "t": float(tl.t[k]), "sigma_RN": ref.sigma_RN[k].tolist(), "psi": float(ref.psi[k]),
            "alpha": None if ref.alpha is None else float(ref.alpha[k]),
            "gamma": None if ref.gamma is None else float(ref.gamma[k]),
            "slew": float(ref.slew[k]), "components": int(ref.components[k]),
            "active": ACTIVE[int(ref.active[k])],
            "omega_RN_N": ref.omega_RN_N[k].tolist(), "rate_exact": bool(ref.rate_exact[k]),
            "omega_samples_RN_N": ([None] * 3 if np.isnan(sampled[k]).any()
                                   else sampled[k].tolist()),
            "domega_RN_N": ref.domega_RN_N[k].tolist(),
            "margin": dict(zip(names, map(float, ref.margin[k]), strict=True)),
            "violation": dict(zip(names, map(float, ref.violation[k]), strict=True)),
            "events": events.get(k, []),
        }
        if k in oracle:
            d["oracle"] = oracle[k].to_dict()
        if k in bsk:
            d["basilisk"] = bsk[k].to_dict()
        out.append(d)
    return out


def write_jsonl(result: TimelineResult, path: str | Path) -> Path:
    """The per-step rows as JSON Lines."""
    path = Path(path)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows(result)), encoding="utf-8")
    return path


def write_csv(result: TimelineResult, path: str | Path) -> Path:
    """The per-step rows as CSV (vectors and per-requirement dicts flattened)."""
    flat = []
    for r in rows(result):
        d: dict[str, Any] = {}
        for key, value in r.items():
            if isinstance(value, dict):
                d.update({f"{key}.{k}": v for k, v in value.items()})
            elif isinstance(value, list) and value and not isinstance(value[0], str):
                d.update({f"{key}_{i}": v for i, v in enumerate(value)})
            elif isinstance(value, list):
                d[key] = " ".join(value)
            else:
                d[key] = value
        flat.append(d)
    keys = list(dict.fromkeys(k for d in flat for k in d))
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(flat)
    return path


def _ratios(errors: list[float]) -> str:
    return ", ".join(f"{a / b:.3g}" if b > 0 else "-" for a, b in pairwise(errors))


def markdown_section(result: TimelineResult, folder: str | Path) -> str:
    """A Markdown section of the run, writing timeline-NAME.png and convergence-NAME.png into
    folder (linked relative to it)."""
    from comparisons.timeline.plots import plot_convergence, plot_timeline  # matplotlib: late

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    ref = result.reference
    tl = ref.timeline
    main = plot_timeline(result, folder / f"timeline-{tl.name}.png")
    conv = plot_convergence(result, folder / f"convergence-{tl.name}.png")
    lines = [f"## Timeline {tl.name}", ""]
    if tl.notes:
        lines += [tl.notes.strip(), ""]
    lines += [f"{len(tl.t)} steps over t = {tl.t[0]:.6g} to {tl.t[-1]:.6g} s; priority order "
              f"{', '.join(tl.base.order)}; slew threshold {tl.slew_threshold:.4g} rad. "
              "Branch policy: the optimal attitude nearest the previous reference.", ""]
    lines += ["### Events", ""]
    if ref.events:
        lines.append(markdown_table(["t (s)", "step", "kind", "level", "value", "detail"],
                                    [[e.t, e.step, e.kind, "-" if e.level is None else e.level,
                                      "-" if e.value is None else e.value, e.detail]
                                     for e in ref.events]))
    else:
        lines.append("None: one branch, no jump above the threshold.")
    w = np.linalg.norm(ref.omega_RN_N, axis=-1)
    lines += ["", "### Reference rate", "",
              f"Largest |omega_RN| {w.max():.4g} rad/s, |domega_RN| "
              f"{np.linalg.norm(ref.domega_RN_N, axis=-1).max():.4g} rad/s^2; exact rate "
              f"(implicit differentiation) at {int(ref.rate_exact.sum())} of {len(w)} steps"
              + ("." if ref.rate_exact.all() else
                 "; the others are tangencies, where it is the order-4 difference."),
              "", RULES, ""]
    gap, relative = sample_rate_gap(ref)
    if gap > 0.0:
        lines += ["Largest difference of the two about the thrust axis, on free steps between "
                  f"free neighbours: {gap:.3g} rad/s ({100 * relative:.2g} % of |omega_RN| "
                  "there); halving the sample step halves it.", ""]
    lines += ["Finite differences against the exact rate, the step halved each time:", ""]
    rows = []
    for order in sorted(result.convergence):
        e = result.convergence[order]
        rows.append([order, result.fd_base_step, e[0], e[-1], _ratios(e), 2.0 ** order])
    lines.append(markdown_table(["order", "h0 (s)", "error at h0 (rad/s)", "error at h_min",
                                 "ratios per halving", "expected ratio"], rows))
    lines += ["", "### Oracle step by step", ""]
    if result.oracle:
        counts = Counter(c.outcome for c in result.oracle)
        dist = [c.distance_rad for c in result.oracle if c.distance_rad is not None]
        lines.append(f"{len(result.oracle)} steps checked: "
                     + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
                     + f"; largest attitude difference {max(dist, default=float('nan')):.3g}"
                     f" rad; certified {sum(bool(c.certified) for c in result.oracle)}.")
        bad = [c for c in result.oracle if c.outcome not in ("agree", "tie")]
        if bad:
            lines += ["", markdown_table(
                ["t (s)", "step", "outcome", "attitude difference (rad)", "reason"],
                [[c.t, c.step, c.outcome, "-" if c.distance_rad is None else c.distance_rad,
                  c.reason] for c in bad])]
    else:
        lines.append("Not run.")
    lines += ["", "### Basilisk oneAxisSolarArrayPoint step by step", ""]
    b = result.basilisk
    if b is None:
        lines.append("Not run.")
    elif b.reason:
        lines.append(f"Not comparable: {b.reason}.")
    else:
        counts = Counter(c.outcome for c in b.checks)
        err = [c.omega_error for c in b.checks if c.omega_error is not None]
        lines.append(f"{len(b.checks)} steps: " + ", ".join(f"{k} {v}" for k, v in
                                                          sorted(counts.items()))
                     + f"; rate error (its backward difference, order 1) median "
                     f"{np.median(err):.3g}, largest {max(err):.3g} rad/s.")
        if b.theta is not None:
            da = [c.alpha_error for c in b.checks]
            lines[-1] += (f" solarArrayReference angle error median {np.median(da):.3g}, "
                          f"largest {max(da):.3g} rad.")
        bad = [c for c in b.checks if c.outcome not in ("agree", "tie")]
        if bad:
            lines += ["", markdown_table(["t (s)", "step", "outcome", "distance (rad)",
                                          "reason"],
                                         [[c.t, c.step, c.outcome, c.distance_rad, c.reason]
                                          for c in bad])]
    lines += ["", f"![timeline {tl.name}]({main.name})", "",
              f"![rate convergence {tl.name}]({conv.name})", ""]
    return "\n".join(lines)
