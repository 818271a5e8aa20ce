"""The paper's Figures 2, 4 and 5, redrawn with the oracle overlaid (matplotlib Agg, PNG).

Figure 2: best Sun incidence gamma (deg) over (beta, delta) in [0, pi]^2 (paper Eq. 22) from
the analytic reference, from the closed form Eq. (23), from the oracle on a coarser grid, and
their differences. Figures 4 and 5: the power solution space Psi (deg on the axes) against K
in [0, 1] at fixed A, B, C (paper Eqs. 24-36), the oracle's arc boundaries as points.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

Arcs = list[tuple[float, float]]

FIGURE4_ABC = (0.777, -1.112, -0.826)
FIGURE5_ABC = (-0.863, -0.216, -0.483)
# Figure 2's grids (points per axis over [0, 180] deg) and Figure 4's and 5's oracle K values:
# the one setting of `xcheck figures` and of `xcheck run`'s report
FIGURE2_GRID = 181
FIGURE2_ORACLE_GRID = 13
ORACLE_K = 21


@dataclass
class Figure2Data:
    """Incidence grids (rad) of Figure 2.

    beta, delta: fine axes (rad); gamma_analytic, gamma_eq23: (len(beta), len(delta)).
    beta_o, delta_o: coarse axes; gamma_oracle, gamma_analytic_o: the oracle's and the
    analytic incidence on the coarse grid.
    """

    beta: np.ndarray
    delta: np.ndarray
    gamma_analytic: np.ndarray
    gamma_eq23: np.ndarray
    beta_o: np.ndarray
    delta_o: np.ndarray
    gamma_oracle: np.ndarray
    gamma_analytic_o: np.ndarray
    oracle: str = "sampling"


def grid_label(x: np.ndarray) -> str:
    """'13 x 13 (15 deg step)': the size and step of a square (beta, delta) grid."""
    step = math.degrees(x[1] - x[0]) if len(x) > 1 else 0.0
    return f"{len(x)} x {len(x)} ({step:g} deg step)"


def difference_limit(z_deg: np.ndarray) -> float:
    """Half-width (deg) of a symmetric colour scale that spans the differences z_deg: their
    largest |.|, or 1 when they are all zero (a scale of width 0 cannot be drawn)."""
    worst = float(np.nanmax(np.abs(z_deg))) if np.isfinite(z_deg).any() else 0.0
    return worst if worst > 0.0 else 1.0


def _image(ax, x, y, z_deg, title, cmap="viridis", vmin=None, vmax=None, label="deg"):
    extent = (math.degrees(x[0]), math.degrees(x[-1]), math.degrees(y[0]), math.degrees(y[-1]))
    im = ax.imshow(z_deg.T, origin="lower", extent=extent, aspect="equal", cmap=cmap,
                   vmin=vmin, vmax=vmax, interpolation="nearest")
    ax.set_xlabel("beta (deg)")
    ax.set_ylabel("delta (deg)")
    ax.set_title(title, fontsize=9)
    ax.set_xticks(range(0, 181, 45))
    ax.set_yticks(range(0, 181, 45))
    bar = plt.colorbar(im, ax=ax, fraction=0.046, pad=0.04, label=label)
    return im, bar


def draw_figure2(data: Figure2Data):
    """Figure 2 as a matplotlib figure: three incidence maps, two difference maps on colour
    scales that span their differences, and sections of the analytic map with oracle points."""
    fig, axes = plt.subplots(2, 3, figsize=(14, 9))
    top = 90.0
    fine, coarse = grid_label(data.beta), grid_label(data.beta_o)
    _image(axes[0, 0], data.beta, data.delta, np.degrees(data.gamma_analytic),
           f"gamma: analytic reference (Alg. 1), {fine}", vmin=0, vmax=top)
    _image(axes[0, 1], data.beta, data.delta, np.degrees(data.gamma_eq23),
           f"gamma: Eq. (23), {fine}", vmin=0, vmax=top)
    _image(axes[0, 2], data.beta_o, data.delta_o, np.degrees(data.gamma_oracle),
           f"gamma: oracle ({data.oracle}), {coarse}", vmin=0, vmax=top)
    diffs = (
        (axes[1, 0], data.beta, data.delta, data.gamma_analytic - data.gamma_eq23,
         f"analytic - Eq. (23), {fine}"),
        (axes[1, 1], data.beta_o, data.delta_o, data.gamma_analytic_o - data.gamma_oracle,
         f"analytic - oracle, {coarse}"),
    )
    for ax, xs, ys, z, title in diffs:
        z_deg = np.degrees(z)
        lim = difference_limit(z_deg)
        worst = float(np.nanmax(np.abs(z_deg)))
        _image(ax, xs, ys, z_deg, f"{title}\nmax |difference| {worst:.2g} deg", cmap="RdBu_r",
               vmin=-lim, vmax=lim, label="difference (deg)")
        if worst == 0.0:
            ax.text(90, 90, "identical", ha="center", va="center")
    ax = axes[1, 2]
    mid = len(data.delta) // 2
    ax.plot(np.degrees(data.beta), np.degrees(data.gamma_analytic[:, 0]),
            label="analytic, delta = 0")
    ax.plot(np.degrees(data.beta), np.degrees(data.gamma_analytic[:, mid]),
            label=f"analytic, delta = {math.degrees(data.delta[mid]):.0f} deg")
    ax.plot(np.degrees(data.beta_o), np.degrees(data.gamma_oracle[:, 0]), "o", ms=4,
            label="oracle, delta = 0")
    ax.set_xlabel("beta (deg)")
    ax.set_ylabel("gamma (deg)")
    ax.set_xticks(range(0, 181, 45))
    ax.set_title("sections of the analytic map, oracle points", fontsize=9)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.15), ncols=2)
    ax.grid(alpha=0.3)
    fig.suptitle("Figure 2: Sun incidence on the array surface (paper Eqs. 22-23)")
    fig.tight_layout()
    return fig


def save_png(fig, path: Path, dpi: int) -> Path:
    """Write a figure to a PNG file and release it."""
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def membership(K: np.ndarray, arcs: Sequence[Arcs], psi: np.ndarray) -> np.ndarray:
    """(len(K), len(psi)) booleans: psi (rad) lies in the arcs of that K (mod 2 pi)."""
    inside = np.zeros((len(K), len(psi)), dtype=bool)
    for i, arc_list in enumerate(arcs):
        for lo, hi in arc_list:
            inside[i] |= np.mod(psi - lo, 2 * math.pi) <= hi - lo
    return inside


CRITICAL_STYLES = ("--", ":")


def draw_psi_against_K(
    K: np.ndarray,
    arcs: Sequence[Arcs],
    K_oracle: np.ndarray,
    boundaries_oracle: Sequence[Sequence[float]],
    abc: tuple[float, float, float],
    critical: dict[str, float],
    title: str,
):
    """Psi(K) as a matplotlib figure: the analytic arcs as one seamless raster (psi in deg),
    arcs of zero length as points, the oracle's arc ends as crosses, the critical K as
    vertical lines named in the legend, which sits below the axes."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(8, 6.5))
    psi = np.linspace(-math.pi, math.pi, 1441)
    inside = membership(K, arcs, psi)
    dK = K[1] - K[0] if len(K) > 1 else 0.01
    green = "#9fd49f"
    ax.imshow(np.where(inside, 1.0, np.nan).T, origin="lower", aspect="auto",
              cmap=ListedColormap([green]), interpolation="nearest",
              extent=(K[0] - dK / 2, K[-1] + dK / 2, -180.0, 180.0), zorder=1)
    dots = [(k, math.degrees(math.remainder(lo, 2 * math.pi)))
            for k, arc_list in zip(K, arcs, strict=True) for lo, hi in arc_list if hi - lo < 1e-3]
    if dots:
        ax.plot(*zip(*dots, strict=True), ".", color="tab:green", ms=3, zorder=2,
                label="analytic Psi, a single point")
    xs = [k for k, b in zip(K_oracle, boundaries_oracle, strict=True) for _ in b]
    ys = [math.degrees(math.remainder(p, 2 * math.pi)) for b in boundaries_oracle for p in b]
    ax.plot(xs, ys, "k+", ms=7, label="oracle arc boundaries (sampling)", zorder=3)
    for j, (name, value) in enumerate(critical.items()):
        if 0.0 <= value <= 1.0:
            ax.axvline(value, color="tab:red", ls=CRITICAL_STYLES[j % 2], lw=1.2,
                       label=f"{name} = {value:.4f}", zorder=2)
    handles, _ = ax.get_legend_handles_labels()
    handles.insert(0, Patch(color=green, label="analytic Psi (power_space), an arc"))
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-185.0, 185.0)
    ax.set_yticks(range(-180, 181, 45))
    ax.set_xlabel("K = sin(gamma_max)")
    ax.set_ylabel("psi (deg)")
    A, B, C = abc
    ax.set_title(f"{title}: A = {A}, B = {B}, C = {C}", fontsize=10)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=2,
              fontsize=8)
    ax.grid(alpha=0.3, zorder=0)
    ax.set_axisbelow(True)
    fig.tight_layout()
    return fig


