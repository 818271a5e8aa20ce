"""The compiled kernels (analytic.kernels) against the numpy path, and solution spaces by sampling.

The numpy path is the reference implementation here: both paths must agree on every output, on
random scenarios and on the edge-case library.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import analytic as an
from analytic.alignment import perpendicular
from analytic.arcs import ArcSet, band_half_widths
from analytic.choice import nearest_psi, refine, solution_space
from analytic.coefficients import circle_coefficients
from analytic.reference import Case, _reference
from conftest import random_dcms, random_units


def _random_problem(rng, n):
    a = random_units(rng, n)
    reqs = [an.Align(random_units(rng, n), random_units(rng, n)),
            an.Power(a, random_units(rng, n), rng.choice([0.0, 0.1, 0.5, 1.0], n)),
            an.KeepOut(random_units(rng, n), random_units(rng, n), rng.uniform(0, np.pi, n)),
            an.KeepIn(random_units(rng, n), random_units(rng, n), rng.uniform(0, np.pi, n))]
    array = an.ArrayGeometry(perpendicular(a), rng.uniform(-3, 3, n), rng.uniform(0, 1.5, n))
    return random_dcms(rng, n), reqs, array


def _levels(reqs):
    """(u_B, v_N, lo, hi) per requirement, unit vectors, as reference solves them."""
    out = []
    for r in reqs:
        u = np.asarray(r.u_B, float)
        v = np.asarray(r.v_N, float)
        if r.kind == "align":
            lo = hi = 1.0
        elif r.kind == "power":
            lo, hi = -np.asarray(r.K, float), np.asarray(r.K, float)
        elif r.kind == "keep_in":
            lo, hi = np.cos(r.theta), 2.0
        else:
            lo, hi = -2.0, np.cos(r.theta)
        out.append((u / np.linalg.norm(u, axis=-1, keepdims=True),
                    v / np.linalg.norm(v, axis=-1, keepdims=True), lo, hi))
    return out


def _conditioning(ref, BN, h1_B):
    """1 / amplitude of trace(PRV(h1, psi) DN BN^T) in psi: how much rounding moves the
    tie-break's psi (large when every aligned attitude is about as near as the others)."""
    M = ref.DN @ np.swapaxes(BN, -1, -2)
    hMh = np.einsum("...i,...ij,...j->...", h1_B, M, h1_B)
    w = np.einsum("...i,...i->...", h1_B, np.stack([M[..., 1, 2] - M[..., 2, 1],
                                                     M[..., 2, 0] - M[..., 0, 2],
                                                     M[..., 0, 1] - M[..., 1, 0]], -1))
    return 1.0 / np.maximum(np.hypot(np.trace(M, axis1=-2, axis2=-1) - hMh, w), 1e-300)


def _subset(ref, mask):
    def pick(x):
        return x if x is None or np.ndim(x) == 0 else x[mask]
    return type(ref)(**{k: (tuple(S.take(np.flatnonzero(mask)) for S in v) if k == "spaces"
                            else v if k == "kinds" else pick(v))
                        for k, v in vars(ref).items()})


def _boundary_gap(ref, BN, h1_B, levels, i, j):
    """How far level j of scenario i is from a change of band shape (a2 = 0, a1 = pi, a1 = a2)."""
    u, v, lo, hi = levels[j]
    h = np.broadcast_to(h1_B, (len(BN), 3))[i]
    m, p, q = circle_coefficients(np.broadcast_to(u, (len(BN), 3))[i],
                                  np.broadcast_to(v, (len(BN), 3))[i], h, ref.DN[i])
    a1, a2, _ = band_half_widths(m, np.hypot(p, q), np.broadcast_to(lo, len(BN))[i],
                                 np.broadcast_to(hi, len(BN))[i])
    return min(a2, np.pi - a1, a1 - a2)


