"""Timelines against independent truth: paper Eq. (23) and the event times
it implies for the gimbal sweep, dense sampling of the aligned circle, scipy rotations for the
gimbal, convergence orders of the finite differences against the exact rate, the certified
oracle and Basilisk step by step, and named-field errors for bad timeline files."""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar
from scipy.spatial.transform import Rotation

import analytic
from comparisons import metrics
from comparisons import timeline as T
from comparisons.errors import InputError
from comparisons.scenario import ArrayGeometry, Requirement, Scenario
from comparisons.timeline.output import markdown_section
from comparisons.timeline.plots import draw_timeline, keep_margins, plot_convergence, time_unit

DEG = math.pi / 180.0


def eq23(beta: np.ndarray, delta: float) -> np.ndarray:
    """Paper Eq. (23), the four cases as written (rad)."""
    h = math.pi / 2
    return np.select(
        [(beta <= h) & (delta < h - beta), (beta <= h) & (delta > beta + h),
         (beta > h) & (delta < beta - h), (beta > h) & (delta > 3 * h - beta)],
        [h - beta - delta, -h - beta + delta, -h + beta - delta, beta + delta - 3 * h], 0.0)


def dense_min_abs_power(h1_B, hR1_N, a_B, s_N, samples=4001):
    """min over the aligned circle of |a . RN s| by sampling, refined by a bounded scalar
    minimisation around the best sample (independent of analytic/)."""
    # an aligned attitude R0 with R0 hR1 = h1 (R0 maps N to R), then R0 turned about h1
    R0 = Rotation.align_vectors([h1_B], [hR1_N])[0].as_matrix()
    s0 = R0 @ s_N

    def f(psi):
        return abs(Rotation.from_rotvec(psi * h1_B).apply(s0) @ a_B)

    psi = np.linspace(-math.pi, math.pi, samples)
    best = psi[np.argmin([f(x) for x in psi])]
    step = psi[1] - psi[0]
    return minimize_scalar(f, bounds=(best - step, best + step), method="bounded",
                           options={"xatol": 1e-12}).fun


def _base(reqs, sigma=(0.0, 0.0, 0.0), array=None) -> Scenario:
    return Scenario("test", sigma, tuple(reqs), array)


def _align_power(s_N=(1.0, 0.0, 0.0), K=0.0):
    return [Requirement("align", (0.0, 0.0, 1.0), (0.0, 0.0, 1.0)),
            Requirement("power", (0.0, 1.0, 0.0), s_N, K=K)]


# --------------------------------------------------------------------------------- geometry


