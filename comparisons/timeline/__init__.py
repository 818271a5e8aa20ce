"""Timelines: time-varying geometry, the attitude reference along it, its rates, and the
oracle and Basilisk checking it step by step.

A timeline is a base Scenario (requirements in priority order, the array, the attitude at
t0) plus three directions sampled over time t (s): the requested thrust direction hR1_N(t),
the thrust axis h1_B(t) (given directly, or by the two angles of a gimballed thruster) and
the Sun s_N(t).

The modules, in the order data flows: `model` (the timeline, its headings, what a reference
along it is), `files` (CSV and TOML readers, the built-in timelines), `rates` (exact and
finite-difference rates), `reference` (the branch policy and events: `analytic_timeline`),
`runner` (the peers step by step: `run_timeline`), `output` (rows, CSV, JSON Lines, the
Markdown section), `plots` (PNG figures, imported only when drawn) and `command`
(`xcheck timeline`).

Examples
--------
The built-in gimbal sweep (201 steps over 200 s) followed by the analytic reference: the
last level's set splits at t = 200/3 s and merges at t = 400/3 s, so at the first samples
after those times:

>>> ref = analytic_timeline(gimbal_sweep())
>>> ref.RN.shape
(201, 3, 3)
>>> [(e.kind, e.t) for e in ref.events if e.kind in ("split", "merge")]
[('split', 67.0), ('merge', 134.0)]
"""

from comparisons.timeline.command import add_parser, run
from comparisons.timeline.files import (
    CSV_COLUMNS,
    GENERATORS,
    builtin_names,
    from_dict,
    gimbal_sweep,
    load,
    loads_toml,
    psyche_spiral,
    read_csv,
)
from comparisons.timeline.model import (
    MAX_SAMPLE_STEP,
    SLEW_THRESHOLD,
    SUN_AXIS_TOL,
    Event,
    Gimbal,
    Headings,
    Profile,
    Timeline,
    TimelineReference,
    circle_angle,
    complex_step_profile,
    rotate,
    sampled_profile,
    sampled_timeline,
    solve_steps,
    step_array,
    step_requirements,
    sun_signs,
)
from comparisons.timeline.output import RULES, markdown_section, rows, write_csv, write_jsonl
from comparisons.timeline.rates import (
    ACTIVE,
    ACTIVE_END_TOL,
    SINGULAR_TOL,
    STENCILS,
    active,
    exact_rate,
    fd_omega,
    free_steps,
    locked_reference,
    rate_convergence,
    sample_rate,
    sample_rate_gap,
)
from comparisons.timeline.reference import (
    END_TOL,
    SUN_ALONG_AXIS_FLAG,
    TIE_TOL,
    analytic_timeline,
)
from comparisons.timeline.runner import (
    BasiliskRun,
    StepCheck,
    TimelineResult,
    basilisk_timeline,
    oracle_timeline,
    run_timeline,
)

__all__ = [
    "ACTIVE", "ACTIVE_END_TOL", "CSV_COLUMNS", "END_TOL", "GENERATORS", "MAX_SAMPLE_STEP",
    "RULES", "SINGULAR_TOL", "SLEW_THRESHOLD", "STENCILS", "SUN_ALONG_AXIS_FLAG", "SUN_AXIS_TOL",
    "TIE_TOL", "BasiliskRun", "Event", "Gimbal", "Headings", "Profile", "StepCheck", "Timeline",
    "TimelineReference", "TimelineResult", "active", "add_parser", "analytic_timeline",
    "basilisk_timeline", "builtin_names", "circle_angle", "complex_step_profile", "exact_rate",
    "fd_omega", "free_steps", "from_dict", "gimbal_sweep", "load", "loads_toml", "locked_reference",
    "markdown_section", "oracle_timeline", "psyche_spiral", "rate_convergence", "read_csv",
    "rotate", "rows", "run", "run_timeline", "sample_rate", "sample_rate_gap",
    "sampled_profile", "sampled_timeline",
    "solve_steps", "step_array", "step_requirements", "sun_signs", "write_csv", "write_jsonl",
]
