"""The solver protocol: anything that turns scenarios into attitude references.

A solver has a `name`, says which priority orders it can express (`supports`), and solves a
batch of scenarios. Built-in solvers live in this package; a user's own solver is loaded from
`module:function` (see `comparisons.solvers.registry`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np

from comparisons.frames import Attitude
from comparisons.scenario import Scenario

Status = Literal["ok", "unsupported", "failed"]


@dataclass
class Solution:
    """What a solver returns for one scenario.

    RN: the reference attitude as a DCM (3 x 3), None unless status is "ok".
    alpha: the reference array angle about the drive axis, rad (None if not computed).
    psi: rotation about the aligned axis, rad, on the solver's own circle (None if n/a).
    spaces: feasible arcs after each requirement, [(lo, hi), ...] per level (None if n/a),
    rad on the same psi circle (see DN).
    certified: for the oracle, whether its own evidence certifies the answer.
    extra: solver-specific diagnostics (JSON-serialisable).
    """

    status: Status
    RN: np.ndarray | None = None
    alpha: float | None = None
    psi: float | None = None
    spaces: list[list[tuple[float, float]]] | None = None
    certified: bool | None = None
    message: str = ""
    seconds: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def attitude(self) -> Attitude | None:
        """The reference attitude [RN] as a frames.Attitude, None without one."""
        return None if self.RN is None else Attitude(np.asarray(self.RN, dtype=float), "RN")

    @property
    def rotation(self) -> Any:
        """The reference as a scipy Rotation carrying N's axes onto R's (as_matrix() is
        RN.T, as_quat() is q_RN scalar last), None without an attitude."""
        return None if self.attitude is None else self.attitude.as_scipy()

    @property
    def sigma_RN(self) -> np.ndarray | None:
        """The reference's MRP sigma_RN (|sigma| <= 1), None without an attitude."""
        return None if self.attitude is None else self.attitude.mrp

    @property
    def q_RN(self) -> np.ndarray | None:
        """The reference's unit quaternion, scalar first (q0 >= 0), None without one."""
        return None if self.attitude is None else self.attitude.quat(scalar_first=True)

    @property
    def alpha_rad(self) -> float | None:
        """The reference array angle about the drive axis, rad (the field alpha)."""
        return self.alpha

    @property
    def psi_rad(self) -> float | None:
        """The rotation about the aligned axis, rad (the field psi), on the solver's own
        circle: measured from DN when the solver reports DN, as the analytic solver does."""
        return self.psi

    @property
    def DN(self) -> np.ndarray | None:
        """The Eq. 7 frame [DN] that psi and spaces are measured from (RN = PRV(h1_B, psi)
        DN), when the solver reports it (extra["DN"]; the analytic solver does)."""
        DN = self.extra.get("DN")
        return None if DN is None else np.asarray(DN, dtype=float)


@runtime_checkable
class Solver(Protocol):
    """Solve a batch of scenarios; one Solution per scenario, in order, never raising for a
    scenario it cannot handle (that is status "unsupported" or "failed")."""

    name: str

    def supports(self, scenario: Scenario) -> bool: ...

    def solve(self, scenarios: list[Scenario]) -> list[Solution]: ...
