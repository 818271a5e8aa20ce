"""The scenario model: one attitude-reference problem, as users write it in TOML or JSON.

A scenario is the current attitude, the requirements in priority order (paper Eq. 1 in the
four kinds of docs/architecture.md), the solar-array geometry for Section 5 and the
tolerances of the verdict. Vectors are stored normalised; angles in radians; the attitude as
the MRP sigma_BN with |sigma| <= 1.

Every constructor validates: bad input raises `comparisons.errors.InputError` whose `field`
names the input (`requirements[1].K`, `attitude.BN`, ...). Files are read with `load` (TOML
or JSON by suffix) and written in canonical form (radians, sigma_BN) with `dump`; a canonical
file reads back to an identical Scenario.

File keys beyond docs/architecture.md: a power requirement without K, gamma or gamma_deg
has K = 0 (maximum power, Section 3); a requirement may carry a `name`; the attitude's MRP
is replaced by its shadow set when |sigma| > 1; a quaternion q_BN of any non-zero magnitude is
normalised. Limits: files are regular files of at most MAX_FILE_BYTES (no FIFOs or devices),
at most MAX_REQUIREMENTS requirements, names of at most MAX_NAME printable characters on one
line (no `|`, which would split a Markdown table), no key given twice (TOML refuses it, and so
does the JSON reader here).

Over 500 lines: the model and its file format are one contract. Each field's validation, its
file keys and its canonical form stand side by side, so that a key cannot be read without the
check that the constructor makes; the safe reading of files is `comparisons.userfiles`.
"""

from __future__ import annotations

import json
import math
import os
import re
import tomllib
from dataclasses import asdict, dataclass, field, fields
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
import tomli_w

from comparisons import frames
from comparisons.errors import InputError, excerpt
from comparisons.userfiles import MAX_FILE_BYTES, read_text

RequirementKind = Literal["align", "power", "keep_in", "keep_out"]
KINDS: tuple[str, ...] = ("align", "power", "keep_in", "keep_out")

MAX_REQUIREMENTS = 64
"""Most requirements a scenario may have (the paper's problems have a handful; each costs
the oracle a lexicographic level)."""

MAX_NAME = 200
"""Longest scenario or requirement name accepted, characters."""

PERPENDICULAR_TOL = 1e-9
"""Largest |b . a| accepted for the array zero direction b and drive axis a (unit vectors)."""

ORTHONORMAL_TOL = 1e-9
"""Largest entry of |BN BN^T - I| accepted for an attitude given as a DCM."""

_UNIT_KEEP = 4e-16
"""A vector whose norm is within this of 1 is kept as written, so canonical files round-trip."""


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(where, f"expected a number, got {type(value).__name__} "
                         f"{excerpt(value)}")
    try:
        x = float(value)
    except OverflowError:
        raise InputError(where, "expected a finite number, got an integer too large") from None
    if not math.isfinite(x):
        raise InputError(where, f"must be finite, got {x!r}")
    return x


def _vector(value: Any, where: str, n: int = 3) -> tuple[float, ...]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple) or len(value) != n:
        raise InputError(where, f"expected a list of {n} numbers, got {excerpt(value)}")
    return tuple(_number(x, f"{where}[{i}]") for i, x in enumerate(value))


def unit_vector(value: Any, where: str) -> tuple[float, float, float]:
    """Validate a 3-vector and normalise it; zero or non-finite vectors raise InputError."""
    v = np.array(_vector(value, where))
    u, n = frames.unit(v)
    if not n > 1e-300:
        raise InputError(where, f"must be a non-zero vector (norm > 1e-300), got {v.tolist()!r}")
    if not math.isfinite(n) or abs(n - 1.0) > _UNIT_KEEP:
        v = u
    return tuple(float(x) for x in v)  # type: ignore[return-value]


def printable_text(value: Any, where: str, free: bool = False) -> str:
    """A name: a string of at most MAX_NAME printable characters, no `|`; free text (notes)
    may be longer and hold line breaks and tabs. Control characters and lone surrogates are
    refused in both, so that no input reaches a terminal or a report raw."""
    if not isinstance(value, str):
        raise InputError(where, f"expected a string, got {excerpt(value)}")
    if not free and len(value) > MAX_NAME:
        raise InputError(where, f"at most {MAX_NAME} characters, got {len(value)}")
    allowed = "\n\t" if free else ""
    for i, ch in enumerate(value):
        if not (ch.isprintable() or ch in allowed) or (ch == "|" and not free):
            raise InputError(where, f"character {ch!a} at {i} is not allowed (names are "
                             "printable text on one line without '|'; no control characters "
                             "or lone surrogates)")
    return value


