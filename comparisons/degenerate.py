"""The singular-geometry library: degeneracies of the problem's vectors, alone and in pairs.

Each scenario is a base problem, the alignment (h1_B on hR1_N), one power requirement (drive
axis a_B, Sun s_N, bound K) with a solar array, and one keep-out cone (body axis c_B, inertial
axis c_N, half-angle theta), in which one or two *pins* make the geometry singular:

- `a-h1`: a_B along +-h1_B (beta = 0 or pi of Eq. 22: the power constant on the circle);
- `s-hR1`: s_N along +-hR1_N (delta = 0 or pi; with `a-h1`, the Sun on the drive axis);
- `cone-h1`, `cone-hR1`: the cone's body axis along +-h1_B, its inertial axis along +-hR1_N
  (the cone's cosine constant on the circle);
- `cone-s`: the cone about +-the Sun;
- `current-hR1`: the current attitude with h1 on +-hR1 (Eq. 7's axis undefined);
- `tangent-K`: K at a critical value of Eq. 31 (|m -+ r|: the band touches the circle);
- `tangent-cone`: theta at a tangency of the cone with the circle.

A pin holds exactly (the same floats), at +-1 and +-4 ulp of one component (np.nextafter), and
at log-spaced angles 1e-16 to 1e-3 rad along a seeded direction perpendicular to the target;
pairs of pins combine exactly, at 1 ulp and at 1e-15 rad. The base is written in a coordinate
frame (`axes`: h1 = +Z, hR1 = +X, a = +Y as unit tests like to write them) and in a seeded
generic frame (`generic`), each in both priority orders the analytic solver supports (`align`:
align, power, keep-out; `power`: power, align, keep-out); `frames` more copies of each in
random body and inertial frames (comparisons.variants). Also Basilisk's oneAxisSolarArrayPoint
unit-test grid (`bsk-grid`: Sun and heading alpha apart, h1 and a1 delta apart, 5 x 5 angles).

Names say what a scenario is: `dg-generic-power-a-h1+-ulp4,s-hR1+-exact` is the generic base,
power first, a along -h1 at 4 ulp, s along +hR1 exactly.
"""

from __future__ import annotations

import itertools
import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from comparisons import frames, variants
from comparisons.generators import smallest_rotation_DN
from comparisons.scenario import ArrayGeometry, Requirement, Scenario

ULPS: tuple[int, ...] = (1, -1, 4, -4)
"""Offsets of one component, in units in the last place."""
ANGLES_RAD: tuple[float, ...] = (1e-16, 1e-15, 1e-14, 1e-12, 1e-9, 1e-6, 1e-3)
"""Log-spaced offsets along a perpendicular direction, rad."""
PAIR_OFFSETS: tuple[str, ...] = ("exact", "ulp1", "1e-15")
"""Offsets at which two pins are combined."""
PINS: tuple[str, ...] = ("a-h1", "s-hR1", "cone-h1", "cone-hR1", "cone-s", "current-hR1")
"""Parallel / anti-parallel pins."""
TANGENCIES: tuple[str, ...] = ("tangent-K", "tangent-cone")
BASES: tuple[str, ...] = ("axes", "generic")
ORDERS: tuple[str, ...] = ("align", "power")
DEFAULT_SIZE = 600
"""Scenarios of `library()` by default (an even selection of the whole set)."""


Vec = np.ndarray


