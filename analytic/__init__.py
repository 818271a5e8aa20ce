"""Closed-form attitude reference of the paper (Sections 2 to 5), vectorised over batches.

Public API (docs/architecture.md): `reference`, the requirements `Align`, `Power`, `KeepIn`,
`KeepOut`, `ArrayGeometry`, `Reference`, `ArcSet`, `optimal_pra`, `power_space`,
`keepout_space`, `best_incidence`, `critical_k`, `ArrayFlag` (codes of
`Reference.array_flag`), the `frames` conversions, `InputError`, `UnsupportedOrder` (a
valid order without a closed form) and `supports(kinds)`, which asks before solving.
"""

from analytic import frames
from analytic.arcs import ArcSet
from analytic.array import ArrayFlag
from analytic.errors import InputError, UnsupportedOrder
from analytic.keep import keepout_space
from analytic.power import best_incidence, critical_k, optimal_pra, power_space
from analytic.reference import (
    CASE_NAMES,
    Align,
    ArrayGeometry,
    Case,
    KeepIn,
    KeepOut,
    Power,
    Reference,
    reference,
    supports,
)

__all__ = [
    "CASE_NAMES", "Align", "ArcSet", "ArrayFlag", "ArrayGeometry", "Case", "InputError", "KeepIn",
    "KeepOut", "Power", "Reference", "UnsupportedOrder", "best_incidence", "critical_k", "frames",
    "keepout_space", "optimal_pra", "power_space", "reference", "supports",
]