@settings(max_examples=30, deadline=None)
@given(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), st.floats(-2.0, 2.0), st.floats(-2.0, 2.0))
def test_gimbal_heading_matches_scipy_and_its_rate(th1, th2, r1, r2):
    g = T.Gimbal((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    h, dh = g.heading(np.array([[th1, th2]]), np.array([[r1, r2]]))
    # active rotations: first gimbal about x, then the rider about its own (rotated) y
    truth = (Rotation.from_rotvec([th1, 0, 0]) * Rotation.from_rotvec([0, th2, 0])).apply([0, 0, 1])
    assert np.allclose(h[0], truth, atol=1e-12)
    eps = 1e-6
    plus = (Rotation.from_rotvec([th1 + r1 * eps, 0, 0])
            * Rotation.from_rotvec([0, th2 + r2 * eps, 0])).apply([0, 0, 1])
    minus = (Rotation.from_rotvec([th1 - r1 * eps, 0, 0])
             * Rotation.from_rotvec([0, th2 - r2 * eps, 0])).apply([0, 0, 1])
    assert np.allclose(dh[0], (plus - minus) / (2 * eps), atol=1e-8)


def test_sampled_profile_interpolates_and_differentiates():
    t = np.linspace(0.0, 10.0, 201)
    phi = 0.3 * t
    s = np.stack([np.cos(phi), np.sin(phi), 0.2 + 0 * t], -1) * 3.0  # not unit on purpose
    tl = T.sampled_timeline("s", _base(_align_power()), t, s_N=s)
    H = tl.headings()
    assert np.allclose(H.s_N, s / np.linalg.norm(s, axis=1, keepdims=True), atol=1e-14)
    u = s / np.linalg.norm(s, axis=1, keepdims=True)
    du = np.stack([-np.sin(phi), np.cos(phi), 0 * t], -1) * 0.3 * 3.0 / np.linalg.norm(
        s, axis=1, keepdims=True)
    du -= u * np.sum(u * du, axis=1, keepdims=True)
    assert np.allclose(H.ds_N[5:-5], du[5:-5], atol=1e-5)
    assert np.allclose(H.dhR1_N, 0.0) and np.allclose(H.hR1_N, [0, 0, 1])


# --------------------------------------------------------------------------------- bad files


def _write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


SCENARIO = """
[attitude]
sigma_BN = [0.0, 0.0, 0.0]
[[requirements]]
kind = "align"
body_B = [0.0, 0.0, 1.0]
inertial_N = [0.0, 0.0, 1.0]
[[requirements]]
kind = "power"
body_B = [0.0, 1.0, 0.0]
inertial_N = [1.0, 0.0, 0.0]
"""

GOOD_CSV = "t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n1,1,0.1,0\n2,1,0.2,0\n"


@pytest.mark.parametrize("csv_text, field", [
    ("t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n2,1,0.1,0\n1,1,0.2,0\n", "timeline.t"),  # non-monotonic
    ("t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n0,1,0.1,0\n", "timeline.t"),  # repeated time
    ("t,s_N_x,s_N_y\n0,1,0\n1,1,0\n", "csv.columns"),  # partial group
    ("t,sun_x,s_N_y,s_N_z\n0,1,0,0\n1,1,0,0\n", "csv.columns"),  # unknown column
    ("s_N_x,s_N_y,s_N_z\n1,0,0\n1,0,0\n", "csv.columns"),  # no time
    ("t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n1,nan,0,0\n", "timeline.s_N[1]"),  # NaN
    ("t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n1,0,0,0\n", "timeline.s_N[1]"),  # zero vector
    ("t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n1,abc,0,0\n", "csv.s_N_x[1]"),  # not a number
    ("t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n1,1,0\n", "csv.row[1]"),  # short row
    ("t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n1,-1,0.01,0\n", "timeline.s_N[1]"),  # too coarse
    ("t,s_N_x,s_N_y,s_N_z\n0,1,0,0\n", "timeline.t"),  # one sample
    ("", "csv"),
])
def test_bad_csv_files_name_the_field(tmp_path, csv_text, field):
    _write(tmp_path, "samples.csv", csv_text)
    p = _write(tmp_path, "tl.toml", SCENARIO + '[timeline]\ncsv = "samples.csv"\n')
    with pytest.raises(InputError) as exc:
        T.load(p)
    assert exc.value.field == field, exc.value


@pytest.mark.parametrize("timeline_table, field", [
    ("", "timeline"),
    ('[timeline]\nt = [0, 1]\ns_N = [[1, 0, 0]]\n', "timeline.s_N"),  # wrong row count
    ('[timeline]\nt = [0, 1]\nbogus = 1\n', "timeline.bogus"),
    ('[timeline]\ns_N = [[1, 0, 0], [1, 0, 0]]\n', "timeline.t"),
    ('[timeline]\nt = [0, 1]\nh1_B = [[0, 0, 1], [0, 0, 1]]\ngimbal_angles = [[0, 0], [0, 0]]\n',
     "timeline.h1_B"),
    ('[timeline]\nt = [0, 1]\ngimbal_angles = [[0, 0], [0, "x"]]\n', "timeline.gimbal_angles"),
    ('[timeline]\nt = [0, 1]\nslew_threshold = -1\n', "slew_threshold"),
    ('[timeline]\ngenerator = "nope"\n', "timeline.generator"),
    ('[timeline]\ngenerator = "gimbal_sweep"\n', "attitude"),
    ('[timeline]\ncsv = "missing.csv"\n', "timeline.csv"),
])
def test_bad_toml_timelines_name_the_field(tmp_path, timeline_table, field):
    p = _write(tmp_path, "tl.toml", SCENARIO + timeline_table)
    with pytest.raises(InputError) as exc:
        T.load(p)
    assert exc.value.field == field, exc.value


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e200, 1e300])
def test_sampled_vectors_of_extreme_magnitude_normalise(scale):
    t = np.linspace(0.0, 1.0, 5)
    s = np.tile([3.0, 4.0, 0.0], (5, 1)) * scale
    H = T.sampled_timeline("s", _base(_align_power()), t, s_N=s).headings()
    assert np.allclose(H.s_N, [0.6, 0.8, 0.0], atol=1e-15)


def test_sampled_vectors_given_as_text_are_input_errors():
    with pytest.raises(InputError) as exc:
        T.sampled_timeline("s", _base(_align_power()), [0.0, 1.0],
                           s_N=[["1", "0", "0"], ["1", "0", "0"]])
    assert exc.value.field == "s_N"


def test_power_first_order_and_bad_generator_parameters_are_input_errors(tmp_path):
    power_first = [Requirement("power", (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)),
                   Requirement("align", (0.0, 0.0, 1.0), (0.0, 0.0, 1.0))]
    with pytest.raises(InputError) as exc:
        T.sampled_timeline("x", _base(power_first), [0.0, 1.0])
    assert exc.value.field == "requirements"
    p = _write(tmp_path, "g.toml", '[timeline]\ngenerator = "gimbal_sweep"\n'
               '[timeline.parameters]\nwobble = 3\n')
    with pytest.raises(InputError) as exc:
        T.load(p)
    assert exc.value.field == "timeline.parameters"
    with pytest.raises(InputError) as exc:
        T.load(tmp_path / "nothing.txt")
    assert exc.value.field == "path"


