"""The whole problem: `reference(BN, requirements, array)` (paper Sections 3 to 5), batched.

Supported priority orders (the order is shared by the batch; `supports(kinds)` tells, and
any other order raises UnsupportedOrder, an InputError with field "requirements"):
- the alignment first, then any sequence of power, keep-in and keep-out requirements (the
  paper's order, alignment-keep-power, several cones): lexicographic on the aligned circle;
- power first, then the alignment kept as close as possible, then the rest: if the power band
  meets the aligned circle this is the alignment-first problem; otherwise the best attitude of
  the circle is tilted by gamma_best - gamma_max about s x a, which holds power with the
  least alignment error (Eq. 23 gap), and the later requirements are only evaluated (that
  attitude is the only one of least error); when the power is constant on the circle the
  attitudes of least error are a circle or a surface, on which the later requirements are
  refined as on the aligned circle (`_flat_relaxed`).
Ties: a level whose band misses the set keeps the candidate points (arc ends, extrema) within
1e-15 (cosine) of its least violation, and a level constant to 1e-12 on the circle keeps the
whole set (choice.NEAR_TIE, VIOLATION_TIE); after the last level, the point nearest the
current attitude (largest trace(RN BN^T)). DN is the smallest rotation of BN that aligns h1
(its axis is perpendicular to h1), so that attitude is psi = 0 itself
(choice.nearest_psi(h1_B, DN, BN) = 0, tests/analytic/test_alignment.py; exactly anti-parallel,
every psi ties and 0 is taken): the reference is the point of the set nearest psi = 0.

Over 500 lines: the entry point, the input checks shared by both paths, the numpy path of
both priority orders and the Reference record it fills are one contract, tested as one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from functools import cache
from typing import TYPE_CHECKING

import numpy as np

from analytic import frames, kernels, surface
from analytic.alignment import (
    align_frame,
    aligned_attitude,
    alignment_error,
    perpendicular,
    safe_unit,
)
from analytic.arcs import PI, ArcSet, band_half_widths, concatenate
from analytic.array import array_reference
from analytic.choice import VIOLATION_TIE, nearest_psi, refine, violation
from analytic.coefficients import circle_coefficients
from analytic.errors import InputError, UnsupportedOrder
from analytic.inputs import (
    FLOAT64,
    ORTHONORMAL_TOL,
    angles,
    as_float,
    dcm,
    matrix_array,
    unit_vectors,
    vector_array,
)
from analytic.power import incidence
from analytic.vectors import cross, dot, matvec, tmatvec

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

HOLD_TOL = 1e-12
"""A requirement holds when its violation (cosine) is at most this."""
PERPENDICULAR_TOL = 1e-6
"""Largest |a . b| accepted for the array zero direction b and drive axis a (unit vectors)."""
CHUNK = 32768
"""Scenarios solved per chunk by numpy (bounds memory, keeps the working set in cache)."""
KIND_CODES = {"align": kernels.ALIGN, "power": kernels.POWER, "keep_in": kernels.KEEP_IN,
              "keep_out": kernels.KEEP_OUT}
"""Requirement kinds as the compiled kernel's codes."""
RELAXED_TIE = VIOLATION_TIE
"""Violations (cosine) and alignment errors (rad) within this are equal when choosing among
the candidate relaxed attitudes of a constant power level (`_flat_relaxed`): the tolerance
that called the level constant (its cosine varies by up to this over the set)."""
SPACE_CAPACITY = 6
"""Intervals per scenario and level allocated for the compiled kernel's solution spaces (more
are allocated when a set needs them)."""


@dataclass(frozen=True)
class Align:
    """Alignment (Eq. 2): body u_B (h1) on inertial v_N (hR1)."""

    u_B: object
    v_N: object
    kind = "align"


@dataclass(frozen=True)
class Power:
    """Sun incidence (Eqs. 3, 24): |u_B . RN v_N| <= K, u_B the drive axis a, v_N the Sun s."""

    u_B: object
    v_N: object
    K: object = 0.0
    kind = "power"


@dataclass(frozen=True)
class KeepIn:
    """Keep-in cone (Eq. 5): u_B . RN v_N >= cos(theta), theta in [0, pi] (rad)."""

    u_B: object
    v_N: object
    theta: object
    kind = "keep_in"


@dataclass(frozen=True)
class KeepOut:
    """Keep-out cone: u_B . RN v_N <= cos(theta), theta in [0, pi] (rad)."""

    u_B: object
    v_N: object
    theta: object
    kind = "keep_out"


@dataclass(frozen=True)
class ArrayGeometry:
    """Section 5 inputs: zero direction b_B (unit, perpendicular to the power requirement's
    drive axis within PERPENDICULAR_TOL), current array angle (rad), optional desired Sun angle
    sigma on the array in [0, pi/2] (rad, Eq. 42)."""

    b_B: object
    alpha_current: object = 0.0
    sigma: object | None = None


class Case(IntEnum):
    """Which branch of the paper's algorithms a level falls into (on the circle, alone)."""

    ALIGNED = 0
    """Alignment exact (Eq. 7)."""
    ALIGN_RELAXED = 1
    """Power first and the band misses the aligned circle: the alignment is relaxed."""
    EMPTY = 2
    """Band empty: Alg. 1 Delta < 0 / Alg. 2 [psi_min, psi_min] (Eq. 19) / Alg. 3 empty Theta."""
    ONE_POINT = 3
    """Band is one point: tangency (Delta = 0 at K = 0, or K = K1-)."""
    TWO_POINTS = 4
    """Band is two points: K = 0 with Delta > 0, the two roots of Eq. (17)."""
    ONE_ARC = 5
    """One arc (Alg. 2 [psi1-, psi2-] or merged; Alg. 3 one arc)."""
    TWO_ARCS = 6
    """Two arcs (Alg. 2 Delta > 0 with K < K1+, Figures 3, 4)."""
    CIRCLE = 7
    """Whole circle (K >= max |f|; Alg. 3 Delta_KO < 0 with D > Q)."""
    CONSTANT = 8
    """The requirement does not depend on psi (A = C, B = 0; to VIOLATION_TIE)."""