def _assert_same(fast, slow, BN, h1_B, levels, strict=True) -> int:
    """Both paths agree; returns how many scenarios have different attitudes of equal
    violations (exact ties broken differently, tangencies; strict=False also allows the
    ill-conditioned near-degenerate geometry of the edge-case library, where psi moves by
    rounding / r)."""
    cond = np.minimum(_conditioning(slow, BN, h1_B), 1e6)
    tol = 1e-12 * (1.0 + cond)
    gap = np.abs(fast.RN - slow.RN).max(axis=(-2, -1))
    far = gap > tol
    # An exact tie (equal violations, equal slew) may be broken differently by rounding, and at
    # a tangency (a double root of Eq. 17) the roots move by sqrt(rounding) ~ 1e-8.
    def slew(ref):
        return np.trace(ref.RN[far] @ np.swapaxes(BN[far], -1, -2), axis1=-2, axis2=-1)
    assert np.all(np.abs(fast.violation[far] - slow.violation[far]) <= 1e-12)
    if strict:
        assert np.all((np.abs(slew(fast) - slew(slow)) <= 1e-12) | (gap[far] <= 1e-7))
    near = ~far
    n_far = int(far.sum())
    assert np.all(np.abs(fast.q_RN - slow.q_RN)[near].max(axis=-1) <= 2 * tol[near])
    assert np.all(np.abs(fast.sigma_RN - slow.sigma_RN)[near].max(axis=-1) <= 2 * tol[near])
    cond, tol = cond[near], tol[near]
    fast, slow = _subset(fast, near), _subset(slow, near)
    differ = fast.case != slow.case
    if differ.any():  # only where the band's shape is decided by an equality at rounding level
        for i, j in zip(*np.nonzero(differ), strict=True):
            assert _boundary_gap(slow, BN, h1_B, levels, i, j) < 1e-7, (i, j)
    assert np.array_equal(fast.conflict, slow.conflict)
    assert np.array_equal(fast.holds, slow.holds) or np.all(
        np.abs(fast.violation - slow.violation)[fast.holds != slow.holds] <= 1e-12)
    np.testing.assert_allclose(fast.DN, slow.DN, rtol=0, atol=1e-12)
    assert np.all(np.abs(fast.violation - slow.violation).max(-1) <= tol)
    for key in ("alpha", "epsilon"):
        if getattr(slow, key) is None:
            assert getattr(fast, key) is None
            continue
        d = np.abs(np.angle(np.exp(1j * (getattr(fast, key) - getattr(slow, key)))))
        # the Sun's direction about the drive axis is ill-conditioned by 1 / cos(gamma), and
        # epsilon = arccos(cos(sigma) / cos(gamma)) by 1 / sin(epsilon): a rounding-level
        # change delta of the ratio moves it by up to min(delta / sin(epsilon), 2 sqrt(delta))
        cos_gamma = np.maximum(np.cos(slow.gamma), 1e-9)
        delta = 1e-15 * (1 + cond) / cos_gamma
        acos_gap = np.minimum(delta / np.maximum(np.abs(np.sin(slow.epsilon)), 1e-300),
                              2 * np.sqrt(delta))
        assert np.all(d <= 1e-12 * (1 + cond) / cos_gamma + acos_gap), key
    assert (fast.array_flag is None and slow.array_flag is None) or np.array_equal(
        fast.array_flag, slow.array_flag)
    g = np.linspace(-np.pi, np.pi, 181)
    for A, B in zip(fast.spaces, slow.spaces, strict=True):
        flat_a, flat_b = A.reshape((-1,)).take(slice(0, 3000)), B.reshape((-1,)).take(
            slice(0, 3000))
        ga = np.broadcast_to(g, (flat_a.shape[0], g.size))
        assert np.array_equal(flat_a.is_empty(), flat_b.is_empty())
        np.testing.assert_allclose(flat_a.measure(), flat_b.measure(), atol=1e-9)
        np.testing.assert_allclose(flat_a.distance(ga), flat_b.distance(ga), atol=1e-9)
    return n_far


def test_kernel_equals_numpy_path_on_random_scenarios(rng):
    BN, reqs, array = _random_problem(rng, 100_000)
    ties = _assert_same(an.reference(BN, reqs, array),
                        _reference(BN, reqs, array, compiled=False), BN, reqs[0].u_B,
                        _levels(reqs))
    assert ties <= 10


def _power_first(reqs):
    """The same requirements with power first and the alignment second (Section 4's order)."""
    return [reqs[1], reqs[0], *reqs[2:]]


def test_kernel_equals_numpy_path_on_random_power_first_scenarios(rng):
    # Section 4's order (power, align, ...): a power level the aligned circle cannot meet
    # relaxes the alignment (the tilt of reference._tilt), here in about a tenth of them
    BN, reqs, array = _random_problem(rng, 100_000)
    reqs = _power_first(reqs)
    fast, slow = an.reference(BN, reqs, array), _reference(BN, reqs, array, compiled=False)
    relaxed = slow.case[:, 1] == Case.ALIGN_RELAXED
    assert relaxed.sum() > 5_000 and np.array_equal(fast.case[:, 1], slow.case[:, 1])
    assert np.all(fast.alignment_error[~relaxed] <= 1e-12)
    assert np.all(fast.violation[relaxed, 0] <= 1e-12)  # the tilt holds power exactly
    ties = _assert_same(fast, slow, BN, reqs[1].u_B, _levels(reqs))
    assert ties <= 10