def test_csv_and_inline_files_give_the_same_timeline(tmp_path):
    _write(tmp_path, "samples.csv", GOOD_CSV)
    a = T.load(_write(tmp_path, "a.toml", SCENARIO + '[timeline]\ncsv = "samples.csv"\n'))
    b = T.load(_write(tmp_path, "b.toml", SCENARIO + '[timeline]\nt = [0, 1, 2]\n'
                      's_N = [[1, 0, 0], [1, 0.1, 0], [1, 0.2, 0]]\n'))
    x = np.linspace(0.0, 2.0, 7)
    assert np.allclose(a.headings(x).s_N, b.headings(x).s_N, atol=1e-15)
    assert np.allclose(a.headings().s_N[2], np.array([1, 0.2, 0]) / math.hypot(1, 0.2))


# --------------------------------------------------------------------------------- references


@pytest.fixture(scope="module")
def sweep():
    tl = T.gimbal_sweep(n=121, seconds=120.0, delta=20 * DEG, sweep=40 * DEG)
    return tl, T.analytic_timeline(tl)


def test_gimbal_sweep_incidence_is_eq23_at_every_step(sweep):
    tl, ref = sweep
    H = tl.headings()
    beta = np.arccos(np.clip(H.h1_B @ np.array([0.0, 1.0, 0.0]), -1, 1))
    assert np.allclose(ref.gamma, eq23(beta, 20 * DEG), atol=1e-9)
    for k in (0, 30, 60, 90):
        truth = dense_min_abs_power(H.h1_B[k], H.hR1_N[k], np.array([0, 1.0, 0]), H.s_N[k])
        assert abs(math.sin(ref.gamma[k]) - truth) < 1e-7
    assert np.max(ref.violation[:, 0]) < 1e-14  # the alignment holds exactly


def test_gimbal_sweep_reports_split_and_merge_at_the_eq23_times(sweep):
    tl, ref = sweep
    # |beta - pi/2| = delta: -sweep cos(pi t / T) = -+delta
    t_split = 120.0 / math.pi * math.acos(20.0 / 40.0)
    t_merge = 120.0 / math.pi * math.acos(-20.0 / 40.0)
    first_after = lambda t0: float(tl.t[np.searchsorted(tl.t, t0)])  # noqa: E731
    kinds = {e.kind: e.t for e in ref.events if e.kind in ("split", "merge")}
    assert kinds == {"split": first_after(t_split), "merge": first_after(t_merge)}
    assert any(e.kind == "tie" and e.t == kinds["split"] for e in ref.events)
    assert set(ref.components) == {1, 2}


def test_rates_converge_at_the_stencil_orders(sweep):
    tl, ref = sweep
    # the exact rate is unbounded only at the tangencies, samples t = 40 and 80 s here
    assert list(tl.t[~ref.rate_exact]) == [40.0, 80.0]
    h = 0.05
    for order, expected in ((2, 4.0), (4, 16.0)):
        err = T.rate_convergence(tl, ref, h, order, halvings=2)
        ratios = np.array(err[:-1]) / np.array(err[1:])
        assert np.all(np.abs(ratios / expected - 1.0) < 0.3), (order, err)
    # the acceleration (order-4 differences of the exact rate): Richardson ratios near 16
    smooth = np.r_[5:35, 45:75, 85:115]  # away from the tangencies at 40 and 80 s
    d = [T.analytic_timeline(tl, h).domega_RN_N[smooth] for h in (0.04, 0.02, 0.01)]
    r = np.max(np.abs(d[0] - d[1])) / np.max(np.abs(d[1] - d[2]))
    assert 12.0 < r < 20.0, r


def test_psyche_spiral_rates_converge_and_oracle_agrees():
    tl = T.psyche_spiral(n=41, days=20.0)
    ref = T.analytic_timeline(tl)
    h = float(np.diff(tl.t).min()) * 0.1
    err = T.rate_convergence(tl, ref, h, 4, halvings=2)
    assert err[0] / err[1] > 12 and err[1] / err[2] > 12, err
    assert set(np.unique(ref.active)) <= {0, 1, 2}
    checks = T.oracle_timeline(ref, stride=20)
    assert [c.outcome for c in checks] == ["agree"] * len(checks)
    assert all(c.certified for c in checks)


def _sun_circle_timeline(plane: bool, n: int = 181) -> T.Timeline:
    """The Sun turning once: about hR1 at 60 deg (plane False), or in a plane through hR1."""
    t = np.linspace(0.0, 360.0, n)
    phi = t * DEG
    if plane:
        s = np.stack([np.sin(phi), 0 * phi, np.cos(phi)], -1)
    else:
        s = np.stack([np.sin(60 * DEG) * np.cos(phi), np.sin(60 * DEG) * np.sin(phi),
                      np.cos(60 * DEG) + 0 * phi], -1)
    base = _base(_align_power(tuple(s[0])), array=ArrayGeometry((0.0, 0.0, 1.0), 3.0))
    return T.sampled_timeline("sun", base, t, s_N=s)


