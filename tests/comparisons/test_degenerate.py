"""The singular-geometry library: each case has the geometry its name claims, and the analytic
solver agrees with independent brute-force truths on it (tests/comparisons/brute_force.py).

Acceptance: `brute_force.disagreements` is empty (its docstring states the tolerances). The
default selection (600 scenarios) or the whole library (3410, slow):
`.venv/bin/python tests/comparisons/brute_force.py [all]`. The whole library with the closed
form of the least alignment error instead of its search (checked against it below):
`.venv/bin/python scenarios/errata/degenerate_library.py all`: 3410 scenarios (1705 align
first, 1705 power first, one random-frame variant of each case), 0 disagreements, 19 min at
nice 15 on a loaded host (load 7 to 10).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import brute_force as bf
import numpy as np
import pytest

from comparisons import degenerate

FULL = degenerate.family(size=None)
BY_NAME = {s.name: s for s in FULL}


def _angle(x, y) -> float:
    x, y = np.asarray(x), np.asarray(y)
    return math.atan2(np.linalg.norm(np.cross(x, y)), x @ y)


def test_the_library_is_named_seeded_and_of_a_sensible_size():
    assert len(BY_NAME) == len(FULL)
    assert 2000 <= len(FULL) <= 4000
    assert [s.name for s in degenerate.family(seed=0, size=50)] == [
        s.name for s in degenerate.family(seed=0, size=50)]
    assert degenerate.family(seed=1, size=50) != degenerate.family(seed=0, size=50)
    assert len(degenerate.library()) == degenerate.DEFAULT_SIZE
    kinds = {s.name.split("@")[0] for s in FULL}
    for pin in degenerate.PINS + degenerate.TANGENCIES:
        for order in degenerate.ORDERS:
            for base in degenerate.BASES:
                assert any(n.startswith(f"dg-{base}-{order}-{pin}") for n in kinds)
    assert sum("@frames" in s.name for s in FULL) > len(FULL) / 3
    assert sum("," in s.name for s in FULL) > len(FULL) / 3


def _req(s, kind):
    return next(r for r in s.requirements if r.kind == kind)


@pytest.mark.parametrize("order", degenerate.ORDERS)
@pytest.mark.parametrize("base", degenerate.BASES)
def test_pins_hold_exactly_at_ulps_and_at_their_angles(base, order):
    pre = f"dg-{base}-{order}-"
    for sign, tag in ((1.0, "+"), (-1.0, "-")):
        s = BY_NAME[f"{pre}a-h1{tag}exact"]
        assert _req(s, "power").body_B == tuple(sign * x for x in _req(s, "align").body_B)
        s = BY_NAME[f"{pre}s-hR1{tag}exact,cone-h1{tag}exact"]
        assert _req(s, "power").inertial_N == tuple(sign * x for x in _req(s, "align").inertial_N)
        assert _req(s, "keep_out").body_B == tuple(sign * x for x in _req(s, "align").body_B)
        for k in degenerate.ULPS:
            a = np.array(_req(BY_NAME[f"{pre}a-h1{tag}ulp{k}"], "power").body_B)
            h = sign * np.array(_req(s, "align").body_B)
            ulps = np.abs(a - h) / np.spacing(np.abs(h))
            assert 0 < ulps.max() <= 4 * abs(k) + 4
        for eps in degenerate.ANGLES_RAD[3:]:
            sc = BY_NAME[f"{pre}cone-s{tag}{eps:g}"]
            c = _angle(_req(sc, "keep_out").inertial_N, sign * np.array(_req(sc, "power")
                                                                      .inertial_N))
            assert c == pytest.approx(eps, rel=1e-3, abs=1e-15)
        s = BY_NAME[f"{pre}current-hR1{tag}exact"]
        assert _angle(s.BN.T @ np.array(_req(s, "align").body_B),
                      sign * np.array(_req(s, "align").inertial_N)) < 1e-15


def test_tangencies_touch_the_aligned_circle():
    for name in ("dg-generic-align-tangent-K+exact", "dg-generic-align-tangent-K-exact",
                 "dg-generic-align-tangent-cone+exact", "dg-generic-align-tangent-cone-exact"):
        s = BY_NAME[name]
        psi = np.linspace(-math.pi, math.pi, 200001)
        j = 1 if "tangent-K" in name else 2
        r = s.requirements[j]
        c = np.einsum("i,nij,j->n", np.array(r.body_B), bf.circle(s, psi),
                      np.array(r.inertial_N))
        bound = r.K if r.kind == "power" else math.cos(r.theta)
        touch = np.min(np.abs(np.abs(c) - bound)) if r.kind == "power" else np.min(
            np.abs(c - bound))
        assert touch < 1e-9, name


def test_the_analytic_solver_agrees_with_brute_force_on_the_basilisk_grid():
    bad, _ = bf.disagreements(degenerate.bsk_grid(), n_psi=4001)
    assert bad == []


def test_the_analytic_solver_agrees_with_brute_force_on_the_library():
    bad, _ = bf.disagreements(degenerate.family(size=80), n_psi=4001)
    assert bad == []


def test_the_closed_form_least_alignment_error_is_the_searched_one():
    # scenarios/errata/degenerate_library.py replaces brute_force.relaxed_alignment's (rho,
    # chi) search by its condition solved in closed form: the two agree on power-first rows of
    # the library (both kinds: the band meeting the circle, rho* = 0, and missing it)
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scenarios" / "errata"))
    import degenerate_library

    power_first = [s for s in FULL if s.order[0] == "power"]
    picked = power_first[::263]
    rho = [degenerate_library.least_alignment_error(s) for s in picked]
    assert 0 < sum(r > 0 for r in rho) < len(rho)
    for s, r in zip(picked, rho, strict=True):
        assert r == pytest.approx(bf.relaxed_alignment(s), abs=1e-9), s.name
