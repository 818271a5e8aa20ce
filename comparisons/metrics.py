"""Metrics of one attitude against a scenario, distances between attitudes and between arc sets.

Per requirement (docs/architecture.md): the cosine `c = u_B . RN v_N`, the violation
`max(0, lo - c, c - hi)` (`1 - c` for align), the angle between u and the requirement's
direction seen in the reference frame, and a signed margin in radians (positive when the
requirement holds with room to spare):

- align: margin = -(alignment residual), the residual angle by atan2 (accurate near 0).
- power: incidence gamma = atan2(|c|, |u x w|) (paper Eq. 22c measured from the array normal,
  |a . s| = sin gamma); margin = asin(K) - gamma.
- keep_in: margin = theta - angle(u, w); keep_out: margin = angle(u, w) - theta.

Arc sets on the psi circle follow the contract: a list of closed arcs (lo, hi) with
hi - lo in [0, 2 pi] going counter-clockwise from lo (hi may exceed pi: wrap-around). These
functions are written from the definitions, independently of analytic/.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from comparisons import frames
from comparisons.errors import InputError
from comparisons.scenario import Scenario

TWO_PI = 2.0 * math.pi
Arcs = list[tuple[float, float]]


def _rows(RN: Any, where: str = "RN") -> frames.Rows:
    """RN as the float rows of a rotation matrix; InputError naming `where` if it is not one."""
    R = np.asarray(RN, dtype=float)
    if R.shape != (3, 3) or not np.isfinite(R).all():
        raise InputError(where, f"expected a finite 3 x 3 DCM, got shape {R.shape}")
    rows = tuple(tuple(r) for r in R.tolist())
    gram = max(abs(frames.dot(rows[i], rows[j]) - (1.0 if i == j else 0.0))
               for i in range(3) for j in range(i, 3))
    if gram > 1e-6 or frames.dot(rows[0], frames.cross(rows[1], rows[2])) < 0.0:
        raise InputError(where, "is not a rotation matrix")
    return rows  # type: ignore[return-value]


def array_normal_B(scenario: Scenario, alpha: float) -> np.ndarray:
    """Array surface normal in B at array angle alpha (rad): b rotated by alpha about a.

    Right-handed about the drive axis a: n = cos(alpha) b + sin(alpha) (a x b).
    """
    if scenario.array is None or scenario.power is None:
        raise InputError("array", "the scenario has no array geometry")
    return np.array(_array_normal(scenario.power.body_B, scenario.array.zero_B, alpha))


def _array_normal(a: frames.Vec3, b: frames.Vec3, alpha: float) -> frames.Vec3:
    """cos(alpha) b + sin(alpha) (a x b): array_normal_B on float triples."""
    c, s = math.cos(alpha), math.sin(alpha)
    axb = frames.cross(a, b)
    return c * b[0] + s * axb[0], c * b[1] + s * axb[1], c * b[2] + s * axb[2]


def evaluate(scenario: Scenario, RN: Any, alpha: float | None = None) -> dict[str, Any]:
    """All metrics of attitude RN (DCM, reference from inertial) for the scenario.

    Returns `requirements` (one dict per requirement: kind, cosine, violation, angle_rad,
    margin_rad, and incidence_rad for power), `violations` (the lexicographic vector),
    `alignment_rad` (residual of the first align, None if none), `incidence_rad` (of the
    first power requirement), `slew_rad` (attitude distance from the current BN) and, when
    alpha (rad) is given with an array, `alpha_rad`, `array_sun_angle_rad` (angle between the array
    normal and the Sun in the reference frame) and `array_error_rad` (its excess over the
    target: gamma for maximum power, else max(sigma, gamma) since Eq. 42 gives sigma >= gamma).
    """
    R = _rows(RN)
    per: list[dict[str, Any]] = []
    for r in scenario.requirements:
        u, w = r.body_B, frames.apply(R, r.inertial_N)
        c = min(1.0, max(-1.0, frames.dot(u, w)))
        lo, hi = r.bounds
        angle = frames.vector_angle(u, w)
        d: dict[str, Any] = {"kind": r.kind, "cosine": c, "angle_rad": angle}
        if r.kind == "align":
            d["violation"] = 1.0 - c
            d["margin_rad"] = -angle
        else:
            d["violation"] = max(0.0, lo - c, c - hi)
        if r.kind == "power":
            gamma = math.atan2(abs(c), math.hypot(*frames.cross(u, w)))
            d["incidence_rad"] = gamma
            d["margin_rad"] = math.asin(r.K) - gamma
        elif r.kind == "keep_in":
            d["margin_rad"] = r.theta - angle
        elif r.kind == "keep_out":
            d["margin_rad"] = angle - r.theta
        per.append(d)
    out: dict[str, Any] = {
        "requirements": per,
        "violations": [d["violation"] for d in per],
        "alignment_rad": next((d["angle_rad"] for d in per if d["kind"] == "align"), None),
        "incidence_rad": next((d["incidence_rad"] for d in per if d["kind"] == "power"), None),
        "slew_rad": _distance(R, scenario.BN_rows),
    }
    if alpha is not None and scenario.array is not None:
        s_R = frames.apply(R, scenario.power.inertial_N)  # type: ignore[union-attr]
        normal = _array_normal(scenario.power.body_B, scenario.array.zero_B,  # type: ignore[union-attr]
                               alpha)
        sun_angle = frames.vector_angle(normal, s_R)
        # Eq. 42: cos(sigma) = cos(gamma) cos(epsilon), so no array angle gets below gamma
        gamma = out["incidence_rad"]
        sigma = scenario.array.sigma
        target = gamma if sigma is None else max(sigma, gamma)
        out["alpha_rad"] = float(alpha)
        out["array_sun_angle_rad"] = sun_angle
        out["array_error_rad"] = sun_angle - target
    return out


def attitude_distance(R1: Any, R2: Any) -> float:
    """Principal angle of R1 R2^T in [0, pi], rad (accurate for small and large angles)."""
    return _distance(_rows(R1, "R1"), _rows(R2, "R2"))


def _distance(A: frames.Rows, B: frames.Rows) -> float:
    """Principal angle of A B^T, rad."""
    return frames.rotation_angle(tuple(tuple(frames.dot(a, b) for b in B) for a in A))


def lexicographic_compare(v1: Any, v2: Any, tol: Any) -> tuple[int, int | None, float]:
    """Compare violation vectors level by level with absolute tolerance tol (one number, or
    one per level).

    Returns (sign, level, amount): sign -1 when v1 is better, +1 when worse, 0 when equal
    within tol at every level; level is the first level that decides; amount = v1 - v2 there.
    NaN fails closed: a level with a NaN value (or tolerance) is never equal and decides, v1
    worse when its own value is NaN, better when only v2's is (amount NaN).
    """
    tols = np.broadcast_to(np.asarray(tol, dtype=float), (len(v1),))
    for i, (a, b, t) in enumerate(zip(v1, v2, tols, strict=True)):
        if not abs(a - b) <= t:
            worse = math.isnan(a) or (not math.isnan(b) and a > b)
            return (1 if worse else -1), i, float(a - b)
    return 0, None, 0.0


# --------------------------------------------------------------------------------- arcs


def _normalise(arcs: Arcs, where: str = "arcs") -> list[tuple[float, float]]:
    """Disjoint sorted (start, end) pieces inside [-pi, pi] covering the arcs' union."""
    pieces: list[tuple[float, float]] = []
    for i, arc in enumerate(arcs):
        try:
            lo, hi = float(arc[0]), float(arc[1])
        except (TypeError, ValueError, IndexError):
            raise InputError(f"{where}[{i}]", f"expected (lo, hi), got {arc!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InputError(f"{where}[{i}]", f"must be finite, got {arc!r}")
        length = hi - lo
        if length < 0.0 or length > TWO_PI + 1e-12:
            raise InputError(f"{where}[{i}]", f"length hi - lo must be in [0, 2 pi], got {arc!r}")
        if length >= TWO_PI:
            return [(-math.pi, math.pi)]
        start = math.remainder(lo, TWO_PI)
        if start >= math.pi:
            start -= TWO_PI
        end = start + length
        if end > math.pi:
            pieces += [(start, math.pi), (-math.pi, end - TWO_PI)]
        else:
            pieces.append((start, end))
    pieces.sort()
    merged: list[tuple[float, float]] = []
    for s, e in pieces:
        if merged and s <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], e))
        else:
            merged.append((s, e))
    return merged