def critical_K(A: float, B: float, C: float) -> dict[str, float]:
    """The critical K values of Eq. (31), after the sign flip that makes A >= 0 (Section 4).

    Delta >= 0: K1+ and K1- (the positive roots of Eqs. 31a, 31b, Eq. 33); Delta < 0: K1-, K2-
    (Eq. 31b, both of one sign, Eq. 36).
    """
    if A < 0:
        A, B, C = -A, -B, -C
    root = math.sqrt((A - C) ** 2 + B**2)
    if B * B - 4 * A * C >= 0:
        return {"K+": (root - (A + C)) / 2, "K-": (root + (A + C)) / 2}
    return {"K1-": ((A + C) - root) / 2, "K2-": ((A + C) + root) / 2}


# --- data from the solvers --------------------------------------------------------------------


def incidence(scenarios: Sequence, solutions: Sequence) -> np.ndarray:
    """Sun incidence on the array, rad (the complement of Eq. 22c's angle between a and s),
    of each solved attitude; NaN where the solver gave no attitude."""
    from comparisons import metrics

    out = np.full(len(scenarios), np.nan)
    for i, (s, sol) in enumerate(zip(scenarios, solutions, strict=True)):
        if sol.status == "ok" and sol.RN is not None:
            out[i] = metrics.evaluate(s, sol.RN)["incidence_rad"]
    return out


