"""Basilisk's `celestialTwoBodyPoint` as a peer solver (`basilisk-twobody`).

The module builds the reference frame R from the spacecraft-relative positions of a primary
body r_P1 and a secondary body r_P2 (its EphemerisMsg inputs less the NavTransMsg position): r1
= r_P1 / |r_P1|, r3 = r_P1 x r_P2 normalised, r2 = r3 x r1 (the rows of its RN). The first axis
is on the primary; the second is in the plane of both bodies, on the secondary's side: the
attitude that brings a body axis perpendicular to the first as close as possible to the
secondary. Constant directions are given as the spacecraft at the origin and the two bodies at
P_N and S_N, all velocities zero (so the output rates are zero).

Mapping (`comparisons.peers.two_vector`): the scenario's body vectors define the constant body
frame E whose columns are p_B, e3 x p_B and e3 = p_B x s_B normalised (`body_frame`); with the
module's R on (P_N, S_N), RN = E RN_module puts p_B on P_N and s_B in the plane of P_N and S_N
on S_N's side, the closest it can be. E is the body offset a user would fly; it is undefined
for p_B parallel or anti-parallel to s_B, so such scenarios are `unsupported` (the module's
second axis is perpendicular to its first; every aligned attitude ties and only the current
attitude could choose, which the module never sees). P_N parallel or anti-parallel to S_N
leaves r3 zero: the module's angular rate is NaN and its sigma_RN comes from a matrix with zero
rows; the Solution is `failed`. `singularityThresh` (0 by default) would swap in the orbit
normal r_P1 x v_P1, zero with constant directions, so it is left at 0.

Each scenario Resets the module before its single UpdateState (SelfInit before Reset, as for
the modules of comparisons.solvers.basilisk).
"""

from __future__ import annotations

import time

import numpy as np

from comparisons import frames
from comparisons.peers import TwoVectorPeer, two_vector
from comparisons.scenario import Scenario
from comparisons.solvers import Solution


def body_frame(p_B: np.ndarray, s_B: np.ndarray) -> np.ndarray | None:
    """E with columns (p_B, e3 x p_B, e3), e3 = p_B x s_B normalised; None if p_B x s_B = 0.

    e3 is made perpendicular to p_B once more: for nearly parallel p_B, s_B the computed
    cross product has a relative error up to eps / |p_B x s_B|, which is not perpendicular.
    """
    e3 = np.cross(p_B, s_B)
    if float(np.linalg.norm(e3)) == 0.0:
        return None
    e3 = e3 / np.linalg.norm(e3)
    e3 = e3 - (e3 @ p_B) * p_B
    e3 = e3 / np.linalg.norm(e3)
    return np.column_stack([p_B, np.cross(e3, p_B), e3])


class BasiliskTwoBodySolver(TwoVectorPeer):
    """celestialTwoBodyPoint through the bsk Python API, one Reset and UpdateState per
    scenario; RN = E RN_module (see the module docstring)."""

    name = "basilisk-twobody"

    def __init__(self) -> None:
        try:
            from Basilisk.architecture import messaging
            from Basilisk.fswAlgorithms import celestialTwoBodyPoint
        except ImportError as err:
            self.why_not = f"Basilisk (pip install bsk) cannot be imported: {err}"
            return
        self._nav = messaging.NavTransMsgPayload()
        self._nav_msg = messaging.NavTransMsg().write(self._nav)
        self._primary = messaging.EphemerisMsgPayload()
        self._primary_msg = messaging.EphemerisMsg().write(self._primary)
        self._secondary = messaging.EphemerisMsgPayload()
        self._secondary_msg = messaging.EphemerisMsg().write(self._secondary)
        self.module = celestialTwoBodyPoint.celestialTwoBodyPoint()
        self.module.ModelTag = "xcheckTwoBody"
        self.module.singularityThresh = 0.0
        self.module.transNavInMsg.subscribeTo(self._nav_msg)
        self.module.celBodyInMsg.subscribeTo(self._primary_msg)
        self.module.secCelBodyInMsg.subscribeTo(self._secondary_msg)
        # SelfInit before Reset: Reset without it crashes the interpreter.
        self.module.SelfInit()
        self.module.Reset(0)

    def reason(self, scenario: Scenario) -> str:
        """Why the module cannot express the scenario; "" when it can."""
        reason = super().reason(scenario)
        if reason:
            return reason
        pairs = two_vector(scenario)
        if body_frame(pairs.p_B, pairs.s_B) is None:
            return ("p_B parallel or anti-parallel to s_B: the module's second axis is "
                    "perpendicular to the first, no body frame carries both")
        return ""

    def run(self, P_N: np.ndarray, S_N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The module's (sigma_RN, omega_RN_N) for bodies at P_N and S_N seen from the origin."""
        self._primary.r_BdyZero_N = [float(x) for x in P_N]
        self._primary_msg.write(self._primary)
        self._secondary.r_BdyZero_N = [float(x) for x in S_N]
        self._secondary_msg.write(self._secondary)
        self.module.Reset(0)
        self.module.UpdateState(0)
        out = self.module.attRefOutMsg.read()
        return np.array(out.sigma_RN, dtype=float), np.array(out.omega_RN_N, dtype=float)

    def answer(self, scenario: Scenario) -> Solution:
        """RN = E RN_module; `failed` on a non-finite module output."""
        pairs = two_vector(scenario)
        start = time.perf_counter()
        sigma_RN, omega_RN_N = self.run(pairs.P_N, pairs.S_N)
        E = body_frame(pairs.p_B, pairs.s_B)
        seconds = time.perf_counter() - start
        extra = {"honours_tie_break": False, "sigma_RN_module": sigma_RN.tolist(),
                 "omega_RN_N": [float(x) for x in omega_RN_N]}
        if not (np.all(np.isfinite(sigma_RN)) and np.all(np.isfinite(omega_RN_N))):
            return Solution("failed", seconds=seconds, extra=extra, message=(
                f"non-finite module output sigma_RN={sigma_RN.tolist()}, "
                f"omega_RN_N={omega_RN_N.tolist()} (P_N x S_N = 0 leaves r3 undefined)"))
        return Solution("ok", RN=E @ frames.mrp_to_dcm(sigma_RN), seconds=seconds,  # type: ignore[operator]
                        extra=extra)
