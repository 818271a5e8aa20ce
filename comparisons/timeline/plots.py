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

OUTCOME_ROWS = ("agree", "tie", "worse", "truth_uncertified", "solver_error", "unsupported")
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


def _events(ax: plt.Axes, ref: TimelineReference) -> None:
    for e in ref.events:
        ax.axvline(e.t, color=EVENT_COLOURS.get(e.kind, "k"), lw=0.8, ls="--", alpha=0.7)


def plot_timeline(result: TimelineResult, path: str | Path) -> Path:
    """Six panels over time t (s): incidence gamma, keep margins, psi (unwrapped), array
    angle (unwrapped), |omega_RN| (exact, order-4 finite difference where not exact,
    Basilisk's), verdicts of the oracle and Basilisk per step. Angles in degrees."""
    ref = result.reference
    t = ref.t
    fig, axes = plt.subplots(6, 1, figsize=(9, 13), sharex=True)
    deg = 180.0 / math.pi
    ax = axes[0]
    if ref.gamma is not None:
        ax.plot(t, ref.gamma * deg, color="tab:blue")
    ax.set_ylabel("incidence γ (deg)")
    ax = axes[1]
    margins = keep_margins(ref)
    for name, m in margins.items():
        ax.plot(t, m * deg, label=name)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel("keep margin (deg)")
    if margins:
        ax.legend(fontsize=7, loc="best")
    else:
        ax.text(0.5, 0.5, "no keep-in / keep-out requirement", ha="center",
                transform=ax.transAxes)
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
    ax.set_ylabel("|ω_RN| (rad/s)")
    ax.legend(fontsize=7, loc="best")
    ax = axes[5]
    for label, checks, marker in (("oracle", result.oracle, "o"),
                                  ("basilisk", result.basilisk.checks if result.basilisk
                                   else None, "s")):
        if checks:
            y = [OUTCOME_ROWS.index(c.outcome) for c in checks]
            ax.plot([c.t for c in checks], y, marker, ms=4, ls="none", label=label,
                    alpha=0.7)
    ax.set_yticks(range(len(OUTCOME_ROWS)), OUTCOME_ROWS, fontsize=7)
    ax.set_ylim(-0.5, len(OUTCOME_ROWS) - 0.5)
    ax.set_ylabel("verdict")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper right")
    else:
        ax.text(0.5, 0.5, "no step-by-step check run", ha="center", transform=ax.transAxes)
    ax.set_xlabel("t (s)")
    for ax in axes:
        _events(ax, ref)
        ax.grid(alpha=0.3)
    axes[0].set_title(f"timeline {ref.timeline.name}: dashed lines are events "
                      "(green split, olive merge, red branch switch, orange jump)", fontsize=9)
    fig.tight_layout()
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