def test_psi_is_continuous_across_the_wrap():
    ref = T.analytic_timeline(_sun_circle_timeline(plane=False))
    assert np.max(np.abs(np.diff(ref.psi))) < 3 * DEG
    assert abs(abs(ref.psi[-1] - ref.psi[0]) - 2 * math.pi) < 1e-6  # one full turn
    wrapped = np.angle(np.exp(1j * ref.psi))
    assert np.max(np.abs(np.diff(wrapped))) > math.pi  # the raw angle does cross +-pi
    assert np.max(ref.slew[1:]) < 3 * DEG
    assert not [e for e in ref.events if e.kind in ("jump", "branch_switch")]


def test_array_angle_is_continuous_across_the_wrap_and_sun_along_the_thrust():
    tl = _sun_circle_timeline(plane=True)
    ref = T.analytic_timeline(tl)
    # the Sun turns once in the plane through hR1; the array follows it once about a
    assert abs(abs(ref.alpha[-1] - ref.alpha[0]) - 2 * math.pi) < 1e-6
    assert np.max(np.abs(np.diff(ref.alpha))) < 3 * DEG
    # the normal sees the Sun at every step (gamma = 0, beta = pi/2)
    a, b = np.array([0, 1.0, 0]), np.array([0, 0, 1.0])
    n_B = np.cos(ref.alpha)[:, None] * b + np.sin(ref.alpha)[:, None] * np.cross(a, b)
    s_R = np.einsum("nij,nj->ni", ref.RN, tl.headings().s_N)
    assert np.allclose(np.sum(n_B * s_R, axis=1), 1.0, atol=1e-9)
    # at phi = 0, 180 deg the Sun is along h1 (f constant on the circle): finite, no jump
    assert np.all(np.isfinite(ref.omega_RN_N)) and np.all(np.isfinite(ref.domega_RN_N))
    assert np.max(ref.slew[1:]) < 3 * DEG


def test_singular_request_antiparallel_to_the_base_thrust_axis():
    # hR1 passes through -z_N, anti-parallel to h1 at the base attitude (Eq. 7 undefined)
    t = np.linspace(0.0, 60.0, 61)
    phi = (150.0 + t) * DEG
    hR = np.stack([np.sin(phi), 0 * phi, np.cos(phi)], -1)
    base = _base(_align_power((0.0, 1.0, 0.3)))
    tl = T.sampled_timeline("anti", base, t, hR1_N=hR)
    assert np.any(np.abs(tl.headings().hR1_N @ [0, 0, 1.0] + 1.0) < 1e-12)
    ref = T.analytic_timeline(tl)
    assert np.all(np.isfinite(ref.RN)) and np.max(ref.slew[1:]) < 2 * DEG
    assert np.max(ref.violation[:, 0]) < 1e-14
    fd = T.fd_omega(tl, ref, 1e-3, 4, np.arange(3, 58))
    assert np.allclose(fd, ref.omega_RN_N[3:58], atol=1e-8)


def test_keep_out_flip_is_a_reported_branch_switch_and_the_oracle_agrees():
    tl = T.load("keep-out-flip")
    ref = T.analytic_timeline(tl)
    # the radiator cosines at the two antipodal attitudes are +-sin(theta2 - 5 deg), theta2 =
    # -20 + 0.4 t deg: the preferred attitude changes at t = 62.5 s (first sample 65 s)
    switches = [e for e in ref.events if e.kind == "branch_switch"]
    assert [(e.t, e.level) for e in switches] == [(65.0, 1)]
    jumps = [e for e in ref.events if e.kind == "jump"]
    assert [e.t for e in jumps] == [65.0] and abs(jumps[0].value - math.pi) < 1e-9
    margins = keep_margins(ref)["2:keep_out radiator"]
    assert np.all(margins < 0)  # violated at every step; the smaller violation is kept
    checks = T.oracle_timeline(ref, steps=[12, 13, 14])
    assert [c.outcome for c in checks] == ["agree"] * 3
    assert all(c.certified for c in checks)


# --------------------------------------------------------------------------------- Basilisk


@pytest.mark.basilisk
def test_basilisk_step_by_step_and_its_first_order_rates():
    pytest.importorskip("Basilisk")
    errors = []
    for n in (41, 81):
        tl = T.gimbal_sweep(n=n, seconds=200.0)
        ref = T.analytic_timeline(tl)
        run = T.basilisk_timeline(ref)
        assert not run.reason
        assert [c.outcome for c in run.checks] == ["agree"] * n
        assert max(c.distance_rad for c in run.checks) < 1e-9
        # solarArrayReference's angle: Eq. (40) by arccos, accurate to about sqrt(eps)
        assert max(c.alpha_error for c in run.checks) < 1e-7
        smooth = (tl.t > 0) & (tl.t <= 50.0)  # before the split at 66.7 s
        errors.append(np.max(np.linalg.norm(run.omega_RN_N[smooth]
                                            - ref.omega_RN_N[smooth], axis=1)))
    assert 1.6 < errors[0] / errors[1] < 2.4, errors  # backward difference: order 1


