"""Scenario generators, all deterministic: random geometry, the paper's Figure 2 grid, K sweeps.

On the circle of aligned attitudes `RN(psi) = PRV(h1_B, psi) DN`, a requirement's cosine is
`c(psi) = m + p cos(psi) + q sin(psi)`, and with `t = tan(psi/2)` this is the paper's
Eq. 12, `(A t^2 + B t + C) / (1 + t^2)`, with `A = m - p`, `B = 2 q`, `C = m + p` (Eq. 13).
`requirement_on_circle` builds body and inertial vectors that produce a given (m, p, q) at the
psi-origin of the D frame of Eq. 7 (the smallest rotation of BN that aligns h1 with hR1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from comparisons import frames
from comparisons.errors import InputError
from comparisons.scenario import KINDS, ArrayGeometry, Requirement, Scenario

H1_B = (0.0, 0.0, 1.0)
"""Body vector aligned in the constructed geometries (the e_psi of Eq. 8)."""
HR1_N = (0.2672612419124244, -0.5345224838248488, 0.8017837257372732)
"""Inertial target of the alignment in the constructed geometries, (1, -2, 3)/sqrt(14)."""
SIGMA_BN = (0.1, -0.15, 0.2)
"""Current attitude of the constructed geometries (not aligned, so Eq. 7 is regular)."""


def smallest_rotation_DN(BN: np.ndarray, h1_B: Sequence[float], hR1_N: Sequence[float]
                         ) -> np.ndarray:
    """The D frame of Eq. 7: the smallest rotation of BN that puts h1 on hR1 (DN hR1_N = h1_B).

    BN: current attitude DCM; h1_B, hR1_N: unit vectors. Needs h1 not (anti)parallel to hR1.
    """
    h1 = np.asarray(h1_B, dtype=float)
    x = BN @ np.asarray(hR1_N, dtype=float)
    axis = np.cross(h1, x)
    n = np.linalg.norm(axis)
    if n < 1e-12:
        raise InputError("hR1_N", "h1 and hR1 are (anti)parallel: the Eq. 7 axis is undefined")
    return frames.prv(axis / n, frames.vector_angle(h1, x)) @ BN


def pair_from_sinusoid(m: float, p: float, q: float, e_B: Sequence[float] = H1_B
                       ) -> tuple[np.ndarray, np.ndarray]:
    """(u_B, w_D) with u . PRV(e, psi) w = m + p cos(psi) + q sin(psi).

    With beta = angle(u, e) and delta = angle(w, e): m = cos(beta) cos(delta) and
    (p, q) = sin(beta) sin(delta) (cos(phi), sin(phi)), phi the azimuth of w from u about e.
    Realisable iff |m| + sqrt(p^2 + q^2) <= 1 (the bounds of Eqs. 14-16).
    """
    r = math.hypot(p, q)
    hi, lo = m + r, m - r
    if hi > 1.0 + 1e-12 or lo < -1.0 - 1e-12:
        raise InputError("coefficients", f"no geometry has m = {m:.6g}, |(p, q)| = {r:.6g} "
                         "(needs |m| + |(p, q)| <= 1)")
    diff = math.acos(min(1.0, hi))  # beta - delta
    total = math.acos(max(-1.0, lo))  # beta + delta
    beta, delta = 0.5 * (total + diff), 0.5 * (total - diff)
    phi = math.atan2(q, p)
    e = np.asarray(e_B, dtype=float)
    x = np.cross(e, [1.0, 0.0, 0.0] if abs(e[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(e, x)
    u = math.sin(beta) * x + math.cos(beta) * e
    w = math.sin(delta) * (math.cos(phi) * x + math.sin(phi) * y) + math.cos(delta) * e
    return u, w


def _tuple(v: np.ndarray) -> tuple[float, float, float]:
    return tuple(float(x) for x in v / np.linalg.norm(v))  # type: ignore[return-value]


def requirement_on_circle(kind: str, m: float, p: float, q: float, K: float = 0.0,
                          theta: float = 0.0, name: str = "") -> Requirement:
    """A requirement whose cosine is m + p cos(psi) + q sin(psi) on the circle of the
    standard geometry (H1_B aligned with HR1_N from SIGMA_BN), K and theta as in Requirement."""
    u, w = pair_from_sinusoid(m, p, q)
    DN = smallest_rotation_DN(frames.mrp_to_dcm(np.array(SIGMA_BN)), H1_B, HR1_N)
    return Requirement(kind, _tuple(u), _tuple(DN.T @ w), K=K, theta=theta, name=name)  # type: ignore[arg-type]


def aligned_scenario(name: str, requirements: Sequence[Requirement], notes: str = "",
                     array: ArrayGeometry | None = None) -> Scenario:
    """A scenario of the standard geometry: align H1_B with HR1_N first, then requirements."""
    align = Requirement("align", H1_B, HR1_N, name="h1")
    return Scenario(name, SIGMA_BN, (align, *requirements), array=array, notes=notes)


def coefficients_scenario(name: str, A: float, B: float, C: float, K: float,
                          notes: str = "") -> Scenario:
    """Align then power with the given Eq. 13 coefficients A, B, C and bound K."""
    power = requirement_on_circle("power", 0.5 * (A + C), 0.5 * (C - A), 0.5 * B, K=K,
                                  name="array")
    return aligned_scenario(name, [power], notes)


def k_sweep(A: float, B: float, C: float, Ks: Sequence[float]) -> list[Scenario]:
    """One align-power scenario per K in Ks with the Eq. 13 coefficients (A, B, C) at the
    psi-origin of the D frame (Figures 4 and 5: A, B, C = 0.777, -1.112, -0.826 and
    -0.863, -0.216, -0.483)."""
    return [
        coefficients_scenario(f"ksweep-{i:03d}", A, B, C, float(K),
                              notes=f"K sweep at A = {A!r}, B = {B!r}, C = {C!r}, K = {K!r}")
        for i, K in enumerate(Ks)
    ]


def figure2_angles(n_beta: int, n_delta: int) -> tuple[np.ndarray, np.ndarray]:
    """The grid axes of Figure 2: beta and delta (rad), each evenly spaced over [0, pi]."""
    for value, where in ((n_beta, "n_beta"), (n_delta, "n_delta")):
        if isinstance(value, bool) or not isinstance(value, int) or value < 2:
            raise InputError(where, f"expected an integer >= 2, got {value!r}")
    return np.linspace(0.0, math.pi, n_beta), np.linspace(0.0, math.pi, n_delta)


def figure2_grid(n_beta: int, n_delta: int) -> list[Scenario]:
    """Align-power (K = 0) scenarios over the (beta, delta) grid of Figure 2, beta-major.

    beta = angle(a_B, h1_B), delta = angle(s_N, hR1_N) (Eq. 22); the Sun's azimuth about
    hR1 is fixed (the incidence depends on beta and delta only).
    """
    betas, deltas = figure2_angles(n_beta, n_delta)
    BN = frames.mrp_to_dcm(np.array(SIGMA_BN))
    DN = smallest_rotation_DN(BN, H1_B, HR1_N)
    out = []
    for i, beta in enumerate(betas):
        a_B = (math.sin(beta), 0.0, math.cos(beta))
        for j, delta in enumerate(deltas):
            s_D = np.array([math.sin(delta) * math.cos(0.7), math.sin(delta) * math.sin(0.7),
                            math.cos(delta)])
            power = Requirement("power", a_B, _tuple(DN.T @ s_D), K=0.0, name="array")
            out.append(aligned_scenario(
                f"fig2-b{i:03d}-d{j:03d}", [power],
                notes=f"Figure 2 grid: beta = {beta!r} rad, delta = {delta!r} rad"))
    return out


def _unit(rng: np.random.Generator) -> tuple[float, float, float]:
    while True:
        v = rng.normal(size=3)
        n = np.linalg.norm(v)
        if n > 1e-6:
            return _tuple(v)


def _random_requirement(kind: str, rng: np.random.Generator) -> Requirement:
    u, v = _unit(rng), _unit(rng)
    if kind == "power":
        return Requirement("power", u, v, K=float(rng.uniform(0.0, 1.0)))
    if kind in ("keep_in", "keep_out"):
        return Requirement(kind, u, v, theta=float(rng.uniform(0.0, math.pi)))  # type: ignore[arg-type]
    return Requirement("align", u, v)


DEFAULT_ORDER = ("align", "power", "keep_out")
"""Priority order of the general random family."""

SECTION3_ORDERS: tuple[tuple[str, ...], ...] = tuple(
    first + third for first in (("align", "power"), ("power", "align"))
    for third in ((), ("keep_out",), ("keep_in",))
)
"""Priority orders of the paper's Section 3 problem (and of Basilisk's oneAxisSolarArrayPoint):
alignment and maximum power in either order, optionally one cone about the Sun line."""

FAMILIES = ("general", "section3")


def _check_count(value: object, where: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise InputError(where, f"expected a non-negative integer, got {value!r}")


def _family_order(family: str, order: Sequence[str] | None) -> tuple[str, ...] | None:
    """The fixed priority order of a family (None: section3 draws one per scenario)."""
    if family not in FAMILIES:
        raise InputError("family", f"expected one of {FAMILIES}, got {family!r}")
    if order is None:
        return DEFAULT_ORDER if family == "general" else None
    order = tuple(order)
    if not order or any(k not in KINDS for k in order):
        raise InputError("order", f"expected a non-empty sequence of {KINDS}, got {order!r}")
    if family == "section3" and order not in SECTION3_ORDERS:
        raise InputError("order", f"the section3 family has the orders {SECTION3_ORDERS}, "
                         f"got {order!r}")
    return order


def _section3_requirements(order: tuple[str, ...], rng: np.random.Generator
                           ) -> tuple[Requirement, ...]:
    """Align h1 with hR1, maximum power (K = 0) on the drive axis, and a cone of a random body
    axis about +s or -s (the Sun line of the power requirement) with theta uniform on [0, pi]."""
    align = Requirement("align", _unit(rng), _unit(rng), name="h1")
    power = Requirement("power", _unit(rng), _unit(rng), K=0.0, name="array")
    by_kind = {"align": align, "power": power}
    if len(order) == 3:
        sign = 1.0 if rng.uniform() < 0.5 else -1.0
        axis = tuple(sign * x for x in power.inertial_N)
        by_kind[order[2]] = Requirement(order[2], _unit(rng), axis,  # type: ignore[arg-type]
                                        theta=float(rng.uniform(0.0, math.pi)), name="cone")
    return tuple(by_kind[k] for k in order)


def random_scenarios(n: int, seed: int, order: Sequence[str] | None = None,
                     array: bool = True, family: str = "general") -> list[Scenario]:
    """n random scenarios, reproducible from seed.

    family `general` (default order DEFAULT_ORDER): directions uniform on the sphere, K
    uniform on [0, 1], theta uniform on [0, pi]. family `section3`, the paper's Section 3
    problem that Basilisk's modules express: K = 0 and the cone (if any) about +-s, the
    order drawn per scenario from SECTION3_ORDERS unless `order` names one of them.
    Both: the current attitude uniform on SO(3); with `array` and exactly one power
    requirement, a random zero direction b perpendicular to the drive axis and a random
    current angle (rad). Scenario i depends on (seed, i) only, so a longer list extends a
    shorter one.
    """
    _check_count(n, "n")
    _check_count(seed, "seed")
    fixed = _family_order(family, order)
    prefix = "random" if family == "general" else family
    out = []
    for i in range(n):
        rng = np.random.default_rng([seed, i] if family == "general" else [seed, i, 3])
        q = rng.normal(size=4)
        sigma = frames.quat_to_mrp(q / np.linalg.norm(q))
        if family == "general":
            reqs = tuple(_random_requirement(kind, rng) for kind in fixed)  # type: ignore[union-attr]
        else:
            drawn = SECTION3_ORDERS[int(rng.integers(len(SECTION3_ORDERS)))]
            reqs = _section3_requirements(fixed or drawn, rng)
        kinds = [r.kind for r in reqs]
        geometry = None
        if array and kinds.count("power") == 1:
            a = np.asarray(next(r for r in reqs if r.kind == "power").body_B)
            b = np.cross(a, _unit(rng))
            geometry = ArrayGeometry(_tuple(b - (b @ a) * a), float(rng.uniform(-math.pi, math.pi)))
        note = f"random_scenarios(seed={seed}" + ("" if family == "general"
                                                  else f", family={family!r}") + f") #{i}"
        out.append(Scenario(f"{prefix}-{seed}-{i:05d}", tuple(float(x) for x in sigma), reqs,
                            array=geometry, notes=note))
    return out
