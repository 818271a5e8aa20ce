"""The oracle's self-check campaign: seeded random problems, every level
certified or flagged, IPOPT against the sampling check, alignment residuals.

Families: "apk" align, power, keep_out (the paper's order); "pak" power first; "apkk" two
keep-out cones. Vectors are uniform on the sphere, [BN] uniform on SO(3), K = 0 exactly in a
fifth of the problems (maximum power) and sin(gamma), gamma uniform in [0, pi/2], otherwise;
cone half-angles uniform in [0, pi].
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from oracle.attitude import attitude_distance, dcm_from_quaternion, quaternion_from_dcm
from oracle.lexicographic import solve
from oracle.problem import Problem, Requirement
from oracle.sampling import sample

FAMILIES = ("apk", "pak", "apkk")
AGREE_TOL = 1e-10
"""Largest |IPOPT - sampling| per level (cosine units) for agreement."""


def random_problem(rng: np.random.Generator, family: str) -> Problem:
    """One random problem of `family` ("apk", "pak" or "apkk")."""

    def unit() -> np.ndarray:
        v = rng.normal(size=3)
        return v / np.linalg.norm(v)

    K = 0.0 if rng.uniform() < 0.2 else float(np.sin(rng.uniform(0.0, np.pi / 2)))
    BN = dcm_from_quaternion(rng.normal(size=4))
    align = Requirement.align(unit(), unit())
    power = Requirement.power(unit(), unit(), K)
    cones = [Requirement.keep_out(unit(), unit(), rng.uniform(0.0, np.pi))
             for _ in range(2 if family == "apkk" else 1)]
    order = {"apk": [align, power, *cones], "pak": [power, align, *cones],
             "apkk": [align, power, *cones]}[family]
    return Problem(order, BN)


@dataclass
class Figures:
    """What one campaign measured.

    problems, levels: counts; certified: certified requirement levels; compared: levels with a
    sampling value; disagree: levels with |IPOPT - sampling| > AGREE_TOL; silently_wrong: of
    those, the certified ones (must be 0); worst_agreement: largest |IPOPT - sampling|;
    worst_alignment: largest alignment residual (rad); worst_tie: largest angle (rad) between
    the oracle's attitude and the sampled tie-break attitude; tie_certified: certified
    tie-breaks; solves: IPOPT runs; failures: (seed index, reason) of flagged problems.
    """

    family: str
    problems: int = 0
    levels: int = 0
    certified: int = 0
    compared: int = 0
    disagree: int = 0
    silently_wrong: int = 0
    worst_agreement: float = 0.0
    worst_alignment: float = 0.0
    worst_tie: float = 0.0
    tie_certified: int = 0
    solves: int = 0
    failures: list[tuple[int, str]] = field(default_factory=list)

    @property
    def certified_fraction(self) -> float:
        """Certified requirement levels over all requirement levels."""
        return self.certified / max(self.levels, 1)

    def __str__(self) -> str:
        return (f"{self.family}: {self.problems} problems, {self.certified}/{self.levels} levels "
                f"certified ({100 * self.certified_fraction:.2f} %), {self.disagree} of "
                f"{self.compared} disagree with sampling (silently wrong {self.silently_wrong}), "
                f"worst |IPOPT - sampling| {self.worst_agreement:.2e}, worst alignment residual "
                f"{self.worst_alignment:.2e} rad, worst tie-break distance {self.worst_tie:.2e} "
                f"rad, tie-break certified {self.tie_certified}/{self.problems}, "
                f"{self.solves / max(self.problems, 1):.1f} IPOPT runs per problem")


def run(family: str, n: int, seed: int = 0) -> Figures:
    """Solve n seeded random problems of `family` and measure them against their evidence."""
    rng = np.random.default_rng([seed, FAMILIES.index(family)])
    fig = Figures(family)
    for i in range(n):
        problem = random_problem(rng, family)
        sol = solve(problem)
        fig.problems += 1
        fig.levels += len(sol.levels)
        fig.certified += sum(lv.certified for lv in sol.levels)
        fig.tie_certified += bool(sol.tie_break and sol.tie_break.certified)
        fig.solves += sol.solves
        if sol.alignment_residual is not None:
            fig.worst_alignment = max(fig.worst_alignment, sol.alignment_residual)
        if not sol.certified:
            fig.failures.append((i, "uncertified level"))
        if not problem.aligned_first:
            continue
        sampled = sample(problem)
        for lv, v in zip(sol.levels, sampled.optimum, strict=True):
            d = abs(lv.value - v)
            fig.compared += 1
            fig.worst_agreement = max(fig.worst_agreement, d)
            if d > AGREE_TOL:
                fig.disagree += 1
                fig.silently_wrong += lv.certified
                fig.failures.append((i, f"level {lv.index} differs from sampling by {d:.2e}"))
        fig.worst_tie = max(fig.worst_tie, attitude_distance(
            quaternion_from_dcm(sampled.RN), sol.q_RN))
    return fig