@pytest.mark.basilisk
def test_basilisk_keeps_the_nearest_branch_at_the_keep_out_switch():
    # a finding, not a wish: a2Hat_B does not make the module leave the nearer attitude
    pytest.importorskip("Basilisk")
    ref = T.analytic_timeline(T.load("keep-out-flip"))
    run = T.basilisk_timeline(ref)
    assert [c.t for c in run.checks if c.outcome == "worse"] == [0.0, 65.0]
    assert all(c.outcome == "agree" for c in run.checks if c.t not in (0.0, 65.0))


@pytest.mark.basilisk
def test_timeline_exits_one_when_basilisk_is_worse_as_a_campaign_does(tmp_path, capsys):
    # keep-out-flip: Basilisk keeps the nearer attitude against the keep-out, worse at two
    # steps; the command exited 0 on them
    pytest.importorskip("Basilisk")
    root = argparse.ArgumentParser()
    T.add_parser(root.add_subparsers(dest="command"))
    args = ["timeline", "keep-out-flip", "--oracle-stride", "0", "--out", str(tmp_path)]
    assert T.run(root.parse_args(args)) == 1
    assert "2 disagreements (oracle 0, basilisk 2)" in capsys.readouterr().out
    assert T.run(root.parse_args([*args, "--no-basilisk"])) == 0
    assert "0 disagreements (oracle 0, basilisk 0)" in capsys.readouterr().out


def test_basilisk_reports_orders_it_cannot_express():
    pytest.importorskip("Basilisk")
    tl = T.gimbal_sweep(n=5, K=0.1)
    run = T.basilisk_timeline(T.analytic_timeline(tl))
    assert "K" in run.reason and not run.checks


# --------------------------------------------------------------------------------- outputs


def test_results_markdown_plots_and_cli(tmp_path):
    tl = T.load("keep-out-flip")
    result = T.run_timeline(tl, oracle_stride=None, basilisk=False)
    rows = T.rows(result)
    assert len(rows) == len(tl.t)
    assert {"branch_switch", "jump"} <= set(rows[13]["events"])
    assert all(not r["events"] for i, r in enumerate(rows) if i != 13)
    jl = T.write_jsonl(result, tmp_path / "r.jsonl")
    back = [json.loads(x) for x in jl.read_text().splitlines()]
    assert [r["t"] for r in back] == list(tl.t)
    text = T.write_csv(result, tmp_path / "r.csv").read_text().splitlines()
    assert text[0].startswith("t,") and len(text) == len(tl.t) + 1
    md = markdown_section(result, tmp_path)
    assert "| 65 | 13 | branch_switch | 1 |" in md
    for png in ("timeline-keep-out-flip.png", "convergence-keep-out-flip.png"):
        assert (tmp_path / png).stat().st_size > 10_000 and f"({png})" in md

    root = argparse.ArgumentParser()
    T.add_parser(root.add_subparsers(dest="command"))
    args = root.parse_args(["timeline", "gimbal-sweep", "--out", str(tmp_path / "cli"),
                            "--oracle-stride", "0", "--no-basilisk"])
    assert T.run(args) == 0
    assert (tmp_path / "cli" / "timeline.md").exists()
    bad = root.parse_args(["timeline", str(tmp_path / "r.csv"), "--oracle-stride", "0"])
    with pytest.raises(InputError):
        T.run(bad)


def test_convergence_plot_of_exact_rates_has_no_log_of_zero(tmp_path):
    # errors of exactly 0 (a timeline the finite differences get exact) cannot go on a log
    # axis: the plot says so instead of warning and drawing nothing
    tl = T.load("keep-out-flip")
    result = T.run_timeline(tl, oracle_stride=None, basilisk=False)
    zero = dataclasses.replace(result, convergence={2: [0.0, 0.0, 0.0], 4: [0.0, 0.0, 0.0]})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        path = plot_convergence(zero, tmp_path / "c.png")
        some = dataclasses.replace(result, convergence={2: [0.0, 1e-6, 2.5e-7]})
        plot_convergence(some, tmp_path / "d.png")
    assert path.stat().st_size > 5_000 and (tmp_path / "d.png").stat().st_size > 5_000


@pytest.mark.parametrize(("span_s", "unit"), [(100.0, "s"), (600.0, "s"), (3600.0, "min"),
                                               (86400.0, "h"), (5.2e6, "days")])
def test_time_axis_unit_follows_the_span(span_s, unit):
    # a 60-day timeline was drawn in units of 1e6 s
    name, size = time_unit(span_s)
    assert name == unit and 1.0 <= span_s / size <= 600.0


