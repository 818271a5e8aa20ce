"""The two-vector ("aligned and constrained") peers: their common mapping, scenario library
and side-by-side table.

Orekit's `AlignedAndConstrained`, Basilisk's `celestialTwoBodyPoint` and the Wahba baseline
all take one primary pair (p_B on P_N exactly) and one secondary pair (s_B as close as
possible to S_N). In the paper's Eq. (1) that is an `align` requirement followed by a
`keep_in` of half-angle 0 about S_N: its violation 1 - s_B . RN S_N is smallest where the
secondary is closest. A `keep_out` of half-angle pi about -S_N has the same violation
(1 + s_B . RN (-S_N)) and maps the same way. Anything else, including a longer order, is not
what these peers compute (`two_vector_reason` says why).

`TwoVectorPeer` is the solve frame the three adapters share. `library` builds the family in
generic frames: random pairs, the already-matching geometry
(the secondary reachable exactly), and the degenerate ones (p_B, s_B or P_N, S_N parallel
or anti-parallel, exactly and within OFFSETS_RAD). `peer_table` turns campaign rows into
the side-by-side comparison of the peers on the scenarios all of them express.
"""

from __future__ import annotations

import math
import statistics
from collections import Counter, defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from comparisons import frames
from comparisons.edge_cases import OFFSETS_RAD
from comparisons.errors import InputError
from comparisons.scenario import Requirement, Scenario
from comparisons.solvers import Solution
from comparisons.verdict import OUTCOMES


@dataclass(frozen=True)
class TwoVector:
    """A scenario as a two-vector problem (unit vectors): p_B on P_N, then s_B toward S_N."""

    p_B: np.ndarray
    P_N: np.ndarray
    s_B: np.ndarray
    S_N: np.ndarray


def two_vector_reason(scenario: Scenario) -> str:
    """Why the scenario is not a two-vector problem; "" when it is (see the module docstring)."""
    order = scenario.order
    if order not in (("align", "keep_in"), ("align", "keep_out")):
        return (f"priority order {order}: a two-vector law expresses (align, keep_in theta = 0) "
                "or its equivalent (align, keep_out theta = pi)")
    keep = scenario.requirements[1]
    wanted = 0.0 if keep.kind == "keep_in" else math.pi
    if keep.theta != wanted:
        return (f"{keep.kind} half-angle {keep.theta:.6g} rad: a two-vector law only brings the "
                f"secondary as close as possible (theta = {wanted:.6g})")
    if scenario.array is not None:
        return "array geometry: a two-vector law has no solar-array angle"
    return ""


def two_vector(scenario: Scenario) -> TwoVector:
    """The pairs of a scenario for which two_vector_reason is empty."""
    align, keep = scenario.requirements
    sign = 1.0 if keep.kind == "keep_in" else -1.0
    return TwoVector(np.asarray(align.body_B), np.asarray(align.inertial_N),
                     np.asarray(keep.body_B), sign * np.asarray(keep.inertial_N))


class TwoVectorPeer:
    """What the two-vector peers share: `reason` (why a scenario is unsupported, "" when it is
    not), `supports` and a `solve` that answers each supported scenario with `answer`.

    why_not: set by a peer whose package is missing; it then makes every scenario unsupported.
    """

    name = ""
    why_not = ""

    def reason(self, scenario: Scenario) -> str:
        """Why this peer cannot express the scenario; "" when it can."""
        return self.why_not or two_vector_reason(scenario)

    def supports(self, scenario: Scenario) -> bool:
        """True when the peer is installed and the scenario maps (see `reason`)."""
        return not self.reason(scenario)

    def answer(self, scenario: Scenario) -> Solution:
        """The peer's Solution of a scenario it supports."""
        raise NotImplementedError

    def solve(self, scenarios: list[Scenario]) -> list[Solution]:
        """One Solution per scenario, in order; unsupported ones say why in `message`."""
        for i, s in enumerate(scenarios):
            if not isinstance(s, Scenario):
                raise InputError(f"scenarios[{i}]", f"expected a Scenario, got {type(s).__name__}")
        reasons = [self.reason(s) for s in scenarios]
        return [Solution("unsupported", message=why) if why else self.answer(s)
                for s, why in zip(scenarios, reasons, strict=True)]


# --------------------------------------------------------------------------------- library


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _tilted(v: np.ndarray, angle: float, rng: np.random.Generator) -> np.ndarray:
    """v rotated by angle (rad) about a random axis perpendicular to it."""
    axis = np.cross(v, _unit(rng))
    w = frames.prv(axis / np.linalg.norm(axis), angle) @ v
    return w / np.linalg.norm(w)