def _in_range(x: float, lo: float, hi: float, where: str, unit: str = "") -> float:
    if not lo <= x <= hi:
        raise InputError(where, f"must be in [{lo:g}, {hi:g}]{unit}, got {x!r}")
    return x


@dataclass(frozen=True)
class Requirement:
    """One requirement `lo <= u_B . [RN] v_N <= hi` (paper Eq. 1).

    kind: `align` (c = 1), `power` (|c| <= K, K = sin of the largest Sun incidence on the
    array), `keep_in` (c >= cos theta), `keep_out` (c <= cos theta).
    body_B, inertial_N: unit vectors (body and inertial components); normalised on the way in.
    K: power bound in [0, 1] (power only). theta: cone half-angle in [0, pi], rad (keep only).
    """

    kind: RequirementKind
    body_B: tuple[float, float, float]
    inertial_N: tuple[float, float, float]
    K: float = 0.0
    theta: float = 0.0
    name: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InputError("kind", f"must be one of {', '.join(KINDS)}, got "
                             f"{excerpt(self.kind)}")
        object.__setattr__(self, "body_B", unit_vector(self.body_B, "body_B"))
        object.__setattr__(self, "inertial_N", unit_vector(self.inertial_N, "inertial_N"))
        K = _in_range(_number(self.K, "K"), 0.0, 1.0, "K")
        theta = _in_range(_number(self.theta, "theta"), 0.0, math.pi, "theta", " rad")
        if self.kind != "power" and K != 0.0:
            raise InputError("K", f"only a power requirement has K, this one is {self.kind}")
        if self.kind not in ("keep_in", "keep_out") and theta != 0.0:
            raise InputError("theta", f"only keep_in/keep_out have theta, this is {self.kind}")
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "theta", theta)
        printable_text(self.name, "name")

    @property
    def bounds(self) -> tuple[float, float]:
        """(lo, hi) on the cosine c = u_B . RN v_N (docs/architecture.md table)."""
        if self.kind == "align":
            return (1.0, 1.0)
        if self.kind == "power":
            return (-self.K, self.K)
        if self.kind == "keep_in":
            return (math.cos(self.theta), 1.0)
        return (-1.0, math.cos(self.theta))


@dataclass(frozen=True)
class ArrayGeometry:
    """Section 5 inputs. The drive axis is the body vector of the scenario's power requirement.

    zero_B: the array's zero-angle direction b (unit, perpendicular to the drive axis).
    angle: the current array angle alpha about the drive axis, rad.
    sigma: the desired Sun angle on the array surface (Eq. 42) in [0, pi/2], rad; None for
    maximum power.
    """

    zero_B: tuple[float, float, float]
    angle: float = 0.0
    sigma: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "zero_B", unit_vector(self.zero_B, "zero_B"))
        object.__setattr__(self, "angle", _number(self.angle, "angle"))
        if self.sigma is not None:
            sigma = _in_range(_number(self.sigma, "sigma"), 0.0, math.pi / 2, "sigma", " rad")
            object.__setattr__(self, "sigma", sigma)


@dataclass(frozen=True)
class Tolerances:
    """Verdict tolerances; what each one gates is documented in comparisons.verdict.

    violation: cosine units. alignment_rad, attitude_rad, psi_rad, alpha_rad: rad.
    extremum: cosine units (critical K values against the oracle's extrema).
    tangency: |dc/dpsi| below which an arc boundary counts as ill-conditioned.
    """

    violation: float = 1e-8
    alignment_rad: float = 1e-7
    attitude_rad: float = 1e-6
    psi_rad: float = 1e-6
    alpha_rad: float = 1e-6
    extremum: float = 1e-7
    tangency: float = 1e-3

    def __post_init__(self) -> None:
        for f in fields(self):
            x = _number(getattr(self, f.name), f.name)
            if x <= 0.0:
                raise InputError(f.name, f"a tolerance must be positive, got {x!r}")
            object.__setattr__(self, f.name, x)


