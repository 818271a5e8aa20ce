"""Constraint-priority experiments: the same scenarios solved under several priority orders.

Each scenario's requirements are permuted; every permuted scenario is solved and its attitude
measured against the scenario's requirements in their original order, so a requirement keeps
its identity across orders. Per order: how often each requirement holds, the spread of the
Sun incidence (rad), of the keep-cone margins (rad) and of the alignment error (rad).
"""

from __future__ import annotations

import csv
import itertools
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from comparisons import campaign
from comparisons.errors import InputError
from comparisons.scenario import Scenario

SPREAD = (10, 50, 90)


def requirement_labels(scenario: Scenario) -> list[str]:
    """A label per requirement: its kind, numbered when a kind repeats (keep_out#2)."""
    seen: dict[str, int] = {}
    labels = []
    for r in scenario.requirements:
        seen[r.kind] = seen.get(r.kind, 0) + 1
        labels.append(r.kind if seen[r.kind] == 1 else f"{r.kind}#{seen[r.kind]}")
    return labels


def all_orders(scenario: Scenario) -> list[tuple[int, ...]]:
    """Every permutation of the requirement indices, the scenario's own order first."""
    return list(itertools.permutations(range(len(scenario.requirements))))


def reorder(scenario: Scenario, order: Sequence[int]) -> Scenario:
    """The scenario with its requirements in `order` (indices into the original list)."""
    if sorted(order) != list(range(len(scenario.requirements))):
        raise InputError("order", f"{tuple(order)} is not a permutation of the requirements")
    return replace(scenario, requirements=tuple(scenario.requirements[i] for i in order),
                   name=f"{scenario.name}-order-{''.join(map(str, order))}")


def parse_order(text: str, labels: Sequence[str]) -> tuple[int, ...]:
    """`power,align,keep_out` (labels as requirement_labels gives them) to requirement indices."""
    names = [x.strip() for x in text.split(",")]
    if sorted(names) != sorted(labels):
        raise InputError("order", f"{text!r} must name each of {list(labels)} once")
    return tuple(list(labels).index(n) for n in names)


def order_label(labels: Sequence[str], order: Sequence[int]) -> str:
    """`align > power > keep_out` for an order of requirement indices."""
    return " > ".join(labels[i] for i in order)


@dataclass(frozen=True)
class OrderTask:
    """One chunk of an experiment: scenarios, the order to apply, the solver name."""

    index: int
    scenarios: tuple[Scenario, ...]
    order: tuple[int, ...]
    solver: str


def solve_order_chunk(task: OrderTask) -> list[dict[str, Any]]:
    """Solve the reordered scenarios; measure each attitude against the original order."""
    from comparisons import metrics

    solver = campaign.solver_by_name(task.solver)
    permuted = [reorder(s, task.order) for s in task.scenarios]
    rows = []
    for original, solution in zip(task.scenarios, solver.solve(permuted), strict=True):
        row: dict[str, Any] = {"scenario": original.name, "status": solution.status}
        if solution.status == "ok" and solution.RN is not None:
            m = metrics.evaluate(original, solution.RN)
            row["holds"] = [
                d["violation"] <= original.tolerances.violation for d in m["requirements"]
            ]
            row["margins"] = [d.get("margin_rad") for d in m["requirements"]]
            row["incidence_rad"] = m["incidence_rad"]
            row["alignment_rad"] = m["alignment_rad"]
        rows.append(row)
    return rows


