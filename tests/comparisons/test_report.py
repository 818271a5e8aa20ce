"""Reports and figure helpers: Markdown tables, the worst-case scatter, Psi plotting pieces."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from comparisons import report
from comparisons.campaign import CampaignSpec, Source, summarise
from comparisons.report import figures

PNG = b"\x89PNG\r\n\x1a\n"


def rows_with(outcomes: list[str]) -> list[dict]:
    return [
        {
            "chunk": 0,
            "scenario": f"{i:05d}-s{i}",
            "solver": "analytic",
            "verdict": {"outcome": o, "level_name": "1:power" if o == "worse" else "",
                        "reason": "violation larger" if o == "worse" else ""},
            "disagreement": o == "worse",
            "severity": 10.0 ** -i if o == "worse" else 0.0,
            "metrics": {"incidence_rad": 0.1 * i},
            "seconds": 0.001,
        }
        for i, o in enumerate(outcomes)
    ]


SPEC = CampaignSpec("r", (Source("random", {"n": 4, "seed": 0}),), ("analytic",))


def test_markdown_table_shape_and_escaping():
    text = report.markdown_table(["a", "b"], [[1, "x|y"], [0.000123456, math.nan]])
    lines = text.splitlines()
    assert lines[0] == "| a | b |" and lines[1] == "|---|---|"
    assert lines[2] == "| 1 | x\\|y |" and lines[3] == "| 0.000123 | - |"


def test_report_tables_and_scatter(tmp_path):
    rows = rows_with(["agree", "worse", "tie", "worse"])
    summary = summarise(rows, SPEC, complete=True)
    path = report.write_report(tmp_path, summary, rows, SPEC.to_dict(),
                               {"00001-s1|analytic": "reproducers/analytic/00001-s1.toml"})
    text = path.read_text()
    assert "| analytic | 4 | 1 | 1 | 2 | 2 |" in text  # rows, agree, tie, worse, disagreements
    worst = text.index("00001-s1")
    assert worst < text.index("00003-s3")  # severity 1e-1 ranks before 1e-3
    assert "reproducers/analytic/00001-s1.toml" in text
    assert (tmp_path / report.SCATTER).read_bytes().startswith(PNG)


def test_report_without_disagreements_draws_no_scatter(tmp_path):
    rows = rows_with(["agree", "agree"])
    report.write_report(tmp_path, summarise(rows, SPEC, True), rows, SPEC.to_dict())
    assert "every verdict agrees" in (tmp_path / report.REPORT).read_text()
    assert not (tmp_path / report.SCATTER).exists()


def test_critical_K_matches_the_paper():
    expected = {"K1-": 0.454, "K2-": 0.891}  # the paper's Section 4 text on Figure 5
    got = figures.critical_K(*figures.FIGURE5_ABC)
    assert got.keys() == expected.keys()
    for k, v in expected.items():
        assert got[k] == pytest.approx(v, abs=6e-4)


def test_critical_K_are_where_the_power_parabola_touches_zero():
    # Delta >= 0 (Figure 4): y-(t) = (A-K)t^2 + Bt + (C-K) has a double root at K = K- (Eq. 29)
    A, B, C = figures.FIGURE4_ABC
    crit = figures.critical_K(A, B, C)
    K = crit["K-"]
    assert B * B - 4 * (A - K) * (C - K) == pytest.approx(0.0, abs=1e-12)
    K = crit["K+"]
    assert B * B - 4 * (A + K) * (C + K) == pytest.approx(0.0, abs=1e-12)


@given(
    lo=st.floats(-math.pi, math.pi, exclude_max=True),
    length=st.floats(0.0, 2 * math.pi),
    x=st.floats(-math.pi, math.pi),
)
def test_membership_holds_the_points_of_the_arc(lo, length, x):
    inside = figures.membership(np.zeros(1), [[(lo, lo + length)]], np.array([x]))[0, 0]
    inside_arc = (x - lo) % (2 * math.pi) <= length
    # on a boundary rounding may decide either way: skip points within 1e-9 of an end
    near_end = min(abs(math.remainder(x - lo, 2 * math.pi)),
                   abs(math.remainder(x - lo - length, 2 * math.pi))) < 1e-9
    if not near_end:
        assert inside == inside_arc


# --- what a reader sees: colour scales, grids, labels, legends, fills ------------------------


def figure2_of(differences_rad: float, grid: int = 19, oracle_grid: int = 7):
    """Figure 2 data from Eq. (23), the analytic and oracle maps off it by differences_rad."""
    import analytic

    def maps(n):
        x = np.linspace(0.0, math.pi, n)
        B, D = np.meshgrid(x, x, indexing="ij")
        return x, np.asarray(analytic.best_incidence(B, D), dtype=float)

    x, g = maps(grid)
    xo, go = maps(oracle_grid)
    wobble = differences_rad * np.cos(np.arange(g.size)).reshape(g.shape)
    return figures.Figure2Data(x, x, g + wobble, g, xo, xo, go, go + differences_rad)


def colour_limits(ax) -> tuple[float, float]:
    return ax.get_images()[0].get_clim()


@pytest.mark.parametrize("differences_rad", [1e-15, 2e-3])
def test_difference_panels_colour_scale_spans_their_differences(differences_rad):
    # a fixed +-1e-9 deg scale drew differences of 1e-13 deg as one blank colour
    data = figure2_of(differences_rad)
    fig = figures.draw_figure2(data)
    for title, diff in (("analytic - Eq. (23)", data.gamma_analytic - data.gamma_eq23),
                        ("analytic - oracle", data.gamma_analytic_o - data.gamma_oracle)):
        ax = next(a for a in fig.axes if a.get_title().startswith(title))
        lo, hi = colour_limits(ax)
        assert hi == -lo == pytest.approx(math.degrees(np.max(np.abs(diff))), rel=1e-12)
    plt_close(fig)


def test_identical_maps_get_a_drawable_scale_and_say_so():
    fig = figures.draw_figure2(figure2_of(0.0))
    ax = next(a for a in fig.axes if a.get_title().startswith("analytic - Eq. (23)"))
    assert colour_limits(ax) == (-1.0, 1.0)
    assert any(t.get_text() == "identical" for t in ax.texts)
    plt_close(fig)


def test_figure2_titles_name_both_grids():
    fig = figures.draw_figure2(figure2_of(1e-15, grid=19, oracle_grid=7))
    titles = [a.get_title() for a in fig.axes]
    assert "gamma: oracle (sampling), 7 x 7 (30 deg step)" in titles
    assert "gamma: Eq. (23), 19 x 19 (10 deg step)" in titles
    plt_close(fig)


def test_figures_and_run_draw_one_oracle_grid():
    # `xcheck figures` without options and `xcheck run` (make_figures' defaults) share one grid
    import argparse
    import inspect

    from comparisons.commands import figures as command

    root = argparse.ArgumentParser()
    command.add_parser(root.add_subparsers(dest="command"))
    args = root.parse_args(["figures"])
    assert args.grid is None and args.oracle_grid is None and args.oracle_k is None
    defaults = {k: v.default for k, v in inspect.signature(figures.make_figures).parameters.items()}
    assert defaults["oracle_grid"] == figures.FIGURE2_ORACLE_GRID
    assert defaults["grid"] == figures.FIGURE2_GRID
    run_source = Path(inspect.getsourcefile(command)).with_name("run.py").read_text()
    call = run_source[run_source.index("figures.make_figures("):]
    call = call[:call.index(")\n")]
    assert "grid" not in call and "oracle_k" not in call  # the defaults, as `xcheck figures`


def psi_figure(abc):
    import analytic

    K = np.linspace(0.0, 1.0, 201)
    A, B, C = abc
    space = analytic.power_space(np.full_like(K, A), np.full_like(K, B), np.full_like(K, C), K)
    arcs = [space.to_list(i) for i in range(len(K))]
    ends = [[x for lo, hi in a if hi - lo < 2 * math.pi for x in (lo, hi)] for a in arcs[::20]]
    fig = figures.draw_psi_against_K(K, arcs, K[::20], ends, abc, figures.critical_K(*abc),
                                     "Figure")
    fig.canvas.draw()
    return fig


def overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


@pytest.mark.parametrize("abc", [figures.FIGURE4_ABC, figures.FIGURE5_ABC])
def test_psi_figure_labels_and_legend_stay_off_the_data(abc):
    # Figure 4's K+ and K- (0.951, 1.000) labels overlapped each other and their dashed lines
    fig = psi_figure(abc)
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    legend = ax.get_legend().get_window_extent(renderer)
    assert not overlap(legend, ax.get_window_extent(renderer))
    texts = [t.get_window_extent(renderer) for t in ax.texts + ax.get_legend().get_texts()]
    assert not any(overlap(a, b) for i, a in enumerate(texts) for b in texts[i + 1:])
    crossing = [ax.transData.transform((value, 0.0))[0] for value in figures.critical_K(*abc)
                .values()]  # the vertical lines at the critical K, in display x
    assert not any(box.x0 < x < box.x1 for box in texts[:len(ax.texts)] for x in crossing)
    named = [t.get_text() for t in ax.get_legend().get_texts()]
    assert all(any(t.startswith(f"{k} = ") for t in named) for k in figures.critical_K(*abc))
    assert ax.get_ylabel() == "psi (deg)" and ax.get_ylim() == (-185.0, 185.0)
    plt_close(fig)


def test_psi_fill_is_one_colour_across_K_columns():
    # overlapping semi-transparent bars, one per K, drew a darker seam between columns
    fig = psi_figure(figures.FIGURE5_ABC)  # Psi is the whole circle from K2- = 0.891
    ax = fig.axes[0]
    pixels = np.asarray(fig.canvas.buffer_rgba())
    height = pixels.shape[0]
    (x0, y), (x1, _) = ax.transData.transform([(0.92, 100.0), (0.99, 100.0)])
    row = pixels[round(height - y), int(x0):int(x1)]
    assert len(row) > 20 and (row == row[0]).all()
    plt_close(fig)


def test_figure2_section_legend_sits_outside_the_axes():
    fig = figures.draw_figure2(figure2_of(1e-15))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    ax = next(a for a in fig.axes if a.get_legend() is not None)
    assert not overlap(ax.get_legend().get_window_extent(renderer),
                       ax.get_window_extent(renderer))
    plt_close(fig)


def plt_close(fig) -> None:
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_psi_plot_is_a_png(tmp_path):
    K = np.linspace(0, 1, 5)
    arcs = [[(-0.5, 0.5)], [(2.0, 4.0)], [], [(-math.pi, math.pi)], [(0.1, 0.1)]]
    fig = figures.draw_psi_against_K(K, arcs, K[:2], [[-0.5, 0.5], [2.0]],
                                     figures.FIGURE4_ABC, {"K-": 0.3}, "test")
    path = figures.save_png(fig, tmp_path / "psi.png", dpi=110)
    assert path.read_bytes().startswith(PNG)


def test_report_embeds_figures_with_captions_and_numbers(tmp_path):
    (tmp_path / "figures").mkdir()
    K = np.linspace(0, 1, 3)
    fig = figures.draw_psi_against_K(K, [[(0.0, 0.1)]] * 3, K, [[0.0, 0.1]] * 3,
                                     figures.FIGURE5_ABC, {"K1-": 0.454}, "t")
    figures.save_png(fig, tmp_path / "figures" / "figure5.png", dpi=110)
    (tmp_path / "figures" / "figures.json").write_text(
        '{"figure5": {"max_hausdorff_rad": 1.5e-14, "K_oracle": [0, 0.5, 1]}}')
    rows = rows_with(["agree"])
    text = report.write_report(tmp_path, summarise(rows, SPEC, True), rows, SPEC.to_dict(),
                               figures=[Path("figures/figure5.png")]).read_text()
    assert "![figure5](figures/figure5.png)" in text
    assert "K1- = 0.454" in text  # the caption
    assert "| max_hausdorff_rad | 1.5e-14 |" in text and "K_oracle" not in text


# --- priority experiments (the tables and plots of comparisons.experiment) ----------------------


def test_reorder_permutes_and_labels_follow():
    from comparisons import experiment, generators

    sc = generators.random_scenarios(1, seed=4, order=("align", "keep_out", "power", "keep_out"))[0]
    assert experiment.requirement_labels(sc) == ["align", "keep_out", "power", "keep_out#2"]
    orders = experiment.all_orders(sc)
    assert len(orders) == 24 and orders[0] == (0, 1, 2, 3)
    moved = experiment.reorder(sc, (2, 0, 3, 1))
    assert moved.requirements == tuple(sc.requirements[i] for i in (2, 0, 3, 1))
    labels = experiment.requirement_labels(sc)
    assert experiment.order_label(labels, (2, 0, 3, 1)) == "power > align > keep_out#2 > keep_out"
    assert experiment.parse_order("power, align,keep_out#2,keep_out", labels) == (2, 0, 3, 1)


def test_experiment_input_errors():
    from comparisons import experiment, generators
    from comparisons.errors import InputError

    sc = generators.random_scenarios(1, seed=4)[0]
    with pytest.raises(InputError) as err:
        experiment.reorder(sc, (0, 0, 1))
    assert err.value.field == "order"
    for text in ("align,power", "align,power,keep_in", "align,align,power,keep_out"):
        with pytest.raises(InputError) as err:
            experiment.parse_order(text, experiment.requirement_labels(sc))
        assert err.value.field == "order"
    other = generators.random_scenarios(1, seed=4, order=("align", "power"))[0]
    with pytest.raises(InputError) as err:
        experiment.run_experiment([sc, other], workers=0)
    assert err.value.field == "scenarios"
    with pytest.raises(InputError):
        experiment.run_experiment([], workers=0)


def test_experiment_table_counts_what_holds():
    from comparisons import experiment

    result = {
        "labels": ["align", "keep_out"],
        "solver": "x",
        "orders": [{"order": [0, 1], "label": "align > keep_out", "rows": [
            {"scenario": "a", "status": "ok", "holds": [True, False], "margins": [0.0, -0.2],
             "incidence_rad": None, "alignment_rad": 0.0},
            {"scenario": "b", "status": "ok", "holds": [True, True], "margins": [0.0, 0.4],
             "incidence_rad": None, "alignment_rad": 0.0},
            {"scenario": "c", "status": "failed"},
        ]}],
    }
    (line,) = experiment.tabulate(result)
    assert line["solved"] == 2 and line["scenarios"] == 3
    assert line["holds:align"] == 1.0 and line["holds:keep_out"] == 0.5
    assert line["keep_margin_rad.p50"] == pytest.approx(0.1)
    assert math.isnan(line["incidence_rad.p50"])


def test_the_side_by_side_section_counts_only_scenarios_every_candidate_expresses():
    from comparisons.report.markdown import peers_section

    def row(scenario, solver, outcome, amount=None):
        return {"scenario": scenario, "solver": solver, "seconds": 0.001,
                "verdict": {"outcome": outcome, "amount": amount, "level": 0,
                            "level_name": "0:align"}}

    rows = [row("a", "p", "agree"), row("a", "q", "worse", 0.25),
            row("b", "p", "tie"), row("b", "q", "unsupported"),
            row("c", "p", "agree"), row("c", "q", "agree"), row("c", "p/spaces", "worse", 1.0)]
    text = peers_section(rows, ["p", "q", "p/spaces"])
    assert "The 2 scenarios every candidate expresses" in text  # b: q cannot express it
    lines = {line.split(" | ")[0].strip("| "): line for line in text.splitlines()}
    assert lines["q"].startswith("| q | 1 | 1 |") and "0:align 0.25" in lines["q"]
    assert peers_section(rows, ["p"]) == ""


# --- the report's explanations (comparisons.report.explain) --------------------------------------


def explained_row(sid: str, solver: str, outcome: str, message: str = "",
                  details: dict | None = None, seconds: float = 1e-4, level_name: str = "",
                  amount: float | None = None, metrics: dict | None = None) -> dict:
    return {"scenario": sid, "solver": solver, "message": message, "seconds": seconds,
            "truth_seconds": 0.05, "disagreement": outcome == "worse",
            "severity": abs(amount or 0.0), "metrics": metrics or {},
            "verdict": {"outcome": outcome, "reason": "", "level": None,
                        "level_name": level_name, "amount": amount, "details": details or {}}}


def test_unsupported_reasons_are_counted_per_solver_with_their_values_folded():
    from comparisons.report import explain

    k = "power K = {} > 0: the module only maximises power (K = 0)"
    rows = [explained_row("a", "bsk", "unsupported", k.format(0.951)),
            explained_row("b", "bsk", "unsupported", k.format(1)),
            explained_row("c", "bsk", "unsupported", k.format("2.5e-3")),
            explained_row("d", "bsk", "unsupported", "priority order ('align',): no"),
            explained_row("e", "ana", "unsupported", "no closed form for ('keep_out', 'align')"),
            explained_row("f", "ana", "agree")]
    text = explain.unsupported_section(rows)
    lines = [line for line in text.splitlines() if line.startswith("| bsk") or
             line.startswith("| ana")]
    assert lines[0].startswith("| ana | 1 | no closed form")
    assert lines[1].startswith("| bsk | 3 | power K = x > x: the module only maximises power "
                               "(K = x) | power K = 0.951")
    assert lines[2].startswith("| bsk | 1 | priority order")
    assert len(lines) == 3
    assert explain.unsupported_section([explained_row("f", "ana", "agree")]) == ""


def test_ties_report_the_extra_slew_distribution_and_write_the_worst_as_scenario_files(tmp_path):
    from comparisons import generators
    from comparisons.campaign import scenario_ids
    from comparisons.report import explain
    from comparisons.scenario import Scenario

    scenarios = generators.random_scenarios(8, seed=3)
    ids = scenario_ids(scenarios)
    excess = [0.0, 2e-7, 3e-4, 0.01, 0.02, 0.3, 0.5, -0.1]  # rad
    spread = [0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0]
    rows = [explained_row(sid, "bsk", "tie", details={"slew_excess_rad": x,
                                                      "rounding_spread_rad": s},
                          metrics={"distance_to_truth_rad": abs(x) + 0.1})
            for sid, x, s in zip(ids, excess, spread, strict=True)]
    rows.append(explained_row(ids[0], "bsk/spaces", "tie"))  # arcs rows have no slew
    text = explain.ties_section(rows, tmp_path, dict(zip(ids, scenarios, strict=True)))
    line = next(x for x in text.splitlines() if x.startswith("| bsk | 8 |"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    median, p90, top = (float(c) for c in cells[2:5])
    assert median == pytest.approx(math.degrees(np.percentile(excess, 50)), rel=1e-2)
    assert p90 == pytest.approx(math.degrees(np.percentile(excess, 90)), rel=1e-2)
    assert top == pytest.approx(math.degrees(0.5), rel=1e-2)
    # equally near: |x| <= 1e-6 (2); within rounding: 3e-4 <= 1e-6 + 1e-3 (1); beyond: 5
    assert cells[5:] == ["2", "1", "5"]
    worst = [x for x in text.splitlines() if x.startswith("| bsk | 0")]
    assert len(worst) == explain.TIES_SHOWN
    assert worst[0].split(" | ")[1] == ids[6]  # 0.5 rad, the largest extra slew
    path = tmp_path / worst[0].rstrip(" |").rsplit(" | ", 1)[1]
    assert path.parent == tmp_path / "reproducers" / "bsk" / "ties"
    back = Scenario.load(path)
    assert back.name == ids[6] and back.requirements == scenarios[6].requirements
    assert explain.ties_section([explained_row("a", "bsk", "agree")]) == ""


def test_trades_name_the_level_given_at_and_the_level_gained_at():
    from comparisons.report import explain

    rows = [explained_row("a", "peer", "trade", level_name="1:power", amount=5e-13,
                          details={"gained": 2e-6, "gainedlevel_name": "tie-break"})]
    text = explain.trades_section(rows)
    assert "| peer | a | 1:power | 5e-13 | tie-break | 2e-06 |" in text
    assert explain.trades_section([explained_row("a", "peer", "tie")]) == ""


def test_seconds_per_scenario_leave_out_arcs_and_unsupported_rows():
    from comparisons.report import explain

    rows = [explained_row(f"{i}", "ana", "agree", seconds=s) for i, s in
            enumerate([1.0, 2.0, 3.0, 4.0, 5.0])]
    rows += [explained_row("9", "ana/spaces", "agree", seconds=100.0),
             explained_row("8", "ana", "unsupported", seconds=100.0)]
    text = explain.seconds_section(rows, "oracle")
    assert "| ana | 5 | 3 | 4.6 | 5 |" in text
    assert "| oracle (truth) | 5 | 0.05 | 0.05 | 0.05 |" in text  # one per scenario


def test_sources_are_described_in_words_with_their_scenario_counts():
    from comparisons import edge_cases
    from comparisons.campaign import default_spec
    from comparisons.report import explain

    lines = explain.source_lines(default_spec(3, 1, 2).to_dict())
    n_edge = len(edge_cases.library())
    assert lines == [
        "  - 3 random scenarios of the general family (seed 1): 3 scenarios",
        "  - 2 random scenarios of the paper's Section 3 problem (K = 0, cones about the Sun; "
        "seed 1): 2 scenarios",
        f"  - the edge-case library, each also in 4 generic frames: {n_edge * 5} scenarios",
    ]
    assert explain.describe_source("k_sweep", {"A": 1, "B": 2, "C": 3, "n": 5}) == (
        "5 values of K over [0, 1] at A = 1, B = 2, C = 3")
    assert explain.describe_source("edge_cases", {"stride": 6, "ulps": [1, -1]}) == (
        "the edge-case library (every 6th case), with each scenario's neighbours at +1, -1 ulp")


def test_a_campaign_row_times_its_own_scenario_and_the_kernels_load_before_the_timing(tmp_path):
    # the analytic solver solves a batch in one call; its rows carried the batch's mean, the
    # same number for every scenario of a chunk (and the kernels' load in a worker's first
    # one: a chunk now loads them, worker.load_kernels, before its timed calls)
    import subprocess
    import sys

    from comparisons.campaign import CampaignSpec, Source, run_campaign

    spec = CampaignSpec("t", (Source("random", {"n": 8, "seed": 5}),), ("analytic",),
                        truth="sampling", chunk_size=8)
    result = run_campaign(spec, tmp_path, workers=0)
    seconds = [r["seconds"] for r in result.records if r["solver"] == "analytic"]
    assert len(seconds) == 8 and all(s > 0 for s in seconds)
    assert len(set(seconds)) == 8
    probe = ("from comparisons.campaign import worker; from analytic import kernels; "
             "k = kernels.solve_aligned_serial; before = len(k.signatures); "
             "worker.load_kernels(); print(before, len(k.signatures))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          timeout=600)
    before, after = map(int, done.stdout.split())
    assert before == 0 and after > 0, done.stderr


def test_figure2_arrays_are_the_figure2_grid_without_its_scenario_objects():
    from comparisons import generators

    fast = figures.figure2_inputs(7, 5)
    slow = figures.scenario_inputs(generators.figure2_grid(7, 5))
    for name in ("BN", "h1_B", "hR1_N", "a_B", "sun_N", "K"):
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), rtol=0, atol=4e-16)
    np.testing.assert_allclose(figures.analytic_incidence(fast),
                               figures.analytic_incidence(generators.figure2_grid(7, 5)),
                               rtol=0, atol=1e-14)
