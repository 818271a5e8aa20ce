"""Solvers by name: the built-ins and a user's own `module:function`.

`get("analytic" | "oracle" | "sampling" | "basilisk" | "orekit" | "basilisk-twobody" |
"wahba-baseline")` builds a built-in solver (Basilisk and Orekit are imported only when asked
for); `get("basilisk:max_power_for_k")` passes constructor options
after a colon, `NAME:key[=value],...` (a bare key is true; values true/false, numbers or
text). `get("package.module:attr")` imports user code: this is the
one deliberate import of user code in the toolkit. `attr` is either a Solver class
(instantiated without arguments) or a function taking list[Scenario] and returning
list[Solution]; such a function is wrapped so that its exceptions and malformed answers
become `failed` Solutions instead of crashing a campaign.
"""

from __future__ import annotations

import importlib
import time
import traceback
from collections.abc import Callable
from typing import Any

from comparisons.errors import InputError
from comparisons.scenario import Scenario
from comparisons.solvers import Solution, Solver

BUILTIN: tuple[str, ...] = ("analytic", "oracle", "sampling", "basilisk", "orekit",
                             "basilisk-twobody", "wahba-baseline")


def names() -> list[str]:
    """The built-in solver names."""
    return list(BUILTIN)


class FunctionSolver:
    """A user's function list[Scenario] -> list[Solution] as a Solver (supports everything)."""

    def __init__(self, name: str, fn: Callable[[list[Scenario]], list[Solution]]) -> None:
        self.name = name
        self.fn = fn

    def supports(self, scenario: Scenario) -> bool:
        """A plain function declares no limits; it answers `unsupported` itself if it must."""
        return True

    def solve(self, scenarios: list[Scenario]) -> list[Solution]:
        """Call the function once on the batch; errors become failed Solutions."""
        start = time.perf_counter()
        try:
            out = list(self.fn(list(scenarios)))
        except Exception as err:  # a user's solver must not crash the campaign
            message = f"{type(err).__name__}: {err}"
            trace = traceback.format_exc(limit=5)
            return [Solution("failed", message=message, extra={"traceback": trace})
                    for _ in scenarios]
        seconds = (time.perf_counter() - start) / max(len(scenarios), 1)
        if len(out) != len(scenarios) or not all(isinstance(s, Solution) for s in out):
            message = f"{self.name} returned {len(out)} items, not {len(scenarios)} Solutions"
            return [Solution("failed", message=message) for _ in scenarios]
        for s in out:
            s.seconds = s.seconds or seconds
        return out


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


def _user(spec: str) -> Solver:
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
        return _user(name)
    raise InputError("solver", f"unknown solver {name!r}; built-ins: {', '.join(BUILTIN)}, "
                     "or module:function")