@dataclass(frozen=True)
class Problem:
    """The base problem's vectors (unit, float64) and numbers; pins edit a copy."""

    BN: np.ndarray
    h1_B: Vec
    hR1_N: Vec
    a_B: Vec
    s_N: Vec
    K: float
    c_B: Vec
    c_N: Vec
    theta: float


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _perpendicular(v: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    w = rng.normal(size=3)
    return _unit(w - (w @ v) * v)


def base_problem(frame: str, seed: int) -> Problem:
    """The base problem in the coordinate frame (`axes`) or a seeded generic frame."""
    rng = np.random.default_rng([seed, BASES.index(frame)])
    if frame == "axes":
        z, x, y = np.eye(3)[2], np.eye(3)[0], np.eye(3)[1]
        return Problem(np.eye(3), z, x, y, _unit(np.array([1.0, 2.0, 3.0])), 0.0,
                       x, _unit(np.array([0.0, 1.0, 1.0])), 0.6)
    units = [_unit(rng.normal(size=3)) for _ in range(6)]
    BN = variants.random_rotations(1, seed)[0]
    return Problem(BN, *units[:4], float(rng.choice([0.0, 0.2])), units[4], units[5], 0.6)


def _at(target: np.ndarray, offset: str, rng: np.random.Generator) -> np.ndarray:
    """target exactly, one component k ulp off (`ulpK`, `ulp-K`), or `ANGLE` rad off along a
    seeded perpendicular."""
    v = np.array(target, dtype=float)
    if offset == "exact":
        return v
    if offset.startswith("ulp"):
        k = int(offset[3:])
        # a component whose nudge keeps the norm within 4e-16 of 1, so that the Scenario keeps
        # the vector as written (comparisons.scenario.unit_vector)
        ok = np.flatnonzero(np.abs(v) * abs(k) * np.finfo(float).eps <= 3e-16)
        i = int(rng.choice(ok)) if ok.size else int(np.argmin(np.abs(v)))
        for _ in range(abs(k)):
            v[i] = np.nextafter(v[i], math.copysign(math.inf, k))
        return v
    eps = float(offset)
    return math.cos(eps) * v + math.sin(eps) * _perpendicular(v, rng)


def _aligned_BN(BN: np.ndarray, h1_B: np.ndarray, v_N: np.ndarray) -> np.ndarray:
    """The current attitude turned so that its h1 lies on v_N."""
    return smallest_rotation_DN(BN, h1_B, v_N)


def _circle_range(u_B: np.ndarray, v_N: np.ndarray, p: Problem) -> tuple[float, float]:
    """(min, max) of u_B . RN v_N over the aligned circle: cos(beta + delta), cos(beta - delta)
    with beta = angle(u, h1), delta = angle(v, hR1)."""
    beta = math.atan2(np.linalg.norm(np.cross(u_B, p.h1_B)), u_B @ p.h1_B)
    delta = math.atan2(np.linalg.norm(np.cross(v_N, p.hR1_N)), v_N @ p.hR1_N)
    return math.cos(beta + delta), math.cos(beta - delta)


def _pin(p: Problem, pin: str, sign: float, offset: str,
         rng: np.random.Generator) -> Problem:
    """The problem with one pin applied (sign: parallel +1, anti-parallel -1; for the
    tangencies, which of the two touching values)."""
    d = dict(vars(p))
    if pin == "a-h1":
        d["a_B"] = _at(sign * p.h1_B, offset, rng)
    elif pin == "s-hR1":
        d["s_N"] = _at(sign * p.hR1_N, offset, rng)
    elif pin == "cone-h1":
        d["c_B"] = _at(sign * p.h1_B, offset, rng)
    elif pin == "cone-hR1":
        d["c_N"] = _at(sign * p.hR1_N, offset, rng)
    elif pin == "cone-s":
        d["c_N"] = _at(sign * p.s_N, offset, rng)
    elif pin == "current-hR1":
        d["BN"] = _aligned_BN(p.BN, p.h1_B, _unit(_at(sign * p.hR1_N, offset, rng)))
    elif pin == "tangent-K":
        lo, hi = _circle_range(_unit(p.a_B), _unit(p.s_N), p)
        K = min(abs(hi if sign > 0 else lo), 1.0)
        d["K"] = min(max(_shift(K, offset), 0.0), 1.0)
    elif pin == "tangent-cone":
        lo, hi = _circle_range(_unit(p.c_B), _unit(p.c_N), p)
        theta = math.acos(max(-1.0, min(1.0, hi if sign > 0 else lo)))
        d["theta"] = min(max(_shift(theta, offset), 0.0), math.pi)
    else:
        raise ValueError(f"unknown pin {pin!r}")
    return Problem(**d)


def _shift(x: float, offset: str) -> float:
    """A number exactly, k ulp off, or off by +ANGLE (tangencies)."""
    if offset == "exact":
        return x
    if offset.startswith("ulp"):
        k = int(offset[3:])
        for _ in range(abs(k)):
            x = float(np.nextafter(x, math.copysign(math.inf, k)))
        return x
    return x + float(offset)


def _scenario(name: str, p: Problem, order: str, notes: str) -> Scenario:
    a = tuple(float(x) for x in p.a_B)
    align = Requirement("align", tuple(p.h1_B), tuple(p.hR1_N), name="h1")
    power = Requirement("power", a, tuple(p.s_N), K=p.K, name="array")
    cone = Requirement("keep_out", tuple(p.c_B), tuple(p.c_N), theta=p.theta, name="cone")
    a_unit = np.array(power.body_B)
    b = np.cross(a_unit, [0.3, -0.5, 0.8] if abs(a_unit @ _unit(np.array([0.3, -0.5, 0.8])))
                 < 0.9 else [1.0, 0.0, 0.0])
    b = _unit(b - (b @ a_unit) * a_unit)
    reqs = (align, power, cone) if order == "align" else (power, align, cone)
    return Scenario(name, tuple(float(x) for x in frames.dcm_to_mrp(p.BN)), reqs,
                    array=ArrayGeometry(tuple(float(x) for x in b)), notes=notes)


def _offset_tag(offset: str) -> str:
    return offset if not offset[0].isdigit() else f"{float(offset):g}"


def _single_offsets(pin: str) -> list[str]:
    angles = ANGLES_RAD if pin not in TANGENCIES else (1e-15, 1e-12, 1e-9, 1e-6)
    return ["exact", *(f"ulp{k}" for k in ULPS), *(repr(x) for x in angles)]


_SIGN = {1.0: "+", -1.0: "-"}


def _cases() -> list[tuple[tuple[tuple[str, float, str], ...], str]]:
    """((pin, sign, offset), ...) per case, with a note."""
    out = []
    for pin in PINS + TANGENCIES:
        for sign in (1.0, -1.0):
            for off in _single_offsets(pin):
                out.append((((pin, sign, off),), "one degeneracy"))
    for (p1, p2) in itertools.combinations((*PINS, "tangent-K"), 2):
        if {p1, p2} == {"cone-hR1", "cone-s"}:
            continue  # both move the cone's inertial axis
        for s1, s2 in itertools.product((1.0, -1.0), repeat=2):
            for off in PAIR_OFFSETS:
                out.append((((p1, s1, off), (p2, s2, off)), "two degeneracies at once"))
    return out


def _case_name(pins: tuple[tuple[str, float, str], ...]) -> str:
    return ",".join(f"{pin}{_SIGN[sign]}{_offset_tag(off)}" for pin, sign, off in pins)


def _build(base: str, order: str, pins: tuple[tuple[str, float, str], ...], note: str,
           seed: int) -> Scenario:
    name = _case_name(pins)
    rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
    p = base_problem(base, seed)
    for pin, sign, off in pins:
        p = _pin(p, pin, sign, off, rng)
    what = "; ".join(f"{pin} {'parallel' if sign > 0 else 'anti-parallel'} {off}"
                     for pin, sign, off in pins)
    return _scenario(f"dg-{base}-{order}-{name}", p, order,
                     f"{note}: {what} ({base} frame, {order} first)")


def bsk_grid() -> list[Scenario]:
    """Basilisk's oneAxisSolarArrayPoint unit-test grid: BN = I, Sun (1, 2, 3), a1 (9, 8, 7);
    the heading alpha from the Sun about Sun x (4, 5, 6), h1 delta from a1 about a1 x (6, 5, 4),
    alpha and delta in {0, pi/5, ..., 4 pi/5}; K = 0, no cone; both orders. At alpha = delta = 0
    two pairs are exactly parallel (h1 = a1, hR1 = Sun)."""
    sun, a1 = _unit(np.array([1.0, 2.0, 3.0])), _unit(np.array([9.0, 8.0, 7.0]))
    ax_n, ax_b = _unit(np.cross(sun, [4.0, 5.0, 6.0])), _unit(np.cross(a1, [6.0, 5.0, 4.0]))
    ang = np.linspace(0.0, math.pi, 5, endpoint=False)
    out = []
    for (i, alpha), (j, delta), order in itertools.product(enumerate(ang), enumerate(ang), ORDERS):
        hN = frames.prv(ax_n, alpha) @ sun if alpha else sun
        hB = frames.prv(ax_b, delta) @ a1 if delta else a1
        align = Requirement("align", tuple(hB), tuple(hN), name="h1")
        power = Requirement("power", tuple(a1), tuple(sun), K=0.0, name="array")
        reqs = (align, power) if order == "align" else (power, align)
        out.append(Scenario(f"bsk-grid-{order}-alpha{i}-delta{j}", (0.0, 0.0, 0.0), reqs,
                            notes=f"Basilisk unit-test grid: alpha = {i} pi/5, delta = {j} pi/5, "
                                  f"{order} first"))
    return out


def family(seed: int = 0, size: int | None = DEFAULT_SIZE, frames_per_case: int = 1,
           keep: Callable[[Scenario], bool] | None = None) -> list[Scenario]:
    """The library: every case in both bases and both orders, with `frames_per_case` random-frame
    variants each, plus the Basilisk grid; `size` scenarios evenly chosen from it (None: all)."""
    out = bsk_grid()
    for pins, note in _cases():
        for base, order in itertools.product(BASES, ORDERS):
            s = _build(base, order, pins, note, seed)
            out.append(s)
            out += [v.scenario for v in variants.frame_variants(
                s, frames_per_case, seed=seed * 7919 + len(out))]
    if keep is not None:
        out = [s for s in out if keep(s)]
    if size is not None and size < len(out):
        idx = np.unique(np.linspace(0, len(out) - 1, size).round().astype(int))
        out = [out[i] for i in idx]
    return out


def library(seed: int = 0, size: int | None = DEFAULT_SIZE) -> list[Scenario]:
    """The default selection of the singular-geometry library (`family` with one frame
    variant per case)."""
    return family(seed, size)
