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


def on_aligned_circle(BN: np.ndarray, psi: float) -> np.ndarray:
    """RN at psi (rad) on the standard geometry's circle: H1_B on HR1_N, turned by psi about
    H1_B from the smallest rotation from BN (psi = 0: DN of Eq. 7)."""
    return frames.prv(np.array(H1_B), psi) @ smallest_rotation_DN(BN, H1_B, HR1_N)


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

ADVERSARIAL_FAMILIES = ("near_tangent", "nearly_flat", "two_arcs", "near_parallel_cone",
                        "power_first_miss")
"""Degenerate geometry that fools a numerical truth (`adversarial_scenario`)."""

FAMILIES = ("general", "section3", *ADVERSARIAL_FAMILIES)


def _check_count(value: object, where: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise InputError(where, f"expected a non-negative integer, got {value!r}")


def _family_order(family: str, order: Sequence[str] | None) -> tuple[str, ...] | None:
    """The fixed priority order of a family (None: section3 and the adversarial families draw
    one per scenario)."""
    if family not in FAMILIES:
        raise InputError("family", f"expected one of {FAMILIES}, got {family!r}")
    if family in ADVERSARIAL_FAMILIES:
        if order is not None:
            raise InputError("order", f"the {family} family fixes its own orders")
        return None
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


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(10.0 ** rng.uniform(math.log10(lo), math.log10(hi)))


def _signed(rng: np.random.Generator, lo: float, hi: float) -> float:
    """A magnitude log-uniform on [lo, hi] with a random sign."""
    return _log_uniform(rng, lo, hi) * (1.0 if rng.uniform() < 0.5 else -1.0)


def _circle(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A random current attitude (MRP sigma_BN) and alignment (h1_B, hR1_N), with the D frame
    of Eq. 7."""
    q = rng.normal(size=4)
    sigma = frames.quat_to_mrp(q / np.linalg.norm(q))
    h1, hR1 = np.array(_unit(rng)), np.array(_unit(rng))
    return sigma, h1, hR1, smallest_rotation_DN(frames.mrp_to_dcm(sigma), h1, hR1)


def _sinusoid(rng: np.random.Generator, amplitude: float | None = None
              ) -> tuple[float, float, float]:
    """A random realisable (m, p, q): |m| + |(p, q)| <= 1, the amplitude given or uniform."""
    r = float(rng.uniform(0.05, 0.95)) if amplitude is None else amplitude
    m = float(rng.uniform(-1.0, 1.0)) * (1.0 - r)
    phase = float(rng.uniform(-math.pi, math.pi))
    return m, r * math.cos(phase), r * math.sin(phase)


def _one_signed(rng: np.random.Generator) -> tuple[float, float, float]:
    """A random (m, p, q) whose cosine stays positive on the circle, m - r >= 1e-3 (so a power
    band |c| <= K is tangent to it at its least cosine only)."""
    r = float(rng.uniform(0.05, 0.45))
    phase = float(rng.uniform(-math.pi, math.pi))
    return float(rng.uniform(r + 1e-3, 1.0 - r)), r * math.cos(phase), r * math.sin(phase)


def _cone_of(kind: str, mpq: tuple[float, float, float], bound: float, h1: np.ndarray,
             DN: np.ndarray, name: str) -> Requirement:
    """A keep_in or keep_out whose cosine on the circle is m + p cos(psi) + q sin(psi) and
    whose bound on it is `bound` (cos theta, clipped into [-1, 1])."""
    u, w = pair_from_sinusoid(*mpq, e_B=h1)
    theta = math.acos(min(1.0, max(-1.0, bound)))
    return Requirement(kind, _tuple(u), _tuple(DN.T @ w), theta=theta, name=name)  # type: ignore[arg-type]


def _power_of(mpq: tuple[float, float, float], K: float, h1: np.ndarray, DN: np.ndarray
              ) -> Requirement:
    u, w = pair_from_sinusoid(*mpq, e_B=h1)
    return Requirement("power", _tuple(u), _tuple(DN.T @ w), K=min(1.0, max(0.0, K)),
                       name="array")


def _near_tangent_band(rng: np.random.Generator, h1: np.ndarray, DN: np.ndarray,
                       miss: float) -> Requirement:
    """A keep-in, keep-out or power band whose boundary misses the circle's extreme cosine by
    `miss` (> 0: the circle misses the band, < 0: it enters it by |miss|)."""
    kind = ("keep_in", "keep_out", "power")[int(rng.integers(3))]
    m, p, q = _sinusoid(rng)
    r = math.hypot(p, q)
    if kind == "keep_in":  # c >= cos theta, tangent at the top of the cosine
        return _cone_of(kind, (m, p, q), m + r + miss, h1, DN, "band")
    if kind == "keep_out":  # c <= cos theta, tangent at the bottom
        return _cone_of(kind, (m, p, q), m - r - miss, h1, DN, "band")
    m, p, q = _one_signed(rng)
    return _power_of((m, p, q), m - math.hypot(p, q) - miss, h1, DN)


def adversarial_scenario(family: str, rng: np.random.Generator
                         ) -> tuple[tuple[Requirement, ...], np.ndarray, str]:
    """Requirements, current attitude (MRP sigma_BN) and a note of one scenario of an
    adversarial family.

    near_tangent: align, then a keep-in, keep-out or power band missing the circle of aligned
    attitudes by 1e-15 to 1e-6 in cosine (either sign: just missing or just entering), then a
    random keep-out. nearly_flat: align, a power or cone requirement whose cosine varies by
    1e-15 to 1e-6 around the circle with its bound inside or just outside that range, then a
    random keep-out. two_arcs: align, power with K = 1e-9 to 1e-4 about a cosine crossing zero
    twice (two narrow disjoint arcs), then a keep-out that nearly ties them. near_parallel_cone:
    align, a cone whose inertial axis is 1e-12 to 1e-3 rad from the aligned direction (or body
    axis from the aligned axis), then power. power_first_miss: power, align, keep-out, the band
    missing the circle by 1e-15 to 1e-6 (the alignment then cannot be exact).
    """
    sigma, h1, hR1, DN = _circle(rng)
    align = Requirement("align", _tuple(h1), _tuple(hR1), name="h1")
    other = _random_requirement("keep_out", rng)
    if family == "near_tangent":
        miss = _signed(rng, 1e-15, 1e-6)
        return (align, _near_tangent_band(rng, h1, DN, miss), other), sigma, f"miss {miss:.3g}"
    if family == "nearly_flat":
        variation = _log_uniform(rng, 1e-15, 1e-6)
        m, p, q = _sinusoid(rng, 0.5 * variation)
        bound = m + variation * float(rng.uniform(-1.5, 1.5))
        kind = ("keep_in", "keep_out", "power")[int(rng.integers(3))]
        flat = (_power_of((m, p, q), abs(bound), h1, DN) if kind == "power"
                else _cone_of(kind, (m, p, q), bound, h1, DN, "flat"))
        return (align, flat, other), sigma, f"variation {variation:.3g}"
    if family == "two_arcs":
        K = _log_uniform(rng, 1e-9, 1e-4)
        r = float(rng.uniform(0.2, 0.5))
        _, p, q = _sinusoid(rng, r)
        m = float(rng.uniform(-0.9, 0.9)) * r  # |m| < r: the cosine crosses zero twice
        power = _power_of((m, p, q), K, h1, DN)
        # a keep-out violated nearly equally everywhere: it nearly ties the two arcs
        mk, pk, qk = _sinusoid(rng, _log_uniform(rng, 1e-9, 1e-2))
        cone = _cone_of("keep_out", (mk, pk, qk), mk - 0.5, h1, DN, "cone")
        return (align, power, cone), sigma, f"K {K:.3g}"
    if family == "near_parallel_cone":
        eps = _log_uniform(rng, 1e-12, 1e-3)
        kind = ("keep_in", "keep_out")[int(rng.integers(2))]
        tilt = frames.prv(np.array(_unit(rng)), eps)
        body, inertial = ((tilt @ h1, np.array(_unit(rng))) if rng.uniform() < 0.5
                          else (np.array(_unit(rng)), tilt @ hR1))
        c = float(body @ h1) * float(DN @ inertial @ h1)
        theta = math.acos(min(1.0, max(-1.0, c + _signed(rng, 1e-15, 1e-6))))
        cone = Requirement(kind, _tuple(body), _tuple(inertial), theta=theta, name="cone")  # type: ignore[arg-type]
        return (align, cone, _random_requirement("power", rng)), sigma, f"tilt {eps:.3g} rad"
    miss = _log_uniform(rng, 1e-15, 1e-6)
    m, p, q = _one_signed(rng)
    power = _power_of((m, p, q), m - math.hypot(p, q) - miss, h1, DN)
    return (power, align, other), sigma, f"miss {miss:.3g}"



def random_scenarios(n: int, seed: int, order: Sequence[str] | None = None,
                     array: bool = True, family: str = "general") -> list[Scenario]:
    """n random scenarios, reproducible from seed.

    family `general` (default order DEFAULT_ORDER): directions uniform on the sphere, K
    uniform on [0, 1], theta uniform on [0, pi]. family `section3`, the paper's Section 3
    problem that Basilisk's modules express: K = 0 and the cone (if any) about +-s, the
    order drawn per scenario from SECTION3_ORDERS unless `order` names one of them.
    ADVERSARIAL_FAMILIES: degenerate geometry (`adversarial_scenario`), their own orders.
    All: the current attitude uniform on SO(3); with `array` and exactly one power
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
        tag = [] if family == "general" else [FAMILIES.index(family) + 2]  # section3: 3
        rng = np.random.default_rng([seed, i, *tag])
        q = rng.normal(size=4)
        sigma = frames.quat_to_mrp(q / np.linalg.norm(q))
        extra = ""
        if family in ADVERSARIAL_FAMILIES:
            reqs, sigma, extra = adversarial_scenario(family, rng)
        elif family == "general":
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
        note += f": {extra}" if extra else ""
        out.append(Scenario(f"{prefix}-{seed}-{i:05d}", tuple(float(x) for x in sigma), reqs,
                            array=geometry, notes=note))
    return out