CASE_NAMES = {c.value: c.name.lower() for c in Case}


@dataclass(frozen=True)
class Reference:
    """Result of `reference` for a batch of shape (...); n requirements. Angles in rad.

    RN, sigma_RN, q_RN (scalar first): the reference attitude; DN: the Eq. (7) frame; psi: the
    angle on the circle RN = PRV(h1_B, psi) DN. spaces: one ArcSet per requirement other than
    the alignment, in priority order: the feasible set on the circle after that level. DN and
    spaces are the diagnostics: None when `reference` was called with diagnostics=False.
    (..., n): cosine c, violation, margin (min(c - lo, hi - c), positive inside), holds,
    case (Case codes), conflict (the level's band missed the set of the levels above: Eq. 38).
    gamma: achieved incidence arcsin|a . s| of the first power requirement (None without one);
    alignment_error: angle(h1, hR1); alpha, b_R_B, epsilon, array_flag: Section 5 (None
    without `array`). `as_rotation()`: RN as a scipy Rotation.
    """

    kinds: tuple[str, ...]
    RN: np.ndarray
    sigma_RN: np.ndarray
    q_RN: np.ndarray
    DN: np.ndarray | None
    psi: np.ndarray
    spaces: tuple[ArcSet, ...] | None
    cosine: np.ndarray
    violation: np.ndarray
    margin: np.ndarray
    holds: np.ndarray
    case: np.ndarray
    conflict: np.ndarray
    alignment_error: np.ndarray
    gamma: np.ndarray | None
    alpha: np.ndarray | None
    b_R_B: np.ndarray | None
    epsilon: np.ndarray | None
    array_flag: np.ndarray | None

    def __repr__(self) -> str:
        """A summary: batch shape, priority order, how many scenarios hold every requirement."""
        every = np.asarray(self.holds).all(axis=-1)
        return (f"<Reference batch={np.shape(every)} {'>'.join(self.kinds)}"
                f"{' array' if self.alpha is not None else ''} holds "
                f"{int(np.count_nonzero(every))}/{every.size} "
                f"diagnostics={'off' if self.spaces is None else 'on'}>")

    def as_rotation(self) -> Rotation:
        """The reference attitude RN as a scipy Rotation of the same batch shape.

        scipy's matrices rotate vectors (as_matrix() maps R-frame components to N), so
        as_matrix() is RN transposed (docs/architecture.md).

        Examples
        --------
        >>> import numpy as np
        >>> import analytic as an
        >>> ref = an.reference(np.eye(3), [an.Align([0, 0, 1], [1, 0, 0])])
        >>> rotation = ref.as_rotation()
        >>> bool(np.allclose(rotation.as_matrix(), ref.RN.T))
        True
        >>> rotation.apply([0.0, 0.0, 1.0]).round(12) + 0.0  # h1 of R, in N: on hR1
        array([1., 0., 0.])
        """
        from scipy.spatial.transform import Rotation

        return Rotation.from_matrix(np.swapaxes(self.RN, -1, -2))


_REQUIREMENT_TYPES = (Align, Power, KeepIn, KeepOut)


def _alignment_index(kinds: tuple[str, ...]) -> int:
    """Index of the alignment in a closed-form order, -1 for an order without one."""
    if kinds[:1] == ("align",) and "align" not in kinds[1:]:
        return 0
    if kinds[:2] == ("power", "align") and "align" not in kinds[2:]:
        return 1
    return -1


def supports(kinds: object) -> bool:
    """Whether `reference` has a closed form for this priority order of requirement kinds
    ("align", "power", "keep_in", "keep_out"): the alignment first, then the others in any
    order, or power first and the alignment second. Ask before solving, as cvxpy's is_dcp.

    Examples
    --------
    >>> import analytic as an
    >>> an.supports(["align", "power", "keep_out"]), an.supports(["power", "align"])
    (True, True)
    >>> an.supports(["keep_out", "align"]), an.supports(["align", "align"])
    (False, False)
    """
    try:
        kinds = tuple(kinds)  # type: ignore[call-overload]
    except TypeError:
        return False
    known = all(isinstance(k, str) and k in KIND_CODES for k in kinds)
    return known and _alignment_index(kinds) >= 0


@cache
def _order_of(types: tuple[type, ...]) -> tuple[tuple[str, ...], int]:
    """(kinds, index of the alignment) of requirements of these types (a kind is a class
    attribute, so the types decide it); InputError for what is not a requirement,
    UnsupportedOrder for an order without a closed form."""
    for i, t in enumerate(types):
        if not issubclass(t, _REQUIREMENT_TYPES):
            raise InputError(f"requirements[{i}]", "not an analytic requirement (Align, Power, "
                             f"KeepIn, KeepOut): {t.__name__}")
    kinds = tuple(t.kind for t in types)
    ia = _alignment_index(kinds)
    if ia < 0:
        raise UnsupportedOrder(kinds, f"order {list(kinds)} not supported analytically: "
                               "supported are align first (then power/keep_in/keep_out in any "
                               "order) and power, align, ...; use the oracle")
    return kinds, ia


def _bounds(req: object, field: str) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(req, Align):
        return np.array(1.0), np.array(1.0)
    if isinstance(req, Power):
        K = angles(req.K, f"{field}.K", 0.0, 1.0)
        return -K, K
    theta = angles(req.theta, f"{field}.theta", 0.0, np.pi)
    if isinstance(req, KeepIn):
        return np.cos(theta), np.full(theta.shape, 2.0)
    return np.full(theta.shape, -2.0), np.cos(theta)