SOLVER_LOOKUP: dict[str, Any] = {}
"""`get`: the solver registry's lookup by name, which comparisons.solvers.registry puts here
when it is imported (the package comparisons imports it), so that Scenario.solve resolves
names without this module importing the solvers, which are built on it."""


@dataclass(frozen=True)
class Scenario:
    """One problem: current attitude (MRP sigma_BN), requirements in priority order, array."""

    name: str
    sigma_BN: tuple[float, float, float]
    requirements: tuple[Requirement, ...]
    array: ArrayGeometry | None = None
    tolerances: Tolerances = field(default_factory=Tolerances)
    notes: str = ""

    def __post_init__(self) -> None:
        printable_text(self.name, "name")
        printable_text(self.notes, "notes", free=True)
        sigma = frames.mrp_shadow(np.array(_vector(self.sigma_BN, "attitude.sigma_BN")))
        object.__setattr__(self, "sigma_BN", tuple(float(x) for x in sigma))
        reqs = tuple(self.requirements)
        if not reqs:
            raise InputError("requirements", "at least one requirement is needed")
        if len(reqs) > MAX_REQUIREMENTS:
            raise InputError("requirements", f"at most {MAX_REQUIREMENTS} requirements, got "
                             f"{len(reqs)}")
        for i, r in enumerate(reqs):
            if not isinstance(r, Requirement):
                raise InputError(f"requirements[{i}]",
                                 f"expected a Requirement, got {excerpt(r)}")
        object.__setattr__(self, "requirements", reqs)
        if self.array is not None:
            self._check_array()
        if not isinstance(self.tolerances, Tolerances):
            raise InputError("tolerances", f"expected Tolerances, got "
                             f"{excerpt(self.tolerances)}")

    def _check_array(self) -> None:
        if not isinstance(self.array, ArrayGeometry):
            raise InputError("array", f"expected ArrayGeometry, got {excerpt(self.array)}")
        powers = [r for r in self.requirements if r.kind == "power"]
        if len(powers) != 1:
            raise InputError(
                "array", f"needs one power requirement (the drive axis), found {len(powers)}"
            )
        dot = float(np.dot(powers[0].body_B, self.array.zero_B))
        if abs(dot) > PERPENDICULAR_TOL:
            raise InputError(
                "array.zero_B", f"must be perpendicular to the drive axis, b . a = {dot:.3g}"
            )

    @property
    def order(self) -> tuple[str, ...]:
        """The priority order as the tuple of requirement kinds."""
        return tuple(r.kind for r in self.requirements)

    @property
    def BN(self) -> np.ndarray:
        """The current attitude as a DCM (MRP to DCM, Schaub and Junkins Eq. 3.153)."""
        return np.array(self.BN_rows)

    @cached_property
    def BN_rows(self) -> frames.Rows:
        """BN as the rows of floats (frames.Rows), computed once per scenario."""
        return tuple(tuple(r) for r in frames.mrp_to_dcm(np.asarray(self.sigma_BN)).tolist())

    @property
    def power(self) -> Requirement | None:
        """The first power requirement (the array drive axis), or None."""
        return next((r for r in self.requirements if r.kind == "power"), None)

    @property
    def attitude(self) -> frames.Attitude:
        """The current attitude [BN] as a frames.Attitude (DCM, MRP, quaternion, scipy)."""
        return frames.Attitude(self.BN, "BN")

    @classmethod
    def load(cls, source: str | Path) -> Scenario:
        """A scenario from a file path (TOML or JSON by suffix), a built-in name
        (`builtin_names()`, e.g. "psyche-cruise") or "-" for standard input (JSON when it
        starts with "{", else TOML).

        Examples
        --------
        >>> Scenario.load("psyche-cruise").order
        ('align', 'power', 'keep_out')
        """
        return load_source(source)

    def solve(self, solver: str = "analytic", **options: Any) -> Any:
        """Solve this scenario with a registered solver (`comparisons.solvers.registry`:
        a built-in name such as "analytic", "oracle", "sampling", "basilisk", or
        "module:function"), constructor options as keywords. Returns its
        comparisons.solvers.Solution (a Solver never raises for a scenario it cannot
        handle: its status says "unsupported" or "failed").

        Examples
        --------
        >>> solution = Scenario.load("psyche-cruise").solve("analytic")
        >>> solution.status, solution.rotation.as_matrix().shape
        ('ok', (3, 3))
        """
        (solution,) = SOLVER_LOOKUP["get"](solver, **options).solve([self])
        return solution


