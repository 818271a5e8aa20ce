"""Solvers by name: the built-ins and a user's own `module:function`.

`get("analytic" | "oracle" | "sampling" | "basilisk" | "orekit" | "basilisk-twobody" |
"wahba-baseline")` builds a built-in solver (Basilisk and Orekit are imported only when asked
for); `get("basilisk:max_power_for_k")` passes constructor options
after a colon, `NAME:key[=value],...` (a bare key is true; values true/false, numbers or
text). `get("package.module:attr")` imports user code: this is the
one deliberate import of user code in the toolkit. `attr` is either a Solver class
(instantiated without arguments) or a function taking list[Scenario] and returning
list[Solution]. User code runs in a child process of its own (solvers.isolated), and its
exceptions, exits, crashes, hangs and malformed answers become `failed` Solutions instead of
ending a campaign.
"""

from __future__ import annotations

import importlib
import json
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from comparisons.errors import InputError
from comparisons.scenario import SOLVER_LOOKUP, Scenario
from comparisons.solvers import Solution, Solver

BUILTIN: tuple[str, ...] = ("analytic", "oracle", "sampling", "basilisk", "orekit",
                             "basilisk-twobody", "wahba-baseline")


def names() -> list[str]:
    """The built-in solver names."""
    return list(BUILTIN)


MESSAGE_MAX = 2000
"""Characters of a user solver's message kept (a 20 MB message would be stored in every row)."""
EXTRA_MAX = 20000
"""Characters of the JSON of a user solver's `extra` at most."""


def cap(text: str, limit: int = MESSAGE_MAX) -> str:
    """`text` cut to `limit` characters, saying how much was cut."""
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text) - limit} more)"


class FunctionSolver:
    """A user's function list[Scenario] -> list[Solution] as a Solver (supports everything)."""

    def __init__(self, name: str, fn: Callable[[list[Scenario]], list[Solution]]) -> None:
        self.name = name
        self.fn = fn

    def supports(self, scenario: Scenario) -> bool:
        """A plain function declares no limits; it answers `unsupported` itself if it must."""
        return True

    def solve(self, scenarios: list[Scenario]) -> list[Any]:
        """The function's answer on the batch, as a list (solve_checked checks it)."""
        return list(self.fn(list(scenarios)))


def _finite(value: Any, what: str, allow_none: bool = True) -> float | None:
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise ValueError(f"{what} is a {type(value).__name__}, not a number")
    if not np.isfinite(value):
        raise ValueError(f"{what} is {value}")
    return float(value)


def checked_solution(s: Any) -> Solution:
    """A user solver's answer for one scenario as a well-formed Solution, or a failed one
    saying what is wrong: a status, RN a finite 3 x 3 rotation matrix of numbers when ok, alpha,
    psi and seconds finite numbers, spaces pairs of finite numbers, the message text (capped
    at MESSAGE_MAX), extra a small JSON object."""
    if not isinstance(s, Solution):
        return Solution("failed", message=f"returned a {type(s).__name__}, not a Solution")
    try:
        if s.status not in ("ok", "unsupported", "failed"):
            raise ValueError(f"status {str(s.status)[:40]!r} is not ok, unsupported or failed")
        if not isinstance(s.message, str):
            raise ValueError(f"message is a {type(s.message).__name__}, not text")
        RN = None
        if s.status == "ok":
            if not isinstance(s.RN, list | tuple | np.ndarray):
                raise ValueError(f"RN is a {type(s.RN).__name__}, not a 3 x 3 matrix")
            try:
                RN = np.array(s.RN, dtype=float)
            except (TypeError, ValueError):
                raise ValueError("RN is not a 3 x 3 matrix of numbers") from None
            if RN.shape != (3, 3) or not np.isfinite(RN).all():
                raise ValueError(f"RN is not a finite 3 x 3 matrix (shape {RN.shape})")
        spaces = s.spaces
        if spaces is not None:
            spaces = [[(_finite(lo, "an arc end", False), _finite(hi, "an arc end", False))
                       for lo, hi in level] for level in spaces]
        if not isinstance(s.extra, dict) or len(json.dumps(s.extra)) > EXTRA_MAX:
            raise ValueError(f"extra is not a JSON object of at most {EXTRA_MAX} characters")
        certified = s.certified if isinstance(s.certified, bool) else None
        return Solution(s.status, RN, _finite(s.alpha, "alpha"), _finite(s.psi, "psi"), spaces,
                        certified, cap(s.message), _finite(s.seconds, "seconds", False) or 0.0,
                        s.extra)
    except (ValueError, TypeError, RecursionError) as exc:
        return Solution("failed", message=cap(f"malformed Solution: {exc}"))


