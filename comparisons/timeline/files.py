"""Timelines from files: CSV samples, TOML (samples inline, a CSV beside it, or a generator
with parameters), and the built-in timelines (`psyche_spiral`, `gimbal_sweep` and the TOML
files of comparisons/data/timelines).
"""

from __future__ import annotations

import csv
import io
import math
import tomllib
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from comparisons.errors import InputError
from comparisons.scenario import (
    MAX_FILE_BYTES,
    ArrayGeometry,
    Requirement,
    Scenario,
    builtin,
)
from comparisons.scenario import from_dict as scenario_from_dict
from comparisons.timeline.model import (
    SLEW_THRESHOLD,
    Gimbal,
    Timeline,
    check_angles,
    check_base,
    check_threshold,
    complex_step_profile,
    rotate,
    sample_times,
    sampled_timeline,
    sun_signs,
)


def _psyche_base() -> Scenario:
    return builtin("psyche-cruise")


def psyche_spiral(n: int = 121, days: float = 60.0, *, base: Scenario | None = None,
                  slew_threshold: float = SLEW_THRESHOLD) -> Timeline:
    """A Psyche-like spiral cruise: n samples over `days` (t in s).

    The heliocentric longitude advances 2 pi per 500 days (the Sun turns about 43 deg over 60
    days, 3 deg out of the plane); thrust is along-track tilted by a(t) = -25 + 12 sin(2 pi t
    / 40 d) deg towards the anti-Sun line and b(t) (0 to 20 deg) out of plane; the gimbal
    (axes B x then y, nominal +z) makes a momentum-dumping wobble of 2 and 1.5 deg
    (periods 5 and 7 days). Base: the psyche-cruise example (arrays within 5 deg, radiator
    kept 70 deg off the Sun).
    """
    base = _psyche_base() if base is None else base
    check_base(base)
    day, deg = 86400.0, math.pi / 180.0
    gimbal = Gimbal(base.requirements[0].body_B, (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    g1, g2, h0 = (np.asarray(x) for x in (gimbal.axis1_B, gimbal.axis2_B, gimbal.nominal_B))

    def vectors(t: Any) -> tuple[Any, Any, Any]:
        lam = 0.3 + 2.0 * np.pi * t / (500.0 * day)
        r_hat = np.stack([np.cos(lam), np.sin(lam), 0.0 * lam], -1)
        along = np.stack([-np.sin(lam), np.cos(lam), 0.0 * lam], -1)
        z = np.stack([0.0 * lam, 0.0 * lam, 1.0 + 0.0 * lam], -1)
        s = -r_hat + math.tan(math.radians(3.0)) * z
        a = deg * (-25.0 + 12.0 * np.sin(2.0 * np.pi * t / (40.0 * day)))
        b = 20.0 * deg * t / (days * day)
        hR = (np.cos(a)[..., None] * along
              + np.sin(a)[..., None] * (np.cos(b)[..., None] * r_hat + np.sin(b)[..., None] * z))
        th1 = 2.0 * deg * np.sin(2.0 * np.pi * t / (5.0 * day))
        th2 = 1.5 * deg * np.cos(2.0 * np.pi * t / (7.0 * day))
        h1 = rotate(g1, th1, rotate(g2, th2, h0 + 0.0 * r_hat))
        return hR, h1, s

    t = sample_times(n, days, "days") * day
    return Timeline("psyche-spiral", base, t, complex_step_profile(vectors),
                    sun_signs(base), check_threshold(slew_threshold), gimbal, None,
                    "Psyche-like spiral cruise, slowly turning thrust and Sun, gimbal wobble")


def gimbal_sweep(n: int = 201, seconds: float = 200.0, *, delta: float = math.radians(20.0),
                 sweep: float = math.radians(40.0), K: float = 0.0,
                 radiator_B: tuple[float, float, float] | None = None,
                 radiator_theta: float = math.radians(150.0),
                 slew_threshold: float = SLEW_THRESHOLD) -> Timeline:
    """A gimbal sweep across the beta = pi/2 line of the paper's Figure 2 (t in s).

    Thrust axis h1_B = Rot(x_B, theta1) z_B with theta1 = -sweep cos(pi t / seconds); drive
    axis a = y_B, so beta = angle(a, h1) = pi/2 + theta1 (rad) sweeps pi/2 -+ sweep. The
    request hR1_N = z_N is fixed, the Sun at angle delta from it, s_N = (sin delta cos 30 deg,
    sin delta sin 30 deg, cos delta). Eq. (23): two max-power solutions exactly while
    |beta - pi/2| <= delta (with sweep > delta: a split, then a merge). Base attitude identity,
    array zero direction z_B. Requirements (align, power K), and with `radiator_B` a third:
    that body axis kept out of a cone of half-angle radiator_theta (rad) about the Sun.
    """
    if not 0.0 <= delta <= math.pi:
        raise InputError("delta", f"must be in [0, pi] rad, got {delta!r}")
    phi = math.radians(30.0)
    s0 = (math.sin(delta) * math.cos(phi), math.sin(delta) * math.sin(phi), math.cos(delta))
    reqs = [Requirement("align", (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), name="thrust"),
            Requirement("power", (0.0, 1.0, 0.0), s0, K=K, name="arrays")]
    if radiator_B is not None:
        reqs.append(Requirement("keep_out", tuple(radiator_B), s0, theta=radiator_theta,
                                name="radiator"))
    base = Scenario("gimbal-sweep", (0.0, 0.0, 0.0), tuple(reqs),
                    ArrayGeometry((0.0, 0.0, 1.0), 0.0))
    gimbal = Gimbal((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))

    def vectors(t: Any) -> tuple[Any, Any, Any]:
        th1 = -sweep * np.cos(np.pi * t / seconds)
        one = 1.0 + 0.0 * th1
        h1 = np.stack([0.0 * th1, -np.sin(th1), np.cos(th1)], -1)
        return (np.stack([0.0 * one, 0.0 * one, one], -1), h1,
                np.stack([s0[0] * one, s0[1] * one, s0[2] * one], -1))

    t = sample_times(n, seconds, "seconds")
    return Timeline("gimbal-sweep", base, t, complex_step_profile(vectors),
                    sun_signs(base), check_threshold(slew_threshold), gimbal, None,
                    f"gimbal sweep of beta across pi/2, delta = {math.degrees(delta):.6g} deg")


GENERATORS: dict[str, Callable[..., Timeline]] = {"psyche_spiral": psyche_spiral,
                                                  "gimbal_sweep": gimbal_sweep}
"""Built-in generators by the name used in timeline files (`generator = "..."`)."""
_GROUPS = {"hR1_N": ("hR1_N_x", "hR1_N_y", "hR1_N_z"), "h1_B": ("h1_B_x", "h1_B_y", "h1_B_z"),
           "s_N": ("s_N_x", "s_N_y", "s_N_z"), "gimbal": ("gimbal1", "gimbal2"),
           "gimbal_deg": ("gimbal1_deg", "gimbal2_deg")}
CSV_COLUMNS = ("t", *(c for cols in _GROUPS.values() for c in cols))
"""Columns a timeline CSV may have: t (s, required), hR1_N_{x,y,z} (N), h1_B_{x,y,z} (B),
gimbal1, gimbal2 (rad) or gimbal1_deg, gimbal2_deg, s_N_{x,y,z} (N); a group is all or none."""
_TIMELINE_KEYS = {"generator", "parameters", "csv", "t", "hR1_N", "h1_B", "s_N",
                  "gimbal_angles", "gimbal_angles_deg", "gimbal", "slew_threshold",
                  "slew_threshold_deg"}


def read_csv(text: str) -> dict[str, np.ndarray]:
    """The columns of a timeline CSV (header row, then one row per time) by group:
    {"t": (n,), "hR1_N": (n, 3), ...}; gimbal angles in rad under "gimbal_angles"."""
    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise InputError("csv", "empty file")
    header = [c.strip() for c in rows[0]]
    unknown = [c for c in header if c not in CSV_COLUMNS]
    if unknown:
        raise InputError("csv.columns", f"unknown column {unknown[0]!r}; allowed: "
                         f"{', '.join(CSV_COLUMNS)}")
    if len(set(header)) != len(header):
        raise InputError("csv.columns", "a column appears twice")
    if "t" not in header:
        raise InputError("csv.columns", "missing the time column t (s)")
    data = np.empty((len(rows) - 1, len(header)))
    for i, r in enumerate(rows[1:]):
        if len(r) != len(header):
            raise InputError(f"csv.row[{i}]", f"line {i + 2} has {len(r)} values, the header "
                             f"{len(header)}")
        for j, c in enumerate(r):
            try:
                data[i, j] = float(c)
            except ValueError:
                raise InputError(f"csv.{header[j]}[{i}]", f"line {i + 2}: not a number: "
                                 f"{c!r}") from None
    col = {c: data[:, j] for j, c in enumerate(header)}
    if "gimbal1" in col and "gimbal1_deg" in col:
        raise InputError("csv.columns", "give gimbal angles in rad or in deg, not both")
    out = {"t": col["t"]}
    for group, cols in _GROUPS.items():
        present = [c for c in cols if c in col]
        if present and len(present) != len(cols):
            missing = sorted(set(cols) - set(present))
            raise InputError("csv.columns", f"group {group} needs {', '.join(cols)}; missing "
                             f"{', '.join(missing)}")
        if present:
            v = np.stack([col[c] for c in cols], -1)
            if group == "gimbal_deg":
                out["gimbal_angles"] = np.radians(v)
            elif group == "gimbal":
                out["gimbal_angles"] = v
            else:
                out[group] = v
    return out


def _gimbal(d: Any, base: Scenario) -> Gimbal:
    if not isinstance(d, dict):
        raise InputError("timeline.gimbal", "expected a table with axis1_B, axis2_B")
    unknown = sorted(set(d) - {"axis1_B", "axis2_B"})
    if unknown:
        raise InputError(f"timeline.gimbal.{unknown[0]}", "unknown key; allowed: axis1_B, "
                         "axis2_B (the nominal thrust axis is the alignment's body_B)")
    return Gimbal(base.requirements[0].body_B, d.get("axis1_B", (1.0, 0.0, 0.0)),
                  d.get("axis2_B", (0.0, 1.0, 0.0)))


def from_dict(data: Any, folder: Path | None = None) -> Timeline:
    """A Timeline from a timeline document: a scenario document (the base, optional with a
    generator) plus a [timeline] table (keys in docs/timeline.md)."""
    if not isinstance(data, dict):
        raise InputError("file", "expected a table")
    data = dict(data)
    tl = data.pop("timeline", None)
    if not isinstance(tl, dict):
        raise InputError("timeline", "missing [timeline] table")
    unknown = sorted(set(tl) - _TIMELINE_KEYS)
    if unknown:
        raise InputError(f"timeline.{unknown[0]}", f"unknown key; allowed: "
                         f"{', '.join(sorted(_TIMELINE_KEYS))}")
    threshold = tl.get("slew_threshold", SLEW_THRESHOLD)
    if "slew_threshold_deg" in tl:
        threshold = math.radians(tl["slew_threshold_deg"]) if isinstance(
            tl["slew_threshold_deg"], int | float) else tl["slew_threshold_deg"]
    if "generator" in tl:
        return _generated(tl, data, check_threshold(threshold))
    base = scenario_from_dict(data)
    name = data.get("name", base.name)
    source: dict[str, Any] = {}
    if "csv" in tl:
        inline = sorted(set(tl) & {"t", "hR1_N", "h1_B", "s_N", "gimbal_angles",
                                   "gimbal_angles_deg"})
        if inline:
            raise InputError(f"timeline.{inline[0]}", "give samples in the csv file or inline, "
                             "not both")
        source = read_csv(_read_text(Path(folder or ".") / str(tl["csv"]), "timeline.csv"))
    else:
        if "t" not in tl:
            raise InputError("timeline.t", "missing (sample times, s) or give csv = FILE")
        source = {k: tl[k] for k in ("t", "hR1_N", "h1_B", "s_N") if k in tl}
        if "gimbal_angles" in tl and "gimbal_angles_deg" in tl:
            raise InputError("timeline.gimbal_angles", "give rad or deg, not both")
        if "gimbal_angles" in tl:
            source["gimbal_angles"] = tl["gimbal_angles"]
        if "gimbal_angles_deg" in tl:
            deg = tl["gimbal_angles_deg"]
            source["gimbal_angles"] = np.radians(check_angles(
                deg, len(deg) if isinstance(deg, list) else -1, "timeline.gimbal_angles_deg"))
    gimbal = None
    if "gimbal_angles" in source:
        gimbal = _gimbal(tl.get("gimbal", {}), base)
    elif "gimbal" in tl:
        raise InputError("timeline.gimbal", "gimbal geometry without gimbal angles")
    return _prefixed_timeline(lambda: sampled_timeline(
        name, base, source["t"], hR1_N=source.get("hR1_N"), h1_B=source.get("h1_B"),
        s_N=source.get("s_N"), gimbal=gimbal, angles=source.get("gimbal_angles"),
        slew_threshold=threshold, notes=data.get("notes", "")))


def _prefixed_timeline(build: Callable[[], Timeline]) -> Timeline:
    try:
        return build()
    except InputError as err:
        if err.field.startswith(("timeline", "csv", "slew")):
            raise
        raise InputError(f"timeline.{err.field}", err.problem) from None


def _generated(tl: dict[str, Any], data: dict[str, Any], threshold: float) -> Timeline:
    """A generator's timeline: [timeline.parameters] are its keyword arguments (`*_deg` keys
    in degrees); psyche_spiral takes the file's scenario keys, if any, as its base."""
    name = tl["generator"]
    if name not in GENERATORS:
        raise InputError("timeline.generator", f"unknown generator {name!r}; have "
                         f"{', '.join(GENERATORS)}")
    params = tl.get("parameters", {})
    if not isinstance(params, dict):
        raise InputError("timeline.parameters", "expected a table")
    for k, v in params.items():
        if k.endswith("_deg") and (isinstance(v, bool) or not isinstance(v, int | float)):
            raise InputError(f"timeline.parameters.{k}", f"expected a number, got {v!r}")
    params = {k.removesuffix("_deg"): math.radians(v) if k.endswith("_deg") else v
              for k, v in params.items()}
    scenario_keys = sorted(set(data) - {"name", "notes"})
    if scenario_keys and name == "psyche_spiral":
        params["base"] = scenario_from_dict(data)
    elif scenario_keys:
        raise InputError(scenario_keys[0], f"{name} builds its own scenario; remove the "
                         "scenario keys")
    try:
        return GENERATORS[name](slew_threshold=threshold, **params)
    except TypeError as err:
        raise InputError("timeline.parameters", str(err)) from None


def _read_text(path: Path, field_name: str) -> str:
    try:
        size = path.stat().st_size
        if size > 20 * MAX_FILE_BYTES:
            raise InputError(field_name, f"{path} is {size} bytes, the limit is "
                             f"{20 * MAX_FILE_BYTES}")
        return path.read_bytes().decode("utf-8")
    except OSError as err:
        raise InputError(field_name, f"cannot read {path}: {err.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(field_name, f"{path} is not UTF-8 text") from None


def loads_toml(text: str, folder: Path | None = None) -> Timeline:
    """A Timeline from TOML text (a csv = FILE is relative to `folder`)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError("file", f"malformed TOML: {err}") from None
    return from_dict(data, folder)


_BUILTIN = "data/timelines"


def builtin_names() -> list[str]:
    """Names of the built-in timelines (files in comparisons/data/timelines/)."""
    folder = resources.files("comparisons").joinpath(_BUILTIN)
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load(path: str | Path) -> Timeline:
    """A timeline file (.toml, a scenario plus [timeline]; or a bare .csv with the base
    scenario psyche-cruise), or a built-in timeline by name."""
    path = Path(path)
    if not path.exists() and str(path) in builtin_names():
        path = Path(str(resources.files("comparisons").joinpath(f"{_BUILTIN}/{path}.toml")))
    suffix = path.suffix.lower()
    if suffix == ".csv":
        s = read_csv(_read_text(path, "path"))
        return sampled_timeline(path.stem, _psyche_base(), s["t"], hR1_N=s.get("hR1_N"),
                                h1_B=s.get("h1_B"), s_N=s.get("s_N"))
    if suffix != ".toml":
        raise InputError("path", f"timeline files end in .toml or .csv (or name a built-in: "
                         f"{', '.join(builtin_names())}), got {path.name!r}")
    return loads_toml(_read_text(path, "path"), path.parent)
