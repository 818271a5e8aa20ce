"""The edge-case library: every branch of the paper's algorithms and every singular geometry.

`library()` returns named scenarios whose notes say what each exercises. The power cases are
built from the Eq. 13 coefficients (A, B, C) at the psi-origin of the D frame; the keep cases
from the cone's own coefficients on the circle: writing its cosine as
`c(psi) = (A_k t^2 + B_k t + C_k) / (1 + t^2)`, a keep-out `c <= cos(theta)` is the paper's
Eq. 20 with the cone axis negated, `D = -A_k, E = -B_k, F = -C_k, Q = cos(pi - theta)`
(Eq. 37: z = (D - Q) t^2 + E t + (F - Q) >= 0), and a keep-in `c >= cos(theta)` is Eq. 20 as
printed with `D = A_k, E = B_k, F = C_k, Q = cos(theta)`.
Parallel and anti-parallel vectors appear exactly and at offsets 1e-15 to 1e-3 rad.
"""

from __future__ import annotations

import math

import numpy as np

from comparisons import frames
from comparisons.generators import (
    H1_B,
    HR1_N,
    SIGMA_BN,
    aligned_scenario,
    coefficients_scenario,
    requirement_on_circle,
    smallest_rotation_DN,
)
from comparisons.scenario import ArrayGeometry, Requirement, Scenario

OFFSETS_RAD: tuple[float, ...] = (1e-15, 1e-12, 1e-9, 1e-6, 1e-3)
"""Angular offsets from exact (anti)parallelism, rad."""

FIGURE4 = (0.777, -1.112, -0.826)
"""A, B, C of the paper's Figures 3 and 4 (Delta > 0)."""
FIGURE5 = (-0.863, -0.216, -0.483)
"""A, B, C of the paper's Figure 5 (Delta < 0)."""


def critical_K(A: float, B: float, C: float) -> list[float]:
    """The distinct non-zero |K| among Eq. 31's K+ = (-(A + C) +- sqrt((A - C)^2 + B^2)) / 2
    and K- = ((A + C) +- sqrt(...)) / 2, sorted: the |min| and |max| of f on the circle."""
    m, r = 0.5 * (A + C), 0.5 * math.hypot(A - C, B)
    return sorted({abs(x) for x in (m - r, m + r) if abs(x) > 0.0})


def _power_cases() -> list[Scenario]:
    table = [
        ("power-A0", 0.0, 0.6, 0.3, 0.0, "A = 0, B != 0: Alg. 1 psi = -2 atan(C / B) branch"),
        ("power-A0-B0", 0.0, 0.0, 0.5, 0.0, "A = 0 and B = 0: Alg. 1 psi = pi branch"),
        ("power-A0-C0", 0.0, 0.8, 0.0, 0.0, "A = 0 and C = 0: roots t = 0 and t = infinity"),
        ("power-B0-pos", 0.5, 0.0, -0.3, 0.0, "B = 0 with Delta > 0 (A C < 0): two roots"),
        ("power-B0-neg", 0.4, 0.0, 0.6, 0.0, "B = 0 with Delta < 0: Alg. 1 psi = 0 or pi"),
        ("power-C0", 0.5, 0.4, 0.0, 0.0, "C = 0: a root at psi = 0"),
        ("power-Delta0", 0.25, 0.5, 0.25, 0.0, "Delta = 0: f tangent to zero (double root)"),
        ("power-Delta-neg", 0.6, 0.2, 0.5, 0.0, "Delta < 0: no root, Eq. 19 minimiser"),
        ("power-Delta-pos", 0.3, -0.7, -0.4, 0.0, "Delta > 0: two roots of Eq. 17"),
        ("power-A-neg", -0.5, 0.3, 0.2, 0.1, "A < 0: Alg. 2 flips the signs of A, B, C"),
        ("power-constant", 0.3, 0.0, 0.3, 0.2, "A = C, B = 0: f constant on the circle"),
    ]
    return [coefficients_scenario(n, A, B, C, K, notes) for n, A, B, C, K, notes in table]