def test_timeline_plot_draws_round_off_flat_and_shades_violated_margins():
    # keep-out-flip: the incidence is 0 to round-off (7e-15 deg) and the radiator's keep-out
    # margin is negative throughout
    import matplotlib.pyplot as plt

    result = T.run_timeline(T.load("keep-out-flip"), oracle_stride=None, basilisk=False)
    fig = draw_timeline(result)
    incidence, margin = fig.axes[0], fig.axes[1]
    gamma_deg = np.degrees(result.reference.gamma)
    assert np.ptp(gamma_deg) < 1e-10
    lo, hi = incidence.get_ylim()
    assert hi - lo >= 1.0 and lo < gamma_deg.min() <= gamma_deg.max() < hi
    assert any("constant to round-off" in t.get_text() for t in incidence.texts)
    m_deg = np.degrees(next(iter(keep_margins(result.reference).values())))
    assert (m_deg < 0).all()
    shaded = [c for c in margin.collections if "violated" in c.get_label()]
    assert shaded
    ys = np.concatenate([p.vertices[:, 1] for c in shaded for p in c.get_paths()])
    assert ys.max() <= 1e-9 and ys.min() == pytest.approx(m_deg.min())
    assert fig.axes[-1].get_xlabel() == "t (s)"
    plt.close(fig)


def test_timeline_plot_clips_no_point_of_any_panel():
    # the flat axis of a constant analytic rate must not hide Basilisk's rates (up to 4.6 rad/s
    # here, its differences across the branch switch)
    import matplotlib.pyplot as plt

    pytest.importorskip("Basilisk")
    fig = draw_timeline(T.run_timeline(T.load("keep-out-flip"), oracle_stride=None))
    for ax in fig.axes:
        lo, hi = ax.get_ylim()
        for line in ax.get_lines():
            if line.get_transform() == ax.transData:
                y = np.asarray(line.get_ydata(), dtype=float)
                assert ((lo <= y) & (y <= hi)).all(), (ax.get_ylabel(), line.get_label())
    plt.close(fig)


@pytest.mark.parametrize("name", ["keep-out-flip", "gimbal-sweep"])
def test_timeline_legends_cover_no_data_point(name):
    import matplotlib.pyplot as plt

    fig = draw_timeline(T.run_timeline(T.load(name), oracle_stride=None, basilisk=False))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        box = legend.get_window_extent(renderer)
        # the data lines (event lines and the zero line span the axes: any legend meets them)
        x, y = np.concatenate([ax.transData.transform(line.get_xydata())
                               for line in ax.get_lines()
                               if line.get_transform() == ax.transData]).T
        inside = (box.x0 < x) & (x < box.x1) & (box.y0 < y) & (y < box.y1)
        assert not inside.any(), ax.get_ylabel()
    plt.close(fig)


def test_sun_across_the_drive_axis_holds_then_flips_the_array():
    # drive axis = thrust axis, Sun through the request at the middle sample: the Sun lies
    # along the drive axis there (alpha undefined, held), and the array must turn by pi
    t = np.linspace(0.0, 20.0, 21)
    phi = (t - 10.0) * DEG
    s = np.stack([np.sin(phi), 0 * phi, np.cos(phi)], -1)
    reqs = [Requirement("align", (0.0, 0.0, 1.0), (0.0, 0.0, 1.0)),
            Requirement("power", (0.0, 0.0, 1.0), tuple(s[0]))]
    tl = T.sampled_timeline("along", _base(reqs, array=ArrayGeometry((1.0, 0.0, 0.0), 0.5)),
                            t, s_N=s)
    ref = T.analytic_timeline(tl)
    from analytic.array import ArrayFlag

    assert T.SUN_ALONG_AXIS_FLAG == ArrayFlag.SUN_ALONG_AXIS
    assert np.all(np.isfinite(ref.alpha)) and ref.alpha[10] == ref.alpha[9]
    flips = [e for e in ref.events if e.kind == "array_jump"]
    assert [e.step for e in flips] == [11] and abs(flips[0].value - math.pi) < 1e-9
    assert np.max(ref.slew[1:]) < 1e-12  # f is constant on the circle: the attitude stays
    checks = T.oracle_timeline(ref, steps=[10])
    assert checks[0].outcome in ("agree", "tie")