def solve_checked(solver: Any, name: str, scenarios: list[Scenario]) -> list[Solution]:
    """A user solver's Solutions for the batch, each checked (checked_solution); anything it
    raises, even SystemExit, becomes a failed Solution per scenario."""
    start = time.perf_counter()
    try:
        out = list(solver.solve(list(scenarios)))
    except BaseException as err:  # a user's solver must not end the campaign, even by exiting
        message = cap(f"{type(err).__name__}: {err}")
        trace = cap(traceback.format_exc(limit=5))
        return [Solution("failed", message=message, extra={"traceback": trace})
                for _ in scenarios]
    seconds = (time.perf_counter() - start) / max(len(scenarios), 1)
    if len(out) != len(scenarios):
        message = f"{name} returned {len(out)} items, not {len(scenarios)} Solutions"
        return [Solution("failed", message=message) for _ in scenarios]
    solutions = [checked_solution(s) for s in out]
    for s in solutions:
        s.seconds = s.seconds or seconds
    return solutions


def _builtin(name: str, options: dict[str, Any]) -> Solver:
    if name == "analytic":
        from comparisons.solvers.analytic import AnalyticSolver

        return AnalyticSolver(**options)
    if name == "oracle":
        from comparisons.solvers.oracle import OracleSolver

        return OracleSolver(**options)
    if name == "sampling":
        from comparisons.solvers.sampling import SamplingSolver

        return SamplingSolver(**options)
    if name == "orekit":
        from comparisons.solvers.orekit import OrekitSolver

        return OrekitSolver(**options)
    if name == "wahba-baseline":
        from comparisons.solvers.wahba import WahbaSolver

        return WahbaSolver(**options)
    if name == "basilisk-twobody":
        from comparisons.solvers.basilisk_twobody import BasiliskTwoBodySolver

        return BasiliskTwoBodySolver(**options)
    try:
        from comparisons.solvers.basilisk import BasiliskSolver
    except ImportError as err:
        raise InputError("solver", f"basilisk is unavailable here: {err}") from None
    return BasiliskSolver(**options)


def load_user(spec: str) -> Solver:
    """Import the user's `module:function` or `module:Class` in this process (the child of
    isolated.IsolatedSolver does)."""
    module_name, _, attr = spec.partition(":")
    if not module_name or not attr:
        raise InputError("solver", f"expected module:function, got {spec!r}")
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise InputError("solver", f"cannot import {module_name!r}: {err}") from None
    target = getattr(module, attr, None)
    if target is None:
        raise InputError("solver", f"module {module_name!r} has no attribute {attr!r}")
    if isinstance(target, type):
        solver = target()
        if not isinstance(solver, Solver):
            raise InputError("solver", f"{spec} is not a Solver (name, supports, solve)")
        return solver
    if not callable(target):
        raise InputError("solver", f"{spec} is neither a Solver class nor a function")
    return FunctionSolver(spec, target)


def _option_value(text: str) -> Any:
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def parse_options(text: str) -> dict[str, Any]:
    """`key[=value],...` as constructor options (a bare key is true)."""
    options = {}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        if not key.strip().isidentifier():
            raise InputError("solver", f"expected key[=value],... after the colon, got {text!r}")
        options[key.strip()] = _option_value(value.strip()) if sep else True
    return options


def get(name: str, **options: Any) -> Solver:
    """A solver by built-in name (optionally `NAME:key[=value],...`) or `module:function`;
    options go to built-in constructors."""
    if not isinstance(name, str) or not name:
        raise InputError("solver", f"expected a solver name, got {name!r}")
    builtin, colon, rest = name.partition(":")
    if colon and builtin in BUILTIN:
        return get(builtin, **parse_options(rest), **options)
    if name in BUILTIN:
        try:
            return _builtin(name, options)
        except TypeError as err:  # an option the constructor does not take
            raise InputError("solver", f"{name}: {err}") from None
    if ":" in name:
        if options:
            raise InputError("solver", "options are only for built-in solvers")
        from comparisons.solvers.isolated import IsolatedSolver

        return IsolatedSolver(name)
    raise InputError("solver", f"unknown solver {name!r}; built-ins: {', '.join(BUILTIN)}, "
                     "or module:function")


def unavailable(names: Sequence[str], build: Callable[[str], Any]) -> str | None:
    """Why one of the named solvers cannot be built in this process by `build` (`get`, or a
    cache of it), or None: a module:function that does not import here, Basilisk or Orekit
    not installed. What a campaign checks on a remote Dask worker before each of its tasks,
    with the worker's own cache of solvers (campaign.solver_by_name, so the check builds the
    solvers the task then uses; executors.map_chunks)."""
    for name in names:
        try:
            build(name)
        except InputError as exc:
            return exc.problem
    return None


SOLVER_LOOKUP["get"] = get