def _exact_tangency() -> Scenario:
    """Delta = 0 to the bit on every machine. power-Delta0 is tangent in exact arithmetic, but
    its vectors pass through rotations and trigonometric functions whose last bit varies with
    the CPU and the libraries (on some hosts rounding puts f's minimum above zero: an empty
    band). Here [BN] = I, h1 = hR1 = x and the drive axis and Sun mirror each other,
    a = (0.6, 0.8, 0) and s = (0.8, 0, 0.6), so m = (a.x)(s.x) and r = |(a x s).x| are the
    same rounded product."""
    align = Requirement("align", (1.0, 0.0, 0.0), (1.0, 0.0, 0.0), name="h1")
    power = Requirement("power", (0.6, 0.8, 0.0), (0.8, 0.0, 0.6), K=0.0, name="array")
    return Scenario("power-Delta0-exact", (0.0, 0.0, 0.0), (align, power),
                    notes="Delta = 0 exactly in floating point (m = r = 0.48): f tangent to "
                          "zero, one maximum-power attitude (Alg. 1 double root)")


def _k_cases(label: str, A: float, B: float, C: float) -> list[Scenario]:
    out = []
    crit = critical_K(A, B, C)
    Ks = [("K0", 0.0, "K = 0: the maximum-power case of Section 3"),
          ("K1", 1.0, "K = 1: every aligned attitude satisfies the power bound")]
    if 0.0 <= abs(A) <= 1.0:
        Ks.append(("KeqA", abs(A), "K = |A|: y- degenerates into a line, t2- -> infinity"))
    for k, K in enumerate(crit):
        if K <= 1.0:
            Ks.append((f"Kcrit{k}", K, f"K at the critical value {K!r} (Eq. 31)"))
            for eps in (1e-12, 1e-6):
                if K - eps >= 0.0:
                    Ks.append((f"Kcrit{k}-{eps:g}", K - eps, f"K = critical - {eps:g}"))
                if K + eps <= 1.0:
                    Ks.append((f"Kcrit{k}+{eps:g}", K + eps, f"K = critical + {eps:g}"))
    for tag, K, note in Ks:
        out.append(coefficients_scenario(
            f"{label}-{tag}", A, B, C, K, f"{label} coefficients A, B, C = {A}, {B}, {C}; {note}"))
    return out


def _keep_cases() -> list[Scenario]:
    """Align, power (generic, Delta > 0 so two max-power solutions), keep cone last."""
    power = requirement_on_circle("power", -0.05, -0.35, 0.3, K=0.0, name="array")
    table = [
        # name, kind, A_k, B_k, C_k, theta, notes
        ("keepout-DeqQ-E0-all", "keep_out", math.cos(1.0), 0.0, 0.2, 1.0,
         "keep-out D = Q, E = 0, F >= Q: the whole circle"),
        ("keepout-DeqQ-E0-none", "keep_out", math.cos(1.0), 0.0, 0.9, 1.0,
         "keep-out D = Q, E = 0, F < Q: empty, Alg. 3 returns theta_min"),
        ("keepout-DeqQ-Epos", "keep_out", math.cos(1.2), -0.4, 0.1, 1.2,
         "keep-out D = Q, E > 0: one boundary, the other at t = infinity"),
        ("keepout-DeqQ-Eneg", "keep_out", math.cos(1.2), 0.4, 0.1, 1.2,
         "keep-out D = Q, E < 0"),
        ("keepout-E0", "keep_out", 0.2, 0.0, -0.5, 1.3, "keep-out E = 0 (symmetric boundaries)"),
        ("keepout-all", "keep_out", 0.1, 0.2, 0.05, 1.0,
         "keep-out Delta_KO < 0 with D > Q: every aligned attitude keeps out"),
        ("keepout-none", "keep_out", 0.7, 0.1, 0.8, 1.4,
         "keep-out Delta_KO < 0 with D < Q: none does; farthest attitude"),
        ("keepout-two-DgtQ", "keep_out", -0.2, 0.9, 0.5, 1.2,
         "keep-out two boundaries with D > Q: [-pi, theta1] U [theta2, pi]"),
        ("keepout-two-DltQ", "keep_out", 0.6, 0.9, -0.2, 1.2,
         "keep-out two boundaries with D < Q: [theta2, theta1]"),
        ("keepin-two", "keep_in", 0.5, 0.6, -0.1, 1.0, "keep-in with two boundaries"),
        ("keepin-none", "keep_in", -0.6, 0.1, -0.5, 0.5, "keep-in that no aligned attitude meets"),
        ("keepout-theta0", "keep_out", 0.3, 0.5, -0.2, 0.0,
         "keep-out cone of half-angle 0: only exact alignment is excluded"),
        ("keepout-thetapi", "keep_out", 0.3, 0.5, -0.2, math.pi,
         "keep-out cone of half-angle pi: only exact anti-alignment holds"),
        ("keepin-theta0", "keep_in", 0.3, 0.5, -0.2, 0.0,
         "keep-in cone of half-angle 0: only exact alignment holds"),
        ("keepin-thetapi", "keep_in", 0.3, 0.5, -0.2, math.pi,
         "keep-in cone of half-angle pi: always holds"),
    ]
    out = []
    for name, kind, A, B, C, theta, notes in table:
        keep = requirement_on_circle(kind, 0.5 * (A + C), 0.5 * (C - A), 0.5 * B,
                                     theta=theta, name="cone")
        out.append(aligned_scenario(name, [power, keep], notes))
    return out