# --------------------------------------------------------------------------------- dicts

_TOP_KEYS = {"name", "notes", "attitude", "requirements", "array", "tolerances"}
_REQ_KEYS = {"kind", "name", "body_B", "inertial_N", "K", "gamma", "gamma_deg", "theta",
             "theta_deg"}
_ARRAY_KEYS = {"zero_B", "angle", "angle_deg", "sigma", "sigma_deg"}
_ATT_KEYS = {"sigma_BN", "BN", "q_BN"}


def _table(value: Any, where: str, allowed: set[str]) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise InputError(where or "file", f"expected a table, got {type(value).__name__}")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise InputError(
            f"{where}.{unknown[0]}" if where else unknown[0],
            f"unknown key; allowed: {', '.join(sorted(allowed))}",
        )
    return value


def _exclusive(d: dict[str, Any], where: str, keys: tuple[str, ...]) -> tuple[str, float] | None:
    """(key, number) of the one of keys present in d, None if none; two present raise."""
    present = [k for k in keys if k in d]
    if len(present) > 1:
        raise InputError(f"{where}.{present[1]}", f"give only one of {', '.join(present)}")
    if not present:
        return None
    return present[0], _number(d[present[0]], f"{where}.{present[0]}")


def _radians(item: tuple[str, float] | None) -> float | None:
    """The angle of an (key, value) item in radians (`*_deg` keys are degrees)."""
    if item is None:
        return None
    key, x = item
    return math.radians(x) if key.endswith("_deg") else x


def _attitude(value: Any) -> tuple[float, float, float]:
    d = _table(value, "attitude", _ATT_KEYS)
    present = [k for k in ("sigma_BN", "BN", "q_BN") if k in d]
    if len(present) != 1:
        raise InputError("attitude", f"give exactly one of sigma_BN, BN, q_BN, got {present}")
    key = present[0]
    where = f"attitude.{key}"
    if key == "sigma_BN":
        return _vector(d[key], where)
    if key == "q_BN":
        q, n = frames.unit(np.array(_vector(d[key], where, 4)))
        if not n > 1e-300:
            raise InputError(where, "must be a non-zero quaternion (norm > 1e-300)")
        return tuple(frames.quat_to_mrp(q))  # type: ignore[return-value]
    rows = d[key]
    if not isinstance(rows, list | tuple) or len(rows) != 3:
        raise InputError(where, "expected 3 rows of 3 numbers")
    C = np.array([_vector(r, f"{where}[{i}]") for i, r in enumerate(rows)])
    big = float(np.max(np.abs(C)))
    if big > 1.0 + ORTHONORMAL_TOL:  # before C C^T, which could overflow
        raise InputError(where, f"must be a rotation matrix (entries within [-1, 1], got "
                         f"{big:.3g})")
    err = float(np.max(np.abs(C @ C.T - np.eye(3))))
    if err > ORTHONORMAL_TOL or np.linalg.det(C) < 0.0:
        raise InputError(where, f"must be a rotation matrix (|BN BN^T - I| = {err:.3g}, det > 0)")
    return tuple(frames.dcm_to_mrp(C))  # type: ignore[return-value]


def _prefixed(where: str, build: Any, *args: Any, **kwargs: Any) -> Any:
    """Call a validating constructor, prefixing the field of its InputError with where."""
    try:
        return build(*args, **kwargs)
    except InputError as err:
        raise InputError(f"{where}.{err.field}", err.problem) from None


def _requirement(value: Any, i: int) -> Requirement:
    where = f"requirements[{i}]"
    d = _table(value, where, _REQ_KEYS)
    for key in ("kind", "body_B", "inertial_N"):
        if key not in d:
            raise InputError(f"{where}.{key}", "missing")
    kind = d["kind"]
    if kind not in KINDS:
        raise InputError(f"{where}.kind", f"must be one of {', '.join(KINDS)}, got "
                         f"{excerpt(kind)}")
    K_item = _exclusive(d, where, ("K", "gamma", "gamma_deg"))
    K = None
    if K_item is not None:
        K = K_item[1]
        if K_item[0] != "K":
            gamma = _radians(K_item)
            K = math.sin(_in_range(gamma, 0.0, math.pi / 2, f"{where}.{K_item[0]}", " rad"))
    theta = _radians(_exclusive(d, where, ("theta", "theta_deg")))
    if kind == "power" and theta is not None:
        raise InputError(f"{where}.theta", "a power requirement has K (or gamma), not theta")
    if kind != "power" and K is not None:
        raise InputError(f"{where}.K", f"only a power requirement has K, this is {kind}")
    if kind in ("keep_in", "keep_out") and theta is None:
        raise InputError(f"{where}.theta", "missing (give theta in rad or theta_deg)")
    return _prefixed(
        where,
        Requirement,
        kind=kind,
        body_B=_vector(d["body_B"], f"{where}.body_B"),
        inertial_N=_vector(d["inertial_N"], f"{where}.inertial_N"),
        K=0.0 if K is None else K,
        theta=0.0 if theta is None else theta,
        name=d.get("name", ""),
    )


