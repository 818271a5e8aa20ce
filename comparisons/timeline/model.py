"""The timeline model: a base Scenario and three directions sampled over time (the
requested thrust direction, the thrust axis, possibly by a `Gimbal`, and the Sun), their
validation, the headings at any time, and what a reference along a timeline is
(`TimelineReference`, its `Event`s).

A timeline is a base Scenario (requirements in priority order, the array, the attitude at
t0) plus three directions sampled over time t (s): the requested thrust direction hR1_N(t),
the thrust axis h1_B(t) (given directly, or by the two angles of a gimballed thruster, see
`Gimbal`) and the Sun s_N(t). Requirement 0 must be the alignment (it takes h1_B, hR1_N);
every requirement whose inertial vector is +-s of the base's power requirement follows +-s_N(t).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

import analytic
from comparisons import frames
from comparisons.errors import InputError
from comparisons.scenario import (
    ArrayGeometry,
    Requirement,
    Scenario,
    unit_vector,
)

SLEW_THRESHOLD = 0.1
"""Default step slew (rad) above which a `jump` event is reported."""
SUN_AXIS_TOL = 1e-9
"""A cone axis within this (rad) of +-s follows the Sun."""
MAX_SAMPLE_STEP = math.radians(60.0)
"""Largest angle between consecutive samples of a direction (interpolation stays defined)."""
_KIND_CLASS = {"align": analytic.Align, "power": analytic.Power, "keep_in": analytic.KeepIn,
               "keep_out": analytic.KeepOut}


def dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", x, y)


def rotate(e_B: np.ndarray, theta: np.ndarray, v_B: np.ndarray) -> np.ndarray:
    """v turned right-handed (active) by theta (rad) about unit e, batched (Rodrigues)."""
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    return v_B * c + np.cross(e_B, v_B) * s + e_B * dot(e_B, v_B)[..., None] * (1.0 - c)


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
    return u, (dv - u * dot(u, dv)[..., None]) / n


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


def check_base(base: Scenario) -> None:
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
    step = np.arctan2(np.linalg.norm(np.cross(u[:-1], u[1:]), axis=-1), dot(u[:-1], u[1:]))
    bad = np.flatnonzero(step > MAX_SAMPLE_STEP)
    if len(bad):
        raise InputError(f"{field_name}[{bad[0] + 1}]", f"turns {math.degrees(step[bad[0]]):.1f}"
                         f" deg from the previous sample; at most "
                         f"{math.degrees(MAX_SAMPLE_STEP):.0f} deg (sample more densely)")
    return u


def check_angles(v: Any, n: int, field_name: str) -> np.ndarray:
    return np.unwrap(_finite_rows(v, n, 2, field_name, "2 gimbal angles"), axis=0)


def sample_times(n: Any, span: Any, field_name: str) -> np.ndarray:
    """n >= 2 equally spaced times over [0, span] (s)."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
        raise InputError("n", f"must be an integer >= 2 (samples), got {n!r}")
    if isinstance(span, bool) or not isinstance(span, int | float) or not 0 < span < math.inf:
        raise InputError(field_name, f"must be a positive duration, got {span!r}")
    return np.linspace(0.0, float(span), int(n))


def check_threshold(x: Any) -> float:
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
    check_base(base)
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
    ang = None if gimbal is None else check_angles(angles, n, "gimbal_angles")
    return Timeline(name, base, t, sampled_profile(t, hR, h1, s, gimbal, ang), sun_signs(base),
                    check_threshold(slew_threshold), gimbal, ang, notes)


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
    """The analytic reference along a timeline of n steps (comparisons.timeline.reference).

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


def step_requirements(tl: Timeline, H: Headings) -> list[Any]:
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


def step_array(tl: Timeline) -> Any:
    a = tl.base.array
    return None if a is None else analytic.ArrayGeometry(np.asarray(a.zero_B), 0.0, a.sigma)


def solve_steps(tl: Timeline, BN: np.ndarray, H: Headings) -> Any:
    try:
        return analytic.reference(BN, step_requirements(tl, H), step_array(tl))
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
    return np.arctan2(-dot(h1_B, axial), np.trace(M, axis1=-2, axis2=-1) - hMh)