@dataclass
class AlignPowerInputs:
    """Align + power problems as arrays (n scenarios): BN (n, 3, 3), the alignment h1_B on
    hR1_N, the array normal a_B and the Sun sun_N (n, 3), the power bound K (n,)."""

    BN: np.ndarray
    h1_B: np.ndarray
    hR1_N: np.ndarray
    a_B: np.ndarray
    sun_N: np.ndarray
    K: np.ndarray


def scenario_inputs(scenarios: Sequence) -> AlignPowerInputs:
    """The arrays of align + power scenarios."""
    def stack(get):
        return np.array([get(s) for s in scenarios], dtype=float)

    return AlignPowerInputs(stack(lambda s: s.BN), stack(lambda s: s.requirements[0].body_B),
                            stack(lambda s: s.requirements[0].inertial_N),
                            stack(lambda s: s.power.body_B), stack(lambda s: s.power.inertial_N),
                            stack(lambda s: s.power.K))


def figure2_inputs(n_beta: int, n_delta: int) -> AlignPowerInputs:
    """The arrays of generators.figure2_grid(n_beta, n_delta), beta-major, the same numbers
    built without a Scenario per point (the 181 x 181 grid's 32761 Scenario objects took 35 s
    on a loaded host, the analytic solve of all of them a fraction of it)."""
    from comparisons import frames, generators

    betas, deltas = generators.figure2_angles(n_beta, n_delta)
    BN = frames.mrp_to_dcm(np.array(generators.SIGMA_BN))
    DN = generators.smallest_rotation_DN(BN, generators.H1_B, generators.HR1_N)
    n = n_beta * n_delta
    B, D = (x.ravel() for x in np.meshgrid(betas, deltas, indexing="ij"))
    a_B = np.stack([np.sin(B), np.zeros(n), np.cos(B)], -1)
    s_D = np.stack([np.sin(D) * math.cos(0.7), np.sin(D) * math.sin(0.7), np.cos(D)], -1)
    return AlignPowerInputs(np.broadcast_to(BN, (n, 3, 3)),
                            np.broadcast_to(np.array(generators.H1_B), (n, 3)),
                            np.broadcast_to(np.array(generators.HR1_N), (n, 3)), a_B,
                            s_D @ DN, np.zeros(n))


