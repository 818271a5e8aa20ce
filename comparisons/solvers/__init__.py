"""The solver protocol: anything that turns scenarios into attitude references.

A solver has a `name`, says which priority orders it can express (`supports`), and solves a
batch of scenarios. Built-in solvers live in this package; a user's own solver is loaded from
`module:function` (see `comparisons.solvers.registry`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np

from comparisons.scenario import Scenario

Status = Literal["ok", "unsupported", "failed"]


@dataclass
class Solution:
    """What a solver returns for one scenario.

    RN: the reference attitude as a DCM (3 x 3), None unless status is "ok".
    alpha: the reference array angle about the drive axis, rad (None if not computed).
    psi: rotation about the aligned axis, rad, on the solver's own circle (None if n/a).
    spaces: feasible arcs after each requirement, [(lo, hi), ...] per level (None if n/a).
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


@runtime_checkable
class Solver(Protocol):
    """Solve a batch of scenarios; one Solution per scenario, in order, never raising for a
    scenario it cannot handle (that is status "unsupported" or "failed")."""

    name: str

    def supports(self, scenario: Scenario) -> bool: ...

    def solve(self, scenarios: list[Scenario]) -> list[Solution]: ...