def _array(value: Any) -> ArrayGeometry:
    d = _table(value, "array", _ARRAY_KEYS)
    if "zero_B" not in d:
        raise InputError("array.zero_B", "missing")
    angle = _radians(_exclusive(d, "array", ("angle", "angle_deg")))
    sigma = _radians(_exclusive(d, "array", ("sigma", "sigma_deg")))
    return _prefixed(
        "array",
        ArrayGeometry,
        zero_B=_vector(d["zero_B"], "array.zero_B"),
        angle=0.0 if angle is None else angle,
        sigma=sigma,
    )


def from_dict(data: Any) -> Scenario:
    """Build and validate a Scenario from the file structure of docs/architecture.md."""
    d = _table(data, "", _TOP_KEYS)
    if "attitude" not in d:
        raise InputError("attitude", "missing (give sigma_BN, BN or q_BN)")
    reqs = d.get("requirements")
    if not isinstance(reqs, list) or not reqs:
        raise InputError("requirements", "expected a non-empty list of requirement tables")
    if len(reqs) > MAX_REQUIREMENTS:
        raise InputError("requirements", f"at most {MAX_REQUIREMENTS} requirements, got "
                         f"{len(reqs)}")
    requirements = tuple(_requirement(r, i) for i, r in enumerate(reqs))
    tolerances = Tolerances()
    if "tolerances" in d:
        tol = _table(d["tolerances"], "tolerances", {f.name for f in fields(Tolerances)})
        tolerances = _prefixed("tolerances", Tolerances, **tol)
    return Scenario(
        name=d.get("name", "scenario"),
        sigma_BN=_attitude(d["attitude"]),
        requirements=requirements,
        array=_array(d["array"]) if "array" in d else None,
        tolerances=tolerances,
        notes=d.get("notes", ""),
    )


def to_dict(scenario: Scenario) -> dict[str, Any]:
    """The canonical file structure of a Scenario (radians, sigma_BN, every tolerance)."""
    reqs = []
    for r in scenario.requirements:
        d: dict[str, Any] = {"kind": r.kind}
        if r.name:
            d["name"] = r.name
        d["body_B"] = list(r.body_B)
        d["inertial_N"] = list(r.inertial_N)
        if r.kind == "power":
            d["K"] = r.K
        elif r.kind in ("keep_in", "keep_out"):
            d["theta"] = r.theta
        reqs.append(d)
    out: dict[str, Any] = {"name": scenario.name}
    if scenario.notes:
        out["notes"] = scenario.notes
    out["attitude"] = {"sigma_BN": list(scenario.sigma_BN)}
    out["requirements"] = reqs
    if scenario.array is not None:
        a = scenario.array
        out["array"] = {"zero_B": list(a.zero_B), "angle": a.angle}
        if a.sigma is not None:
            out["array"]["sigma"] = a.sigma
    out["tolerances"] = asdict(scenario.tolerances)
    return out


# --------------------------------------------------------------------------------- files


_DEEP_NESTING = r"(?:[\[{]\s*){100}"
"""A hundred arrays or tables opened in a row: no scenario nests so deep, and a parser that
recurses per level may overflow its stack on such text before it can refuse it."""


def loads_toml(text: str) -> Scenario:
    """Parse and validate a scenario from TOML text."""
    if re.search(_DEEP_NESTING, text):
        raise InputError("file", "malformed TOML: nested too deeply")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError("file", f"malformed TOML: {err}") from None
    except RecursionError:
        raise InputError("file", "malformed TOML: nested too deeply") from None
    return from_dict(data)