def test_desired_sun_angle_keeps_its_branch_and_eq42():
    # Eq. (42): cos(sigma) = cos(gamma) cos(epsilon); the normal sees the Sun at sigma
    tl0 = T.gimbal_sweep(n=61, seconds=60.0)
    base = tl0.base
    sigma = 25 * DEG
    base = Scenario(base.name, base.sigma_BN, base.requirements,
                    ArrayGeometry((0.0, 0.0, 1.0), 0.0, sigma))
    tl = dataclasses.replace(tl0, base=base)
    ref = T.analytic_timeline(tl)
    a, b = np.array([0, 1.0, 0]), np.array([0, 0, 1.0])
    n_B = np.cos(ref.alpha)[:, None] * b + np.sin(ref.alpha)[:, None] * np.cross(a, b)
    s_R = np.einsum("nij,nj->ni", ref.RN, tl.headings().s_N)
    ok = ref.gamma <= sigma
    assert ok.sum() > 10
    assert np.allclose(np.arccos(np.clip(np.sum(n_B * s_R, 1), -1, 1))[ok], sigma, atol=1e-9)
    assert np.max(np.abs(np.diff(ref.alpha))) < 0.2


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_exact_rate_matches_finite_differences_on_random_timelines(seed):
    # random requirements and smooth random motions of hR1, h1 and the Sun; every kind of
    # active condition (free, boundary, extremum) occurs over the examples
    rng = np.random.default_rng(seed)

    def vec():
        return tuple(rng.normal(size=3))

    # K = 0 (two points) or K >= 1e-3: the stencil (+-2 h, h = 1e-4 s) must move the attitude
    # far less than the power level's arcs are wide. With K = 7e-5 (seed 164) the arcs were
    # 1.4e-4 rad wide, and h = 1e-3 s at 0.14 rad/s crossed them: the difference missed the
    # exact rate by 16 %, while h = 1e-4 s matched it to 4e-12 rad/s.
    reqs = [Requirement("align", vec(), vec()),
            Requirement("power", vec(), vec(),
                        K=float(rng.choice([0.0, rng.uniform(1e-3, 0.5)])))]
    if rng.random() < 0.6:
        axis = reqs[1].inertial_N if rng.random() < 0.5 else vec()
        reqs.append(Requirement(str(rng.choice(["keep_out", "keep_in"])), vec(), axis,
                                theta=float(rng.uniform(0.3, 2.8))))
    base = Scenario("random", tuple(rng.normal(size=3) * 0.3), tuple(reqs))
    c = rng.normal(size=(3, 3, 3)) * 0.3
    start = [reqs[0].inertial_N, reqs[0].body_B, reqs[1].inertial_N]

    def vectors(t):
        return tuple(np.asarray(start[i]) + np.stack(
            [c[i, j, 0] * np.sin(0.3 * t + c[i, j, 1]) + 0.05 * c[i, j, 2] * t
             for j in range(3)], -1) for i in range(3))

    tl = T.Timeline("random", base, np.linspace(0.0, 20.0, 41),
                    T.complex_step_profile(vectors), T.sun_signs(base))
    ref = T.analytic_timeline(tl)
    near = {k + d for e in ref.events for k in (e.step,) for d in (-1, 0, 1)}
    steps = np.array([k for k in range(1, 40) if ref.rate_exact[k] and k not in near])
    if len(steps) == 0:
        return
    fd = T.fd_omega(tl, ref, 1e-4, 4, steps)
    w = np.linalg.norm(ref.omega_RN_N[steps], axis=1)
    assert np.all(np.linalg.norm(fd - ref.omega_RN_N[steps], axis=1) <= 1e-6 * (1 + w))


@pytest.mark.parametrize("tl", [T.psyche_spiral(n=31, days=30.0), T.gimbal_sweep(n=61)],
                         ids=["psyche", "sweep"])
def test_policy_equals_the_analytic_tie_break_followed_step_by_step(tl):
    # one analytic.reference per step with the previous reference as the current attitude:
    # the contract's tie-break applied sequentially is the continuity policy
    ref = T.analytic_timeline(tl)
    H = tl.headings()
    first_tie = min((e.step for e in ref.events if e.kind == "tie"), default=len(tl.t))
    prev = tl.base.BN
    for k in range(first_tie):
        reqs = [analytic.Align(H.h1_B[k], H.hR1_N[k])]
        for j, r in enumerate(tl.base.requirements[1:], start=1):
            v = tl.sun_signs[j] * H.s_N[k] if tl.sun_signs[j] else np.asarray(r.inertial_N)
            reqs.append(analytic.Power(r.body_B, v, r.K) if r.kind == "power" else
                        (analytic.KeepOut if r.kind == "keep_out" else analytic.KeepIn)(
                            r.body_B, v, r.theta))
        prev = analytic.reference(prev, reqs).RN
        assert metrics.attitude_distance(prev, ref.RN[k]) < 1e-9, k


