"""Basilisk's flight-software modules as a peer solver (paper Sections 3 and 5).

`oneAxisSolarArrayPoint` gives the reference attitude, `solarArrayReference` the array angle,
both driven through the real `bsk` package (imported as `Basilisk`). What the modules can
express, found by driving them (docs/basilisk.md has the evidence):

- `alignmentPriority` 0 is the order (align, power) with K = 0: h1 on hR exactly, then
  |a1 . s| as small as possible. `alignmentPriority` 1 is (power, align) with K = 0: a1 . s = 0
  exactly, then h1 as close to hR as possible. K > 0 (an arc of power) is not in the module;
  `BasiliskSolver(max_power_for_k=True)` passes such a requirement as maximum power, which is
  all the flight module does, and its later levels can then be worse than the truth.
- `a2Hat_B` is the only third requirement: among the two max-power attitudes the module keeps
  the one with the larger a2 . s. That is a keep-in of the Sun for a2 = u, and a keep-out of
  the Sun for a2 = -u (smaller u . s means a smaller violation for any cone half-angle, which
  the module never sees). Cones about other vectors, or several cones, are not expressible.
- `h2Hat_B` makes the alignment a choice between two body axes; no scenario kind says that,
  so it is always left at zero here.
- `solarArrayReference` `a1Hat_B` is the drive axis (the power requirement's body_B) and its
  `a2Hat_B` is the scenario's zero_B; its theta is the right-handed angle about the drive axis
  from zero_B to the Eq. (39) direction, the representative within pi of the current angle.
  It has no Eq. (42) offset, so a scenario with array.sigma is unsupported.

Between equally good attitudes the module's choice ignores the current attitude, so its
Solutions say `extra["honours_tie_break"] = False` (the verdict then calls a different
attitude with equal violations a tie). Each scenario is independent: both modules are Reset
before every scenario, which clears the finite-difference history (calling UpdateState twice
at one time stamp without a Reset turns the rates into NaN).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from comparisons import frames
from comparisons.errors import InputError
from comparisons.scenario import Requirement, Scenario
from comparisons.solvers import Solution

SUN_AXIS_TOL = 1e-9
"""Largest angle (rad) between a cone axis and +-s for the cone to count as a Sun cone."""

ORDERS = {("align", "power"): 0, ("power", "align"): 1}
"""Priority orders the module expresses, and the `alignmentPriority` of each."""


@dataclass(frozen=True)
class ModuleInputs:
    """A scenario mapped onto oneAxisSolarArrayPoint (all unit vectors).

    h1_B: body heading (B). hR_N: inertial heading (N). a1_B: array drive axis (B).
    s_B: Sun direction in the current body frame, BN s_N (the module's vehSunPntBdy).
    a2_B: body axis kept close to the Sun (B), zero when the scenario has no third level.
    alignment_priority: 0 for (align, power), 1 for (power, align).
    """

    h1_B: np.ndarray
    hR_N: np.ndarray
    a1_B: np.ndarray
    s_B: np.ndarray
    a2_B: np.ndarray
    alignment_priority: int


def _sun_sign(keep: Requirement, s_N: np.ndarray) -> int:
    """+1 if the cone axis is s, -1 if it is -s, 0 otherwise (within SUN_AXIS_TOL)."""
    angle = frames.vector_angle(np.asarray(keep.inertial_N), s_N)
    if angle <= SUN_AXIS_TOL:
        return 1
    if angle >= math.pi - SUN_AXIS_TOL:
        return -1
    return 0


def unsupported_reason(scenario: Scenario, max_power_for_k: bool = False) -> str:
    """Why the modules cannot express the scenario; "" when they can. With max_power_for_k a
    power requirement with K > 0 counts as expressible (as maximum power)."""
    order = scenario.order
    if order[:2] not in ORDERS or len(order) > 3:
        return (
            f"priority order {order}: the modules express (align, power) or (power, align), "
            "optionally followed by one keep_in/keep_out cone about the Sun"
        )
    power = scenario.power
    if power is not None and power.K > 0.0 and not max_power_for_k:
        return f"power K = {power.K:.3g} > 0: the module only maximises power (K = 0)"
    if len(order) == 3:
        keep = scenario.requirements[2]
        if keep.kind not in ("keep_in", "keep_out"):
            return f"third requirement {keep.kind}: only a keep_in/keep_out cone fits (a2Hat_B)"
        if _sun_sign(keep, np.asarray(power.inertial_N)) == 0:
            off = frames.vector_angle(np.asarray(keep.inertial_N), np.asarray(power.inertial_N))
            return (
                f"{keep.kind} axis {math.degrees(min(off, math.pi - off)):.3g} deg from the Sun "
                "line (not +-s): a2Hat_B only keeps a body axis close to the Sun"
            )
    if scenario.array is not None and scenario.array.sigma is not None:
        return "array.sigma: solarArrayReference has no Eq. (42) Sun-angle offset"
    return ""


def module_inputs(scenario: Scenario) -> ModuleInputs:
    """Map a supported scenario onto the module's parameters and navigation message.

    The keep cone becomes a2_B = +u_B when maximising u . s lowers its violation (keep_in of s,
    keep_out of -s) and a2_B = -u_B when minimising it does (keep_out of s, keep_in of -s).
    """
    by_kind = {r.kind: r for r in scenario.requirements[:2]}
    align, power = by_kind["align"], by_kind["power"]
    s_N = np.asarray(power.inertial_N)
    a2_B = np.zeros(3)
    if len(scenario.requirements) == 3:
        keep = scenario.requirements[2]
        toward = _sun_sign(keep, s_N) * (1 if keep.kind == "keep_in" else -1)
        a2_B = toward * np.asarray(keep.body_B)
    return ModuleInputs(
        h1_B=np.asarray(align.body_B),
        hR_N=np.asarray(align.inertial_N),
        a1_B=np.asarray(power.body_B),
        s_B=scenario.BN @ s_N,
        a2_B=a2_B,
        alignment_priority=ORDERS[scenario.order[:2]],
    )


class BasiliskSolver:
    """oneAxisSolarArrayPoint + solarArrayReference through the bsk Python API.

    The modules are created once per solver; `solve` writes each scenario's inputs, Resets
    both modules and calls UpdateState once. RN is the module's sigma_RN as a DCM; alpha the
    array angle theta in rad (None without an array). max_power_for_k: accept power
    requirements with K > 0 and give the module maximum power (see the module docstring).
    """

    name = "basilisk"

    def __init__(self, max_power_for_k: bool = False) -> None:
        if not isinstance(max_power_for_k, bool):
            raise InputError("max_power_for_k", f"expected true or false, got {max_power_for_k!r}")
        self.max_power_for_k = max_power_for_k
        try:
            from Basilisk.architecture import bskLogging, messaging
            from Basilisk.fswAlgorithms import oneAxisSolarArrayPoint, solarArrayReference
        except ImportError as err:
            self.available = False
            self._why_not = f"Basilisk (pip install bsk) cannot be imported: {err}"
            return
        self.available = True
        self._why_not = ""
        self._module_error = bskLogging.BasiliskError
        self._nav = messaging.NavAttMsgPayload()
        self._nav_msg = messaging.NavAttMsg().write(self._nav)
        self._hinge = messaging.HingedRigidBodyMsgPayload()
        self._hinge_msg = messaging.HingedRigidBodyMsg().write(self._hinge)

        self.attitude = oneAxisSolarArrayPoint.oneAxisSolarArrayPoint()
        self.attitude.ModelTag = "xcheckAttitude"
        self.attitude.attNavInMsg.subscribeTo(self._nav_msg)

        self.array = solarArrayReference.solarArrayReference()
        self.array.ModelTag = "xcheckArray"
        self.array.attitudeFrame = 0
        self.array.pointingMode = 0
        self.array.attNavInMsg.subscribeTo(self._nav_msg)
        self.array.attRefInMsg.subscribeTo(self.attitude.attRefOutMsg)
        self.array.hingedRigidBodyInMsg.subscribeTo(self._hinge_msg)
        # Placeholder geometry so the first Reset sees valid unit vectors.
        self.attitude.a1Hat_B = self.array.a1Hat_B = [0.0, 1.0, 0.0]
        self.attitude.h1Hat_B = [0.0, 0.0, 1.0]
        self.attitude.hHat_N = [1.0, 0.0, 0.0]
        self.array.a2Hat_B = [1.0, 0.0, 0.0]
        # SelfInit before Reset: Reset without it crashes the interpreter.
        for module in (self.attitude, self.array):
            module.SelfInit()
            module.Reset(0)

    def supports(self, scenario: Scenario) -> bool:
        """True when the modules express the scenario (see `unsupported_reason`)."""
        return self.available and not unsupported_reason(scenario, self.max_power_for_k)

    def solve(self, scenarios: list[Scenario]) -> list[Solution]:
        """One Solution per scenario, in order; unsupported ones say why in `message`."""
        for i, s in enumerate(scenarios):
            if not isinstance(s, Scenario):
                raise InputError(f"scenarios[{i}]", f"expected a Scenario, got {type(s).__name__}")
        return [self._solve_one(s) for s in scenarios]

    def _solve_one(self, scenario: Scenario) -> Solution:
        reason = self._why_not or unsupported_reason(scenario, self.max_power_for_k)
        if reason:
            return Solution(status="unsupported", message=reason)
        start = time.perf_counter()
        inputs = module_inputs(scenario)
        try:
            sigma_RN, theta = self.run(inputs, scenario)
        except self._module_error as err:
            return Solution(status="failed", message=f"Basilisk: {err}".strip())
        seconds = time.perf_counter() - start
        extra: dict[str, Any] = {
            # Between equally good attitudes the module does not take the nearest (B1-B4).
            "honours_tie_break": False,
            "alignmentPriority": inputs.alignment_priority,
            "a2Hat_B": inputs.a2_B.tolist(),
            "sigma_RN": sigma_RN.tolist(),
        }
        if not np.all(np.isfinite(sigma_RN)) or (theta is not None and not math.isfinite(theta)):
            return Solution(
                status="failed",
                message=f"non-finite module output sigma_RN={sigma_RN.tolist()}, theta={theta}",
                seconds=seconds,
                extra=extra,
            )
        return Solution(
            status="ok", RN=frames.mrp_to_dcm(sigma_RN), alpha=theta, seconds=seconds, extra=extra
        )

    def run(self, inputs: ModuleInputs, scenario: Scenario) -> tuple[np.ndarray, float | None]:
        """Write one scenario into the modules, Reset, UpdateState; (sigma_RN, theta or None)."""
        att = self.attitude
        att.h1Hat_B = inputs.h1_B.tolist()
        att.hHat_N = inputs.hR_N.tolist()
        att.a1Hat_B = inputs.a1_B.tolist()
        att.a2Hat_B = inputs.a2_B.tolist()
        att.h2Hat_B = [0.0, 0.0, 0.0]
        att.alignmentPriority = inputs.alignment_priority
        self._nav.sigma_BN = list(scenario.sigma_BN)
        self._nav.vehSunPntBdy = inputs.s_B.tolist()
        self._nav_msg.write(self._nav)
        att.Reset(0)
        att.UpdateState(0)
        sigma_RN = np.array(att.attRefOutMsg.read().sigma_RN, dtype=float)
        if scenario.array is None:
            return sigma_RN, None
        self.array.a1Hat_B = inputs.a1_B.tolist()
        self.array.a2Hat_B = list(scenario.array.zero_B)
        self._hinge.theta = scenario.array.angle
        self._hinge_msg.write(self._hinge)
        self.array.Reset(0)
        self.array.UpdateState(0)
        return sigma_RN, float(self.array.hingedRigidBodyRefOutMsg.read().theta)
