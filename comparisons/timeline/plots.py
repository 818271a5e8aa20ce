"""Plots of a timeline run (matplotlib Agg, PNG).

`plot_timeline`: incidence, keep margins, psi, array angle, reference rate and verdicts over
time, events as vertical lines. `plot_convergence`: finite-difference rate error against the
step.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

from comparisons.timeline.model import TimelineReference
from comparisons.timeline.runner import TimelineResult

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

OUTCOME_ROWS = ("agree", "tie", "trade", "worse", "truth_uncertified", "solver_error",
                "unsupported")
EVENT_COLOURS = {"split": "tab:green", "merge": "tab:olive", "tie": "tab:gray",
                 "branch_switch": "tab:red", "jump": "tab:orange", "array_jump": "tab:purple"}


def keep_margins(ref: TimelineReference) -> dict[str, np.ndarray]:
    """Angular margin (rad, positive inside) of every keep_in / keep_out requirement, by name:
    theta - angle(u, w) for keep_in, angle(u, w) - theta for keep_out."""
    out = {}
    for j, r in enumerate(ref.timeline.base.requirements):
        if r.kind not in ("keep_in", "keep_out"):
            continue
        angle = np.arccos(np.clip(ref.cosine[:, j], -1.0, 1.0))
        out[f"{j}:{r.kind} {r.name}".strip()] = (r.theta - angle if r.kind == "keep_in"
                                                 else angle - r.theta)
    return out


# (name, seconds per unit, the longest span drawn in that unit)
TIME_UNITS = (("s", 1.0, 600.0), ("min", 60.0, 3 * 3600.0), ("h", 3600.0, 3 * 86400.0),
              ("days", 86400.0, math.inf))
# below these spans a panel is drawn flat, on an axis HALF either side of the mean: its
# variation is round-off, not a step
ANGLE_SPAN_FLOOR_DEG, ANGLE_HALF_DEG = 1e-6, 1.0
RATE_SPAN_FLOOR, RATE_HALF = 1e-9, 1e-2  # relative to the largest |omega|


def time_unit(span_s: float) -> tuple[str, float]:
    """The unit to draw a time span (s) in, and its length in s: s up to 10 min, min up to
    3 h, h up to 3 days, days beyond."""
    return next((name, size) for name, size, longest in TIME_UNITS if span_s <= longest)


def floor_span(ax: plt.Axes, values: np.ndarray, floor: float, half: float, unit: str) -> bool:
    """Draw values whose span is below `floor` on an axis `half` either side of their mean and
    say that they are constant, instead of letting autoscale blow round-off up into a step.
    Returns whether it did."""
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return False
    lo, hi = float(finite.min()), float(finite.max())
    if hi - lo >= floor:
        return False
    mid = (lo + hi) / 2
    ax.set_ylim(mid - half, mid + half)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.text(0.01, 0.92, f"constant to round-off: {mid:.6g} {unit}, span {hi - lo:.1e} {unit}",
            transform=ax.transAxes, fontsize=8, va="top")
    return True


def _events(ax: plt.Axes, ref: TimelineReference, scale: float) -> None:
    for e in ref.events:
        ax.axvline(e.t / scale, color=EVENT_COLOURS.get(e.kind, "k"), lw=0.8, ls="--",
                   alpha=0.7)


def draw_timeline(result: TimelineResult):
    """Six panels over time (in a unit chosen from the span, time_unit): incidence gamma, keep
    margins (violations shaded), psi (unwrapped), array angle (unwrapped), |omega_RN| (exact,
    order-4 finite difference where not exact, Basilisk's), verdicts of the oracle and
    Basilisk per step. Angles in degrees; a panel constant to round-off is drawn flat."""
    ref = result.reference
    unit, scale = time_unit(float(ref.t[-1] - ref.t[0]) if len(ref.t) else 0.0)
    t = ref.t / scale
    fig, axes = plt.subplots(6, 1, figsize=(9, 13), sharex=True)
    deg = 180.0 / math.pi
    ax = axes[0]
    if ref.gamma is not None:
        ax.plot(t, ref.gamma * deg, color="tab:blue")
        floor_span(ax, ref.gamma * deg, ANGLE_SPAN_FLOOR_DEG, ANGLE_HALF_DEG, "deg")
    ax.set_ylabel("incidence γ (deg)")
    ax = axes[1]
    margins = keep_margins(ref)
    for name, m in margins.items():
        ax.plot(t, m * deg, label=name)
        if (m < 0.0).any():
            ax.fill_between(t, m * deg, 0.0, where=m < 0.0, color="tab:red", alpha=0.25,
                            interpolate=True, label=f"{name} violated (margin < 0)")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel("keep margin (deg)")
    if margins:
        ax.legend(fontsize=7, loc="best")
    else:
        ax.text(0.5, 0.5, "no keep-in / keep-out requirement", ha="center",
                transform=ax.transAxes)
        ax.set_yticks([])
    axes[2].plot(t, ref.psi * deg, color="tab:brown")
    axes[2].set_ylabel("ψ unwrapped (deg)")
    if ref.alpha is not None:
        axes[3].plot(t, ref.alpha * deg, color="tab:purple", label="analytic (unwrapped)")
        b = result.basilisk
        if b is not None and b.theta is not None:
            axes[3].plot(t, b.theta * deg, ".", ms=3, color="tab:orange",
                         label="Basilisk solarArrayReference")
        axes[3].legend(fontsize=7, loc="best")
    axes[3].set_ylabel("array angle α (deg)")
    ax = axes[4]
    w = np.linalg.norm(ref.omega_RN_N, axis=-1)
    ax.plot(t, w, color="tab:blue", label="analytic (exact)")
    if not ref.rate_exact.all():
        ax.plot(t[~ref.rate_exact], w[~ref.rate_exact], "x", color="tab:red",
                label="finite difference (tangency)")
    if result.basilisk is not None and result.basilisk.checks:
        ax.plot(t, np.linalg.norm(result.basilisk.omega_RN_N, axis=-1), ".", ms=3,
                color="tab:orange", label="Basilisk (differences across calls)")
    drawn = np.concatenate([line.get_ydata() for line in ax.get_lines()])  # Basilisk's too
    w_max = max(float(np.nanmax(np.abs(drawn), initial=0.0)), 1e-300)
    floor_span(ax, drawn, RATE_SPAN_FLOOR * w_max, RATE_HALF * w_max, "rad/s")
    ax.set_ylabel("|ω_RN| (rad/s)")
    ax.legend(fontsize=7, loc="best")
    ax = axes[5]
    for label, checks, marker in (("oracle", result.oracle, "o"),
                                  ("basilisk", result.basilisk.checks if result.basilisk
                                   else None, "s")):
        if checks:
            y = [OUTCOME_ROWS.index(c.outcome) for c in checks]
            ax.plot([c.t / scale for c in checks], y, marker, ms=4, ls="none", label=label,
                    alpha=0.7)
    ax.set_yticks(range(len(OUTCOME_ROWS)), OUTCOME_ROWS, fontsize=7)
    ax.set_ylim(-0.5, len(OUTCOME_ROWS) - 0.5)
    ax.set_ylabel("verdict")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="best")
    else:
        ax.text(0.5, 0.5, "no step-by-step check run", ha="center", transform=ax.transAxes)
    ax.set_xlabel(f"t ({unit})")
    for ax in axes:
        _events(ax, ref, scale)
        ax.grid(alpha=0.3)
    axes[0].set_title(f"timeline {ref.timeline.name}: dashed lines are events "
                      "(green split, olive merge, red branch switch, orange jump)", fontsize=9)
    fig.tight_layout()
    return fig


def plot_timeline(result: TimelineResult, path: str | Path) -> Path:
    """Draw the timeline's panels (draw_timeline) into a PNG file."""
    fig = draw_timeline(result)
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_convergence(result: TimelineResult, path: str | Path) -> Path:
    """Largest |omega_fd - omega_exact| (rad/s) against the finite-difference step (s), with
    reference slopes 2 and 4 through the first point, log-log."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for order, errors in sorted(result.convergence.items()):
        h = result.fd_base_step / 2.0 ** np.arange(len(errors))
        e = np.asarray(errors, dtype=float)
        shown = e > 0.0  # a log axis cannot show an error of exactly 0
        if not shown.any():
            continue
        h0, e0 = h[shown][0], e[shown][0]
        ax.loglog(h[shown], e[shown], "o-", label=f"order {order}")
        ax.loglog(h, e0 * (h / h0) ** order, "k:", lw=0.8)
    ax.set_xlabel("finite-difference step h (s)")
    ax.set_ylabel("max |ω_fd − ω_exact| (rad/s)")
    ax.set_title(f"{result.reference.timeline.name}: rate convergence (dotted: h^2, h^4)",
                 fontsize=9)
    ax.grid(alpha=0.3, which="both")
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    else:
        ax.text(0.5, 0.5, "every finite-difference error is 0: the rates are exact",
                ha="center", transform=ax.transAxes)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