def run_experiment(
    scenarios: Sequence[Scenario],
    solver: str = "oracle",
    orders: Sequence[tuple[int, ...]] | None = None,
    *,
    workers: int | None = None,
    dask: str | None = None,
) -> dict[str, Any]:
    """Solve `scenarios` (all with the same requirement kinds, in the same order) under each
    order and tabulate. Returns {"labels", "orders": [{"order", "label", "rows"}...]}."""
    if not scenarios:
        raise InputError("scenarios", "an experiment needs at least one scenario")
    labels = requirement_labels(scenarios[0])
    for s in scenarios:
        if requirement_labels(s) != labels:
            raise InputError("scenarios", f"{s.name} has requirements {requirement_labels(s)},"
                             f" the first scenario {labels}; an experiment needs one structure")
    orders = list(orders) if orders is not None else all_orders(scenarios[0])
    tasks = [OrderTask(i, tuple(scenarios), tuple(o), solver) for i, o in enumerate(orders)]
    results = dict(campaign.map_chunks(solve_order_chunk, tasks, workers=workers, dask=dask))
    return {
        "labels": labels,
        "solver": solver,
        "orders": [
            {"order": list(t.order), "label": order_label(labels, t.order), "rows": results[t]}
            for t in tasks
        ],
    }


def _keep_margin(row: dict[str, Any], keep: Sequence[int]) -> float | None:
    """The smallest margin (rad) over the keep-in/out requirements of a solved row."""
    return min(row["margins"][i] for i in keep) if keep else None


def _spread(values: Sequence[float | None]) -> dict[str, float]:
    finite = [v for v in values if v is not None and math.isfinite(v)]
    if not finite:
        return {f"p{p}": math.nan for p in SPREAD}
    return {f"p{p}": float(np.percentile(finite, p)) for p in SPREAD}


def tabulate(result: dict[str, Any]) -> list[dict[str, Any]]:
    """One line per order: solved count, fraction of solved scenarios where each requirement
    holds, and the 10/50/90 percentiles of incidence, keep margin and alignment error."""
    labels = result["labels"]
    keep = [i for i, lab in enumerate(labels) if lab.startswith("keep")]
    table = []
    for entry in result["orders"]:
        solved = [r for r in entry["rows"] if "holds" in r]
        line: dict[str, Any] = {"order": entry["label"], "solved": len(solved),
                                "scenarios": len(entry["rows"])}
        for i, lab in enumerate(labels):
            line[f"holds:{lab}"] = (
                sum(r["holds"][i] for r in solved) / len(solved) if solved else math.nan
            )
        for name, values in (
            ("incidence_rad", [r["incidence_rad"] for r in solved]),
            ("keep_margin_rad", [_keep_margin(r, keep) for r in solved]),
            ("alignment_rad", [r["alignment_rad"] for r in solved]),
        ):
            for p, v in _spread(values).items():
                line[f"{name}.{p}"] = v
        table.append(line)
    return table