def analytic_incidence(problems: Sequence | AlignPowerInputs) -> np.ndarray:
    """Incidence (rad) of analytic.reference on align + power problems (scenarios, or their
    arrays), in one batch: gamma = atan2(|a . w|, |a x w|) with w = RN s (Eq. 22c measured from
    the array normal)."""
    import analytic

    p = problems if isinstance(problems, AlignPowerInputs) else scenario_inputs(problems)
    ref = analytic.reference(p.BN, [analytic.Align(p.h1_B, p.hR1_N),
                                    analytic.Power(p.a_B, p.sun_N, p.K)])
    w = np.einsum("nij,nj->ni", np.asarray(ref.RN), p.sun_N)
    a = p.a_B
    return np.arctan2(np.abs(np.sum(a * w, axis=-1)), np.linalg.norm(np.cross(a, w), axis=-1))


def figure2_data(grid: int, oracle_grid: int, *, oracle: str = "sampling",
                 workers: int | None = None) -> Figure2Data:
    """Incidence maps of Figure 2: analytic on a grid x grid mesh of (beta, delta), Eq. (23)
    there, and the oracle (and analytic again) on an oracle_grid x oracle_grid mesh."""
    import analytic
    from comparisons import campaign, generators

    beta, delta = generators.figure2_angles(grid, grid)
    g_analytic = analytic_incidence(figure2_inputs(grid, grid)).reshape(grid, grid)
    B, D = np.meshgrid(beta, delta, indexing="ij")
    g_eq23 = np.asarray(analytic.best_incidence(B, D), dtype=float)
    beta_o, delta_o = generators.figure2_angles(oracle_grid, oracle_grid)
    coarse = generators.figure2_grid(oracle_grid, oracle_grid)
    solutions = campaign.solve_parallel(oracle, coarse, workers=workers)
    shape = (oracle_grid, oracle_grid)
    g_oracle = incidence(coarse, solutions).reshape(shape)
    g_analytic_o = analytic_incidence(coarse).reshape(shape)
    return Figure2Data(beta, delta, g_analytic, g_eq23, beta_o, delta_o, g_oracle,
                       g_analytic_o, oracle)


@dataclass
class PsiKData:
    """Psi against K (Figures 4 and 5): analytic arcs per K, the oracle's arc boundaries."""

    abc: tuple[float, float, float]
    K: np.ndarray
    arcs: list[Arcs]
    K_oracle: np.ndarray
    boundaries_oracle: list[list[float]]
    hausdorff_rad: list[float]


def psi_k_data(abc: tuple[float, float, float], n_analytic: int, n_oracle: int, *,
               workers: int | None = None) -> PsiKData:
    """analytic.power_space over K in [0, 1], and the sampling oracle's power-level arcs on
    scenarios from generators.k_sweep (mapped onto the analytic psi, verdict_spaces.psi_offset)."""
    import analytic
    from comparisons import campaign, generators, metrics, verdict_spaces

    A, B, C = abc
    K = np.linspace(0.0, 1.0, n_analytic)
    space = analytic.power_space(np.full_like(K, A), np.full_like(K, B), np.full_like(K, C), K)
    arcs = [space.to_list(i) for i in range(len(K))]
    K_o = np.linspace(0.0, 1.0, n_oracle)
    scenarios = generators.k_sweep(A, B, C, list(K_o))
    sampled = campaign.solve_parallel("sampling", scenarios, workers=workers)
    analytic_solutions = campaign.solve_safely("analytic", scenarios)
    boundaries, distances = [], []
    for s, samp, ana in zip(scenarios, sampled, analytic_solutions, strict=True):
        if samp.status != "ok" or ana.status != "ok":
            boundaries.append([])
            distances.append(math.nan)
            continue
        level = s.order.index("power") - 1
        DN = verdict_spaces.circle_frame(s, ana)
        phi = verdict_spaces.psi_offset(s, DN, np.asarray(samp.extra["R0"]))
        mapped = [(lo + phi, hi + phi) for lo, hi in samp.spaces[level]]
        boundaries.append([x for lo, hi in mapped if hi - lo < 2 * math.pi for x in (lo, hi)])
        distances.append(metrics.hausdorff_circle(ana.spaces[level], mapped))
    return PsiKData(abc, K, arcs, K_o, boundaries, distances)