def _shape_case(m: np.ndarray, r: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Case of the band {lo <= m + r cos(x) <= hi} alone, from its half-widths a2 <= |x| <= a1."""
    a1, a2, ok = band_half_widths(m, r, lo, hi)
    whole, joined = (a2 == 0) & (a1 == PI), (a2 == 0) | (a1 == PI)
    case = np.select(
        [2.0 * r <= VIOLATION_TIE, ~ok, whole, (a1 == a2) & joined, a1 == a2, joined],
        [Case.CONSTANT, Case.EMPTY, Case.CIRCLE, Case.ONE_POINT, Case.TWO_POINTS, Case.ONE_ARC],
        Case.TWO_ARCS,
    )
    return case.astype(np.int8)


def _tilt(RN: np.ndarray, a_B: np.ndarray, s_N: np.ndarray, K: np.ndarray) -> np.ndarray:
    """RN turned by gamma - arcsin(K) about sign(a.s) a x s: the least tilt that holds power.

    The axis is made exactly perpendicular to a: when a and s are nearly parallel their cross
    product is mostly rounding, and a turn about an axis off the perpendicular of a changes the
    incidence by less than the angle turned (exactly parallel: any perpendicular of a)."""
    s_R = matvec(RN, s_N)
    sa = dot(a_B, s_R)
    n = np.where(sa[..., None] < 0, -1.0, 1.0) * cross(a_B, s_R)
    n, _ = safe_unit(n - dot(n, a_B)[..., None] * a_B, lambda: perpendicular(a_B))
    phi = np.maximum(incidence(a_B, s_R) - np.arcsin(K), 0.0)
    return frames.prv_to_dcm(n, -phi) @ RN


def _flat_relaxed(BN: np.ndarray, tilted: np.ndarray, reqs: list[tuple], h1_B: np.ndarray,
                  hR1_N: np.ndarray) -> np.ndarray:
    """Power first, its band missing the circle, and the power constant on it (Case.CONSTANT:
    a along h1 or the Sun along hR1, beta or delta of Eq. 22 at 0 or pi). The attitudes of least
    alignment error are then not one point. a along h1: the circle PRV(h1, psi) `tilted`; the
    Sun along hR1: the circle PRV(x, psi) `tilted`, x = tilted hR1 the body's hR1 (held); both:
    the surface of attitudes with x as far from h1 as in `tilted`, every one holding power, on
    which BN turned toward hR1 (`align_frame` with the miss) is the nearest.

    The later levels are refined on the circles about h1 and about x through `tilted` and
    through that nearest attitude (`_levels`: the method of the aligned circle), and each
    circle's point nearest BN is a candidate. On the surface two more: the set of x the levels
    leave on the circle about h1, its x nearest BN's and the smallest turn of BN that puts hR1
    there (exact when the later levels depend on x alone: cones about +-hR1, e.g. about the
    Sun); the same with h1's inertial direction on the circle about x (cones of body axis
    +-h1). With both pairs parallel, one more: the optimum over the whole surface
    (`_on_surface`, any cone); with exactly one, only the circle that is the set
    (`_candidate_applies`). The best candidate by every level in order (the alignment error
    at the alignment's place), then slew, ties within RELAXED_TIE (docs/errata.md, erratum 12)."""
    near = align_frame(BN, h1_B, hR1_N, alignment_error(tilted, h1_B, hR1_N))
    cands, sets = [], []
    for P in (tilted, near):
        for e_B in (h1_B, matvec(P, hR1_N)):
            S = _levels(reqs, 1, e_B, P)[0]
            cands.append(aligned_attitude(P, e_B, S.nearest(nearest_psi(e_B, P, BN))))
            sets.append((S, e_B))
    (S, e_B), P = sets[2], near  # hR1's body direction on its circle about h1, nearest BN's
    _, p, q = circle_coefficients(matvec(BN, hR1_N), hR1_N, e_B, P)
    x_B = matvec(aligned_attitude(P, e_B, S.nearest(np.arctan2(q, p))), hR1_N)
    cands.append(align_frame(BN, x_B, hR1_N))
    (S, e_B) = sets[3]  # h1's inertial direction on its circle about hR1, nearest BN's
    _, p, q = circle_coefficients(h1_B, tmatvec(BN, h1_B), e_B, P)
    h1_N = tmatvec(aligned_attitude(P, e_B, S.nearest(np.arctan2(q, p))), h1_B)
    cands.append(align_frame(BN, h1_B, h1_N))
    cands.append(_on_surface(BN, tilted, reqs))

    def key(R: np.ndarray) -> np.ndarray:
        levels = [alignment_error(R, h1_B, hR1_N) if j == 1 else
                  violation(dot(u, matvec(R, v)), lo, hi) for j, (_, u, v, lo, hi) in
                  enumerate(reqs)]
        return np.stack([*levels, -np.trace(R @ np.swapaxes(BN, -1, -2), axis1=-2, axis2=-1)],
                        -1)

    a_h1, s_hR1 = (np.linalg.norm(cross(x, y), axis=-1) <= surface.PARALLEL
                   for x, y in ((reqs[0][1], h1_B), (reqs[0][2], hR1_N)))
    best, k_best = tilted, key(tilted)
    for c, R in enumerate(cands):
        k = key(R)
        diff = k[:, :-1] - k_best[:, :-1]
        decisive = np.abs(diff) > RELAXED_TIE
        first = np.argmax(decisive, axis=-1)[:, None]
        better = np.where(decisive.any(-1), np.take_along_axis(diff, first, -1)[:, 0] < 0,
                          k[:, -1] < k_best[:, -1]) & _candidate_applies(c, a_h1, s_hR1)
        best = np.where(better[:, None, None], R, best)
        k_best = np.where(better[:, None], k, k_best)
    return best


def _candidate_applies(c: int, a_h1: np.ndarray, s_hR1: np.ndarray) -> np.ndarray:
    """Whether candidate c of `_flat_relaxed` is compared: with exactly one pair parallel the
    set of least error is known exactly (the circle about h1, c = 0, or about the body's hR1,
    c = 1, both through the tilt), and a point of another circle within RELAXED_TIE of it (a
    tangency's rounding, 1e-8 rad wide) must not win by slew (kernels.candidate_applies)."""
    one = a_h1 != s_hR1
    return ~one | ((c == 0) & a_h1) | ((c == 1) & s_hR1)


def _on_surface(BN: np.ndarray, tilted: np.ndarray, reqs: list[tuple]) -> np.ndarray:
    """Per scenario, where both pairs are parallel, the best attitude of the surface
    (`surface.on_surface`, the one implementation both paths call); `tilted` elsewhere."""
    u_B, v_N = (np.stack([x[k] for x in reqs], 1) for k in (1, 2))
    lo, hi = (np.stack([np.broadcast_to(x[k], BN.shape[:1]) for x in reqs], 1) for k in (3, 4))
    out = tilted.copy()
    for i in range(BN.shape[0]):
        out[i] = surface.on_surface(BN[i], tilted[i], u_B[i], v_N[i], lo[i], hi[i],
                                    RELAXED_TIE)[1]
    return out


def _levels(reqs: list[tuple], skip: int, h_B: np.ndarray,
            R0: np.ndarray) -> tuple[ArcSet, list, list, list]:
    """Every level of reqs = [(req, u_B, v_N, lo, hi)] but index `skip`, in order, refined on
    the circle PRV(h_B, psi) R0 (unit h_B; paper Eqs. 12, 20, 38 in the sinusoid form): (the
    final set, the set after each level, each level's Case alone, its conflict mask)."""
    S = ArcSet.circle(R0.shape[:1])
    spaces, cases, conflicts = [], [], []
    for i, (_req, u, v, lo, hi) in enumerate(reqs):
        if i == skip:
            continue
        m, p, q = circle_coefficients(u, v, h_B, R0)
        r, psi0 = np.sqrt(p * p + q * q), np.arctan2(q, p)  # |p|, |q| <= 2: no overflow
        cases.append(_shape_case(m, r, lo, hi))
        S, conflict = refine(S, m, r, psi0, lo, hi)
        spaces.append(S)
        conflicts.append(conflict)
    return S, spaces, cases, conflicts


def _solve(BN: np.ndarray, reqs: list[tuple], ia: int, array: tuple | None,
           diagnostics: bool) -> dict:
    """Flat batch (N,): reqs = [(req, u_B, v_N, lo, hi)], ia = index of the alignment."""
    h1_B, hR1_N = reqs[ia][1], reqs[ia][2]
    DN = align_frame(BN, h1_B, hR1_N)
    N = BN.shape[0]
    S, spaces, cases, conflicts = _levels(reqs, ia, h1_B, DN)
    psi = S.nearest(np.zeros(N))  # psi = 0: the aligned attitude nearest BN (module doc)
    RN = aligned_attitude(DN, h1_B, psi)
    align_case = np.full(N, Case.ALIGNED, np.int8)
    if ia == 1:
        relaxed = conflicts[0]
        tilted = _tilt(RN, reqs[0][1], reqs[0][2], reqs[0][4])
        i = np.flatnonzero(relaxed & (cases[0] == Case.CONSTANT))
        if i.size:
            tilted[i] = _flat_relaxed(BN[i], tilted[i], [(x[0], *(y[i] for y in x[1:]))
                                                          for x in reqs], h1_B[i], hR1_N[i])
        RN = np.where(relaxed[:, None, None], tilted, RN)
        align_case = np.where(relaxed, Case.ALIGN_RELAXED, Case.ALIGNED).astype(np.int8)
    cases.insert(ia, align_case)
    conflicts.insert(ia, np.zeros(N, bool))
    cos = np.stack([dot(u, matvec(RN, v)) for _, u, v, _, _ in reqs], -1)
    lo = np.stack([np.broadcast_to(x[3], (N,)) for x in reqs], -1)
    hi = np.stack([np.broadcast_to(x[4], (N,)) for x in reqs], -1)
    out = dict(RN=RN, DN=DN if diagnostics else None, psi=psi,
               spaces=spaces if diagnostics else None, cosine=cos,
               violation=violation(cos, lo, hi), margin=np.minimum(cos - lo, hi - cos),
               case=np.stack(cases, -1), conflict=np.stack(conflicts, -1),
               alignment_error=alignment_error(RN, h1_B, hR1_N))
    ip = _power_index([x[0] for x in reqs])
    if ip >= 0:
        s_R = matvec(RN, reqs[ip][2])
        out["gamma"] = incidence(reqs[ip][1], s_R)
        if array is not None:
            b_B, alpha_current, sigma = array
            alpha, b_R, eps, flag = array_reference(reqs[ip][1], b_B, s_R, alpha_current, sigma)
            out.update(alpha=alpha, b_R_B=b_R, epsilon=eps, array_flag=flag)
    return out


def _array_inputs(array: ArrayGeometry, a_B: np.ndarray) -> tuple:
    b = unit_vectors(array.b_B, "array.b_B")
    a, b = np.broadcast_arrays(a_B, b)
    ab = dot(a, b)
    if np.any(np.abs(ab) > PERPENDICULAR_TOL):
        raise InputError("array.b_B", f"not perpendicular to the drive axis (|a . b| up to "
                         f"{np.abs(ab).max():.3g} > {PERPENDICULAR_TOL:g})")
    b = unit_vectors(b - ab[..., None] * a, "array.b_B")
    alpha = as_float(array.alpha_current, "array.alpha_current")
    sigma = None if array.sigma is None else angles(array.sigma, "array.sigma", 0.0, np.pi / 2)
    return b, alpha, sigma


def _power_index(requirements: list, array: ArrayGeometry | None = None) -> int:
    """Index of the first power requirement, -1 without one (InputError if `array` needs it)."""
    kinds = [r.kind for r in requirements]
    ip = kinds.index("power") if "power" in kinds else -1
    if array is not None and ip < 0:
        raise InputError("array", "needs a power requirement (its u_B is the drive axis)")
    return ip


def _parameter(req: object, i: int) -> tuple[object, str]:
    """The bound parameter of requirement i (K, theta; 0 for the alignment) and its field."""
    kind = req.kind
    if kind == "power":
        return req.K, _fields(i)[2]
    if kind == "align":
        return 0.0, f"requirements[{i}]"
    return req.theta, _fields(i)[3]


def _batch(shapes: list[tuple[int, ...]]) -> tuple[tuple[int, ...], int]:
    """(batch shape, number of scenarios) that the input shapes broadcast to."""
    try:
        batch = np.broadcast_shapes(*shapes)
    except ValueError as exc:
        raise InputError("requirements", f"batch shapes do not broadcast: {shapes}") from exc
    N = int(np.prod(batch))
    if N == 0:
        raise InputError("BN", f"empty batch (shape {batch}): no scenario to solve")
    return batch, N


def _parse(BN: object, requirements: list, array: ArrayGeometry | None) -> tuple:
    """Every input checked and normalised by numpy, flat: (BN (N, 3, 3), [(requirement, u_B,
    v_N, lo, hi)], array inputs or None, batch shape); the first defect, in the order BN,
    requirements (bound, u_B, v_N), array, raises."""
    BN = dcm(BN, "BN")
    parsed = []
    for i, req in enumerate(requirements):
        f = f"requirements[{i}]"
        lo, hi = _bounds(req, f)
        parsed.append((req, unit_vectors(req.u_B, f"{f}.u_B"), unit_vectors(req.v_N, f"{f}.v_N"),
                       lo, hi))
    arr = None
    if array is not None:
        arr = _array_inputs(array, parsed[_power_index(requirements, array)][1])
    shapes = [BN.shape[:-2]] + [x.shape[:-1] for p in parsed for x in p[1:3]]
    shapes += [np.shape(x) for p in parsed for x in p[3:]]
    if arr is not None:
        shapes += [arr[0].shape[:-1], np.shape(arr[1])] + ([] if arr[2] is None
                                                           else [np.shape(arr[2])])
    batch, _ = _batch(shapes)

    def flat(x: np.ndarray, tail: tuple[int, ...] = ()) -> np.ndarray:
        return _flat_input(x, batch, tail)

    reqs = [(r, flat(u, (3,)), flat(v, (3,)), flat(lo), flat(hi)) for r, u, v, lo, hi in parsed]
    arrf = None if arr is None else (flat(arr[0], (3,)), flat(arr[1]),
                                     None if arr[2] is None else flat(arr[2]))
    return flat(BN, (3, 3)), reqs, arrf, batch


def _kernel_field(f: int, requirements: list) -> str:
    """The input field of solve_aligned's flag column f."""
    L = len(requirements)
    if f == 0:
        return "BN"
    if f > 3 * L:
        return ("array.b_B", "array.alpha_current", "array.sigma")[f - 1 - 3 * L]
    j, k = divmod(f - 1, 3)
    return (*_fields(j)[:2], _parameter(requirements[j], j)[1])[k]


def _flat_input(x: np.ndarray, batch: tuple[int, ...], tail: tuple[int, ...] = ()) -> np.ndarray:
    """x broadcast to batch + tail as a C-contiguous, writable float64 (N, *tail) array: x itself
    when it already is one (the kernel is compiled for this one array type)."""
    shape = (*batch, *tail)
    if (x.shape == shape and x.dtype == np.float64 and x.flags.c_contiguous
            and x.flags.writeable):
        return x.reshape((-1, *tail))
    out = np.empty(shape)
    out[...] = x
    return out.reshape((-1, *tail))


def _kernel_rows(x: np.ndarray, batch: tuple[int, ...], tail: tuple[int, ...]) -> np.ndarray:
    """An input (float64) as solve_aligned takes it: (N, *tail) as `_flat_input`, or its one row
    (1, *tail) when it is the same for the whole batch (a constant is not copied N times; a
    view of x when it is C-contiguous and writable: the kernel only reads it)."""
    if x.size == math.prod(tail):
        row = x[None] if x.shape == tail else x.reshape((1, *tail))
        if row.flags.carray:  # C-contiguous, aligned and writable: numba's one array type
            return row
        return np.array(row, np.float64, order="C")
    return _flat_input(x, batch, tail)


_PAD = {(3,): np.zeros((1, 3)), (1,): np.zeros((1, 1))}
"""solve_aligned's requirement inputs beyond the last requirement (never read)."""
_NOT_WRITTEN = dict(DN=np.empty((0, 3, 3)), gamma=np.empty(0), alpha=np.empty(0),
                    b_R_B=np.empty((0, 3)), epsilon=np.empty(0),
                    array_flag=np.empty(0, np.int8), sp_start=np.empty((0, 0, 0)),
                    sp_stop=np.empty((0, 0, 0)), sp_valid=np.empty((0, 0, 0), bool),
                    sp_count=np.empty((0, 0), np.int64))
"""Empty stand-ins for the outputs solve_aligned does not write in a call (without
diagnostics, power or array): having no element, they cannot be written, so one each serves
every call."""
_TOLERANCES = np.array([ORTHONORMAL_TOL, PERPENDICULAR_TOL])
"""solve_aligned's `tol` (read only)."""


def _shared_batch(shapes: list[tuple[int, ...]]) -> tuple[tuple[int, ...], int]:
    """`_batch`, without numpy's broadcasting when every input has the same batch shape."""
    first = shapes[0]
    if all(x == first for x in shapes):
        N = math.prod(first)
        if N:
            return first, N
    return _batch(shapes)


def _outputs(N: int, L: int, ip: int, has_array: bool, diagnostics: bool,
             k: int) -> dict[str, np.ndarray]:
    """The arrays solve_aligned fills, by kernels.OUTPUTS name, for N scenarios of L levels
    and sets of up to k intervals."""
    levels, scalars = np.empty((3, N, L)), np.empty((2, N))  # fewer allocations: views
    out = dict(_NOT_WRITTEN, RN=np.empty((N, 3, 3)), psi=scalars[0], q_RN=np.empty((N, 4)),
               sigma_RN=np.empty((N, 3)), cosine=levels[0], violation=levels[1],
               margin=levels[2], case=np.empty((N, L), np.int8),
               conflict=np.empty((N, L), bool), alignment_error=scalars[1],
               bad=np.zeros(((N + kernels.BLOCK - 1) // kernels.BLOCK, 4 + 3 * L), np.int8))
    if ip >= 0:
        out["gamma"] = np.empty(N)
    if has_array:
        out.update(alpha=np.empty(N), b_R_B=np.empty((N, 3)), epsilon=np.empty(N),
                   array_flag=np.empty(N, np.int8))
    if diagnostics:
        out.update(DN=np.empty((N, 3, 3)), sp_start=np.empty((L - 1, N, k)),
                   sp_stop=np.empty((L - 1, N, k)), sp_valid=np.empty((L - 1, N, k), bool),
                   sp_count=np.empty((L - 1, N), np.int64))
    return out


@cache
def _fields(i: int) -> tuple[str, str, str, str]:
    """Input field names of requirement i: u_B, v_N, K (power), theta (cones)."""
    f = f"requirements[{i}]"
    return f"{f}.u_B", f"{f}.v_N", f"{f}.K", f"{f}.theta"


@cache
def _kind_codes(kinds: tuple[str, ...]) -> np.ndarray:
    """solve_aligned's `kind` (read only) for an order of requirement kinds."""
    return np.array([KIND_CODES[k] for k in kinds], np.int64)


def _is_float64(x: object, shape: tuple[int, ...]) -> bool:
    """x is a float64 array of this shape (or a float, for shape ()): read as it is."""
    if type(x) is np.ndarray:
        return x.dtype is FLOAT64 and x.shape == shape
    return not shape and isinstance(x, float)


_NO_ARRAY = [0.0] * 5
"""solve_one's b_B, alpha_current and sigma without an array (never read)."""
_ONE_TAIL = [*_TOLERANCES.tolist(), HOLD_TOL]
"""The end of solve_one's x: the tolerances of solve_aligned's `tol`, then HOLD_TOL."""
_ND = np.ndarray
_FLOAT64_SCALAR = np.float64


def _single_inputs(BN: object, requirements: list, array: ArrayGeometry | None
                   ) -> np.ndarray | None:
    """solve_one's x (BN, then u_B, v_N and K or theta of each requirement, then b_B,
    alpha_current, sigma and the tolerances) of one scenario whose inputs are all float64
    arrays of their shapes or floats already: their values as they are (the kernel checks
    them); None when any input is something else. (`_is_float64` written out for the
    vectors: this runs on every single-scenario call.)"""
    if not _is_float64(BN, (3, 3)):
        return None
    x = BN.ravel().tolist()
    for r in requirements:
        u, v, kind = r.u_B, r.v_N, r.kind
        if not (type(u) is _ND and type(v) is _ND and u.dtype is FLOAT64 and v.dtype is FLOAT64
                and u.shape == (3,) and v.shape == (3,)):
            return None
        p = 0.0 if kind == "align" else r.K if kind == "power" else r.theta  # as `_parameter`
        if type(p) is not float and type(p) is not _FLOAT64_SCALAR:
            if not _is_float64(p, ()):
                return None
            p = float(p)
        x += u.tolist()
        x += v.tolist()
        x.append(p)
    if array is None:
        x += _NO_ARRAY
    else:
        sigma = 0.0 if array.sigma is None else array.sigma
        if not (_is_float64(array.b_B, (3,)) and _is_float64(array.alpha_current, ())
                and _is_float64(sigma, ())):
            return None
        x += array.b_B.tolist()
        x += (float(array.alpha_current), float(sigma))
    x += _ONE_TAIL
    return np.fromiter(x, FLOAT64, len(x))


def _packed(rows: list[np.ndarray], array: ArrayGeometry | None) -> np.ndarray:
    """solve_one's x from the one-row inputs of `_batch_inputs` (one scenario)."""
    tail = [np.array(_NO_ARRAY)] if array is None else []
    return np.concatenate([r.ravel() for r in rows] + tail + [np.array(_ONE_TAIL)])


@cache
def _one_plan(kinds: tuple[str, ...], ia: int, ip: int, has_array: bool, has_sigma: bool,
              diagnostics: bool, k: int) -> tuple[np.ndarray, tuple[int, ...]]:
    """solve_one's `codes` (read only: the flags, the kind codes, then the output layout) and
    the layout (kernels.one_layout)."""
    layout = kernels.one_layout(len(kinds), k)
    codes = np.array([len(kinds), ia, ip, has_array, has_sigma, diagnostics, k,
                      *_kind_codes(kinds), *layout], np.int64)
    return codes, tuple(layout.tolist())


def _solve_one(x: np.ndarray, kinds: tuple[str, ...], requirements: list, ia: int, ip: int,
               array: ArrayGeometry | None, diagnostics: bool) -> dict:
    """One scenario packed in x (`_single_inputs`) by kernels.solve_one: the Reference's
    fields, each in the scenario's shape (views of solve_one's four output buffers)."""
    L = len(kinds)
    has_array = array is not None
    k = SPACE_CAPACITY
    while True:
        codes, o = _one_plan(kinds, ia, ip, has_array, has_array and array.sigma is not None,
                             diagnostics, k)
        f, i8 = np.empty(o[-1]), np.empty(L + 1, np.int8)
        b = np.empty(2 * L + (L - 1) * k, bool)
        n = np.empty(L - 1, np.int64) if diagnostics else _UNREAD_COUNTS
        rejected = kernels.solve_one(x, codes, f, i8, b, n)
        if rejected >= 0:
            raise InputError(_kernel_field(rejected, requirements), _REJECTED)
        if not diagnostics:
            break
        widths = [max(1, w) for w in n.tolist()]
        if max(widths, default=1) <= k:
            break
        k = max(widths)  # rare: a set of more than SPACE_CAPACITY intervals; solve again
    cosine, violation_, margin = f[o[10]:o[13]].reshape(3, L)
    out = {"kinds": kinds, "RN": f[o[0]:o[1]].reshape(3, 3), "sigma_RN": f[o[3]:o[4]],
           "q_RN": f[o[2]:o[3]], "DN": None, "psi": f[o[5], ...], "spaces": None,
           "cosine": cosine, "violation": violation_, "margin": margin,
           "holds": b[L:2 * L], "case": i8[:L], "conflict": b[:L],
           "alignment_error": f[o[6], ...], "gamma": f[o[7], ...] if ip >= 0 else None,
           "alpha": None, "b_R_B": None, "epsilon": None, "array_flag": None}
    if has_array:
        out.update(alpha=f[o[8], ...], b_R_B=f[o[4]:o[5]], epsilon=f[o[9], ...],
                   array_flag=i8[L, ...])
    if diagnostics:
        start, stop = f[o[13]:o[14]].reshape(L - 1, k), f[o[14]:o[15]].reshape(L - 1, k)
        valid = b[2 * L:].reshape(L - 1, k)
        out["DN"] = f[o[1]:o[2]].reshape(3, 3)
        out["spaces"] = tuple(_fields_set(ArcSet, {"start": start[j, :w], "stop": stop[j, :w],
                                                   "valid": valid[j, :w]})
                              for j, w in enumerate(widths))
    return out


_UNREAD_COUNTS = np.empty(kernels.MAX_LEVELS, np.int64)
"""solve_one's `n` without diagnostics: the kernel writes no counts then, so every call may
pass this one."""


def _fields_set(cls: type, fields: dict) -> object:
    """A frozen dataclass `cls` of these fields, set at once: the generated __init__ sets them
    one by one through object.__setattr__, a cost a single scenario's Reference and its
    ArcSets feel (bench_analytic.py --one)."""
    obj = object.__new__(cls)
    obj.__dict__.update(fields)
    return obj


_REJECTED = ("rejected by the compiled input check (not finite, zero, out of range, not "
             "orthonormal or not perpendicular)")


def _batch_inputs(BN: object, requirements: list, array: ArrayGeometry | None) -> tuple:
    """(solve_aligned's rows as `_single_inputs` lists them, batch shape, N) of any batch: types
    and shapes checked (InputError), broadcast, a constant kept as one row."""
    BN = matrix_array(BN, "BN", finite=False)
    raw, tails = [BN], [(3, 3)]
    for i, r in enumerate(requirements):
        f_u, f_v = _fields(i)[:2]
        raw += (vector_array(r.u_B, f_u, finite=False), vector_array(r.v_N, f_v, finite=False),
                as_float(*_parameter(r, i), finite=False)[..., None])
        tails += ((3,), (3,), (1,))
    if array is not None:
        raw += (vector_array(array.b_B, "array.b_B", finite=False),
                as_float(array.alpha_current, "array.alpha_current", finite=False),
                np.zeros(()) if array.sigma is None else as_float(array.sigma, "array.sigma",
                                                                  finite=False))
        tails += ((3,), (), ())
    batch, N = _shared_batch([x.shape[:x.ndim - len(t)] for x, t in zip(raw, tails, strict=True)])
    return [_kernel_rows(x, batch, t) for x, t in zip(raw, tails, strict=True)], batch, N


def _solve_compiled(BN: object, requirements: list, ia: int, array: ArrayGeometry | None,
                    diagnostics: bool, kinds: tuple[str, ...] | None = None) -> tuple:
    """The problem with the alignment at index ia (0, or 1 after a first power requirement) by
    the compiled kernel: (the same dict as `_solve`, batch, False), or for one scenario (the
    Reference's fields, (), True).

    Here only types and shapes are checked; values (finite, non-zero, in range, orthonormal,
    perpendicular) are checked by the kernel, which flags the fields it rejects: InputError
    names the first (the caller lets `_parse` explain it). One scenario (batch ()) goes to
    kernels.solve_one packed in one array (`_single_inputs` reads float64 inputs as they are;
    others are converted by `_batch_inputs` first); a batch below kernels.PARALLEL_MIN runs
    the kernel in this thread (kernels.solve_aligned_serial). `kinds`: the requirements' kinds
    when the caller has them (`_order_of`)."""
    L = len(requirements)
    if kinds is None:
        kinds = _order_of(tuple(map(type, requirements)))[0]
    ip = kinds.index("power") if "power" in kinds else _power_index(requirements, array)
    x = _single_inputs(BN, requirements, array)
    if x is None:
        rows, batch, N = _batch_inputs(BN, requirements, array)
        if not batch:
            x = _packed(rows, array)
    if x is not None:
        return _solve_one(x, kinds, requirements, ia, ip, array, diagnostics), (), True
    pad = kernels.MAX_LEVELS - L
    U = tuple(rows[1:3 * L + 1:3]) + (_PAD[(3,)],) * pad
    V = tuple(rows[2:3 * L + 1:3]) + (_PAD[(3,)],) * pad
    PAR = tuple(rows[3:3 * L + 1:3]) + (_PAD[(1,)],) * pad
    has_array, has_sigma = array is not None, array is not None and array.sigma is not None
    b, alpha_c, sigma = rows[3 * L + 1:] if has_array else (_PAD[(3,)], _PAD[(1,)][0],
                                                             _PAD[(1,)][0])
    kind = _kind_codes(kinds)
    inputs = (rows[0], U, V, PAR, kind, ia, ip, has_array, b, alpha_c,
              sigma, has_sigma, 8 + 6 * L, _TOLERANCES, diagnostics)
    solve = kernels.solve_aligned_serial if N < kernels.PARALLEL_MIN else kernels.solve_aligned
    k = SPACE_CAPACITY
    while True:
        out = _outputs(N, L, ip, has_array, diagnostics, k)
        solve(*inputs, *(out[name] for name in kernels.OUTPUTS))
        bad = out.pop("bad")
        if np.count_nonzero(bad):
            rejected = np.flatnonzero(bad.any(axis=0))
            raise InputError(_kernel_field(int(rejected[0]), requirements), _REJECTED)
        if not diagnostics:
            break
        widths = out["sp_count"].max(axis=1).tolist()
        most = max(widths, default=1)
        if most <= k:
            break
        k = most  # rare: a set of more than SPACE_CAPACITY intervals; solve again with room
    start, stop, valid, _ = (out.pop(name) for name in kernels.OUTPUTS[-5:-1])
    out["spaces"] = [ArcSet(start[j, :, :max(1, w)], stop[j, :, :max(1, w)],
                            valid[j, :, :max(1, w)])
                     for j, w in enumerate(widths)] if diagnostics else None
    for name in ("DN", "gamma", "alpha", "b_R_B", "epsilon", "array_flag"):
        if out[name] is _NOT_WRITTEN.get(name):
            out[name] = None
    return out, batch, False


def reference(BN: object, requirements: list, array: ArrayGeometry | None = None, *,
              diagnostics: bool = True) -> Reference:
    """The analytic reference for every scenario of a batch (paper Sections 3 to 5).

    BN (..., 3, 3) current attitude [BN]; requirements: Align, Power, KeepIn, KeepOut in
    priority order, fields broadcasting with BN's batch shape (vectors normalised on the way
    in); array: optional ArrayGeometry (needs a Power requirement: its u_B is the drive axis);
    diagnostics: also the solution spaces and DN (False leaves them None: what a guidance loop
    uses comes faster, with less memory). Up to kernels.MAX_LEVELS requirements run the
    compiled kernels (analytic.kernels), both orders (align first, power then align); more run
    numpy. An order without a closed form raises UnsupportedOrder (`supports` asks first).

    Examples
    --------
    One scenario: body z on inertial x, then full Sun (K = 0) on an array whose drive axis is
    body y, with the Sun along inertial z. The aligned attitude nearest BN holds both:

    >>> import numpy as np
    >>> import analytic as an
    >>> requirements = [an.Align([0, 0, 1], [1, 0, 0]), an.Power([0, 1, 0], [0, 0, 1], 0.0)]
    >>> ref = an.reference(np.eye(3), requirements)
    >>> ref
    <Reference batch=() align>power holds 1/1 diagnostics=on>
    >>> ref.RN.round(12) + 0.0
    array([[ 0.,  0., -1.],
           [ 0.,  1.,  0.],
           [ 1.,  0.,  0.]])
    >>> float(ref.psi), ref.holds.tolist(), ref.spaces[0].to_list()  # Psi: two points
    (0.0, [True, True], [(-3.141592653589793, -3.141592653589793), (0.0, 0.0)])

    A batch: three current attitudes (about body z) against the same requirements; each field
    gains the batch shape:

    >>> BN = an.frames.prv_to_dcm(np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.4, 1.2]))
    >>> batch = an.reference(BN, requirements, diagnostics=False)
    >>> batch
    <Reference batch=(3,) align>power holds 3/3 diagnostics=off>
    >>> batch.RN.shape, batch.violation.shape, batch.psi.round(6) + 0.0
    ((3, 3, 3), (3, 2), array([ 0. , -0.4, -1.2]))

    Bad input names its field:

    >>> try:
    ...     an.reference(np.eye(3), [an.Align([0, 0, 0], [1, 0, 0])])
    ... except an.InputError as err:
    ...     print(err.field, "|", err.problem)
    requirements[0].u_B | zero vector has no direction
    """
    if type(diagnostics) is not bool and not isinstance(diagnostics, np.bool_):
        raise InputError("diagnostics", f"expected True or False, got {diagnostics!r}")
    return _reference(BN, requirements, array, compiled=True, diagnostics=bool(diagnostics))


def _reference(BN: object, requirements: list, array: ArrayGeometry | None,
               compiled: bool, diagnostics: bool = True) -> Reference:
    """`reference`, by the compiled kernels where they apply, or by numpy alone."""
    requirements = list(requirements)
    if not requirements:
        raise InputError("requirements", "empty: at least an alignment is needed")
    kinds, ia = _order_of(tuple(map(type, requirements)))
    if compiled and len(requirements) <= kernels.MAX_LEVELS:
        try:
            out, batch, shaped = _solve_compiled(BN, requirements, ia, array, diagnostics,
                                                 kinds)
        except InputError:
            _parse(BN, requirements, array)  # names the first defect in the documented order
            raise
        return _fields_set(Reference, out) if shaped else _result(requirements, [out], batch)
    BNf, reqs, arrf, batch = _parse(BN, requirements, array)
    N = BNf.shape[0]
    parts = [_solve(BNf[sl], [(r, u[sl], v[sl], lo[sl], hi[sl]) for r, u, v, lo, hi in reqs],
                    ia, None if arrf is None else tuple(None if x is None else x[sl] for x in arrf),
                    diagnostics)
             for sl in (slice(s, s + CHUNK) for s in range(0, N, CHUNK))]
    return _result(requirements, parts, batch)


def _result(requirements: list, parts: list[dict], batch: tuple[int, ...]) -> Reference:
    """The Reference of a batch solved in flat parts (dicts of `_solve` / `_solve_compiled`)."""
    one = len(parts) == 1

    def cat(key: str, tail: tuple[int, ...] = ()) -> np.ndarray | None:
        x = parts[0].get(key)
        if x is None:
            return None
        if not one:
            x = np.concatenate([p[key] for p in parts])
        return x[0, ...] if not batch else x.reshape(batch + tail)  # x[0, ...]: a view

    n = len(requirements)
    RN = cat("RN", (3, 3))
    q = cat("q_RN", (4,)) if "q_RN" in parts[0] else frames.dcm_to_quat(RN)
    sigma_RN = cat("sigma_RN", (3,)) if "sigma_RN" in parts[0] else frames.quat_to_mrp(q)
    spaces = None if parts[0]["spaces"] is None else tuple(
        S if S.shape == batch else S.reshape(batch) for S in (
            (parts[0]["spaces"][j] if one else concatenate([p["spaces"][j] for p in parts]))
            for j in range(n - 1)))
    violation_ = cat("violation", (n,))
    return _fields_set(Reference, dict(
        kinds=tuple(r.kind for r in requirements), RN=RN, sigma_RN=sigma_RN,
        q_RN=q, DN=cat("DN", (3, 3)), psi=cat("psi"), spaces=spaces, cosine=cat("cosine", (n,)),
        violation=violation_, margin=cat("margin", (n,)), holds=violation_ <= HOLD_TOL,
        case=cat("case", (n,)), conflict=cat("conflict", (n,)),
        alignment_error=cat("alignment_error"), gamma=cat("gamma"), alpha=cat("alpha"),
        b_R_B=cat("b_R_B", (3,)), epsilon=cat("epsilon"), array_flag=cat("array_flag"),
    ))
