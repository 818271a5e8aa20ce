"""A deliberately broken candidate: the analytic solver with its Eq. (7) frame replaced by the
printed one (analytic.published.dn_eq7), for the search and shrink tests.

Every aligned attitude is [DN] turned about hR1, so the analytic answer [RN] = [DN] M (M a
rotation about hR1_N, or the power-first tilt) becomes [DN_printed] M: the same answer where
the printed frame is right, and the printed frame's faults (errata 11: 0/0 exactly parallel or
anti-parallel, up to 3.3e-3 rad near anti-parallel) where it is not.
"""

from __future__ import annotations

import numpy as np

from analytic import alignment, published
from comparisons.scenario import Scenario
from comparisons.solvers import Solution
from comparisons.solvers.registry import get


def solve(scenarios: list[Scenario]) -> list[Solution]:
    """The analytic answers, re-based on the printed Eq. (7)."""
    out = []
    for s, sol in zip(scenarios, get("analytic").solve(scenarios), strict=True):
        align = next((r for r in s.requirements if r.kind == "align"), None)
        if sol.status != "ok" or align is None:
            out.append(sol)
            continue
        h1, hR1 = np.array(align.body_B), np.array(align.inertial_N)
        DN = alignment.align_frame(s.BN, h1, hR1)
        with np.errstate(invalid="ignore", divide="ignore"):
            printed = published.dn_eq7(s.BN, h1, hR1)
        RN = printed @ DN.T @ sol.RN
        if not np.all(np.isfinite(RN)):
            out.append(Solution("failed", message="printed Eq. (7): 0/0 axis"))
            continue
        out.append(Solution("ok", RN, sol.alpha, certified=sol.certified, extra=sol.extra))
    return out