def _scenario(name: str, pairs: Sequence[np.ndarray], rng: np.random.Generator,
              notes: str) -> Scenario:
    sigma = frames.quat_to_mrp(_unit_quat(rng))
    p_B, P_N, s_B, S_N = (tuple(float(x) for x in v) for v in pairs)
    reqs = (Requirement("align", p_B, P_N, name="primary"),  # type: ignore[arg-type]
            Requirement("keep_in", s_B, S_N, theta=0.0, name="secondary"))  # type: ignore[arg-type]
    return Scenario(name, tuple(float(x) for x in sigma), reqs, notes=notes)


def random_two_vector(n: int, seed: int = 0) -> list[Scenario]:
    """n random two-vector scenarios: directions and the current attitude uniform."""
    out = []
    for i in range(n):
        rng = np.random.default_rng([seed, i, 24])
        out.append(_scenario(f"two-vector-{seed}-{i:05d}", [_unit(rng) for _ in range(4)], rng,
                             f"random_two_vector(seed={seed}) #{i}"))
    return out


def degenerate_two_vector(seed: int = 0) -> list[Scenario]:
    """The degenerate geometries in generic frames: the body pair or the inertial pair
    parallel or anti-parallel, exactly and tilted by each of OFFSETS_RAD; and the geometry
    whose secondary can be met exactly (angle(p_B, s_B) = angle(P_N, S_N))."""
    out = []
    rng = np.random.default_rng([seed, 24, 0])
    for pair in ("body", "inertial"):
        for sign, tag in ((1.0, "parallel"), (-1.0, "antiparallel")):
            for eps in (0.0, *OFFSETS_RAD):
                first, other = _unit(rng), _unit(rng)
                second = _tilted(sign * first, eps, rng) if eps else sign * first
                pairs = ([first, other, second, _unit(rng)] if pair == "body"
                         else [_unit(rng), first, _unit(rng), second])
                label = "exact" if eps == 0.0 else f"{eps:g}"
                out.append(_scenario(f"two-vector-{pair}-{tag}-{label}", pairs, rng,
                                     f"{pair} pair {tag} ({label} rad off)"))
    p_B, s_B = _unit(rng), _unit(rng)
    BN = frames.mrp_to_dcm(frames.quat_to_mrp(_unit_quat(rng)))
    out.append(_scenario("two-vector-reachable", [p_B, BN.T @ p_B, s_B, BN.T @ s_B], rng,
                         "the secondary can be met exactly (zero violation at both levels)"))
    return out


def _unit_quat(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def library(n_random: int = 200, seed: int = 0, degenerate: bool = True) -> list[Scenario]:
    """random_two_vector(n_random, seed) followed (unless `degenerate` is False) by
    degenerate_two_vector(seed)."""
    return random_two_vector(n_random, seed) + (degenerate_two_vector(seed) if degenerate
                                                else [])


# --------------------------------------------------------------------------------- table


def common_scenarios(rows: Iterable[dict[str, Any]], solvers: Sequence[str]) -> set[str]:
    """Scenarios for which every one of `solvers` has a row that is not `unsupported`."""
    expressed: dict[str, set[str]] = defaultdict(set)
    for r in rows:
        if r["solver"] in solvers and r["verdict"]["outcome"] != "unsupported":
            expressed[r["scenario"]].add(r["solver"])
    return {sid for sid, names in expressed.items() if names >= set(solvers)}


def peer_table(rows: Sequence[dict[str, Any]], solvers: Sequence[str] | None = None
               ) -> dict[str, Any]:
    """The side-by-side comparison of campaign rows (campaign.verdict_row dicts).

    solvers: the peers compared (default: every solver in the rows, `/spaces` rows left out).
    Only scenarios all of them express count. Returns {"scenarios": n, "solvers": [...],
    "rows": [one dict per solver: outcome counts (verdict.OUTCOMES), worst "worse" amount
    per level name, median and max seconds per call]}.
    """
    if solvers is None:
        solvers = sorted({r["solver"] for r in rows if "/" not in r["solver"]})
    common = common_scenarios(rows, solvers)
    table = []
    for name in solvers:
        mine = [r for r in rows if r["solver"] == name and r["scenario"] in common]
        counts = Counter(r["verdict"]["outcome"] for r in mine)
        worst: dict[str, float] = {}
        for r in mine:
            v = r["verdict"]
            if v["outcome"] == "worse" and v.get("amount") is not None:
                key = v.get("level_name") or str(v.get("level"))
                worst[key] = max(worst.get(key, 0.0), abs(float(v["amount"])))
        seconds = [float(r["seconds"]) for r in mine if r["seconds"] > 0.0]
        table.append({
            "solver": name,
            "counts": {k: counts.get(k, 0) for k in OUTCOMES},
            "worst_by_level": worst,
            "median_seconds": statistics.median(seconds) if seconds else None,
            "max_seconds": max(seconds) if seconds else None,
        })
    return {"scenarios": len(common), "solvers": list(solvers), "rows": table}