def make_figures(
    directory: Path,
    which: Sequence[str] = ("2", "4", "5"),
    *,
    grid: int = FIGURE2_GRID,
    oracle_grid: int = FIGURE2_ORACLE_GRID,
    oracle_k: int = ORACLE_K,
    truth: str = "sampling",
    workers: int | None = None,
    log: TextIO | None = None,
) -> list[Path]:
    """Draw the chosen figures into `directory` as PNG, with figures.json holding the
    agreement numbers (max differences in rad, Hausdorff distances of the arcs in rad).

    truth: the oracle of Figure 2, `sampling` (oracle.sample) or `oracle` (IPOPT); Figures 4
    and 5 always overlay the sampling oracle's arcs. log: where to say what is being drawn,
    one line per figure with its wall time (None: silent).
    """
    import json

    def begin(text: str) -> float:
        if log is not None:
            print(f"{text} ...", end=" ", file=log, flush=True)
        return time.perf_counter()

    def done(start: float, path: Path) -> None:
        if log is not None:
            print(f"{time.perf_counter() - start:.1f} s, {path}", file=log, flush=True)

    directory.mkdir(parents=True, exist_ok=True)
    paths, numbers = [], {}
    if "2" in which:
        start = begin(f"figure 2: best incidence, analytic and Eq. (23) on {grid} x {grid}, "
                      f"the {truth} oracle on {oracle_grid} x {oracle_grid}")
        d = figure2_data(grid, oracle_grid, oracle=truth, workers=workers)
        paths.append(save_png(draw_figure2(d), directory / "figure2.png", dpi=100))
        done(start, paths[-1])
        numbers["figure2"] = {
            "max_abs_analytic_minus_eq23_rad": float(np.nanmax(np.abs(d.gamma_analytic
                                                                       - d.gamma_eq23))),
            "max_abs_analytic_minus_oracle_rad": float(np.nanmax(np.abs(d.gamma_analytic_o
                                                                         - d.gamma_oracle))),
            "max_gamma_rad": float(np.nanmax(d.gamma_analytic)),
            "plateau_fraction": float(np.mean(d.gamma_analytic < 1e-9)),
        }
    for number, abc in (("4", FIGURE4_ABC), ("5", FIGURE5_ABC)):
        if number not in which:
            continue
        start = begin(f"figure {number}: Psi against K, analytic at 401 K, the sampling "
                      f"oracle at {oracle_k}")
        d = psi_k_data(abc, 401, oracle_k, workers=workers)
        crit = critical_K(*abc)
        fig_psi = draw_psi_against_K(d.K, d.arcs, d.K_oracle, d.boundaries_oracle, abc, crit,
                                     f"Figure {number}: solution space Psi")
        paths.append(save_png(fig_psi, directory / f"figure{number}.png", dpi=110))
        done(start, paths[-1])
        numbers[f"figure{number}"] = {
            "critical_K": crit,
            "max_hausdorff_rad": float(np.nanmax(d.hausdorff_rad)),
            "K_oracle": d.K_oracle.tolist(),
            "hausdorff_rad": [None if math.isnan(h) else h for h in d.hausdorff_rad],
        }
    (directory / "figures.json").write_text(json.dumps(numbers, indent=2) + "\n")
    return paths
