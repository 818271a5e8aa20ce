"""Timeline campaigns (issue 7): time-varying geometry, the reference along it, and its rates.

A timeline is a base Scenario (requirements in priority order, the array, the attitude at
t0) plus three directions sampled over time t (s): the requested thrust direction hR1_N(t),
the thrust axis h1_B(t) (given directly, or by the two angles of a gimballed thruster, see
`Gimbal`) and the Sun s_N(t). Requirement 0 must be the alignment (it takes h1_B, hR1_N);
every requirement whose inertial vector is +-s of the base's power requirement follows +-s_N(t).

Reference along the timeline (`analytic_timeline`), vectorised over the steps:

1. `analytic.reference` at every step with the base attitude gives the feasible set of every
   level (arcs of psi on the step's circle RN = PRV(h1_B, psi) DN, docs/architecture.md).
2. Branch policy (continuity): at step k the reference is the point of the last level's set
   nearest the previous reference RN[k-1] (RN[-1] = the base attitude). This is the
   contract's tie-break with the previous reference as the current attitude, so the oracle
   and Basilisk, given that attitude, face the same problem. Equidistant candidates are a
   `tie` event (the first component in psi order is taken).
3. `analytic.reference` again at every step with BN = RN[k] gives the outputs at the chosen
   attitude (incidence, margins, cases, array angle). psi is reported on the circle of the
   base attitude and the array angle alpha unwrapped (continuous across +-pi); with a desired
   Sun angle sigma the +-epsilon branch of Eq. (43) nearer the previous alpha is kept.

Events (`Event.kind`): `split` / `merge` (the number of components of the last level's set
goes up / down), `tie`, `branch_switch` (at some level with two or more components, a lower
priority moved the reference off the component that continues the previous one; `level`
names it), `jump` (step slew above the slew threshold, rad) and `array_jump` (array angle
step above the threshold, e.g. the Sun crossing the drive axis).

Rates. `omega_RN` (the rate of R relative to N, dRN/dt = -[omega_R~] RN; N components
reported, as Basilisk's omega_RN_N) is exact: implicit differentiation of the conditions that
hold at the chosen attitude, solved as a 3 x 3 linear system per step (`exact_rate`). The
conditions are the alignment (two equations) and the one that fixes the angle about h1: the
boundary of the first level whose set has the point as an end (c = bound), an interior
extremum of that level's cosine (dc/dpsi = 0, when the level conflicts), or, for a point
inside an arc, the continuity policy itself (omega . h1 = 0: the minimal rotation). At a
tangency (split, merge) that system is singular (the rate is unbounded, square-root
behaviour); there the rate is the order-4 finite difference and `rate_exact` is False.
Finite differences (`fd_omega`) re-solve the analytic reference at t + j h with BN = RN[k]
and the same active condition (`locked_reference`: same branch, same arc end) and use the
central stencils of order 2 (j = +-1) or 4 (j = +-1, +-2) on the DCM. The acceleration
`domega_RN_N` is the order-4 central difference of the exact rate.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

import analytic
from comparisons import frames, metrics
from comparisons.errors import InputError
from comparisons.scenario import (
    MAX_FILE_BYTES,
    ArrayGeometry,
    Requirement,
    Scenario,
    builtin,
    unit_vector,
)
from comparisons.scenario import from_dict as scenario_from_dict
from comparisons.solvers import Solution

SLEW_THRESHOLD = 0.1
"""Default step slew (rad) above which a `jump` event is reported."""
TIE_TOL = 1e-9
"""Candidate distances (rad of psi) within this are a tie."""
END_TOL = 1e-9
"""psi (rad) within this of an arc end counts as on the end."""
SINGULAR_TOL = 1e-7
"""|row3 . h1| below this makes the rate system singular (tangency)."""
SUN_AXIS_TOL = 1e-9
"""A cone axis within this (rad) of +-s follows the Sun."""
MAX_SAMPLE_STEP = math.radians(60.0)
"""Largest angle between consecutive samples of a direction (interpolation stays defined)."""
STENCILS = {2: ((-1, -0.5), (1, 0.5)),
            4: ((-2, 1.0 / 12.0), (-1, -8.0 / 12.0), (1, 8.0 / 12.0), (2, -1.0 / 12.0))}
"""Central finite-difference weights (offset j, weight) of first derivatives, by order."""

_KIND_CLASS = {"align": analytic.Align, "power": analytic.Power, "keep_in": analytic.KeepIn,
               "keep_out": analytic.KeepOut}
SUN_ALONG_AXIS_FLAG = 1
"""analytic's array flag for the Sun along the drive axis (alpha undefined, held)."""
ACTIVE_END_TOL = 1e-8
"""psi (rad) of the chosen attitude within this of an arc end: that end fixes it."""
ACTIVE = ("free", "boundary", "extremum")
"""What fixes the angle about h1 at a step (index codes of `TimelineReference.active`)."""


# --------------------------------------------------------------------------------- geometry


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", x, y)


def rotate(e_B: np.ndarray, theta: np.ndarray, v_B: np.ndarray) -> np.ndarray:
    """v turned right-handed (active) by theta (rad) about unit e, batched (Rodrigues)."""
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    return v_B * c + np.cross(e_B, v_B) * s + e_B * _dot(e_B, v_B)[..., None] * (1.0 - c)