def test_gimbal_csv_in_degrees_equals_radians(tmp_path):
    rows = [(t, 0.0, -20.0 + 2.0 * t) for t in range(6)]
    deg = "t,gimbal1_deg,gimbal2_deg\n" + "".join(f"{a},{b},{c}\n" for a, b, c in rows)
    rad = "t,gimbal1,gimbal2\n" + "".join(f"{a},{math.radians(b)!r},{math.radians(c)!r}\n"
                                          for a, b, c in rows)
    _write(tmp_path, "deg.csv", deg)
    _write(tmp_path, "rad.csv", rad)
    gimbal = '[timeline.gimbal]\naxis1_B = [1, 0, 0]\naxis2_B = [0, 1, 0]\n'
    a = T.load(_write(tmp_path, "a.toml", SCENARIO + '[timeline]\ncsv = "deg.csv"\n' + gimbal))
    b = T.load(_write(tmp_path, "b.toml", SCENARIO + '[timeline]\ncsv = "rad.csv"\n' + gimbal))
    # h1 = Rot(y, theta2) z at the samples
    th2 = np.radians([-20.0 + 2.0 * t for t in range(6)])
    truth = np.stack([np.sin(th2), 0 * th2, np.cos(th2)], -1)
    assert np.allclose(a.headings().h1_B, truth, atol=1e-14)
    assert np.allclose(b.headings().h1_B, truth, atol=1e-14)
    _write(tmp_path, "both.csv",
           "t,gimbal1,gimbal2,gimbal1_deg,gimbal2_deg\n0,0,0,0,0\n1,0,0,0,0\n")
    with pytest.raises(InputError) as exc:
        T.load(_write(tmp_path, "c.toml", SCENARIO + '[timeline]\ncsv = "both.csv"\n' + gimbal))
    assert exc.value.field == "csv.columns"
    for bad_n in (1, -3, 2.5):
        with pytest.raises(InputError) as exc:
            T.gimbal_sweep(n=bad_n)
        assert exc.value.field == "n"


def test_acceleration_matches_differences_along_the_trajectory():
    # central differences of the exact rate across samples (a different method and step):
    # their error against domega_RN_N falls by about 4 when the sample step halves
    errors = []
    for n in (201, 401, 801):
        tl = T.gimbal_sweep(n=n, seconds=200.0)
        ref = T.analytic_timeline(tl)
        dt = tl.t[1] - tl.t[0]
        cd = (ref.omega_RN_N[2:] - ref.omega_RN_N[:-2]) / (2 * dt)
        tt = tl.t[1:-1]
        smooth = ((tt > 5) & (tt < 55)) | ((tt > 80) & (tt < 120)) | ((tt > 145) & (tt < 195))
        errors.append(np.max(np.linalg.norm(cd[smooth] - ref.domega_RN_N[1:-1][smooth],
                                            axis=1)))
    assert 3.0 < errors[0] / errors[1] < 5.0 and 3.0 < errors[1] / errors[2] < 5.0, errors


def test_rate_is_unbounded_like_an_inverse_square_root_after_the_split():
    # near the plateau edge of Figure 2 the two roots of Eq. (17) separate like
    # sqrt(t - t_split), so |omega_RN| ~ (t - t_split)^(-1/2)
    tl = T.gimbal_sweep(n=4001, seconds=200.0)
    ref = T.analytic_timeline(tl)
    dt = tl.t - 200.0 / math.pi * math.acos(0.5)
    after = (dt > 0.0) & (dt < 1.0) & ref.rate_exact
    w = np.linalg.norm(ref.omega_RN_N, axis=1)
    slope = np.polyfit(np.log(dt[after]), np.log(w[after]), 1)[0]
    assert abs(slope + 0.5) < 0.03, slope
    assert w[(dt > -1.0) & (dt < 0.0)].max() < 0.02  # bounded before: one smooth solution


def test_the_verdict_panel_has_a_row_for_every_outcome():
    # a step judged with an outcome the panel has no row for would raise in draw_timeline
    from comparisons import verdict
    from comparisons.timeline import plots

    assert sorted(plots.OUTCOME_ROWS) == sorted(verdict.OUTCOMES)


def test_sampled_attitudes_and_the_reported_rate_each_follow_their_stated_rule():
    # The samples follow the branch policy (the optimum nearest the previous sample), the
    # reported rate the continuous rule at each sample (free: omega . h1 = 0). The rate the
    # samples follow, a three-point difference across them, differs from the reported one
    # about the thrust axis at first order in the sample step (both rules keep the alignment);
    # across it only by the difference's own error, second order.
    about, across = [], []
    for n in (81, 161, 321):
        ref = T.analytic_timeline(T.psyche_spiral(n=n, days=40.0))
        steps = T.free_steps(ref)
        assert len(steps) > n // 2
        diff = T.sample_rate(ref.t, ref.RN)[steps] - ref.omega_RN_N[steps]
        h1_N = np.einsum("nji,nj->ni", ref.RN[steps], ref.headings.h1_B[steps])
        along = np.sum(diff * h1_N, -1)
        about.append(float(np.max(np.abs(along))))
        across.append(float(np.max(np.linalg.norm(diff - along[:, None] * h1_N, axis=-1))))
        assert T.sample_rate_gap(ref)[0] == pytest.approx(about[-1], rel=1e-12)
    for a, b in itertools.pairwise(about):
        assert 1.7 < a / b < 2.3, about
    for a, b in itertools.pairwise(across):
        assert 3.5 < a / b < 4.5, across
    # That the reported rate is the continuous rule's (finite differences of the locked
    # reference converge to it at their stencils' orders): test_rates_converge_at_the_stencil_
    # orders and test_psyche_spiral_rates_converge_and_oracle_agrees.
