"""The scenario model: one attitude-reference problem, as users write it in TOML or JSON.

A scenario is the current attitude, the requirements in priority order (paper Eq. 1 in the
four kinds of docs/architecture.md), the solar-array geometry for Section 5 and the
tolerances of the verdict. Vectors are stored normalised; angles in radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

RequirementKind = Literal["align", "power", "keep_in", "keep_out"]
KINDS: tuple[str, ...] = ("align", "power", "keep_in", "keep_out")


@dataclass(frozen=True)
class Requirement:
    """One requirement `lo <= u_B . [RN] v_N <= hi` (paper Eq. 1).

    kind: `align` (c = 1), `power` (|c| <= K, K = sin of the largest Sun incidence on the
    array), `keep_in` (c >= cos theta), `keep_out` (c <= cos theta).
    body_B, inertial_N: unit vectors (body and inertial components).
    K: power bound in [0, 1] (power only). theta: cone half-angle in [0, pi], rad (keep only).
    """

    kind: RequirementKind
    body_B: tuple[float, float, float]
    inertial_N: tuple[float, float, float]
    K: float = 0.0
    theta: float = 0.0
    name: str = ""


@dataclass(frozen=True)
class ArrayGeometry:
    """Section 5 inputs. The drive axis is the body vector of the scenario's power requirement.

    zero_B: the array's zero-angle direction b (unit, perpendicular to the drive axis).
    angle: the current array angle alpha about the drive axis, rad.
    sigma: the desired Sun angle on the array surface (Eq. 42), rad; None for maximum power.
    """

    zero_B: tuple[float, float, float]
    angle: float = 0.0
    sigma: float | None = None


@dataclass(frozen=True)
class Tolerances:
    """Verdict tolerances (see comparisons.verdict for what each one gates)."""

    violation: float = 1e-9
    alignment_rad: float = 1e-9
    attitude_rad: float = 1e-6
    psi_rad: float = 1e-6
    alpha_rad: float = 1e-6


@dataclass(frozen=True)
class Scenario:
    """One problem: current attitude (MRP sigma_BN), requirements in priority order, array."""

    name: str
    sigma_BN: tuple[float, float, float]
    requirements: tuple[Requirement, ...]
    array: ArrayGeometry | None = None
    tolerances: Tolerances = field(default_factory=Tolerances)
    notes: str = ""

    @property
    def order(self) -> tuple[str, ...]:
        """The priority order as the tuple of requirement kinds."""
        return tuple(r.kind for r in self.requirements)

    @property
    def BN(self) -> np.ndarray:
        """The current attitude as a DCM (MRP to DCM, Schaub and Junkins Eq. 3.153)."""
        s = np.asarray(self.sigma_BN, dtype=float)
        s2 = s @ s
        tilde = np.array([[0.0, -s[2], s[1]], [s[2], 0.0, -s[0]], [-s[1], s[0], 0.0]])
        return np.eye(3) + (8.0 * tilde @ tilde - 4.0 * (1.0 - s2) * tilde) / (1.0 + s2) ** 2