@dataclass(frozen=True)
class Gimbal:
    """A two-axis thruster gimbal, all vectors unit in body frame B, angles in rad.

    h1_B = Rot(axis1_B, theta1) Rot(axis2_B, theta2) nominal_B, with Rot the right-handed
    (active) rotation: the second axis rides on the first gimbal; nominal_B is the thrust axis
    at zero angles (the base scenario's alignment body_B).
    """

    nominal_B: tuple[float, float, float]
    axis1_B: tuple[float, float, float] = (1.0, 0.0, 0.0)
    axis2_B: tuple[float, float, float] = (0.0, 1.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("nominal_B", "axis1_B", "axis2_B"):
            object.__setattr__(self, name, unit_vector(getattr(self, name), f"gimbal.{name}"))

    def heading(self, theta: np.ndarray, rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(h1_B, dh1_B/dt) (n, 3) for gimbal angles theta (n, 2) (rad) and rates (rad/s)."""
        g1, g2, h0 = (np.asarray(x) for x in (self.axis1_B, self.axis2_B, self.nominal_B))
        h = rotate(g1, theta[:, 0], rotate(g2, theta[:, 1], np.broadcast_to(h0, (len(theta), 3))))
        g2_now = rotate(g1, theta[:, 0], np.broadcast_to(g2, (len(theta), 3)))
        dh = rate[:, :1] * np.cross(g1, h) + rate[:, 1:] * np.cross(g2_now, h)
        return h, dh


@dataclass(frozen=True)
class Headings:
    """The directions at n times: unit vectors (n, 3) and their time derivatives (1/s).

    hR1_N: requested thrust direction (N); h1_B: thrust axis (B); s_N: Sun direction (N).
    """

    hR1_N: np.ndarray
    h1_B: np.ndarray
    s_N: np.ndarray
    dhR1_N: np.ndarray
    dh1_B: np.ndarray
    ds_N: np.ndarray


Profile = Callable[[np.ndarray], Headings]
"""Directions at any times t (s) in the timeline's span."""


def _unit_rate(v: np.ndarray, dv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(v/|v|, d/dt of v/|v|) from v and dv/dt."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    u = v / n
    return u, (dv - u * _dot(u, dv)[..., None]) / n


def complex_step_profile(vectors: Callable[[Any], tuple[Any, Any, Any]]) -> Profile:
    """A Profile from closed-form (hR1_N, h1_B, s_N)(t), not necessarily unit, analytic in t.

    Derivatives by the complex step d/dt f = Im f(t + i h)/h with h = 1e-30 s (exact to
    rounding: no subtraction), so `vectors` must use numpy functions that accept complex t.
    """
    h = 1e-30

    def profile(t: np.ndarray) -> Headings:
        t = np.asarray(t, dtype=float)
        z = vectors(t + 1j * h)
        out = [_unit_rate(np.real(v), np.imag(v) / h) for v in z]
        return Headings(out[0][0], out[1][0], out[2][0], out[0][1], out[1][1], out[2][1])

    return profile


def sampled_profile(t: np.ndarray, hR1_N: np.ndarray, h1_B: np.ndarray | None,
                    s_N: np.ndarray, gimbal: Gimbal | None = None,
                    angles: np.ndarray | None = None) -> Profile:
    """A Profile through samples: cubic splines (not-a-knot) of the vector components (and of
    the gimbal angles, rad, when `gimbal` is given), normalised; derivatives of the splines."""
    def spline(y: np.ndarray) -> CubicSpline:
        return CubicSpline(t, y, axis=0)

    parts = [spline(hR1_N), None if gimbal else spline(h1_B), spline(s_N)]
    ang = spline(angles) if gimbal else None

    def profile(x: np.ndarray) -> Headings:
        x = np.asarray(x, dtype=float)
        hR = _unit_rate(parts[0](x), parts[0](x, 1))
        s = _unit_rate(parts[2](x), parts[2](x, 1))
        h1 = gimbal.heading(ang(x), ang(x, 1)) if gimbal else _unit_rate(parts[1](x),
                                                                        parts[1](x, 1))
        return Headings(hR[0], h1[0], s[0], hR[1], h1[1], s[1])

    return profile


# --------------------------------------------------------------------------------- timeline


@dataclass(frozen=True)
class Timeline:
    """A timeline campaign: base scenario, sample times t (s, increasing), the profile.

    sun_signs: per requirement +1 (inertial vector follows s_N(t)), -1 (follows -s_N(t)) or 0
    (fixed); slew_threshold: step slew (rad) reported as a jump; gimbal: the gimbal geometry
    when the thrust axis comes from gimbal angles; angles (n, 2): their samples (rad) for a
    sampled timeline (None for a generator's).
    """

    name: str
    base: Scenario
    t: np.ndarray
    profile: Profile
    sun_signs: tuple[int, ...]
    slew_threshold: float = SLEW_THRESHOLD
    gimbal: Gimbal | None = None
    angles: np.ndarray | None = None
    notes: str = ""

    def headings(self, t: np.ndarray | None = None) -> Headings:
        """The directions at times t (s; default the samples)."""
        return self.profile(self.t if t is None else np.asarray(t, dtype=float))

    def step_scenario(self, k: int, BN: np.ndarray, alpha: float | None = None) -> Scenario:
        """Step k as a Scenario with current attitude BN (and array angle alpha, rad)."""
        H = self.headings(self.t[k:k + 1])
        reqs = []
        for j, r in enumerate(self.base.requirements):
            u, v = r.body_B, r.inertial_N
            if j == 0:
                u, v = H.h1_B[0], H.hR1_N[0]
            elif self.sun_signs[j]:
                v = self.sun_signs[j] * H.s_N[0]
            reqs.append(Requirement(r.kind, tuple(u), tuple(v), r.K, r.theta, r.name))
        array = self.base.array
        if array is not None and alpha is not None:
            array = ArrayGeometry(array.zero_B, float(alpha), array.sigma)
        return Scenario(f"{self.name}@t={self.t[k]:.9g}", tuple(frames.dcm_to_mrp(BN)),
                        tuple(reqs), array, self.base.tolerances, self.base.notes)


def sun_signs(base: Scenario) -> tuple[int, ...]:
    """Per requirement of base: +1 if its inertial vector is the Sun (the power requirement's
    inertial_N, within SUN_AXIS_TOL rad), -1 if it is -s, 0 otherwise."""
    power = base.power
    if power is None:
        return (0,) * len(base.requirements)
    s = np.asarray(power.inertial_N)
    signs = []
    for r in base.requirements:
        angle = frames.vector_angle(np.asarray(r.inertial_N), s)
        signs.append(1 if r.kind == "power" or angle <= SUN_AXIS_TOL
                     else -1 if angle >= math.pi - SUN_AXIS_TOL else 0)
    return tuple(signs)


def _check_base(base: Scenario) -> None:
    if not isinstance(base, Scenario):
        raise InputError("scenario", f"expected a Scenario, got {type(base).__name__}")
    if base.order[:1] != ("align",) or "align" in base.order[1:]:
        raise InputError("requirements", f"a timeline needs one alignment, first (the thrust "
                         f"axis on its request); got {base.order}")


def _check_times(t: np.ndarray) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise InputError("t", f"expected at least 2 sample times, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InputError("t", "must be finite (found NaN or infinity)")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if len(bad):
        raise InputError("t", f"must increase strictly: t[{bad[0] + 1}] = {t[bad[0] + 1]:.9g} "
                         f"after t[{bad[0]}] = {t[bad[0]]:.9g}")
    return t


def _finite_rows(v: Any, n: int, width: int, field_name: str, what: str) -> np.ndarray:
    """`v` as n finite rows of `width` numbers (text is not a number), else InputError."""
    try:
        raw = np.asarray(v)
        if raw.dtype.kind in "USV":
            raise TypeError(f"text of dtype {raw.dtype}")
        a = raw.astype(float)
    except (TypeError, ValueError):
        raise InputError(field_name, f"expected rows of {what}") from None
    if a.shape != (n, width):
        raise InputError(field_name, f"expected {n} rows of {what} (one per time), got "
                         f"shape {a.shape}")
    bad = np.flatnonzero(~np.isfinite(a).all(-1))
    if len(bad):
        raise InputError(f"{field_name}[{bad[0]}]", f"must be finite, got {a[bad[0]].tolist()}")
    return a


def _check_vectors(v: Any, n: int, field_name: str) -> np.ndarray:
    a = _finite_rows(v, n, 3, field_name, "3 numbers")
    scale = np.abs(a).max(axis=-1)  # scaled first: norms from 1e-300 to 1e300 do not overflow
    bad = np.flatnonzero(~(scale > 1e-300))
    if len(bad):
        raise InputError(f"{field_name}[{bad[0]}]", "zero vector has no direction")
    u = a / scale[:, None]
    u /= np.linalg.norm(u, axis=-1)[:, None]
    step = np.arctan2(np.linalg.norm(np.cross(u[:-1], u[1:]), axis=-1), _dot(u[:-1], u[1:]))
    bad = np.flatnonzero(step > MAX_SAMPLE_STEP)
    if len(bad):
        raise InputError(f"{field_name}[{bad[0] + 1}]", f"turns {math.degrees(step[bad[0]]):.1f}"
                         f" deg from the previous sample; at most "
                         f"{math.degrees(MAX_SAMPLE_STEP):.0f} deg (sample more densely)")
    return u


def _check_angles(v: Any, n: int, field_name: str) -> np.ndarray:
    return np.unwrap(_finite_rows(v, n, 2, field_name, "2 gimbal angles"), axis=0)


def _samples(n: Any, span: Any, field_name: str) -> np.ndarray:
    """n >= 2 equally spaced times over [0, span] (s)."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
        raise InputError("n", f"must be an integer >= 2 (samples), got {n!r}")
    if isinstance(span, bool) or not isinstance(span, int | float) or not 0 < span < math.inf:
        raise InputError(field_name, f"must be a positive duration, got {span!r}")
    return np.linspace(0.0, float(span), int(n))


def _threshold(x: Any) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float) or not 0.0 < x <= math.pi:
        raise InputError("slew_threshold", f"must be a number in (0, pi] rad, got {x!r}")
    return float(x)


def sampled_timeline(name: str, base: Scenario, t: Any, *, hR1_N: Any = None, h1_B: Any = None,
                     s_N: Any = None, gimbal: Gimbal | None = None, angles: Any = None,
                     slew_threshold: float = SLEW_THRESHOLD, notes: str = "") -> Timeline:
    """A Timeline through samples at times t (s). Omitted directions stay at the base
    scenario's (hR1_N, h1_B: the alignment; s_N: the power requirement's). With `gimbal`,
    `angles` (n, 2) (rad) give the thrust axis and h1_B must be omitted. Every vector is
    normalised; bad samples raise InputError naming the field and row."""
    _check_base(base)
    t = _check_times(t)
    n = len(t)
    align = base.requirements[0]
    if gimbal is not None and h1_B is not None:
        raise InputError("h1_B", "give either the thrust axis h1_B or gimbal angles, not both")
    if (gimbal is None) != (angles is None):
        raise InputError("gimbal", "gimbal angles need the gimbal geometry and vice versa")
    sun = base.power.inertial_N if base.power is not None else (1.0, 0.0, 0.0)
    if s_N is not None and base.power is None:
        raise InputError("s_N", "the base scenario has no power requirement (no Sun)")
    hR = _check_vectors(np.broadcast_to(align.inertial_N, (n, 3)) if hR1_N is None else hR1_N,
                        n, "hR1_N")
    s = _check_vectors(np.broadcast_to(sun, (n, 3)) if s_N is None else s_N, n, "s_N")
    h1 = None
    if gimbal is None:
        h1 = _check_vectors(np.broadcast_to(align.body_B, (n, 3)) if h1_B is None else h1_B,
                            n, "h1_B")
    ang = None if gimbal is None else _check_angles(angles, n, "gimbal_angles")
    return Timeline(name, base, t, sampled_profile(t, hR, h1, s, gimbal, ang), sun_signs(base),
                    _threshold(slew_threshold), gimbal, ang, notes)


# --------------------------------------------------------------------------------- generators


def _psyche_base() -> Scenario:
    return builtin("psyche-cruise")


def psyche_spiral(n: int = 121, days: float = 60.0, *, base: Scenario | None = None,
                  slew_threshold: float = SLEW_THRESHOLD) -> Timeline:
    """A Psyche-like spiral cruise: n samples over `days` (t in s).

    The heliocentric longitude advances 2 pi per 500 days (the Sun turns about 43 deg over 60
    days, 3 deg out of the plane); thrust is along-track tilted by a(t) = -25 + 12 sin(2 pi t
    / 40 d) deg towards the anti-Sun line and b(t) (0 to 20 deg) out of plane; the gimbal
    (axes B x then y, nominal +z) makes a momentum-dumping wobble of 2 and 1.5 deg
    (periods 5 and 7 days). Base: the psyche-cruise example (arrays within 5 deg, radiator
    kept 70 deg off the Sun).
    """
    base = _psyche_base() if base is None else base
    _check_base(base)
    day, deg = 86400.0, math.pi / 180.0
    gimbal = Gimbal(base.requirements[0].body_B, (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    g1, g2, h0 = (np.asarray(x) for x in (gimbal.axis1_B, gimbal.axis2_B, gimbal.nominal_B))

    def vectors(t: Any) -> tuple[Any, Any, Any]:
        lam = 0.3 + 2.0 * np.pi * t / (500.0 * day)
        r_hat = np.stack([np.cos(lam), np.sin(lam), 0.0 * lam], -1)
        along = np.stack([-np.sin(lam), np.cos(lam), 0.0 * lam], -1)
        z = np.stack([0.0 * lam, 0.0 * lam, 1.0 + 0.0 * lam], -1)
        s = -r_hat + math.tan(math.radians(3.0)) * z
        a = deg * (-25.0 + 12.0 * np.sin(2.0 * np.pi * t / (40.0 * day)))
        b = 20.0 * deg * t / (days * day)
        hR = (np.cos(a)[..., None] * along
              + np.sin(a)[..., None] * (np.cos(b)[..., None] * r_hat + np.sin(b)[..., None] * z))
        th1 = 2.0 * deg * np.sin(2.0 * np.pi * t / (5.0 * day))
        th2 = 1.5 * deg * np.cos(2.0 * np.pi * t / (7.0 * day))
        h1 = rotate(g1, th1, rotate(g2, th2, h0 + 0.0 * r_hat))
        return hR, h1, s

    t = _samples(n, days, "days") * day
    return Timeline("psyche-spiral", base, t, complex_step_profile(vectors),
                    sun_signs(base), _threshold(slew_threshold), gimbal, None,
                    "Psyche-like spiral cruise, slowly turning thrust and Sun, gimbal wobble")


def gimbal_sweep(n: int = 201, seconds: float = 200.0, *, delta: float = math.radians(20.0),
                 sweep: float = math.radians(40.0), K: float = 0.0,
                 radiator_B: tuple[float, float, float] | None = None,
                 radiator_theta: float = math.radians(150.0),
                 slew_threshold: float = SLEW_THRESHOLD) -> Timeline:
    """A gimbal sweep across the beta = pi/2 line of the paper's Figure 2 (t in s).

    Thrust axis h1_B = Rot(x_B, theta1) z_B with theta1 = -sweep cos(pi t / seconds); drive
    axis a = y_B, so beta = angle(a, h1) = pi/2 + theta1 (rad) sweeps pi/2 -+ sweep. The
    request hR1_N = z_N is fixed, the Sun at angle delta from it, s_N = (sin delta cos 30 deg,
    sin delta sin 30 deg, cos delta). Eq. (23): two max-power solutions exactly while
    |beta - pi/2| <= delta (with sweep > delta: a split, then a merge). Base attitude identity,
    array zero direction z_B. Requirements (align, power K), and with `radiator_B` a third:
    that body axis kept out of a cone of half-angle radiator_theta (rad) about the Sun.
    """
    if not 0.0 <= delta <= math.pi:
        raise InputError("delta", f"must be in [0, pi] rad, got {delta!r}")
    phi = math.radians(30.0)
    s0 = (math.sin(delta) * math.cos(phi), math.sin(delta) * math.sin(phi), math.cos(delta))
    reqs = [Requirement("align", (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), name="thrust"),
            Requirement("power", (0.0, 1.0, 0.0), s0, K=K, name="arrays")]
    if radiator_B is not None:
        reqs.append(Requirement("keep_out", tuple(radiator_B), s0, theta=radiator_theta,
                                name="radiator"))
    base = Scenario("gimbal-sweep", (0.0, 0.0, 0.0), tuple(reqs),
                    ArrayGeometry((0.0, 0.0, 1.0), 0.0))
    gimbal = Gimbal((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))

    def vectors(t: Any) -> tuple[Any, Any, Any]:
        th1 = -sweep * np.cos(np.pi * t / seconds)
        one = 1.0 + 0.0 * th1
        h1 = np.stack([0.0 * th1, -np.sin(th1), np.cos(th1)], -1)
        return (np.stack([0.0 * one, 0.0 * one, one], -1), h1,
                np.stack([s0[0] * one, s0[1] * one, s0[2] * one], -1))

    t = _samples(n, seconds, "seconds")
    return Timeline("gimbal-sweep", base, t, complex_step_profile(vectors),
                    sun_signs(base), _threshold(slew_threshold), gimbal, None,
                    f"gimbal sweep of beta across pi/2, delta = {math.degrees(delta):.6g} deg")


GENERATORS: dict[str, Callable[..., Timeline]] = {"psyche_spiral": psyche_spiral,
                                                  "gimbal_sweep": gimbal_sweep}
"""Built-in generators by the name used in timeline files (`generator = "..."`)."""


# --------------------------------------------------------------------------------- files

_GROUPS = {"hR1_N": ("hR1_N_x", "hR1_N_y", "hR1_N_z"), "h1_B": ("h1_B_x", "h1_B_y", "h1_B_z"),
           "s_N": ("s_N_x", "s_N_y", "s_N_z"), "gimbal": ("gimbal1", "gimbal2"),
           "gimbal_deg": ("gimbal1_deg", "gimbal2_deg")}
CSV_COLUMNS = ("t", *(c for cols in _GROUPS.values() for c in cols))
"""Columns a timeline CSV may have: t (s, required), hR1_N_{x,y,z} (N), h1_B_{x,y,z} (B),
gimbal1, gimbal2 (rad) or gimbal1_deg, gimbal2_deg, s_N_{x,y,z} (N); a group is all or none."""
_TIMELINE_KEYS = {"generator", "parameters", "csv", "t", "hR1_N", "h1_B", "s_N",
                  "gimbal_angles", "gimbal_angles_deg", "gimbal", "slew_threshold",
                  "slew_threshold_deg"}


def read_csv(text: str) -> dict[str, np.ndarray]:
    """The columns of a timeline CSV (header row, then one row per time) by group:
    {"t": (n,), "hR1_N": (n, 3), ...}; gimbal angles in rad under "gimbal_angles"."""
    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise InputError("csv", "empty file")
    header = [c.strip() for c in rows[0]]
    unknown = [c for c in header if c not in CSV_COLUMNS]
    if unknown:
        raise InputError("csv.columns", f"unknown column {unknown[0]!r}; allowed: "
                         f"{', '.join(CSV_COLUMNS)}")
    if len(set(header)) != len(header):
        raise InputError("csv.columns", "a column appears twice")
    if "t" not in header:
        raise InputError("csv.columns", "missing the time column t (s)")
    data = np.empty((len(rows) - 1, len(header)))
    for i, r in enumerate(rows[1:]):
        if len(r) != len(header):
            raise InputError(f"csv.row[{i}]", f"line {i + 2} has {len(r)} values, the header "
                             f"{len(header)}")
        for j, c in enumerate(r):
            try:
                data[i, j] = float(c)
            except ValueError:
                raise InputError(f"csv.{header[j]}[{i}]", f"line {i + 2}: not a number: "
                                 f"{c!r}") from None
    col = {c: data[:, j] for j, c in enumerate(header)}
    if "gimbal1" in col and "gimbal1_deg" in col:
        raise InputError("csv.columns", "give gimbal angles in rad or in deg, not both")
    out = {"t": col["t"]}
    for group, cols in _GROUPS.items():
        present = [c for c in cols if c in col]
        if present and len(present) != len(cols):
            missing = sorted(set(cols) - set(present))
            raise InputError("csv.columns", f"group {group} needs {', '.join(cols)}; missing "
                             f"{', '.join(missing)}")
        if present:
            v = np.stack([col[c] for c in cols], -1)
            if group == "gimbal_deg":
                out["gimbal_angles"] = np.radians(v)
            elif group == "gimbal":
                out["gimbal_angles"] = v
            else:
                out[group] = v
    return out


def _gimbal(d: Any, base: Scenario) -> Gimbal:
    if not isinstance(d, dict):
        raise InputError("timeline.gimbal", "expected a table with axis1_B, axis2_B")
    unknown = sorted(set(d) - {"axis1_B", "axis2_B"})
    if unknown:
        raise InputError(f"timeline.gimbal.{unknown[0]}", "unknown key; allowed: axis1_B, "
                         "axis2_B (the nominal thrust axis is the alignment's body_B)")
    return Gimbal(base.requirements[0].body_B, d.get("axis1_B", (1.0, 0.0, 0.0)),
                  d.get("axis2_B", (0.0, 1.0, 0.0)))


def from_dict(data: Any, folder: Path | None = None) -> Timeline:
    """A Timeline from a timeline document: a scenario document (the base, optional with a
    generator) plus a [timeline] table (keys in docs/timeline.md)."""
    if not isinstance(data, dict):
        raise InputError("file", "expected a table")
    data = dict(data)
    tl = data.pop("timeline", None)
    if not isinstance(tl, dict):
        raise InputError("timeline", "missing [timeline] table")
    unknown = sorted(set(tl) - _TIMELINE_KEYS)
    if unknown:
        raise InputError(f"timeline.{unknown[0]}", f"unknown key; allowed: "
                         f"{', '.join(sorted(_TIMELINE_KEYS))}")
    threshold = tl.get("slew_threshold", SLEW_THRESHOLD)
    if "slew_threshold_deg" in tl:
        threshold = math.radians(tl["slew_threshold_deg"]) if isinstance(
            tl["slew_threshold_deg"], int | float) else tl["slew_threshold_deg"]
    if "generator" in tl:
        return _generated(tl, data, _threshold(threshold))
    base = scenario_from_dict(data)
    name = data.get("name", base.name)
    source: dict[str, Any] = {}
    if "csv" in tl:
        inline = sorted(set(tl) & {"t", "hR1_N", "h1_B", "s_N", "gimbal_angles",
                                   "gimbal_angles_deg"})
        if inline:
            raise InputError(f"timeline.{inline[0]}", "give samples in the csv file or inline, "
                             "not both")
        source = read_csv(_read_text(Path(folder or ".") / str(tl["csv"]), "timeline.csv"))
    else:
        if "t" not in tl:
            raise InputError("timeline.t", "missing (sample times, s) or give csv = FILE")
        source = {k: tl[k] for k in ("t", "hR1_N", "h1_B", "s_N") if k in tl}
        if "gimbal_angles" in tl and "gimbal_angles_deg" in tl:
            raise InputError("timeline.gimbal_angles", "give rad or deg, not both")
        if "gimbal_angles" in tl:
            source["gimbal_angles"] = tl["gimbal_angles"]
        if "gimbal_angles_deg" in tl:
            deg = tl["gimbal_angles_deg"]
            source["gimbal_angles"] = np.radians(_check_angles(
                deg, len(deg) if isinstance(deg, list) else -1, "timeline.gimbal_angles_deg"))
    gimbal = None
    if "gimbal_angles" in source:
        gimbal = _gimbal(tl.get("gimbal", {}), base)
    elif "gimbal" in tl:
        raise InputError("timeline.gimbal", "gimbal geometry without gimbal angles")
    return _prefixed_timeline(lambda: sampled_timeline(
        name, base, source["t"], hR1_N=source.get("hR1_N"), h1_B=source.get("h1_B"),
        s_N=source.get("s_N"), gimbal=gimbal, angles=source.get("gimbal_angles"),
        slew_threshold=threshold, notes=data.get("notes", "")))


def _prefixed_timeline(build: Callable[[], Timeline]) -> Timeline:
    try:
        return build()
    except InputError as err:
        if err.field.startswith(("timeline", "csv", "slew")):
            raise
        raise InputError(f"timeline.{err.field}", err.problem) from None


def _generated(tl: dict[str, Any], data: dict[str, Any], threshold: float) -> Timeline:
    """A generator's timeline: [timeline.parameters] are its keyword arguments (`*_deg` keys
    in degrees); psyche_spiral takes the file's scenario keys, if any, as its base."""
    name = tl["generator"]
    if name not in GENERATORS:
        raise InputError("timeline.generator", f"unknown generator {name!r}; have "
                         f"{', '.join(GENERATORS)}")
    params = tl.get("parameters", {})
    if not isinstance(params, dict):
        raise InputError("timeline.parameters", "expected a table")
    for k, v in params.items():
        if k.endswith("_deg") and (isinstance(v, bool) or not isinstance(v, int | float)):
            raise InputError(f"timeline.parameters.{k}", f"expected a number, got {v!r}")
    params = {k.removesuffix("_deg"): math.radians(v) if k.endswith("_deg") else v
              for k, v in params.items()}
    scenario_keys = sorted(set(data) - {"name", "notes"})
    if scenario_keys and name == "psyche_spiral":
        params["base"] = scenario_from_dict(data)
    elif scenario_keys:
        raise InputError(scenario_keys[0], f"{name} builds its own scenario; remove the "
                         "scenario keys")
    try:
        return GENERATORS[name](slew_threshold=threshold, **params)
    except TypeError as err:
        raise InputError("timeline.parameters", str(err)) from None


def _read_text(path: Path, field_name: str) -> str:
    try:
        size = path.stat().st_size
        if size > 20 * MAX_FILE_BYTES:
            raise InputError(field_name, f"{path} is {size} bytes, the limit is "
                             f"{20 * MAX_FILE_BYTES}")
        return path.read_bytes().decode("utf-8")
    except OSError as err:
        raise InputError(field_name, f"cannot read {path}: {err.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(field_name, f"{path} is not UTF-8 text") from None


def loads_toml(text: str, folder: Path | None = None) -> Timeline:
    """A Timeline from TOML text (a csv = FILE is relative to `folder`)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError("file", f"malformed TOML: {err}") from None
    return from_dict(data, folder)


_BUILTIN = "data/timelines"


def builtin_names() -> list[str]:
    """Names of the built-in timelines (files in comparisons/data/timelines/)."""
    folder = resources.files("comparisons").joinpath(_BUILTIN)
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load(path: str | Path) -> Timeline:
    """A timeline file (.toml, a scenario plus [timeline]; or a bare .csv with the base
    scenario psyche-cruise), or a built-in timeline by name."""
    path = Path(path)
    if not path.exists() and str(path) in builtin_names():
        path = Path(str(resources.files("comparisons").joinpath(f"{_BUILTIN}/{path}.toml")))
    suffix = path.suffix.lower()
    if suffix == ".csv":
        s = read_csv(_read_text(path, "path"))
        return sampled_timeline(path.stem, _psyche_base(), s["t"], hR1_N=s.get("hR1_N"),
                                h1_B=s.get("h1_B"), s_N=s.get("s_N"))
    if suffix != ".toml":
        raise InputError("path", f"timeline files end in .toml or .csv (or name a built-in: "
                         f"{', '.join(builtin_names())}), got {path.name!r}")
    return loads_toml(_read_text(path, "path"), path.parent)


# --------------------------------------------------------------------------------- reference


@dataclass
class Event:
    """Something a reference follower must know about, at step `step` (time t, s)."""

    t: float
    step: int
    kind: str
    level: int | None = None
    value: float | None = None
    detail: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {"t": self.t, "step": self.step, "kind": self.kind, "level": self.level,
                "value": self.value, "detail": self.detail}


@dataclass
class TimelineReference:
    """The analytic reference along a timeline of n steps (see the module docstring).

    RN (n, 3, 3); sigma_RN (n, 3); psi (n,) on the base attitude's circle, unwrapped (rad);
    alpha (n,) array angle unwrapped (rad) or None; gamma (n,) incidence (rad) or None;
    cosine, violation, margin (n, m) per requirement (cosine units); case (n, m) analytic
    Case codes; components (n,) number of components of the last level's set; active (n,)
    ACTIVE codes and active_level (n,) their level (-1 when free); slew (n,) angle from the
    previous reference (rad; step 0 from the base attitude); omega_RN_N (n, 3) rad/s;
    rate_exact (n,) bool; domega_RN_N (n, 3) rad/s^2; events; headings at the samples.
    """

    timeline: Timeline
    RN: np.ndarray
    sigma_RN: np.ndarray
    psi: np.ndarray
    alpha: np.ndarray | None
    gamma: np.ndarray | None
    cosine: np.ndarray
    violation: np.ndarray
    margin: np.ndarray
    case: np.ndarray
    components: np.ndarray
    active: np.ndarray
    active_level: np.ndarray
    slew: np.ndarray
    omega_RN_N: np.ndarray
    rate_exact: np.ndarray
    domega_RN_N: np.ndarray
    events: list[Event]
    headings: Headings
    fd_step: float = 0.0
    """The finite-difference step (s) of the acceleration and of non-exact rates."""

    @property
    def t(self) -> np.ndarray:
        """Sample times (s)."""
        return self.timeline.t


def _requirements(tl: Timeline, H: Headings) -> list[Any]:
    n = len(H.h1_B)
    out = []
    for j, r in enumerate(tl.base.requirements):
        u = np.broadcast_to(np.asarray(r.body_B), (n, 3))
        v = np.broadcast_to(np.asarray(r.inertial_N), (n, 3))
        if j == 0:
            u, v = H.h1_B, H.hR1_N
        elif tl.sun_signs[j]:
            v = tl.sun_signs[j] * H.s_N
        cls = _KIND_CLASS[r.kind]
        extra = () if r.kind == "align" else (r.K,) if r.kind == "power" else (r.theta,)
        out.append(cls(u, v, *extra))
    return out


def _array(tl: Timeline) -> Any:
    a = tl.base.array
    return None if a is None else analytic.ArrayGeometry(np.asarray(a.zero_B), 0.0, a.sigma)


def _solve(tl: Timeline, BN: np.ndarray, H: Headings) -> Any:
    try:
        return analytic.reference(BN, _requirements(tl, H), _array(tl))
    except analytic.InputError as err:
        raise InputError(f"analytic.{err.field}", err.problem) from None


def circle_angle(h1_B: np.ndarray, DN: np.ndarray, R: np.ndarray) -> np.ndarray:
    """psi (rad) of the attitude PRV(h1_B, psi) DN nearest R (largest trace(RN R^T)), batched.

    trace(PRV(h, psi) M) = h.Mh + (tr M - h.Mh) cos(psi) - h.w sin(psi) with M = DN R^T and
    w = (M23 - M32, M31 - M13, M12 - M21).
    """
    M = DN @ np.swapaxes(R, -1, -2)
    hMh = np.einsum("...i,...ij,...j->...", h1_B, M, h1_B)
    axial = np.stack([M[..., 1, 2] - M[..., 2, 1], M[..., 2, 0] - M[..., 0, 2],
                      M[..., 0, 1] - M[..., 1, 0]], -1)
    return np.arctan2(-_dot(h1_B, axial), np.trace(M, axis1=-2, axis2=-1) - hMh)


def _components(arcs: tuple[np.ndarray, ...], k: int) -> list[tuple[float, float]]:
    """Components (lo, length) (rad) of scenario k of ArcSet.arcs(), in psi order."""
    lo, length, valid = (x[k] for x in arcs)
    return [(float(a), float(b)) for a, b, v in zip(lo, length, valid, strict=True) if v]


def _arc_gap(x: float, lo: float, length: float) -> tuple[float, float]:
    """(distance from x to the arc, nearest point of the arc) on the circle (rad)."""
    d = (x - lo) % (2.0 * math.pi)
    if d <= length + END_TOL:
        return 0.0, x
    after, before = d - length, 2.0 * math.pi - d
    return (after, lo + length) if after <= before else (before, lo)


def _nearest(x: float, comps: list[tuple[float, float]]) -> tuple[int, float, list[float]]:
    """(component index, nearest point, distances) of x to the components."""
    gaps = [_arc_gap(x, lo, ln) for lo, ln in comps]
    d = [g[0] for g in gaps]
    j = int(np.argmin(d))
    return j, gaps[j][1], d


def _choose(tl: Timeline, ref1: Any, H: Headings, BN0: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Event]]:
    """The continuity branch policy: (psi, RN, components, events) step by step."""
    n = len(tl.t)
    full = [(-math.pi, 2.0 * math.pi)]
    psi, RN = np.empty(n), np.empty((n, 3, 3))
    ncomp = np.empty(n, int)
    events: list[Event] = []
    prev = BN0
    arcs = [S.arcs() for S in ref1.spaces]
    for k in range(n):
        x = float(circle_angle(H.h1_B[k], ref1.DN[k], prev))
        spaces = [_components(a, k) for a in arcs] or [full]
        last = spaces[-1] or full
        j, p, d = _nearest(x, last)
        ncomp[k] = len(last)
        if len(last) > 1 and sorted(d)[1] - d[j] <= TIE_TOL:
            events.append(Event(float(tl.t[k]), k, "tie", len(spaces), d[j],
                                f"{len(last)} components equidistant from the previous "
                                "reference; the first in psi order is kept"))
        psi[k] = p
        RN[k] = analytic.frames.prv_to_dcm(H.h1_B[k], p) @ ref1.DN[k]
        for level, comps in enumerate(spaces[:-1] if k else [], start=1):
            if len(comps) < 2:
                continue
            cont, _, dc = _nearest(x, comps)
            here = _nearest(p, comps)[0]
            if here != cont and dc[here] - dc[cont] > TIE_TOL:
                events.append(Event(float(tl.t[k]), k, "branch_switch", level, dc[here],
                                    f"level {level} ({tl.base.requirements[level].kind}) "
                                    f"left its branch: a lower priority chose another"))
        if k and ncomp[k] != ncomp[k - 1]:
            kind = "split" if ncomp[k] > ncomp[k - 1] else "merge"
            events.append(Event(float(tl.t[k]), k, kind, len(spaces), float(ncomp[k]),
                                f"last-level set: {ncomp[k - 1]} -> {ncomp[k]} components"))
        prev = RN[k]
    return psi, RN, ncomp, events


def _array_policy(ref2: Any, alpha0: float) -> np.ndarray:
    """Array angle with continuity: Eq. (43)'s +-epsilon nearer the previous angle, unwrapped;
    held where the Sun is along the drive axis (alpha undefined)."""
    eps = np.abs(ref2.epsilon)
    centre = ref2.alpha - ref2.epsilon
    out = np.empty(len(centre))
    prev = alpha0
    for k in range(len(centre)):
        if ref2.array_flag[k] == SUN_ALONG_AXIS_FLAG:
            out[k] = prev
        else:
            cands = np.array([centre[k] + eps[k], centre[k] - eps[k]])
            c = cands + 2.0 * np.pi * np.round((prev - cands) / (2.0 * np.pi))
            out[k] = c[np.argmin(np.abs(c - prev))]
        prev = out[k]
    return out


def active(ref: Any, tl: Timeline) -> tuple[np.ndarray, np.ndarray]:
    """(ACTIVE code, level) per scenario of an analytic Reference: what fixes the angle about
    h1 at ref.psi: the first level whose set has it as an arc end (boundary if that level's
    cosine is at a bound, else extremum), or nothing (free, code 0, level -1)."""
    n = ref.psi.shape[0]
    code, level = np.zeros(n, int), np.full(n, -1)
    bounds = [r.bounds for r in tl.base.requirements]
    open_ = np.ones(n, bool)
    for j, S in enumerate(ref.spaces, start=1):
        lo, length, valid = S.arcs()
        ends = np.concatenate([lo, lo + length], -1)
        real = np.concatenate([valid & (length < 2 * np.pi)] * 2, -1)
        off = np.abs(np.angle(np.exp(1j * (ends - ref.psi[:, None]))))
        on_end = open_ & (real & (off <= ACTIVE_END_TOL)).any(-1)
        c = ref.cosine[:, j]
        at_bound = (np.abs(c - bounds[j][0]) <= 1e-9) | (np.abs(c - bounds[j][1]) <= 1e-9)
        code = np.where(on_end, np.where(at_bound, 1, 2), code)
        level = np.where(on_end, j, level)
        open_ &= ~on_end
    return code, level


def exact_rate(RN: np.ndarray, H: Headings, tl: Timeline, code: np.ndarray,
               level: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(omega_RN_N (n, 3) rad/s, exact mask (n,)) at attitudes RN (n, 3, 3) whose angle about
    h1 is fixed as `code`, `level` say (`active`), by implicit differentiation: alignment
    h1_B = RN hR1_N gives (h1 x p) . omega_R = p . (RN dhR1 - dh1) for p perpendicular to h1;
    a boundary c = u . RN v = bound gives (w x u) . omega_R = u . RN dv (w = RN v); an
    extremum h1 . (w x u) = 0 gives ((w . u) h1 - (h1 . w) u) . omega_R = -(dh1 . (w x u) +
    h1 . ((RN dv) x u)); a free point omega_R . h1 = 0. (u of later levels is fixed in B.)"""
    h1 = H.h1_B
    n = len(h1)
    p1 = np.cross(h1, np.where(np.abs(h1[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    p1 /= np.linalg.norm(p1, axis=-1, keepdims=True)
    p2 = np.cross(h1, p1)
    g = np.einsum("nij,nj->ni", RN, H.dhR1_N) - H.dh1_B
    row3, rhs3 = h1.copy(), np.zeros(n)
    for j, r in enumerate(tl.base.requirements[1:], start=1):
        sel = level == j
        if not sel.any():
            continue
        u = np.asarray(r.body_B)
        sign = tl.sun_signs[j]
        v = sign * H.s_N if sign else np.broadcast_to(np.asarray(r.inertial_N), (n, 3))
        w = np.einsum("nij,nj->ni", RN, v)
        Rdv = np.einsum("nij,nj->ni", RN, sign * H.ds_N)
        wxu = np.cross(w, u)
        boundary = (code == 1)[:, None]
        e_row = _dot(w, u)[:, None] * h1 - _dot(h1, w)[:, None] * u
        e_rhs = -(_dot(H.dh1_B, wxu) + _dot(h1, np.cross(Rdv, u)))
        row3 = np.where(sel[:, None], np.where(boundary, wxu, e_row), row3)
        rhs3 = np.where(sel, np.where(code == 1, _dot(u, Rdv), e_rhs), rhs3)
    A = np.stack([np.cross(h1, p1), np.cross(h1, p2), row3], -2)
    b = np.stack([_dot(p1, g), _dot(p2, g), rhs3], -1)
    exact = np.abs(_dot(row3, h1)) > SINGULAR_TOL
    omega_R = np.linalg.solve(np.where(exact[:, None, None], A, np.eye(3)), b[..., None])[..., 0]
    return np.einsum("nji,nj->ni", RN, omega_R), exact


def _vee_rate(Rdot: np.ndarray, R: np.ndarray) -> np.ndarray:
    """omega_N from dR/dt and R (dR/dt = -[omega_R~] R), antisymmetric part."""
    W = -Rdot @ np.swapaxes(R, -1, -2)
    W = 0.5 * (W - np.swapaxes(W, -1, -2))
    omega_R = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], -1)
    return np.einsum("nji,nj->ni", R, omega_R)


def locked_reference(tl: Timeline, RN: np.ndarray, t: np.ndarray, code: np.ndarray,
                     level: np.ndarray) -> tuple[np.ndarray, Headings]:
    """(RN at times t, headings) near the attitudes RN (n, 3, 3) with the same condition
    fixing the angle about h1 (`active`): the end of the same level's set nearest RN for a
    boundary or extremum, the nearest aligned attitude for a free point. This is the
    reference the continuity policy follows while its active condition does not change,
    forward and backward in time, so its derivative at t is the rate."""
    H = tl.headings(t)
    ref = _solve(tl, RN, H)
    psi = circle_angle(H.h1_B, ref.DN, RN)
    for j, S in enumerate(ref.spaces, start=1):
        sel = (level == j) & (code > 0)
        if not sel.any():
            continue
        lo, length, valid = S.arcs()
        ends = np.concatenate([lo, lo + length], -1)
        ok = np.concatenate([valid & (length < 2.0 * np.pi)] * 2, -1)
        off = np.where(ok, np.abs(np.angle(np.exp(1j * (ends - psi[:, None])))), np.inf)
        pick = np.take_along_axis(ends, np.argmin(off, -1)[:, None], -1)[:, 0]
        psi = np.where(sel & ok.any(-1), pick, psi)
    return analytic.frames.prv_to_dcm(H.h1_B, psi) @ ref.DN, H


def fd_omega(tl: Timeline, ref: TimelineReference, h: float, order: int = 4,
             steps: np.ndarray | None = None) -> np.ndarray:
    """omega_RN_N (len(steps), 3) rad/s by the central difference of step h (s) and order 2 or
    4 (STENCILS) of `locked_reference` around the steps (default all)."""
    if order not in STENCILS:
        raise InputError("order", f"finite-difference order must be one of {sorted(STENCILS)}")
    if isinstance(h, bool) or not isinstance(h, int | float) or not math.isfinite(h) or h <= 0:
        raise InputError("fd_step", f"must be a positive number of seconds, got {h!r}")
    k = np.arange(len(ref.t)) if steps is None else np.asarray(steps)
    RN, code, level, t = ref.RN[k], ref.active[k], ref.active_level[k], ref.t[k]
    Rdot = sum(w * locked_reference(tl, RN, t + j * h, code, level)[0]
               for j, w in STENCILS[order]) / h
    return _vee_rate(Rdot, RN)


def _acceleration(tl: Timeline, RN: np.ndarray, code: np.ndarray, level: np.ndarray,
                  h: float) -> np.ndarray:
    """domega_RN_N (n, 3) rad/s^2: order-4 central difference of the exact rate."""
    total = np.zeros((len(RN), 3))
    for j, w in STENCILS[4]:
        Rj, Hj = locked_reference(tl, RN, tl.t + j * h, code, level)
        total += w * exact_rate(Rj, Hj, tl, code, level)[0]
    return total / h


def _default_step(tl: Timeline) -> float:
    return float(np.min(np.diff(tl.t))) * 1e-2


def analytic_timeline(tl: Timeline, fd_step: float | None = None) -> TimelineReference:
    """The analytic reference along the timeline with the continuity branch policy, events,
    exact rate and order-4 acceleration (fd_step s, default 1% of the smallest sample step)."""
    h = _default_step(tl) if fd_step is None else fd_step
    H = tl.headings()
    n = len(tl.t)
    BN0 = tl.base.BN
    ref1 = _solve(tl, np.broadcast_to(BN0, (n, 3, 3)), H)
    psi, RN, ncomp, events = _choose(tl, ref1, H, BN0)
    ref2 = _solve(tl, RN, H)
    code, level = active(ref2, tl)
    omega, exact = exact_rate(RN, H, tl, code, level)
    slew = np.array([metrics.attitude_distance(a, b)
                     for a, b in zip(RN, np.concatenate([BN0[None], RN[:-1]]), strict=True)])
    alpha = None
    if ref2.alpha is not None:
        alpha = _array_policy(ref2, tl.base.array.angle)
    events += _jump_events(tl, slew, alpha)
    events.sort(key=lambda e: (e.step, e.kind))
    out = TimelineReference(tl, RN, ref2.sigma_RN, np.unwrap(psi), alpha, ref2.gamma,
                            ref2.cosine, ref2.violation, ref2.margin, ref2.case, ncomp, code,
                            level, slew, omega, exact, _acceleration(tl, RN, code, level, h),
                            events, H, h)
    if not exact.all():
        fd = fd_omega(tl, out, h, 4, np.flatnonzero(~exact))
        out.omega_RN_N[~exact] = fd
    return out


def _jump_events(tl: Timeline, slew: np.ndarray, alpha: np.ndarray | None) -> list[Event]:
    out = [Event(float(tl.t[k]), int(k), "jump", None, float(slew[k]),
                 f"reference slews {slew[k]:.4g} rad in one step (threshold "
                 f"{tl.slew_threshold:g})") for k in np.flatnonzero(slew > tl.slew_threshold)
           if k > 0]
    if alpha is not None:
        da = np.abs(np.diff(alpha))
        out += [Event(float(tl.t[k + 1]), int(k + 1), "array_jump", None, float(da[k]),
                      f"array angle moves {da[k]:.4g} rad in one step")
                for k in np.flatnonzero(da > tl.slew_threshold)]
    return out


def rate_convergence(tl: Timeline, ref: TimelineReference, h: float, order: int,
                     halvings: int = 3, steps: np.ndarray | None = None) -> list[float]:
    """Largest |omega_fd - omega_exact| (rad/s) over `steps` for the step h, h/2, ...
    (halvings + 1 values): each should fall by 2**order. Default steps: those with an exact
    rate, not next to an event (where a stencil may straddle a change of active condition)."""
    if steps is None:
        near = {e.step + d for e in ref.events for d in (-1, 0, 1)}
        steps = np.array([k for k in np.flatnonzero(ref.rate_exact) if k not in near], int)
    steps = np.asarray(steps)
    if len(steps) == 0:
        return [0.0] * (halvings + 1)
    out = []
    for i in range(halvings + 1):
        fd = fd_omega(tl, ref, h / 2**i, order, steps)
        out.append(float(np.max(np.linalg.norm(fd - ref.omega_RN_N[steps], axis=-1))))
    return out


# --------------------------------------------------------------------------------- peers


@dataclass
class StepCheck:
    """One step of a peer (oracle, Basilisk) against the analytic reference.

    outcome: the verdict (comparisons.verdict OUTCOMES); distance_rad: attitude angle between
    the peer and the analytic reference; omega_error: |omega_peer - omega_exact| (rad/s) or
    None; alpha_error: |array angle of the peer - the analytic one| wrapped to [0, pi] (rad)
    or None; certified: the oracle's own evidence flag.
    """

    step: int
    t: float
    outcome: str
    distance_rad: float | None
    reason: str = ""
    certified: bool | None = None
    omega_error: float | None = None
    alpha_error: float | None = None
    seconds: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return dict(self.__dict__)


def _prev(ref: TimelineReference, k: int) -> np.ndarray:
    return ref.timeline.base.BN if k == 0 else ref.RN[k - 1]


def _prev_alpha(ref: TimelineReference, k: int) -> float | None:
    if ref.alpha is None:
        return None
    return float(ref.timeline.base.array.angle if k == 0 else ref.alpha[k - 1])


def _analytic_solution(ref: TimelineReference, k: int, certified: bool | None = None
                       ) -> Solution:
    return Solution("ok", RN=ref.RN[k], psi=float(ref.psi[k]), certified=certified,
                    alpha=None if ref.alpha is None else float(ref.alpha[k]))


def oracle_timeline(ref: TimelineReference, stride: int = 1, steps: Any = None,
                    **options: Any) -> list[StepCheck]:
    """The oracle at every `stride`-th step (or at the given `steps`), each with the current
    attitude RN[k-1] (the one the analytic branch policy used, so the same problem), judged
    by comparisons.verdict; `options` go to oracle.solve."""
    from comparisons.solvers.oracle import OracleSolver
    from comparisons.verdict import judge

    if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
        raise InputError("stride", f"must be a positive integer, got {stride!r}")
    solver = OracleSolver(**options)
    out = []
    for k in range(0, len(ref.t), stride) if steps is None else steps:
        scn = ref.timeline.step_scenario(k, _prev(ref, k), _prev_alpha(ref, k))
        truth = solver.solve_one(scn)
        v = judge(scn, _analytic_solution(ref, k), truth)
        dist = None if truth.RN is None else metrics.attitude_distance(truth.RN, ref.RN[k])
        out.append(StepCheck(k, float(ref.t[k]), v.outcome, dist, v.reason, truth.certified,
                             seconds=truth.seconds))
    return out


@dataclass
class BasiliskRun:
    """oneAxisSolarArrayPoint (and solarArrayReference) along the timeline: per step its
    sigma_RN, omega_RN_N and domega_RN_N (its own finite differences across calls), the array
    angle theta and thetaDot (rad, rad/s; None without an array), and the comparison."""

    sigma_RN: np.ndarray
    omega_RN_N: np.ndarray
    domega_RN_N: np.ndarray
    checks: list[StepCheck]
    reason: str = ""
    theta: np.ndarray | None = None
    theta_dot: np.ndarray | None = None


def _wrapped(x: float) -> float:
    return abs(math.remainder(x, 2.0 * math.pi))


def basilisk_timeline(ref: TimelineReference) -> BasiliskRun:
    """Drive Basilisk's oneAxisSolarArrayPoint (and, with an array, solarArrayReference on its
    output) through the timeline with real times: one SelfInit and Reset, then UpdateState(t_ns)
    per step, so its rates are finite differences across calls. At step k the attitude input
    is RN[k-1], the Sun RN[k-1] s_N(t_k), the current array angle alpha[k-1]. Each step is
    judged against the analytic reference taken as the truth (the oracle checks that one) by
    comparisons.verdict (tie = equal violations, different attitude)."""
    from comparisons.solvers.basilisk import module_inputs, unsupported_reason
    from comparisons.verdict import judge

    tl = ref.timeline
    n = len(tl.t)
    empty = BasiliskRun(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), [])
    reason = unsupported_reason(tl.step_scenario(0, tl.base.BN))
    try:
        from Basilisk.architecture import messaging
        from Basilisk.fswAlgorithms import oneAxisSolarArrayPoint, solarArrayReference
    except ImportError as err:
        reason = f"Basilisk cannot be imported: {err}"
    if reason:
        empty.reason = reason
        return empty
    nav = messaging.NavAttMsgPayload()
    nav_msg = messaging.NavAttMsg().write(nav)
    mod = oneAxisSolarArrayPoint.oneAxisSolarArrayPoint()
    mod.ModelTag = "xcheckTimeline"
    mod.attNavInMsg.subscribeTo(nav_msg)
    arr = hinge = hinge_msg = None
    if ref.alpha is not None:
        hinge = messaging.HingedRigidBodyMsgPayload()
        hinge_msg = messaging.HingedRigidBodyMsg().write(hinge)
        arr = solarArrayReference.solarArrayReference()
        arr.ModelTag = "xcheckTimelineArray"
        arr.attitudeFrame, arr.pointingMode = 0, 0
        arr.a1Hat_B = list(tl.base.power.body_B)
        arr.a2Hat_B = list(tl.base.array.zero_B)
        arr.attNavInMsg.subscribeTo(nav_msg)
        arr.attRefInMsg.subscribeTo(mod.attRefOutMsg)
        arr.hingedRigidBodyInMsg.subscribeTo(hinge_msg)
    sigma, omega, domega = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    theta, theta_dot = np.zeros(n), np.zeros(n)
    checks = []
    for k in range(n):
        scn = tl.step_scenario(k, _prev(ref, k), _prev_alpha(ref, k))
        m = module_inputs(scn)
        mod.h1Hat_B, mod.hHat_N, mod.a1Hat_B = m.h1_B.tolist(), m.hR_N.tolist(), m.a1_B.tolist()
        mod.a2Hat_B, mod.h2Hat_B = m.a2_B.tolist(), [0.0, 0.0, 0.0]
        mod.alignmentPriority = m.alignment_priority
        nav.sigma_BN = list(scn.sigma_BN)
        nav.vehSunPntBdy = m.s_B.tolist()
        t_ns = int(np.rint(tl.t[k] * 1e9))
        nav_msg.write(nav, t_ns)
        if arr is not None:
            hinge.theta = _prev_alpha(ref, k)
            hinge_msg.write(hinge, t_ns)
        if k == 0:
            for module in (mod, arr) if arr is not None else (mod,):
                module.SelfInit()
                module.Reset(0)
        mod.UpdateState(t_ns)
        out = mod.attRefOutMsg.read()
        sigma[k], omega[k], domega[k] = out.sigma_RN, out.omega_RN_N, out.domega_RN_N
        alpha_error = None
        if arr is not None:
            arr.UpdateState(t_ns)
            hout = arr.hingedRigidBodyRefOutMsg.read()
            theta[k], theta_dot[k] = hout.theta, hout.thetaDot
            alpha_error = _wrapped(theta[k] - ref.alpha[k])
        RN = frames.mrp_to_dcm(sigma[k])
        cand = Solution("ok", RN=RN, alpha=None if arr is None else float(theta[k]))
        v = judge(scn, cand, _analytic_solution(ref, k, certified=True))
        checks.append(StepCheck(k, float(tl.t[k]), v.outcome,
                                metrics.attitude_distance(RN, ref.RN[k]), v.reason,
                                omega_error=float(np.linalg.norm(omega[k] - ref.omega_RN_N[k]))
                                if k else None, alpha_error=alpha_error))
    return BasiliskRun(sigma, omega, domega, checks, "", None if arr is None else theta,
                       None if arr is None else theta_dot)


# --------------------------------------------------------------------------------- results


@dataclass
class TimelineResult:
    """Everything a timeline run produced."""

    reference: TimelineReference
    oracle: list[StepCheck] | None = None
    basilisk: BasiliskRun | None = None
    convergence: dict[int, list[float]] = field(default_factory=dict)
    fd_base_step: float = 0.0


def rows(result: TimelineResult) -> list[dict[str, Any]]:
    """One JSON-serialisable dict per step: time, attitude, angles, margins, rates, checks."""
    ref = result.reference
    tl = ref.timeline
    oracle = {c.step: c for c in result.oracle or []}
    bsk = {c.step: c for c in (result.basilisk.checks if result.basilisk else [])}
    names = [f"{j}:{r.kind}" + (f" {r.name}" if r.name else "")
             for j, r in enumerate(tl.base.requirements)]
    events: dict[int, list[str]] = {}
    for e in ref.events:
        events.setdefault(e.step, []).append(e.kind)
    out = []
    for k in range(len(tl.t)):
        d: dict[str, Any] = {
            "t": float(tl.t[k]), "sigma_RN": ref.sigma_RN[k].tolist(), "psi": float(ref.psi[k]),
            "alpha": None if ref.alpha is None else float(ref.alpha[k]),
            "gamma": None if ref.gamma is None else float(ref.gamma[k]),
            "slew": float(ref.slew[k]), "components": int(ref.components[k]),
            "active": ACTIVE[int(ref.active[k])],
            "omega_RN_N": ref.omega_RN_N[k].tolist(), "rate_exact": bool(ref.rate_exact[k]),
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


def run_timeline(tl: Timeline, *, oracle_stride: int | None = 1, basilisk: bool = True,
                 fd_step: float | None = None, oracle_options: dict[str, Any] | None = None
                 ) -> TimelineResult:
    """Reference, rates and convergence (orders 2 and 4), the oracle every `oracle_stride`
    steps (None: no oracle) and Basilisk (if asked and the order fits its module)."""
    ref = analytic_timeline(tl, fd_step)
    h0 = _default_step(tl) * 10.0
    conv = {order: rate_convergence(tl, ref, h0, order) for order in STENCILS}
    orc = None if oracle_stride is None else oracle_timeline(ref, oracle_stride,
                                                             **(oracle_options or {}))
    bsk = basilisk_timeline(ref) if basilisk else None
    return TimelineResult(ref, orc, bsk, conv, h0)


# --------------------------------------------------------------------------------- CLI


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add `timeline FILE` to an argparse sub-parser collection; returns the sub-parser."""
    p = subparsers.add_parser(
        "timeline", help="a timeline campaign: reference, rates and checks over time",
        description="Follow the analytic reference along a timeline (TOML or CSV file, or a "
        f"built-in: {', '.join(builtin_names())}), check it step by step against the oracle "
        "and Basilisk, and write rows (CSV, JSON Lines), plots and a Markdown section.",
    )
    p.add_argument("file", help="timeline file or built-in name")
    p.add_argument("--out", type=Path, default=None, help="output folder (runs/timeline-NAME)")
    p.add_argument("--oracle-stride", type=int, default=1, metavar="N",
                   help="run the oracle every N steps (0: never; default 1)")
    p.add_argument("--no-basilisk", action="store_true", help="skip Basilisk")
    p.add_argument("--fd-step", type=float, default=None, metavar="S",
                   help="finite-difference step, s (default 1%% of the smallest sample step)")
    return p


def run(args: argparse.Namespace) -> int:
    """Run `xcheck timeline`: 1 if the oracle finds the analytic reference worse (or failing)
    at some step, else 0 (an uncertified oracle step is reported, not counted)."""
    from comparisons.timeline_plots import markdown_section

    if args.oracle_stride < 0:
        raise InputError("--oracle-stride", f"must be >= 0, got {args.oracle_stride}")
    tl = load(args.file)
    result = run_timeline(tl, oracle_stride=args.oracle_stride or None,
                          basilisk=not args.no_basilisk, fd_step=args.fd_step)
    out = args.out or Path("runs") / f"timeline-{tl.name}"
    out.mkdir(parents=True, exist_ok=True)
    write_csv(result, out / "timeline.csv")
    write_jsonl(result, out / "timeline.jsonl")
    md = markdown_section(result, out)
    (out / "timeline.md").write_text(md, encoding="utf-8")
    print(md)
    bad = [c for c in result.oracle or [] if c.outcome in ("worse", "solver_error")]
    return 1 if bad else 0
