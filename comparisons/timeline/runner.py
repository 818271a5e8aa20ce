"""A timeline run: the analytic reference, the convergence of its finite-difference rates,
and the peers step by step (the oracle with the previous reference as the current attitude;
Basilisk's oneAxisSolarArrayPoint stepped with real times), each judged by
comparisons.verdict.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from comparisons import frames, metrics
from comparisons.errors import InputError
from comparisons.solvers import Solution
from comparisons.timeline.model import Timeline, TimelineReference
from comparisons.timeline.rates import STENCILS, default_fd_step, rate_convergence
from comparisons.timeline.reference import analytic_timeline


@dataclass
class StepCheck:
    """One step of a peer (oracle, Basilisk) against the analytic reference.

    outcome: the verdict (comparisons.verdict OUTCOMES); distance_rad: attitude angle between
    the peer and the analytic reference; omega_error: |omega_peer - omega_exact| (rad/s) or
    None; alpha_error: |array angle of the peer - the analytic one| wrapped to [0, pi] (rad)
    or None; certified: the oracle's own evidence flag.
    """

    step: int
    t: float
    outcome: str
    distance_rad: float | None
    reason: str = ""
    certified: bool | None = None
    omega_error: float | None = None
    alpha_error: float | None = None
    seconds: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return dict(self.__dict__)


def _prev(ref: TimelineReference, k: int) -> np.ndarray:
    return ref.timeline.base.BN if k == 0 else ref.RN[k - 1]


def _prev_alpha(ref: TimelineReference, k: int) -> float | None:
    if ref.alpha is None:
        return None
    return float(ref.timeline.base.array.angle if k == 0 else ref.alpha[k - 1])


def _analytic_solution(ref: TimelineReference, k: int, certified: bool | None = None
                       ) -> Solution:
    return Solution("ok", RN=ref.RN[k], psi=float(ref.psi[k]), certified=certified,
                    alpha=None if ref.alpha is None else float(ref.alpha[k]))


def oracle_timeline(ref: TimelineReference, stride: int = 1, steps: Any = None,
                    **options: Any) -> list[StepCheck]:
    """The oracle at every `stride`-th step (or at the given `steps`), each with the current
    attitude RN[k-1] (the one the analytic branch policy used, so the same problem), judged
    by comparisons.verdict; `options` go to oracle.solve."""
    from comparisons.solvers.oracle import OracleSolver
    from comparisons.verdict import judge

    if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
        raise InputError("stride", f"must be a positive integer, got {stride!r}")
    solver = OracleSolver(**options)
    out = []
    for k in range(0, len(ref.t), stride) if steps is None else steps:
        scn = ref.timeline.step_scenario(k, _prev(ref, k), _prev_alpha(ref, k))
        truth = solver.solve_one(scn)
        v = judge(scn, _analytic_solution(ref, k), truth)
        dist = None if truth.RN is None else metrics.attitude_distance(truth.RN, ref.RN[k])
        out.append(StepCheck(k, float(ref.t[k]), v.outcome, dist, v.reason, truth.certified,
                             seconds=truth.seconds))
    return out


@dataclass
class BasiliskRun:
    """oneAxisSolarArrayPoint (and solarArrayReference) along the timeline: per step its
    sigma_RN, omega_RN_N and domega_RN_N (its own finite differences across calls), the array
    angle theta and thetaDot (rad, rad/s; None without an array), and the comparison."""

    sigma_RN: np.ndarray
    omega_RN_N: np.ndarray
    domega_RN_N: np.ndarray
    checks: list[StepCheck]
    reason: str = ""
    theta: np.ndarray | None = None
    theta_dot: np.ndarray | None = None


def _wrapped(x: float) -> float:
    return abs(math.remainder(x, 2.0 * math.pi))


def basilisk_timeline(ref: TimelineReference) -> BasiliskRun:
    """Drive Basilisk's oneAxisSolarArrayPoint (and, with an array, solarArrayReference on its
    output) through the timeline with real times: one SelfInit and Reset, then UpdateState(t_ns)
    per step, so its rates are finite differences across calls. At step k the attitude input
    is RN[k-1], the Sun RN[k-1] s_N(t_k), the current array angle alpha[k-1]. Each step is
    judged against the analytic reference taken as the truth (the oracle checks that one) by
    comparisons.verdict (tie = equal violations, different attitude)."""
    from comparisons.solvers.basilisk import module_inputs, unsupported_reason
    from comparisons.verdict import judge

    tl = ref.timeline
    n = len(tl.t)
    empty = BasiliskRun(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), [])
    reason = unsupported_reason(tl.step_scenario(0, tl.base.BN))
    try:
        from Basilisk.architecture import messaging
        from Basilisk.fswAlgorithms import oneAxisSolarArrayPoint, solarArrayReference
    except ImportError as err:
        reason = f"Basilisk cannot be imported: {err}"
    if reason:
        empty.reason = reason
        return empty
    nav = messaging.NavAttMsgPayload()
    nav_msg = messaging.NavAttMsg().write(nav)
    mod = oneAxisSolarArrayPoint.oneAxisSolarArrayPoint()
    mod.ModelTag = "xcheckTimeline"
    mod.attNavInMsg.subscribeTo(nav_msg)
    arr = hinge = hinge_msg = None
    if ref.alpha is not None:
        hinge = messaging.HingedRigidBodyMsgPayload()
        hinge_msg = messaging.HingedRigidBodyMsg().write(hinge)
        arr = solarArrayReference.solarArrayReference()
        arr.ModelTag = "xcheckTimelineArray"
        arr.attitudeFrame, arr.pointingMode = 0, 0
        arr.a1Hat_B = list(tl.base.power.body_B)
        arr.a2Hat_B = list(tl.base.array.zero_B)
        arr.attNavInMsg.subscribeTo(nav_msg)
        arr.attRefInMsg.subscribeTo(mod.attRefOutMsg)
        arr.hingedRigidBodyInMsg.subscribeTo(hinge_msg)
    sigma, omega, domega = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    theta, theta_dot = np.zeros(n), np.zeros(n)
    checks = []
    for k in range(n):
        scn = tl.step_scenario(k, _prev(ref, k), _prev_alpha(ref, k))
        m = module_inputs(scn)
        mod.h1Hat_B, mod.hHat_N, mod.a1Hat_B = m.h1_B.tolist(), m.hR_N.tolist(), m.a1_B.tolist()
        mod.a2Hat_B, mod.h2Hat_B = m.a2_B.tolist(), [0.0, 0.0, 0.0]
        mod.alignmentPriority = m.alignment_priority
        nav.sigma_BN = list(scn.sigma_BN)
        nav.vehSunPntBdy = m.s_B.tolist()
        t_ns = int(np.rint(tl.t[k] * 1e9))
        nav_msg.write(nav, t_ns)
        if arr is not None:
            hinge.theta = _prev_alpha(ref, k)
            hinge_msg.write(hinge, t_ns)
        if k == 0:
            for module in (mod, arr) if arr is not None else (mod,):
                module.SelfInit()
                module.Reset(0)
        mod.UpdateState(t_ns)
        out = mod.attRefOutMsg.read()
        sigma[k], omega[k], domega[k] = out.sigma_RN, out.omega_RN_N, out.domega_RN_N
        alpha_error = None
        if arr is not None:
            arr.UpdateState(t_ns)
            hout = arr.hingedRigidBodyRefOutMsg.read()
            theta[k], theta_dot[k] = hout.theta, hout.thetaDot
            alpha_error = _wrapped(theta[k] - ref.alpha[k])
        RN = frames.mrp_to_dcm(sigma[k])
        cand = Solution("ok", RN=RN, alpha=None if arr is None else float(theta[k]))
        v = judge(scn, cand, _analytic_solution(ref, k, certified=True))
        checks.append(StepCheck(k, float(tl.t[k]), v.outcome,
                                metrics.attitude_distance(RN, ref.RN[k]), v.reason,
                                omega_error=float(np.linalg.norm(omega[k] - ref.omega_RN_N[k]))
                                if k else None, alpha_error=alpha_error))
    return BasiliskRun(sigma, omega, domega, checks, "", None if arr is None else theta,
                       None if arr is None else theta_dot)


@dataclass
class TimelineResult:
    """Everything a timeline run produced."""

    reference: TimelineReference
    oracle: list[StepCheck] | None = None
    basilisk: BasiliskRun | None = None
    convergence: dict[int, list[float]] = field(default_factory=dict)
    fd_base_step: float = 0.0


def run_timeline(tl: Timeline, *, oracle_stride: int | None = 1, basilisk: bool = True,
                 fd_step: float | None = None, oracle_options: dict[str, Any] | None = None
                 ) -> TimelineResult:
    """Reference, rates and convergence (orders 2 and 4), the oracle every `oracle_stride`
    steps (None: no oracle) and Basilisk (if asked and the order fits its module)."""
    ref = analytic_timeline(tl, fd_step)
    h0 = default_fd_step(tl) * 10.0
    conv = {order: rate_convergence(tl, ref, h0, order) for order in STENCILS}
    orc = None if oracle_stride is None else oracle_timeline(ref, oracle_stride,
                                                             **(oracle_options or {}))
    bsk = basilisk_timeline(ref) if basilisk else None
    return TimelineResult(ref, orc, bsk, conv, h0)