def _tilted(v: np.ndarray, angle: float) -> tuple[float, float, float]:
    """v rotated by angle (rad) about a fixed axis perpendicular to it."""
    axis = np.cross(v, [0.3, 0.5, 0.8])
    axis /= np.linalg.norm(axis)
    w = frames.prv(axis, angle) @ v
    return tuple(float(x) for x in w / np.linalg.norm(w))  # type: ignore[return-value]


def _offsets(label: str, target: np.ndarray, build, what: str) -> list[Scenario]:
    """Scenarios with a vector exactly along target and tilted from it by each offset."""
    cases = [(f"{label}-exact", tuple(float(x) for x in target), f"{what} exactly")]
    cases += [(f"{label}-{eps:g}", _tilted(target, eps), f"{what} within {eps:g} rad")
              for eps in OFFSETS_RAD]
    return [build(name, v, notes) for name, v, notes in cases]


def _parallel_cases() -> list[Scenario]:
    BN = frames.mrp_to_dcm(np.array(SIGMA_BN))
    h1, hR1 = np.array(H1_B), np.array(HR1_N)
    DN = smallest_rotation_DN(BN, H1_B, HR1_N)
    s_N = tuple(float(x) for x in DN.T @ np.array([0.6, 0.0, 0.8]))
    power = Requirement("power", (0.0, 1.0, 0.0), s_N, K=0.0, name="array")

    def already(name: str, v: tuple[float, float, float], notes: str) -> Scenario:
        # the current attitude has h1 on v, v (anti)parallel to hR1: Eq. 7's axis undefined
        sigma = tuple(float(x) for x in frames.dcm_to_mrp(smallest_rotation_DN(BN, H1_B, v)))
        align = Requirement("align", H1_B, HR1_N, name="h1")
        return Scenario(name, sigma, (align, power), notes=f"{notes} (Eq. 7: phi = 0 or pi)")  # type: ignore[arg-type]

    out: list[Scenario] = []
    for sign, tag in ((1.0, "parallel"), (-1.0, "antiparallel")):
        def drive_axis(n, v, notes):
            return aligned_scenario(n, [Requirement("power", v, s_N, K=0.0, name="array")],
                                    f"drive axis a {notes}: beta = 0 or pi, f constant")

        def sun(n, v, notes):
            return aligned_scenario(n, [Requirement("power", (0.0, 1.0, 0.0), v, name="array")],
                                    f"Sun s {notes}: delta = 0 or pi, f constant")

        def keep_body(n, v, notes):
            cone = Requirement("keep_out", v, s_N, theta=1.0, name="cone")
            return aligned_scenario(n, [power, cone], f"keep-out body {notes}: g constant")

        def sun_on_axis(n, v, notes, sign=sign):
            arr = Requirement("power", v, tuple(float(x) for x in sign * hR1), name="array")
            return aligned_scenario(
                n, [arr], f"a {notes} and s along +-hR1: the Sun on the drive axis, Eq. 39 "
                "is 0/0", array=ArrayGeometry(_perpendicular(v)))

        out += _offsets(f"current-h1-{tag}", sign * hR1, already,
                        f"current attitude with h1 {tag} to hR1")
        out += _offsets(f"a-h1-{tag}", sign * h1, drive_axis, f"{tag} to h1")
        out += _offsets(f"s-hR1-{tag}", sign * hR1, sun, f"{tag} to hR1")
        out += _offsets(f"keep-h1-{tag}", sign * h1, keep_body, f"{tag} to h1")
        out += _offsets(f"sun-on-axis-{tag}", sign * h1, sun_on_axis, f"{tag} to h1")
    return out


