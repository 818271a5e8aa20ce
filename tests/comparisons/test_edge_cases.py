"""The edge-case library: each case really has the singular geometry its name and notes claim.

Coefficients are measured from the scenario's own vectors by evaluating the cosine on the
circle of aligned attitudes with full DCMs (scipy rotations), not taken from the generator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import analytic
from comparisons import edge_cases, frames, generators, scenario
from comparisons.solvers.analytic import AnalyticSolver

LIBRARY = edge_cases.library()
BY_NAME = {s.name: s for s in LIBRARY}
PSI = np.linspace(-math.pi, math.pi, 20001)


def cosine(s: scenario.Scenario, index: int, psi) -> np.ndarray:
    """c(psi) of requirement `index` on the circle RN = PRV(h1, psi) DN (DN: Eq. 7)."""
    top = s.requirements[0]
    h1 = np.asarray(top.body_B)
    DN = generators.smallest_rotation_DN(s.BN, h1, top.inertial_N)
    RD = np.swapaxes(Rotation.from_rotvec(np.atleast_1d(psi)[:, None] * h1).as_matrix(), 1, 2)
    r = s.requirements[index]
    return np.einsum("i,nij,j->n", np.asarray(r.body_B), RD, DN @ np.asarray(r.inertial_N))


def measured_abc(s: scenario.Scenario, index: int = 1) -> tuple[float, float, float]:
    """Eq. 12's A, B, C: C = f(0), A = f(pi) (t -> infinity), B = 2 f'(0)."""
    h = 1e-5
    c0, cpi, cp, cm = cosine(s, index, np.array([0.0, math.pi, h, -h]))
    return float(cpi), float((cp - cm) / h), float(c0)


def test_names_unique_notes_present_and_files_round_trip() -> None:
    assert len(BY_NAME) == len(LIBRARY) > 100
    for s in LIBRARY:
        assert s.notes, s.name
        assert scenario.loads_toml(scenario.dumps_toml(s)) == s


CLAIMS = {
    "power-A0": lambda A, B, C: abs(A) < 1e-9 and abs(B) > 0.1,
    "power-A0-B0": lambda A, B, C: abs(A) < 1e-9 and abs(B) < 1e-9 and abs(C) > 0.1,
    "power-A0-C0": lambda A, B, C: abs(A) < 1e-9 and abs(C) < 1e-9,
    "power-B0-pos": lambda A, B, C: abs(B) < 1e-9 and B * B - 4 * A * C > 0,
    "power-B0-neg": lambda A, B, C: abs(B) < 1e-9 and B * B - 4 * A * C < 0,
    "power-C0": lambda A, B, C: abs(C) < 1e-9,
    "power-Delta0": lambda A, B, C: abs(B * B - 4 * A * C) < 1e-9,
    "power-Delta-neg": lambda A, B, C: B * B - 4 * A * C < -0.1,
    "power-Delta-pos": lambda A, B, C: B * B - 4 * A * C > 0.1,
    "power-A-neg": lambda A, B, C: A < -0.1,
    "power-constant": lambda A, B, C: abs(A - C) < 1e-9 and abs(B) < 1e-9,
}


@pytest.mark.parametrize("name", sorted(CLAIMS))
def test_power_coefficient_cases(name: str) -> None:
    assert CLAIMS[name](*measured_abc(BY_NAME[name]))


@pytest.mark.parametrize(("label", "abc"), [("fig4", edge_cases.FIGURE4),
                                            ("fig5", edge_cases.FIGURE5)])
def test_figure_k_cases(label: str, abc) -> None:
    cases = [s for s in LIBRARY if s.name.startswith(label + "-")]
    c = cosine(cases[0], 1, PSI)
    extremes = sorted({abs(c.min()), abs(c.max())})
    for s in cases:
        np.testing.assert_allclose(measured_abc(s), abc, atol=1e-8)
        K, tag = s.requirements[1].K, s.name[len(label) + 1:]
        if tag == "K0":
            assert K == 0.0
        elif tag == "K1":
            assert K == 1.0
        elif tag == "KeqA":
            assert K == pytest.approx(abs(abc[0]), abs=1e-15)
        elif tag.startswith("Kcrit"):
            offset = float(tag[6:]) if len(tag) > 6 else 0.0
            crit = min(extremes, key=lambda x, K=K, o=offset: abs(abs(K - x) - abs(o)))
            assert abs(K - crit) == pytest.approx(abs(offset), abs=1e-7)
    assert {s.name[len(label) + 1:] for s in cases} >= {"K0", "K1", "Kcrit0", "Kcrit1"}


def test_figure5_critical_values_are_the_papers() -> None:
    # Section 4: "for K <= K1- = 0.454 ... For K >= K2- = 0.891, infinite solutions"
    assert edge_cases.critical_K(*edge_cases.FIGURE5) == pytest.approx([0.454, 0.891], abs=6e-4)


KEEP = {
    # name: claim on (A_k, B_k, C_k, cos theta, min c, max c)
    "keepout-DeqQ-E0-all": lambda A, B, C, Q, lo, hi: abs(A - Q) < 1e-9 and abs(B) < 1e-9
    and hi <= Q + 1e-9,
    "keepout-DeqQ-E0-none": lambda A, B, C, Q, lo, hi: abs(A - Q) < 1e-9 and abs(B) < 1e-9
    and C > Q,
    "keepout-DeqQ-Epos": lambda A, B, C, Q, lo, hi: abs(A - Q) < 1e-9 and -B > 0.1,
    "keepout-DeqQ-Eneg": lambda A, B, C, Q, lo, hi: abs(A - Q) < 1e-9 and -B < -0.1,
    "keepout-E0": lambda A, B, C, Q, lo, hi: abs(B) < 1e-9,
    "keepout-all": lambda A, B, C, Q, lo, hi: hi < Q,
    "keepout-none": lambda A, B, C, Q, lo, hi: lo > Q,
    "keepout-two-DgtQ": lambda A, B, C, Q, lo, hi: lo < Q < hi and -A > -Q,
    "keepout-two-DltQ": lambda A, B, C, Q, lo, hi: lo < Q < hi and -A < -Q,
    "keepin-two": lambda A, B, C, Q, lo, hi: lo < Q < hi,
    "keepin-none": lambda A, B, C, Q, lo, hi: hi < Q,
    "keepout-theta0": lambda A, B, C, Q, lo, hi: Q == 1.0,
    "keepout-thetapi": lambda A, B, C, Q, lo, hi: Q == -1.0,
    "keepin-theta0": lambda A, B, C, Q, lo, hi: Q == 1.0,
    "keepin-thetapi": lambda A, B, C, Q, lo, hi: Q == -1.0,
}


@pytest.mark.parametrize("name", sorted(KEEP))
def test_keep_cases(name: str) -> None:
    s = BY_NAME[name]
    assert s.order[2] == ("keep_in" if name.startswith("keepin") else "keep_out")
    c = cosine(s, 2, PSI)
    assert KEEP[name](*measured_abc(s, 2), math.cos(s.requirements[2].theta), c.min(), c.max())


def offset_of(name: str) -> float:
    tail = name.split("parallel-", 1)[1]
    return 0.0 if tail == "exact" else float(tail)


def measured_angle(s: scenario.Scenario) -> float:
    h1, hR1 = s.requirements[0].body_B, s.requirements[0].inertial_N
    if s.name.startswith("current-h1"):
        return frames.vector_angle(s.BN.T @ np.asarray(h1), hR1)
    if s.name.startswith(("a-h1", "sun-on-axis")):
        return frames.vector_angle(s.requirements[1].body_B, h1)
    if s.name.startswith("s-hR1"):
        return frames.vector_angle(s.requirements[1].inertial_N, hR1)
    return frames.vector_angle(s.requirements[2].body_B, h1)  # keep-h1


PARALLEL = [s.name for s in LIBRARY if "parallel" in s.name]


@pytest.mark.parametrize("name", PARALLEL)
def test_parallel_cases_have_their_offset(name: str) -> None:
    s = BY_NAME[name]
    eps = offset_of(name)
    angle = measured_angle(s)
    if "antiparallel" in name:
        angle = math.pi - angle
    assert angle == pytest.approx(eps, rel=1e-6, abs=2e-15)


def test_offsets_cover_1e15_to_1e3_for_every_family() -> None:
    families = {n.split("parallel-", 1)[0] + "parallel" for n in PARALLEL}
    assert len(families) == 10
    for family in families:
        assert {offset_of(n) for n in PARALLEL if n.startswith(family + "-")} == \
            {0.0, *edge_cases.OFFSETS_RAD}


def test_sun_on_drive_axis_cases_make_eq39_singular() -> None:
    s = BY_NAME["sun-on-axis-parallel-exact"]
    assert s.array is not None
    # after the alignment a stays on h1 and s on hR1: |a . s| = 1 at every psi
    np.testing.assert_allclose(np.abs(cosine(s, 1, PSI[::1000])), 1.0, atol=1e-14)


def test_library_reaches_every_analytic_branch() -> None:
    sols = AnalyticSolver().solve(LIBRARY)
    reached = {n for sol in sols if sol.status == "ok" for n in sol.extra["case"]}
    assert reached == set(analytic.CASE_NAMES.values())
    unsupported = [s.name for s, sol in zip(LIBRARY, sols, strict=True)
                   if sol.status == "unsupported"]
    assert unsupported == ["order-keep-first"]


@pytest.mark.parametrize("name", ["sun-on-axis-parallel-0.001", "power-constant",
                                  "s-hR1-parallel-exact"])
def test_whole_circle_optimal_takes_the_eq7_attitude(name: str) -> None:
    """Reported finding: with a requirement constant around the circle every psi is optimal,
    and the shared tie-break (least slew) picks psi = 0, the Eq. 7 frame; its slew is the
    angle the alignment must close, angle(BN^T h1, hR1), and no sample of the circle slews
    less (scipy rotations, independent of the solver)."""
    s = BY_NAME[name]
    top = s.requirements[0]
    sol = AnalyticSolver().solve([s])[0]
    assert sol.status == "ok" and sol.spaces[-1] == [(-math.pi, math.pi)]
    need = frames.vector_angle(s.BN.T @ np.asarray(top.body_B), np.asarray(top.inertial_N))
    slew = Rotation.from_matrix(sol.RN.T @ s.BN).magnitude()
    assert slew == pytest.approx(need, abs=1e-12)
    DN = generators.smallest_rotation_DN(s.BN, top.body_B, top.inertial_N)
    RD = np.swapaxes(Rotation.from_rotvec(PSI[::50, None] * np.asarray(top.body_B))
                     .as_matrix(), 1, 2)
    slews = Rotation.from_matrix(np.swapaxes(RD @ DN, 1, 2) @ s.BN).magnitude()
    assert slew <= slews.min() + 1e-12


@pytest.mark.parametrize("eps", ["exact", "1e-15", "1e-12", "1e-09", "1e-06", "0.001"])
def test_sampling_circle_is_aligned_when_h1_is_nearly_antiparallel(eps: str) -> None:
    """Reported finding: the sampling oracle's R0 missed the alignment by eps when the current
    h1 was within eps of anti-parallel to hR1. R0 must put h1 on hR1 to rounding."""
    from comparisons.solvers.sampling import SamplingSolver

    s = BY_NAME[f"current-h1-antiparallel-{eps}"]
    top = s.requirements[0]
    away = frames.vector_angle(s.BN.T @ np.asarray(top.body_B), np.asarray(top.inertial_N))
    assert math.pi - away < 2e-3  # the geometry really is nearly anti-parallel
    R0 = np.asarray(SamplingSolver().solve([s])[0].extra["R0"])
    assert frames.vector_angle(R0 @ np.asarray(top.inertial_N), np.asarray(top.body_B)) < 1e-15