def plot(result: dict[str, Any], path: Path) -> Path:
    """Bars of how often each requirement holds per order, box plots of the spreads."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = result["labels"]
    entries = result["orders"]
    names = [e["label"] for e in entries]
    fig, axes = plt.subplots(1, 4, figsize=(18, 5))
    width = 0.8 / len(labels)
    table = tabulate(result)
    for i, lab in enumerate(labels):
        axes[0].bar(np.arange(len(entries)) + i * width, [t[f"holds:{lab}"] for t in table],
                    width, label=lab)
    axes[0].set_ylabel("fraction of scenarios where it holds")
    axes[0].legend(fontsize=8, loc="lower left")
    keep = [i for i, lab in enumerate(labels) if lab.startswith("keep")]
    series = {
        "Sun incidence (deg)": lambda r: r["incidence_rad"],
        "worst keep margin (deg)": lambda r: _keep_margin(r, keep),
        "alignment error (deg)": lambda r: r["alignment_rad"],
    }
    for ax, (title, get) in zip(axes[1:], series.items(), strict=True):
        data = []
        for e in entries:
            vals = [get(r) for r in e["rows"] if "holds" in r]
            data.append([math.degrees(v) for v in vals if v is not None] or [math.nan])
        ax.boxplot(data)
        ax.set_title(title, fontsize=10)
    for ax in axes:
        ax.set_xticks(np.arange(len(entries)) + (0.4 - width / 2 if ax is axes[0] else 1))
        ax.set_xticklabels(names, rotation=60, ha="right", fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle(f"Priority orders ({result['solver']}), {len(entries[0]['rows'])} scenarios")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def write_outputs(result: dict[str, Any], directory: Path) -> dict[str, Path]:
    """experiment.json (every row), experiment.csv (the table), experiment.md, experiment.png."""
    from comparisons.report import markdown_table

    directory.mkdir(parents=True, exist_ok=True)
    table = tabulate(result)
    paths = {
        "json": directory / "experiment.json",
        "csv": directory / "experiment.csv",
        "md": directory / "experiment.md",
        "png": directory / "experiment.png",
    }
    paths["json"].write_text(json.dumps(result, indent=1) + "\n")
    with paths["csv"].open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    plot(result, paths["png"])
    header = list(table[0])
    paths["md"].write_text(
        f"# Priority experiment ({result['solver']})\n\n"
        + markdown_table(header, [[t[h] for h in header] for t in table])
        + f"\n\n![orders]({paths['png'].name})\n"
    )
    return paths


def weight_experiment(n: int, seed: int = 0, truth: str = "oracle",
                      ratios: Sequence[float] | None = None) -> dict[str, Any]:
    """The Wahba baseline (weighted least squares, `wahba-baseline`) against the prioritised
    truth on `n` random two-vector scenarios (align p_B on P_N, then s_B as near S_N as the
    alignment allows), one row per weight ratio of the primary over the secondary
    (solvers.wahba.weight_ratio_study; default ratios solvers.wahba.STUDY_RATIOS)."""
    from comparisons import peers
    from comparisons.solvers import registry, wahba

    scenarios = peers.random_two_vector(n, seed=seed)
    truths = registry.get(truth).solve(scenarios)
    rows = wahba.weight_ratio_study(scenarios, truths, ratios or wahba.STUDY_RATIOS)
    return {"truth": truth, "scenarios": n, "seed": seed, "rows": rows}


def plot_weights(result: dict[str, Any], path: Path) -> Path:
    """The weighted answer's primary error and distance to the truth against the weight ratio
    (log-log; the infinite weight, scipy's exact primary, drawn at the right edge)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in result["rows"] if math.isfinite(r["weight_ratio"])]
    w = [r["weight_ratio"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for key, label in (("primary_error_max_rad", "largest primary (alignment) error"),
                       ("primary_error_median_rad", "median primary error"),
                       ("distance_max_rad", "largest distance to the prioritised attitude")):
        ax.loglog(w, [max(r[key], 1e-17) for r in rows], marker="o", label=label)
    ax.set_xlabel("weight ratio, primary over secondary")
    ax.set_ylabel("rad (round-off drawn at 1e-17)")
    ax.set_title(f"Wahba baseline against the {result['truth']} truth, "
                 f"{result['scenarios']} two-vector scenarios", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def write_weight_outputs(result: dict[str, Any], directory: Path) -> dict[str, Path]:
    """weights.json (strict JSON: the infinite ratio written "inf", other non-finite figures
    null), weights.md (one row per weight ratio) and weights.png."""
    from comparisons.report import markdown_table

    directory.mkdir(parents=True, exist_ok=True)
    paths = {"json": directory / "weights.json", "md": directory / "weights.md",
             "png": directory / "weights.png"}
    rows = [{**r, "weight_ratio": r["weight_ratio"] if math.isfinite(r["weight_ratio"])
             else "inf"} for r in result["rows"]]
    strict = campaign.sanitise({**result, "rows": rows})
    paths["json"].write_text(json.dumps(strict, indent=1, allow_nan=False) + "\n")
    plot_weights(result, paths["png"])
    header = ["weight ratio", "verdicts", "primary error max (rad)", "secondary gain max",
              "distance max (rad)"]
    table = [[f"{r['weight_ratio']:g}",
              ", ".join(f"{k} {v}" for k, v in sorted(r["counts"].items())),
              f"{r['primary_error_max_rad']:.3g}", f"{r['secondary_gain_max']:.3g}",
              f"{r['distance_max_rad']:.3g}"] for r in result["rows"]]
    paths["md"].write_text(
        f"# Weighted least squares against priorities ({result['truth']} truth)\n\n"
        + markdown_table(header, table) + f"\n\n![weights]({paths['png'].name})\n")
    return paths