def _perpendicular(v: tuple[float, float, float]) -> tuple[float, float, float]:
    a = np.asarray(v)
    b = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    b -= (b @ a) * a
    return tuple(float(x) for x in b / np.linalg.norm(b))  # type: ignore[return-value]


def _array_cases() -> list[Scenario]:
    """Section 5: the array angle for maximum power and for a desired Sun angle (Eq. 43)."""
    base = coefficients_scenario("array", 0.6, 0.2, 0.5, 0.0)  # Delta < 0: gamma > 0
    power = base.requirements[1]
    b = _perpendicular(power.body_B)
    out = []
    for tag, sigma, angle, notes in [
        ("array-max-power", None, 0.0, "array angle for maximum power (Eqs. 39-40)"),
        ("array-current-pi", None, math.pi, "current array angle pi (unwrapping)"),
        ("array-sigma-pi2", math.pi / 2, 0.3, "desired Sun angle pi/2: edge-on"),
        ("array-sigma-small", 1e-3, 0.0, "desired Sun angle below gamma: Eq. 43 arccos > 1"),
        ("array-sigma-0", 0.0, 0.0, "desired Sun angle 0"),
    ]:
        array = ArrayGeometry(b, angle, sigma)
        out.append(Scenario(tag, base.sigma_BN, base.requirements, array=array, notes=notes))
    equal = coefficients_scenario("array-sigma-eq-gamma", 0.6, 0.2, 0.5, 0.0)
    gamma = math.asin(min(critical_K(0.6, 0.2, 0.5)))  # m - r > 0: min |c| = m - r
    out.append(Scenario(equal.name, equal.sigma_BN, equal.requirements,
                        array=ArrayGeometry(b, 0.0, gamma),
                        notes="desired Sun angle = the best incidence gamma: Eq. 43 = Eq. 40"))
    return out


def _order_cases() -> list[Scenario]:
    """Priority orders other than the paper's: the analytic solver may not cover them."""
    power = requirement_on_circle("power", -0.05, -0.35, 0.3, K=0.1, name="array")
    cone = requirement_on_circle("keep_out", 0.2, 0.3, 0.1, theta=1.0, name="cone")
    align = Requirement("align", H1_B, HR1_N, name="h1")
    unreachable = requirement_on_circle("power", 0.55, -0.05, 0.1, K=0.1, name="array")
    return [
        Scenario(name, SIGMA_BN, reqs, notes=notes)
        for name, reqs, notes in [
            ("order-power-first", (power, align, cone), "power before the alignment"),
            ("order-power-first-relaxed", (unreachable, align, cone),
             "power before the alignment, no aligned attitude holds power: alignment relaxed"),
            ("order-keep-first", (cone, align, power), "keep-out before everything"),
            ("order-align-only", (align,), "the alignment alone: the nearest aligned attitude"),
            ("order-align-keep", (align, cone), "alignment then keep-out, no power"),
            ("order-two-powers", (align, power, power), "two power requirements"),
        ]
    ]


def library() -> list[Scenario]:
    """Every edge case, each named and with notes saying what it exercises."""
    return (
        _power_cases()
        + _k_cases("fig4", *FIGURE4)
        + _k_cases("fig5", *FIGURE5)
        + _keep_cases()
        + _parallel_cases()
        + _array_cases()
        + _order_cases()
        + [_exact_tangency()]  # last, so that strided selections of the older cases stay put
    )
