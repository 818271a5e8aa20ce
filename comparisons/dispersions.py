"""Dispersions of a user's own scenario, Monte Carlo style: per field a distribution about
its nominal value, a count and a seed; `count` dispersed scenarios named `<base>-d0007`.

A dispersion file (TOML) names the base scenario (a file, relative to the dispersion file, or
a built-in name), the count, optionally the seed (default: the campaign's `--seed`), and one
`[[dispersion]]` table per field:

- a direction (`requirements[i].body_B`, `requirements[i].inertial_N`): turned away from its
  nominal n by an angle theta, at an azimuth uniform about n. `uniform`: uniform over the
  spherical cap of half-angle `angle` (area measure: 1 - cos theta uniform); `normal`: the
  offset in the plane tangent at n an isotropic Gaussian of standard deviation `sigma` per
  axis, mapped onto the sphere along the great circle (theta is Rayleigh), drawn again past
  `bound` (default pi).
- the current attitude (`attitude`): [B'N] = PRV(e, theta) [BN] with the axis e uniform on
  the sphere. `uniform`: uniform (Haar measure) over the attitudes within `angle` of the
  nominal (theta has density proportional to 1 - cos theta); `normal`: the rotation vector
  an isotropic Gaussian of standard deviation `sigma` per axis (theta is Maxwell), at most
  `bound` (default pi).
- a number (`requirements[i].K`, `requirements[i].theta` the cone half-angle,
  `array.angle`, `array.sigma`). `uniform`: over [`low`, `high`], or the nominal
  `plus_minus` a half-width; `normal`: a Gaussian of standard deviation `sigma` about `mean`
  (default the nominal), truncated to [`low`, `high`] (default the field's range: K in
  [0, 1], theta in [0, pi], array.sigma in [0, pi/2], array.angle unbounded).

Angles are in radians, or in degrees with keys ending in `_deg` (`angle_deg`, `sigma_deg`,
`plus_minus_deg`, ...). Where Basilisk's MonteCarlo dispersions clip a draw to its bounds (an
atom at each bound), a draw here is from the distribution truncated to them (inverse CDF of a
uniform draw), so no value piles up at a bound.

Deterministic: each dispersion draws from a stream of its own, seeded by the seed and its
field (`numpy.random.default_rng([seed, field_key(field)])`), a fixed number of uniforms per
scenario, each mapped to its value by an inverse CDF; so a dispersed scenario depends only
on the seed, its index and its dispersions: a larger count keeps the first scenarios, and
adding, removing or reordering a dispersion leaves the others' values as they were.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from comparisons import frames
from comparisons.errors import InputError, excerpt
from comparisons.scenario import KINDS, Scenario, source_name

MAX_COUNT = 1_000_000
"""Most dispersed scenarios of one base."""

DISTRIBUTIONS = ("uniform", "normal")

_FIELD = (r"(attitude|array\.angle|array\.sigma|"
          r"requirements\[(\d+)\]\.(body_B|inertial_N|K|theta))")
_SCALAR_RANGE = {"K": (0.0, 1.0), "theta": (0.0, math.pi), "array.sigma": (0.0, math.pi / 2),
                 "array.angle": (-math.inf, math.inf)}
_FILE_KEYS = {"scenario", "count", "seed", "dispersion"}
_DISPERSION_KEYS = {"field", "distribution"}
_DRAWS = 3
"""Uniform draws per scenario and dispersion (an attitude's angle and axis take three)."""


def _number(d: dict[str, Any], key: str, where: str, angle: bool) -> float | None:
    """d[key] (rad) or d[key_deg] (deg, angles only) as a finite float; None if absent."""
    present = [k for k in (key, f"{key}_deg") if k in d]
    if len(present) > 1:
        raise InputError(f"{where}.{present[1]}", f"give only one of {key}, {key}_deg")
    if not present:
        return None
    k = present[0]
    if k.endswith("_deg") and not angle:
        raise InputError(f"{where}.{k}", "this field is not an angle; give it without _deg")
    x = d[k]
    if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
        raise InputError(f"{where}.{k}", f"expected a finite number, got {excerpt(x)}")
    return math.radians(x) if k.endswith("_deg") else float(x)


@dataclass(frozen=True)
class Dispersion:
    """One field's distribution: `kind` is `direction`, `attitude` or `scalar`; `requirement`
    the index of its requirement (None for attitude and array fields); `part` what of it is
    dispersed (body_B, inertial_N, K, theta, angle, sigma); the parameters in radians."""

    field: str
    kind: str
    distribution: str
    requirement: int | None
    part: str
    params: dict[str, float]

    def values(self, nominal: Any, u: np.ndarray) -> list[Any]:
        """The dispersed values of the field for the uniform draws u (shape (count, _DRAWS))."""
        p = self.params
        if self.kind == "direction":
            theta = _cap_angles(u[:, 0], p["angle"]) if self.distribution == "uniform" else \
                _truncated(stats.rayleigh(scale=p["sigma"]), u[:, 0], 0.0, p["bound"])
            return [tuple(x) for x in turned(np.asarray(nominal), theta, 2 * np.pi * u[:, 1])]
        if self.kind == "attitude":
            theta = _haar_angles(u[:, 0], p["angle"]) if self.distribution == "uniform" else \
                _truncated(stats.maxwell(scale=p["sigma"]), u[:, 0], 0.0, p["bound"])
            axes = _sphere(u[:, 1], u[:, 2])
            BN = frames.mrp_to_dcm(np.asarray(nominal))
            return [tuple(frames.dcm_to_mrp(frames.prv(e, t) @ BN)) for e, t in
                    zip(axes, theta, strict=True)]
        if self.distribution == "uniform":
            return list(p["low"] + u[:, 0] * (p["high"] - p["low"]))
        mean = p.get("mean", nominal)
        lo, hi = (p["low"] - mean) / p["sigma"], (p["high"] - mean) / p["sigma"]
        return list(stats.truncnorm(lo, hi, loc=mean, scale=p["sigma"]).ppf(u[:, 0]))


def _truncated(dist: Any, u: np.ndarray, low: float, high: float) -> np.ndarray:
    """Inverse CDF of `dist` truncated to [low, high] at the uniform draws u."""
    a, b = dist.cdf(low), dist.cdf(high)
    return np.minimum(dist.ppf(a + u * (b - a)), high)


def _cap_angles(u: np.ndarray, angle: float) -> np.ndarray:
    """Angles from the nominal uniform over the cap of half-angle `angle` (area measure):
    1 - cos theta = 2 sin^2(theta/2) = u (1 - cos angle), solved without cancellation."""
    return np.minimum(2.0 * np.arcsin(math.sin(angle / 2.0) * np.sqrt(u)), angle)


def _theta_minus_sin(t: np.ndarray) -> np.ndarray:
    """t - sin t, by its series below 0.1 rad (no cancellation)."""
    t = np.asarray(t, dtype=float)
    t2 = t * t
    series = t * t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0)))
    return np.where(t < 0.1, series, t - np.sin(t))