@pytest.mark.parametrize("order", [list, _power_first])
@pytest.mark.parametrize("compiled", [True, False])
def test_without_diagnostics_every_other_output_is_the_same(rng, compiled, order):
    BN, reqs, array = _random_problem(rng, 20_000)
    reqs = order(reqs)
    full = _reference(BN, reqs, array, compiled=compiled)
    lean = _reference(BN, reqs, array, compiled=compiled, diagnostics=False)
    assert lean.DN is None and lean.spaces is None
    assert full.DN.shape == (20_000, 3, 3) and len(full.spaces) == 3
    for key, value in vars(full).items():
        if key not in ("DN", "spaces", "kinds"):
            np.testing.assert_array_equal(getattr(lean, key), value, err_msg=key)


def _truth_verdicts(scenario, answers) -> list[str]:
    """Verdicts of attitudes `answers` of `scenario` against an independent truth: the sampling
    oracle (oracle.sample) for the alignment first (a tie-break loss that rounding cannot
    separate from the truth, brute_force.rounding_connected, is a `tie`); for power first, the
    brute-force least alignment error of tests/comparisons/brute_force.py (power held,
    alignment within tolerance, else `worse`)."""
    from comparisons import metrics, verdict
    from comparisons.solvers import Solution
    from comparisons.solvers.sampling import SamplingSolver

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "comparisons"))
    import brute_force

    out = []
    if scenario.order[0] == "align":
        truth = SamplingSolver().solve([scenario])[0]
        for R in answers:
            v = verdict.judge(scenario, Solution("ok", RN=R), truth)
            tie = v.level == len(scenario.requirements) and brute_force.rounding_connected(
                scenario, R, truth.RN)
            out.append("tie" if tie else v.outcome)
        return out
    rho, tol = brute_force.relaxed_alignment(scenario), scenario.tolerances
    for R in answers:
        m = metrics.evaluate(scenario, R)
        ok = (m["violations"][0] <= tol.violation
              and abs(m["alignment_rad"] - rho) <= tol.alignment_rad)
        out.append("agree" if ok else "worse")
    return out


def test_kernel_equals_numpy_path_on_the_edge_case_library():
    # the library's closed-form orders, and each align-then-power case again with power first
    # (Section 4's order on the same degenerate geometry)
    edge_cases = pytest.importorskip("comparisons.edge_cases")
    from comparisons.solvers.analytic import _array, _requirements

    problems = []
    for s in edge_cases.library():
        if s.order.count("align") != 1:
            continue
        reqs = _requirements([s])
        if s.order[0] == "align" or s.order[:2] == ("power", "align"):
            problems.append((s, reqs))
        if s.order[:2] == ("align", "power"):
            first = replace(s, name=s.name + " (power first)", requirements=(
                s.requirements[1], s.requirements[0], *s.requirements[2:]))
            problems.append((first, _power_first(reqs)))
    assert len(problems) > 100 and sum("power first" in p[0].name for p in problems) > 30
    differ = []
    for s, reqs in problems:
        BN = np.array([s.BN])
        fast = an.reference(BN, reqs, _array([s]))
        slow = _reference(BN, reqs, _array([s]), compiled=False)
        h1 = np.asarray(reqs[[r.kind for r in reqs].index("align")].u_B, float)
        if _assert_same(fast, slow, BN, h1 / np.linalg.norm(h1, axis=-1, keepdims=True),
                        _levels(reqs), strict=False):
            differ.append((s, fast.RN[0], slow.RN[0]))
    # where the two paths break a tie or a tangency differently (the optimum moves by
    # rounding), each answer is judged on its own against an independent truth
    assert differ == [] or all(v != "worse" for s, *answers in differ
                               for v in _truth_verdicts(s, answers))


def test_constant_requirement_keeps_the_nearest_attitude():
    edge_cases = pytest.importorskip("comparisons.edge_cases")
    from comparisons.solvers.analytic import _array, _requirements


    names = ("sun-on-axis-parallel-0.001", "power-constant", "s-hR1-parallel-exact")
    cases = [s for s in edge_cases.library() if s.name in names]
    assert {s.name for s in cases} == set(names)
    for s in cases:
        BN = np.array([s.BN])
        reqs = _requirements([s])
        ref = an.reference(BN, reqs, _array([s]))
        h1 = np.broadcast_to(np.asarray(reqs[0].u_B, float), (1, 3))
        near = nearest_psi(h1 / np.linalg.norm(h1), ref.DN, BN)
        # the constant level keeps the whole set: the tie-break's nearest attitude is chosen
        assert ref.spaces[-1].contains(near[:, None])[0, 0], s.name
        assert abs(np.angle(np.exp(1j * (ref.psi[0] - near[0])))) < 1e-12, s.name


