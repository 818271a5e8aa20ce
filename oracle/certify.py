"""What certifies a level of the lexicographic solve, and what keeps it from a certificate.

The tolerances of the holds and certificates (`oracle.lexicographic`), the check of the final
attitude against every level's optimum, and the levels whose bound cannot certify them
because rounding above leaves their held set uncertain: `ill_conditioned`, known to a stated
interval, instead of `inconsistent` (docs/oracle.md, "Oracle certificate").
"""

from __future__ import annotations

import numpy as np

from oracle.problem import Requirement
from oracle.results import Level
from oracle.rounding import ROUNDING_GAIN

HELD_SET_END = "held-set end"
"""Status of a level whose best attitude is one of `oracle.circle`'s points (no IPOPT run)."""
HELD_SET_ENDS = "held-set ends"
"""`Level.certificate` of a level on the circle no better and no worse than the best of the
held set's ends and stationary points (`oracle.circle`), whatever its bound's gap."""
HOLD_SLACK = 1e-13
"""Largest excess (cosine units) of a polished run over the held rows for it to count, and of
the final attitude over any level's optimum: the exactness of the lexicographic holds."""
BOUND_TOL = 1e-9
"""A value below its own bound by more than this is an inconsistency, never a certificate
(the conic solves' accuracy; the bound and the value describe the same held set)."""


def verify_holds(levels: list[Level], reqs: tuple[Requirement, ...], RN: np.ndarray) -> None:
    """Each level's violation at the final attitude and its excess over the level's optimum;
    a level broken by more than HOLD_SLACK loses its certificate and says so."""
    for lv in levels:
        lv.violation = reqs[lv.index].violation(RN)
        lv.hold_excess = lv.violation - lv.value
        if lv.hold_excess > HOLD_SLACK:
            lv.certified = False
            lv.note = "; ".join(x for x in (lv.note, f"final attitude breaks this level's "
                                            f"optimum by {lv.hold_excess:.3g}") if x)


def known_to_rounding(levels: list[Level]) -> None:
    """Levels whose bound cannot certify them because of rounding above, made
    `ill_conditioned` (never certified, known to a stated interval) instead of `inconsistent`
    or plainly uncertified, in priority order:

    - a level with a rounding gain over ROUNDING_GAIN whose bound is consistent with it: the
      exact optimum lies in [bound - BOUND_TOL, value + rounding], and that is not empty.
      Below its bound by no more than the gain, the bound held the earlier rows exactly where
      the value meets them to rounding; above it (an open gap), the bound held them to the
      conic solver's accuracy, which a flat row cannot resolve;
    - a level after one held below its own bound (the first case): the relaxation holds that
      level at a value its exact held set may not reach, so the bound is no evidence; a level
      no worse than its held set's ends (`certificate`) is then known to its rounding gain.

    The note states the interval or the reason; a value below its bound otherwise stays
    `inconsistent`."""
    held_below = None
    for lv in levels:
        name = "the tie-break" if lv.index is None else f"level {lv.index}"
        if not (lv.certified or lv.status in ("pinned", "ill_conditioned") or lv.bound is None
                or max(lv.hold_excess, lv.residual) > HOLD_SLACK):
            below = lv.status == "inconsistent"
            if lv.rounding > ROUNDING_GAIN and lv.bound - BOUND_TOL <= lv.value + lv.rounding:
                where = (f"value below its own bound by {-lv.gap:.3g}, within its rounding "
                         "gain" if below else f"gap {lv.gap:.3g} open, and a rounding gain")
                _ill(lv, f"{where} {lv.rounding:.3g}: ill-conditioned, the exact optimum lies "
                     f"in [{lv.bound - BOUND_TOL:.10g}, {lv.value + lv.rounding:.10g}]")
            elif below and held_below is not None and lv.certificate == HELD_SET_ENDS:
                _ill(lv, f"value below its own bound by {-lv.gap:.3g}, a bound that holds "
                     f"{held_below} below that level's own bound (a set its exact rows may "
                     "not reach): no evidence; no worse than the held set's ends, known to "
                     f"its rounding gain {lv.rounding:.3g}")
        if (held_below is None and lv.status == "ill_conditioned" and lv.gap is not None
                and lv.gap < -BOUND_TOL):
            held_below = name


def _ill(lv: Level, why: str) -> None:
    """lv made `ill_conditioned`, uncertified, `why` first in its note (the inconsistency it
    replaces dropped)."""
    lv.status, lv.certified = "ill_conditioned", False
    lv.note = "; ".join(x for x in (why, *(x for x in lv.note.split("; ")
                                          if not x.endswith(": inconsistent"))) if x)