def _haar_angles(u: np.ndarray, angle: float) -> np.ndarray:
    """Rotation angles of attitudes uniform (Haar measure) within `angle` of the nominal:
    density proportional to 1 - cos theta on [0, angle], CDF (theta - sin theta) /
    (angle - sin angle), inverted by bisection to the last bit."""
    target = u * _theta_minus_sin(np.array(angle))
    lo, hi = np.zeros_like(u), np.full_like(u, angle)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        below = _theta_minus_sin(mid) < target
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def _sphere(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit vectors uniform on the sphere (Archimedes: z uniform on [-1, 1])."""
    z = 2.0 * u - 1.0
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = 2.0 * np.pi * v
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def turned(n: np.ndarray, theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """The unit vectors at angle theta from the unit vector n, at azimuth phi about it:
    cos theta n + sin theta (cos phi e1 + sin phi e2), (e1, e2, n) right-handed."""
    n, _ = frames.unit(n)
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    e1, _ = frames.unit(np.cross(n, helper))
    e2 = np.cross(n, e1)
    return (np.cos(theta)[:, None] * n + np.sin(theta)[:, None] *
            (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2))


def _positive(x: float | None, where: str, key: str, upper: float = math.inf) -> float:
    if x is None:
        raise InputError(f"{where}.{key}", "missing")
    if not 0.0 < x <= upper:
        raise InputError(f"{where}.{key}", f"must be in (0, {upper:g}] rad, got {x!r}")
    return x


def parse_dispersion(d: Any, where: str, base: Scenario) -> Dispersion:
    """One `[[dispersion]]` table, checked against the base scenario (InputError naming the
    key: `dispersion[2].angle_deg`)."""
    if not isinstance(d, dict):
        raise InputError(where, f"expected a table, got {excerpt(d)}")
    field = d.get("field")
    m = re.fullmatch(_FIELD, field) if isinstance(field, str) else None
    if m is None:
        raise InputError(f"{where}.field", f"expected attitude, array.angle, array.sigma or "
                         f"requirements[i].body_B|inertial_N|K|theta, got {excerpt(field)}")
    distribution = d.get("distribution", "uniform")
    if distribution not in DISTRIBUTIONS:
        raise InputError(f"{where}.distribution", f"one of {', '.join(DISTRIBUTIONS)}, got "
                         f"{excerpt(distribution)}")
    i = None if m.group(2) is None else int(m.group(2))
    part = m.group(3) or field.split(".")[-1]
    if i is not None:
        if i >= len(base.requirements):
            raise InputError(f"{where}.field", f"{base.name} has {len(base.requirements)} "
                             "requirements")
        r = base.requirements[i]
        owner = {"K": ("power",), "theta": ("keep_in", "keep_out")}.get(part, KINDS)
        if r.kind not in owner:
            raise InputError(f"{where}.field", f"requirement {i} is {r.kind}: it has no "
                             f"{part}")
        if part == "body_B" and base.array is not None and r is base.power:
            raise InputError(f"{where}.field", "the drive axis cannot be dispersed: the "
                             "array's zero_B must stay perpendicular to it")
    elif field.startswith("array") and base.array is None:
        raise InputError(f"{where}.field", f"{base.name} has no array")
    elif field == "array.sigma" and base.array.sigma is None:  # type: ignore[union-attr]
        raise InputError(f"{where}.field", f"{base.name}'s array has no sigma (maximum power)")
    kind = "attitude" if field == "attitude" else (
        "direction" if part in ("body_B", "inertial_N") else "scalar")
    angle = kind != "scalar" or part != "K"
    keys = {"uniform": {"direction": ("angle",), "attitude": ("angle",),
                        "scalar": ("low", "high", "plus_minus")},
            "normal": {"direction": ("sigma", "bound"), "attitude": ("sigma", "bound"),
                       "scalar": ("sigma", "mean", "low", "high")}}[distribution][kind]
    allowed = _DISPERSION_KEYS | set(keys) | {f"{k}_deg" for k in keys if angle}
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise InputError(f"{where}.{unknown[0]}", f"unknown key for a {distribution} "
                         f"{kind} dispersion; allowed: {', '.join(sorted(allowed))}")
    given = {k: _number(d, k, where, angle) for k in keys}
    params = {k: v for k, v in given.items() if v is not None}
    if kind != "scalar":
        if distribution == "uniform":
            params["angle"] = _positive(given["angle"], where, "angle", math.pi)
        else:
            params["sigma"] = _positive(given["sigma"], where, "sigma")
            params["bound"] = _positive(given["bound"], where, "bound", math.pi) \
                if given["bound"] is not None else math.pi
        return Dispersion(field, kind, distribution, i, part, params)
    domain = _SCALAR_RANGE["K" if part == "K" else "theta" if part == "theta" else field]
    nominal = _nominal(base, i, part)
    if distribution == "uniform":
        if given["plus_minus"] is not None:
            if given["low"] is not None or given["high"] is not None:
                raise InputError(f"{where}.plus_minus", "give plus_minus or low and high")
            half = _positive(given["plus_minus"], where, "plus_minus")
            params = {"low": nominal - half, "high": nominal + half}
        elif given["low"] is None or given["high"] is None:
            raise InputError(f"{where}.{'high' if given['low'] is not None else 'low'}",
                             "missing (give low and high, or plus_minus)")
    else:
        params["sigma"] = _positive(given["sigma"], where, "sigma")
        params.setdefault("low", domain[0])
        params.setdefault("high", domain[1])
    if not domain[0] <= params["low"] < params["high"] <= domain[1]:
        key = "plus_minus" if given.get("plus_minus") is not None else (
            "high" if domain[0] <= params["low"] < params["high"] else "low")
        raise InputError(f"{where}.{key}", f"the range [{params['low']:.6g}, "
                         f"{params['high']:.6g}] must be non-empty and within [{domain[0]:g}, "
                         f"{domain[1]:g}] ({field}'s values)")
    return Dispersion(field, kind, distribution, i, part, params)


def _nominal(base: Scenario, i: int | None, part: str) -> Any:
    if part == "attitude":
        return base.sigma_BN
    if i is None:
        return getattr(base.array, part)
    return getattr(base.requirements[i], part)


def _applied(base: Scenario, d: Dispersion, value: Any) -> Scenario:
    if d.kind == "attitude":
        return replace(base, sigma_BN=value)
    if d.requirement is None:
        return replace(base, array=replace(base.array, **{d.part: float(value)}))
    reqs = list(base.requirements)
    v = float(value) if d.kind == "scalar" else value
    reqs[d.requirement] = replace(reqs[d.requirement], **{d.part: v})
    return replace(base, requirements=tuple(reqs))


@dataclass(frozen=True)
class Plan:
    """A dispersion file read: the base scenario, how many, the seed, the dispersions."""

    base: Scenario
    count: int
    seed: int
    dispersions: tuple[Dispersion, ...]

    def scenarios(self) -> list[Scenario]:
        """The `count` dispersed scenarios, `<base>-dNNNN` (index from 0, at least 4 digits)."""
        draws = [np.random.default_rng([self.seed, field_key(d.field)]).random(
            (self.count, _DRAWS)) for d in self.dispersions]
        values = [d.values(_nominal(self.base, d.requirement, d.part), u)
                  for d, u in zip(self.dispersions, draws, strict=True)]
        width = max(4, len(str(self.count - 1)))
        out = []
        for k in range(self.count):
            sc = self.base
            for d, v in zip(self.dispersions, values, strict=True):
                sc = _checked(_applied, sc, d, v[k])
            out.append(replace(sc, name=f"{self.base.name}-d{k:0{width}d}", notes=(
                f"dispersion {k} of {self.base.name} (seed {self.seed}): "
                f"{', '.join(d.field for d in self.dispersions)}")))
        return out


def field_key(field: str) -> int:
    """A field's part of its stream's seed: the first 8 bytes of the SHA-256 of its name."""
    import hashlib

    return int.from_bytes(hashlib.sha256(field.encode()).digest()[:8], "little")


def _checked(build: Callable[..., Scenario], *args: Any) -> Scenario:
    try:
        return build(*args)
    except InputError as err:
        raise InputError(f"dispersion.{err.field}", err.problem) from None


def _integer(d: dict[str, Any], key: str, low: int, high: int) -> int:
    x = d[key]
    if isinstance(x, bool) or not isinstance(x, int) or not low <= x <= high:
        raise InputError(key, f"expected an integer in [{low}, {high}], got {excerpt(x)}")
    return x


def plan(options: dict[str, Any]) -> Plan:
    """The Plan of a `disperse` campaign source's options (`options_from_file` gives them):
    scenario, count, seed and the dispersion tables."""
    unknown = sorted(set(options) - _FILE_KEYS)
    if unknown:
        raise InputError(unknown[0], f"unknown key; allowed: {', '.join(sorted(_FILE_KEYS))}")
    for key in ("scenario", "count", "dispersion"):
        if key not in options:
            raise InputError(key, "missing")
    base = Scenario.load(options["scenario"])
    tables = options["dispersion"]
    if not isinstance(tables, list) or not tables:
        raise InputError("dispersion", "expected one [[dispersion]] table or more")
    parsed = tuple(parse_dispersion(d, f"dispersion[{j}]", base) for j, d in enumerate(tables))
    fields = [d.field for d in parsed]
    twice = next((f for f in fields if fields.count(f) > 1), None)
    if twice:
        raise InputError(f"dispersion[{fields.index(twice, fields.index(twice) + 1)}].field",
                         f"{twice} is dispersed twice")
    seed = _integer(options, "seed", 0, 2**63 - 1) if "seed" in options else 0
    return Plan(base, _integer(options, "count", 1, MAX_COUNT), seed, parsed)


def options_from_text(text: str, folder: Path, seed: int | None = None) -> dict[str, Any]:
    """A dispersion file's TOML as campaign source options: its scenario as a campaign's
    manifest keeps it (a path relative to `folder` made absolute, or a built-in name), the
    seed defaulting to `seed`; checked by `plan`."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError("file", f"malformed TOML: {err}") from None
    if seed is not None:
        data.setdefault("seed", seed)
    return options_from_data(data, folder)


def options_from_data(data: dict[str, Any], folder: Path) -> dict[str, Any]:
    """The options of a dispersion file's content (or a spec file's `disperse` source): its
    scenario made a path relative to `folder`, or kept as a built-in name; checked by `plan`."""
    data = dict(data)
    if isinstance(data.get("scenario"), str):
        from comparisons.scenario import builtin_names as scenario_names

        data["scenario"] = source_name(relative(data["scenario"], folder, scenario_names()))
    plan(data)
    return data


def relative(name: str, folder: Path, builtins: list[str]) -> str | Path:
    """Where a file named in a file in `folder` is: `folder / name` (an absolute name stays
    itself), unless no such file exists and `name` is one of `builtins`."""
    path = folder / name
    return name if not path.exists() and name in builtins else path


BUILTIN = "data/dispersions"


def builtin_names() -> list[str]:
    """The dispersion files shipped in the package (comparisons/data/dispersions/)."""
    from importlib import resources

    folder = resources.files("comparisons").joinpath(BUILTIN)
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def builtin_text(name: str) -> str:
    """The text of a shipped dispersion file."""
    from importlib import resources

    if name not in builtin_names():
        raise InputError("disperse", f"no built-in dispersion file {name!r}; have "
                         f"{', '.join(builtin_names())}")
    return resources.files("comparisons").joinpath(f"{BUILTIN}/{name}.toml").read_text()


def options_from_file(source: str | Path, seed: int | None = None) -> dict[str, Any]:
    """`options_from_text` of a dispersion file, or of a shipped one by name."""
    from comparisons.userfiles import read_text

    path = Path(source)
    if not path.exists() and str(source) in builtin_names():
        return options_from_text(builtin_text(str(source)), Path.cwd(), seed)
    if path.suffix.lower() != ".toml" and not path.exists():
        raise InputError("disperse", f"{str(source)!r} is neither a .toml file nor a "
                         f"built-in dispersion file ({', '.join(builtin_names())})")
    try:
        return options_from_text(read_text(path, "disperse"), path.parent, seed)
    except InputError as err:
        if err.field == "disperse":
            raise
        raise InputError(f"{source}: {err.field}", err.problem) from None
