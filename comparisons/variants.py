"""Generic-frame variants: the same physical scenario written in other body and inertial frames.

A body frame B' = Q_B B and an inertial frame N' = Q_N N change every component and none of the
physics: body vectors become Q_B u_B, inertial vectors Q_N v_N, the current attitude
[B'N'] = Q_B [BN] Q_N^T, the array's zero direction Q_B b_B (its angle about the drive axis is
unchanged). The truth transforms covariantly: [R'N'] = Q_B [RN] Q_N^T with the same violations
and array angle. A solver whose answers differ between variants by more than rounding depends on
the frame (a coordinate axis hides round-off that a generic frame shows), which `covariance`
measures.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from comparisons import frames, metrics
from comparisons.scenario import ArrayGeometry, Scenario


@dataclass(frozen=True)
class Variant:
    """A scenario written in the frames B' = Q_B B, N' = Q_N N of its `base` (name)."""

    scenario: Scenario
    Q_B: np.ndarray
    Q_N: np.ndarray
    base: str


def _rotated(Q: np.ndarray, v: Sequence[float]) -> tuple[float, float, float]:
    return tuple(float(x) for x in Q @ np.asarray(v, dtype=float))  # type: ignore[return-value]


def rotate_scenario(scenario: Scenario, Q_B: np.ndarray, Q_N: np.ndarray,
                    name: str | None = None) -> Scenario:
    """The scenario in the body frame Q_B B and the inertial frame Q_N N (rotation matrices)."""
    Q_B, Q_N = np.asarray(Q_B, dtype=float), np.asarray(Q_N, dtype=float)
    reqs = tuple(replace(r, body_B=_rotated(Q_B, r.body_B), inertial_N=_rotated(Q_N, r.inertial_N))
                 for r in scenario.requirements)
    array = scenario.array
    if array is not None:
        array = ArrayGeometry(_rotated(Q_B, array.zero_B), array.angle, array.sigma)
    sigma = tuple(float(x) for x in frames.dcm_to_mrp(Q_B @ scenario.BN @ Q_N.T))
    return Scenario(scenario.name if name is None else name, sigma, reqs,  # type: ignore[arg-type]
                    array=array, tolerances=scenario.tolerances, notes=scenario.notes)


def undo(RN: np.ndarray, Q_B: np.ndarray, Q_N: np.ndarray) -> np.ndarray:
    """An attitude of the rotated scenario back in the base frames: Q_B^T [R'N'] Q_N."""
    return np.asarray(Q_B).T @ np.asarray(RN, dtype=float) @ np.asarray(Q_N)


def random_rotations(n: int, seed: int) -> np.ndarray:
    """n rotation matrices, uniform on SO(3), from the seed (n, 3, 3)."""
    return Rotation.random(n, random_state=np.random.default_rng(seed)).as_matrix().reshape(n, 3, 3)


def frame_variants(scenario: Scenario, n: int, seed: int = 0) -> list[Variant]:
    """n seeded variants of the scenario in random body and inertial frames, named
    `NAME@frames-SEED-K`; the same (scenario, n, seed) gives the same variants."""
    Q = random_rotations(2 * n, seed)
    return [Variant(rotate_scenario(scenario, Q[2 * k], Q[2 * k + 1],
                                    f"{scenario.name}@frames-{seed}-{k}"),
                    Q[2 * k], Q[2 * k + 1], scenario.name)
            for k in range(n)]


def identity(scenario: Scenario) -> Variant:
    """The scenario itself as a variant (Q_B = Q_N = I)."""
    return Variant(scenario, np.eye(3), np.eye(3), scenario.name)


@dataclass(frozen=True)
class Covariance:
    """Largest spread over the variants of one scenario: of each violation (cosine units, the
    alignment's in rad as the verdict compares it) and of the attitude after undoing the
    rotation (rad)."""

    violation: float
    attitude_rad: float


def _levels(s: Scenario, RN: np.ndarray) -> list[float]:
    m = metrics.evaluate(s, RN)
    return [d["angle_rad"] if d["kind"] == "align" else d["violation"]
            for d in m["requirements"]]


def covariance(variants: Sequence[Variant], RN: Sequence[np.ndarray]) -> Covariance:
    """The spread of the answers RN[k] (in each variant's own frames) of one scenario's
    variants: 0 to rounding for a frame-independent solver."""
    if len(variants) != len(RN) or not variants:
        raise ValueError("one attitude per variant, at least one variant")
    levels = np.array([_levels(v.scenario, R) for v, R in zip(variants, RN, strict=True)])
    back = [undo(R, v.Q_B, v.Q_N) for v, R in zip(variants, RN, strict=True)]
    spread = float(np.max(levels.max(axis=0) - levels.min(axis=0)))
    turn = max(metrics.attitude_distance(back[0], R) for R in back)
    return Covariance(spread, float(turn))