def measure(arcs: Arcs) -> float:
    """Total length of the union of the arcs, rad."""
    return sum(e - s for s, e in _normalise(arcs))


def _intersection_measure(p1: list[tuple[float, float]], p2: list[tuple[float, float]]) -> float:
    total, i, j = 0.0, 0, 0
    while i < len(p1) and j < len(p2):
        lo, hi = max(p1[i][0], p2[j][0]), min(p1[i][1], p2[j][1])
        total += max(0.0, hi - lo)
        if p1[i][1] < p2[j][1]:
            i += 1
        else:
            j += 1
    return total


def symmetric_difference_measure(arcs1: Arcs, arcs2: Arcs) -> float:
    """Length of the points of the circle in exactly one of the two arc sets, rad."""
    p1, p2 = _normalise(arcs1, "arcs1"), _normalise(arcs2, "arcs2")
    both = _intersection_measure(p1, p2)
    return sum(e - s for s, e in p1) + sum(e - s for s, e in p2) - 2.0 * both


def _circle_distance(x: float, y: float) -> float:
    return abs(math.remainder(x - y, TWO_PI))


def _contains(pieces: list[tuple[float, float]], x: float) -> bool:
    x = math.remainder(x, TWO_PI)
    return any(s <= x <= e for s, e in pieces) or (
        x == math.pi and any(s == -math.pi for s, _ in pieces)
    )


def _distance_to(pieces: list[tuple[float, float]], x: float) -> float:
    if _contains(pieces, x):
        return 0.0
    return min(min(_circle_distance(x, s), _circle_distance(x, e)) for s, e in pieces)


def _directed(p1: list[tuple[float, float]], p2: list[tuple[float, float]]) -> float:
    """sup over x in p1 of the distance from x to p2 (p2 non-empty)."""
    candidates = [x for piece in p1 for x in piece]
    # inside p1, the distance to p2 peaks at the midpoints of p2's gaps
    ends = sorted(x for piece in p2 for x in piece)
    gaps = [(ends[k], ends[k + 1]) for k in range(len(ends) - 1)] + [(ends[-1], ends[0] + TWO_PI)]
    for s, e in gaps:
        mid = 0.5 * (s + e)
        if not _contains(p2, mid) and _contains(p1, mid):
            candidates.append(mid)
    return max(_distance_to(p2, x) for x in candidates)


def hausdorff_circle(arcs1: Arcs, arcs2: Arcs) -> float:
    """Hausdorff distance between two arc sets on the circle, rad (inf if one only is empty)."""
    p1, p2 = _normalise(arcs1, "arcs1"), _normalise(arcs2, "arcs2")
    if not p1 and not p2:
        return 0.0
    if not p1 or not p2:
        return math.inf
    return max(_directed(p1, p2), _directed(p2, p1))
