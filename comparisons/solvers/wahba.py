"""The weighted Wahba shortcut as a baseline peer (`wahba-baseline`), not a flight algorithm.

scipy's `Rotation.align_vectors(a, b, weights)` minimises sum_i w_i |a_i - C b_i|^2 over
rotations C, with C.apply(b) ~ a. Here a = (p_B, s_B), b = (P_N, S_N) of the two-vector mapping
(`comparisons.peers.two_vector`), weights (weight, 1), so C.as_matrix() is RN. This is what
many users write first: a large weight on the primary instead of a priority. It is not
lexicographic: for any finite weight the primary is off its target by an angle that shrinks
like 1/weight (`primary_error` has it in closed form), so the alignment (level 0) is broken
beyond `alignment_rad` unless the secondary can be met exactly; past a ratio of about 1e10 the
secondary's information drowns in round-off and the roll wanders instead. `weight = inf` is
scipy's own primary-exact mode (the prioritised answer, the same as Orekit's law).
`weight_ratio_study` measures the gap as the ratio grows.
"""

from __future__ import annotations

import math
import time
import warnings
from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from comparisons import frames
from comparisons.errors import InputError
from comparisons.peers import TwoVectorPeer, two_vector
from comparisons.scenario import Scenario
from comparisons.solvers import Solution

DEFAULT_WEIGHT = 1000.0
"""Primary weight over the secondary's ("a large weight on the primary")."""

STUDY_RATIOS: tuple[float, ...] = (1.0, 1e2, 1e4, 1e6, 1e7, 1e8, 1e10, 1e12, 1e14, 1e16,
                                   math.inf)
"""Weight ratios of the study in docs/wahba.md."""


def wahba_RN(p_B: np.ndarray, P_N: np.ndarray, s_B: np.ndarray, S_N: np.ndarray,
             weight: float) -> tuple[np.ndarray, list[str]]:
    """RN minimising weight |p_B - RN P_N|^2 + |s_B - RN S_N|^2, and scipy's warnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        C, _ = Rotation.align_vectors(np.array([p_B, s_B]), np.array([P_N, S_N]),
                                      weights=[weight, 1.0])
    return C.as_matrix(), [str(w.message) for w in caught]


class WahbaSolver(TwoVectorPeer):
    """scipy align_vectors on the two-vector pairs with weights (weight, 1)."""

    name = "wahba-baseline"

    def __init__(self, weight: float = DEFAULT_WEIGHT) -> None:
        if isinstance(weight, bool) or not isinstance(weight, int | float) or not weight > 0.0:
            raise InputError("weight", f"expected a positive number or inf, got {weight!r}")
        self.weight = float(weight)

    def answer(self, scenario: Scenario) -> Solution:
        """The weighted optimum; scipy's warnings go to `message` and `extra`."""
        pairs = two_vector(scenario)
        start = time.perf_counter()
        RN, caught = wahba_RN(pairs.p_B, pairs.P_N, pairs.s_B, pairs.S_N, self.weight)
        seconds = time.perf_counter() - start
        extra: dict[str, Any] = {"honours_tie_break": False, "weight": self.weight}
        if caught:
            extra["scipy_warnings"] = caught
        return Solution("ok", RN=RN, seconds=seconds, message="; ".join(caught), extra=extra)


def weight_ratio_study(scenarios: Sequence[Scenario], truths: Sequence[Solution],
                       ratios: Sequence[float]) -> list[dict[str, Any]]:
    """How far the weighted answer is from the prioritised one as the weight ratio grows.

    truths: the prioritised Solutions of the same scenarios (the oracle's, or the analytic
    solver's). Per ratio: the verdict counts against the truths (`worse` at the alignment
    means the primary is broken), the largest and median primary error (rad), the largest
    secondary gain (truth's violation minus the weighted one, cosine units: what the weight
    buys by breaking the primary) and the largest attitude distance to the truth (rad).
    """
    from comparisons import metrics, verdict

    if len(truths) != len(scenarios):
        raise InputError("truths", f"{len(truths)} truths for {len(scenarios)} scenarios")
    out = []
    for ratio in ratios:
        solutions = WahbaSolver(weight=ratio).solve(list(scenarios))
        counts: Counter[str] = Counter()
        primary, gain, distance = [], [], []
        for sc, sol, truth in zip(scenarios, solutions, truths, strict=True):
            v = verdict.judge(sc, sol, truth)
            counts[v.outcome if v.outcome != "worse" else f"worse:{v.level_name}"] += 1
            m_c, m_t = verdict.solution_metrics(sc, sol), verdict.solution_metrics(sc, truth)
            if m_c is None or m_t is None:
                continue
            primary.append(m_c["alignment_rad"])
            gain.append(m_t["violations"][1] - m_c["violations"][1])
            distance.append(metrics.attitude_distance(sol.RN, truth.RN))
        out.append({
            "weight_ratio": float(ratio),
            "counts": dict(counts),
            "primary_error_max_rad": max(primary, default=math.nan),
            "primary_error_median_rad": float(np.median(primary)) if primary else math.nan,
            "secondary_gain_max": max(gain, default=math.nan),
            "distance_max_rad": max(distance, default=math.nan),
        })
    return out


def primary_error(scenario: Scenario, weight: float) -> float:
    """The primary error of the weighted answer in closed form, rad.

    The two-observation optimum maps the normal P_N x S_N onto p_B x s_B, so it differs from
    the prioritised answer by a turn x within that plane. With r the prioritised secondary
    residual, |angle(p_B, s_B) - angle(P_N, S_N)|, the cost w (2 - 2 cos x) + 2 - 2 cos(r - x)
    is least at tan x = sin r / (w + cos r).
    """
    pairs = two_vector(scenario)
    r = abs(frames.vector_angle(pairs.p_B, pairs.s_B) - frames.vector_angle(pairs.P_N, pairs.S_N))
    return math.atan2(math.sin(r), weight + math.cos(r))