def dumps_toml(scenario: Scenario) -> str:
    """The canonical TOML text of a scenario."""
    return tomli_w.dumps(to_dict(scenario))


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object as a dict, refusing a key given twice (json keeps the last silently)."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise InputError("file", f"malformed JSON: the key {excerpt(key)} is given twice "
                             "in one object")
        out[key] = value
    return out


def loads_json(text: str) -> Scenario:
    """Parse and validate a scenario from JSON text (a key given twice is refused)."""
    if re.search(_DEEP_NESTING, text):
        raise InputError("file", "malformed JSON: nested too deeply")
    try:
        data = json.loads(text, object_pairs_hook=_unique_keys)
    except InputError:
        raise
    except RecursionError:
        raise InputError("file", "malformed JSON: nested too deeply") from None
    except ValueError as err:  # JSONDecodeError, and integers beyond int_max_str_digits
        raise InputError("file", f"malformed JSON: {err}") from None
    return from_dict(data)


def dumps_json(scenario: Scenario) -> str:
    """The canonical JSON text of a scenario."""
    return json.dumps(to_dict(scenario), indent=2) + "\n"


def _format(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise InputError("path", f"scenario files end in .toml or .json, got {path.name!r}")
    return suffix


def source_path(path: str | Path) -> str:
    """The absolute form of a scenario file's path as given (its suffix checked, symbolic
    links kept, so that the suffix stays the one the user named and a link loop is refused
    when the file is read)."""
    path = Path(path)
    _format(path)
    return os.path.abspath(path)


def load(path: str | Path) -> Scenario:
    """Read a scenario file (TOML or JSON by the suffix of the name given), a regular file of
    at most MAX_FILE_BYTES (read_text)."""
    path = Path(path)
    suffix = _format(path)
    text = read_text(path)
    return loads_toml(text) if suffix == ".toml" else loads_json(text)


def dump(scenario: Scenario, path: str | Path) -> None:
    """Write a scenario in canonical form (TOML or JSON by suffix)."""
    path = Path(path)
    text = dumps_toml(scenario) if _format(path) == ".toml" else dumps_json(scenario)
    path.write_text(text, encoding="utf-8")


# --------------------------------------------------------------------------------- built-ins

_EXAMPLES = "data/examples"


def builtin_names() -> list[str]:
    """Names of the built-in example scenarios (files in comparisons/data/examples/)."""
    folder = resources.files("comparisons").joinpath(_EXAMPLES)
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def builtin_text(name: str) -> str:
    """The TOML file of a built-in example scenario, as shipped (comments, `*_deg` keys)."""
    if name not in builtin_names():
        raise InputError("name", f"no built-in scenario {name!r}; have "
                         f"{', '.join(builtin_names())}")
    return resources.files("comparisons").joinpath(f"{_EXAMPLES}/{name}.toml").read_text()


def builtin(name: str) -> Scenario:
    """A built-in example scenario by name (see builtin_names())."""
    return loads_toml(builtin_text(name))


STDIN = "-"
"""The source name that reads a scenario from standard input."""


def load_source(source: str | Path, stdin: Any = None) -> Scenario:
    """Scenario.load: a path, a built-in name, or STDIN (read from `stdin`, default
    sys.stdin, at most MAX_FILE_BYTES)."""
    text = str(source)
    if text == STDIN:
        import sys

        data = (stdin or sys.stdin).read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:
            raise InputError("stdin", f"more than {MAX_FILE_BYTES} characters")
        return loads_json(data) if data.lstrip().startswith("{") else loads_toml(data)
    path = Path(source)
    exists = os.path.lexists(path)  # False, not an OSError, for a name too long to stat
    if not exists and text in builtin_names():
        return builtin(text)
    if path.suffix.lower() not in (".toml", ".json") and not exists:
        raise InputError("path", f"{text!r} is neither a .toml or .json file nor a built-in "
                         f"scenario ({', '.join(builtin_names())})")
    return load(path)


def source_name(source: str | Path) -> str:
    """How a campaign's manifest keeps a scenario source: a built-in name as given, a file's
    absolute path as `source_path` gives it (links kept)."""
    text = str(source)
    if text in builtin_names() and not os.path.lexists(text):
        return text
    return source_path(text)


def default_scenario() -> Scenario:
    """The Psyche-like cruise example."""
    return builtin("psyche-cruise")