def test_solution_space_kernel_equals_refine_from_the_circle(rng):
    n = 20_000
    m, p, q = rng.uniform(-1, 1, (3, n))
    m[:500] = rng.choice([-1.0, 0.0, 1.0], 500)
    r, psi0 = np.hypot(p, q), np.arctan2(q, p)
    r[:200] = 0.0
    lo = rng.uniform(-1.5, 1.0, n)
    hi = lo + rng.choice([0.0, 0.3, 3.0], n)
    fast = solution_space(m, r, psi0, lo, hi)
    slow, _ = refine(ArcSet.circle((n,)), m, r, psi0, lo, hi)
    for i in range(0, n, 7):
        a, b = fast.to_list(i), slow.to_list(i)
        assert len(a) == len(b), i
        np.testing.assert_allclose(np.reshape(a, -1), np.reshape(b, -1), rtol=0, atol=1e-12)
    # and by sampling: inside the band exactly where the set says (away from its ends)
    g = np.linspace(-np.pi, np.pi, 1001)
    c = m[:, None] + r[:, None] * np.cos(g[None, :] - psi0[:, None])
    inside = (c >= lo[:, None]) & (c <= hi[:, None])
    d = fast.distance(np.broadcast_to(g, (n, g.size)))
    nonempty = inside.any(1)
    assert np.all((d[nonempty] == 0) | ~inside[nonempty])
    assert np.all(inside[nonempty] | (d[nonempty] > 0) | (np.abs(c - lo[:, None]) < 1e-6)[
        nonempty] | (np.abs(c - hi[:, None]) < 1e-6)[nonempty])


def test_the_kernel_tolerances_are_those_of_the_numpy_path():
    """kernels.py cannot import the modules that import it; its copies must not drift."""
    from analytic import arcs, array, choice, kernels
    from analytic.reference import RELAXED_TIE

    assert (kernels.PSI_TOL, kernels.VIOLATION_TIE, kernels.NEAR_TIE, kernels.PARALLEL_TOL,
            kernels.RELAXED_TIE) == (arcs.PSI_TOL, choice.VIOLATION_TIE, choice.NEAR_TIE,
                                     array.PARALLEL_TOL, RELAXED_TIE)


@pytest.mark.parametrize("compiled", [True, False])
def test_power_first_tilt_against_a_brute_force_truth(rng, compiled):
    # the relaxed alignment error of random power-first scenarios whose band misses the circle
    # against brute_force.relaxed_alignment (a search over the body directions of hR1), and
    # power held exactly: the tilt judged by an independent truth, not path against path
    comparisons = pytest.importorskip("comparisons.scenario")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "comparisons"))
    import brute_force

    BN, reqs, _ = _random_problem(rng, 400)
    power, align = reqs[1], reqs[0]
    ref = _reference(BN, [power, align], None, compiled=compiled)
    relaxed = np.flatnonzero(ref.case[:, 1] == Case.ALIGN_RELAXED)[:6]
    assert relaxed.size == 6
    for i in relaxed:
        s = comparisons.Scenario("relaxed", tuple(an.frames.dcm_to_mrp(BN[i])), (
            comparisons.Requirement("power", power.u_B[i], power.v_N[i], K=float(power.K[i])),
            comparisons.Requirement("align", align.u_B[i], align.v_N[i])))
        assert ref.violation[i, 0] <= 1e-12
        assert ref.alignment_error[i] == pytest.approx(brute_force.relaxed_alignment(s),
                                                       abs=1e-9)


def test_outputs_name_the_last_parameters_of_solve_aligned():
    """kernels.OUTPUTS, which the caller fills by name, is the tail of the kernel's signature,
    the one-thread compile has the same, and the first sixteen are Reference fields."""
    import dataclasses
    import inspect

    from analytic import kernels

    for kernel in (kernels.solve_aligned, kernels.solve_aligned_serial):
        names = tuple(inspect.signature(kernel.py_func).parameters)
        assert names[-len(kernels.OUTPUTS):] == kernels.OUTPUTS
        assert "diagnostics" == names[-len(kernels.OUTPUTS) - 1]  # the last input
    fields = {f.name for f in dataclasses.fields(an.Reference)}
    assert set(kernels.OUTPUTS[:16]) <= fields
    assert not set(kernels.OUTPUTS[16:]) & fields
    assert kernels.solve_aligned_serial.py_func.__code__ is kernels.solve_aligned.py_func.__code__
    assert kernels.solve_aligned.targetoptions.get("parallel")
    assert not kernels.solve_aligned_serial.targetoptions.get("parallel")
