"""What a campaign is: its scenario sources, the solvers checked, the truth, the chunk size;
the built-in specs of `xcheck run`; the scenarios a spec stands for.

Rows of `<solver>/spaces` judge a candidate's solution spaces (arcs of psi, rad) against the
sampling oracle; the other rows judge its attitude against the truth solver.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

from comparisons.errors import InputError

SPACES_SUFFIX = "/spaces"


def row_solvers(solvers: Sequence[str], spaces: Sequence[str]) -> tuple[str, ...]:
    """The solver column of a scenario's rows: each candidate, then `<name>/spaces` for the
    candidates whose solution spaces are judged."""
    return tuple(solvers) + tuple(f"{name}{SPACES_SUFFIX}" for name in spaces)


NAME_MAX = 100
"""Characters of a campaign name at most (it names a folder)."""


def check_name(name: str) -> None:
    """InputError naming `name` unless it is a plain folder name: not empty, `.` or `..`, no
    path separator, no control or unpaired surrogate character, at most NAME_MAX characters."""
    if not isinstance(name, str) or name in ("", ".", ".."):
        raise InputError("name", f"campaign name {name!r} must be a folder name")
    bad = [ch for ch in name if ch in "/\\" or not ch.isprintable()]  # surrogates included
    if bad:
        raise InputError("name", f"campaign name {name[:40]!r} holds {bad[0]!r}; use letters, "
                         "digits, '-', '_' or '.'")
    if len(name) > NAME_MAX:
        raise InputError("name", f"campaign name is {len(name)} characters, at most {NAME_MAX}")


@dataclass(frozen=True)
class Source:
    """Where a campaign's scenarios come from.

    kind: `random` (options n, seed, family: `general`, `section3` or one of
    generators.ADVERSARIAL_FAMILIES, see generators.random_scenarios), `edge_cases` (option
    stride: every stride-th case of the library, default 1), `degenerate` (options n, seed:
    n scenarios of the singular-geometry library, comparisons.degenerate; n = 0: all of it),
    `bsk_grid` (Basilisk's unit-test grid), `two_vector` (options n, seed, degenerate: the
    two-vector problems of comparisons.peers.library), `figure2` (options n_beta, n_delta),
    `k_sweep` (options A, B, C, n: K evenly over [0, 1]), `files` (option paths: scenario
    files or built-in names), `inline` (option scenarios: scenario tables as a file holds
    them, e.g. one read from standard input) or `disperse` (options scenario, count, seed,
    dispersion: a dispersion file's content, comparisons.dispersions).

    Every source takes the option `frames` (with `frames_seed`): that many seeded random
    body and inertial frame variants of each of its scenarios (comparisons.variants), run
    right after it (`xcheck campaign --edge-cases` asks for EDGE_FRAMES of them). The option
    `ulps` (a list such as [1, -1, 2, -2]) adds each scenario's ulp neighbours: every
    component of every inertial vector and of the current attitude's MRP moved by that many
    units in the last place, one at a time (`ulp_neighbours`).
    """

    kind: str
    options: dict[str, Any] = field(default_factory=dict)


SOURCE_OPTIONS: dict[str, frozenset[str]] = {
    "random": frozenset({"n", "seed", "family"}),
    "edge_cases": frozenset({"stride"}),
    "degenerate": frozenset({"n", "seed"}),
    "bsk_grid": frozenset(),
    "two_vector": frozenset({"n", "seed", "degenerate"}),
    "figure2": frozenset({"n_beta", "n_delta"}),
    "k_sweep": frozenset({"A", "B", "C", "n"}),
    "files": frozenset({"paths"}),
    "inline": frozenset({"scenarios"}),
    "disperse": frozenset({"scenario", "count", "seed", "dispersion"}),
}
"""The options of each source kind, besides VARIANT_OPTIONS."""
VARIANT_OPTIONS = frozenset({"frames", "frames_seed", "ulps"})


def tolerance_names() -> tuple[str, ...]:
    """The verdict's tolerances a campaign may set (comparisons.scenario.Tolerances)."""
    from dataclasses import fields

    from comparisons.scenario import Tolerances

    return tuple(f.name for f in fields(Tolerances))


def check_tolerances(tolerances: dict[str, Any], where: str = "tolerances") -> dict[str, float]:
    """The campaign-wide tolerances as floats; InputError naming an unknown name or a value
    that is not a positive finite number."""
    from comparisons.scenario import Tolerances

    if not isinstance(tolerances, dict):
        raise InputError(where, f"expected a table of NAME = VALUE, got {tolerances!r}")
    names = tolerance_names()
    for name in tolerances:
        if name not in names:
            raise InputError(f"{where}.{name}", f"no such tolerance; have {', '.join(names)}")
    try:
        checked = Tolerances(**tolerances)
    except InputError as err:
        raise InputError(f"{where}.{err.field}", err.problem) from None
    return {name: getattr(checked, name) for name in sorted(tolerances)}


@dataclass(frozen=True)
class CampaignSpec:
    """A campaign: the scenario sources, the solvers checked, the truth, the chunk size, the
    campaign-wide tolerances.

    spaces: candidates whose solution spaces (arcs of psi per level) are also judged against
    the sampling oracle (verdict_spaces.judge_spaces), as extra rows named `<solver>/spaces`.
    tolerances: verdict tolerances (names of comparisons.scenario.Tolerances) set on every
    scenario of the campaign, over what its file says.
    """

    name: str
    sources: tuple[Source, ...]
    solvers: tuple[str, ...]
    truth: str = "oracle"
    chunk_size: int = 8
    spaces: tuple[str, ...] = ()
    tolerances: dict[str, float] = field(default_factory=dict)

    @property
    def row_solvers(self) -> tuple[str, ...]:
        """The solver column of the rows of each scenario."""
        return row_solvers(self.solvers, self.spaces)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form written to the manifest (`tolerances` only when some are set)."""
        out = json.loads(json.dumps(asdict(self)))
        if not self.tolerances:
            del out["tolerances"]
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CampaignSpec:
        """Inverse of `to_dict`."""
        try:
            sources = tuple(Source(s["kind"], dict(s.get("options", {}))) for s in data["sources"])
            return cls(
                name=str(data["name"]),
                sources=sources,
                solvers=tuple(data["solvers"]),
                truth=str(data.get("truth", "oracle")),
                chunk_size=int(data.get("chunk_size", 8)),
                spaces=tuple(data.get("spaces", ())),
                tolerances=dict(data.get("tolerances", {})),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError("spec", f"not a campaign spec ({exc})") from exc

    def validate(self) -> None:
        """Raise InputError naming the field if the spec cannot run."""
        check_name(self.name)
        if self.chunk_size < 1:
            raise InputError("chunk_size", f"must be >= 1, got {self.chunk_size}")
        if not self.sources:
            raise InputError("sources", "a campaign needs at least one scenario source")
        if not self.solvers:
            raise InputError("solvers", "a campaign needs at least one solver to check")
        if self.truth in self.solvers:
            raise InputError("solvers", f"the truth {self.truth!r} cannot also be a candidate")
        if not set(self.spaces) <= set(self.solvers):
            raise InputError("spaces", f"{self.spaces} must be among the solvers {self.solvers}")
        check_tolerances(self.tolerances)
        for i, src in enumerate(self.sources):
            if src.kind not in SOURCE_OPTIONS:
                raise InputError(f"sources[{i}].kind", f"unknown source kind {src.kind!r}; "
                                 f"have {', '.join(SOURCE_OPTIONS)}")
            allowed = SOURCE_OPTIONS[src.kind] | VARIANT_OPTIONS
            unknown = sorted(set(src.options) - allowed)
            if unknown:
                raise InputError(f"sources[{i}].{unknown[0]}", f"not an option of a "
                                 f"{src.kind} source; have {', '.join(sorted(allowed))}")


EDGE_FRAMES = 12
"""Generic-frame variants of every edge case of `xcheck campaign --edge-cases` unless --frames
says otherwise: the library writes its degeneracies
on coordinate axes, where round-off that a generic frame shows cancels exactly (with 4 frames
Basilisk's worst alignment fault on the library was 1.5e-4 rad, with 12 1.25e-2 rad)."""
RUN_EDGE_FRAMES = 4
"""Frame variants of the edge cases in `xcheck run` (its two-minute budget)."""


@dataclass(frozen=True)
class Frame:
    """Where a variant came from: the position of its base scenario in the campaign and the
    rotations of its body (Q_B) and inertial (Q_N) frames, row by row."""

    base: int
    Q_B: tuple[tuple[float, ...], ...]
    Q_N: tuple[tuple[float, ...], ...]


DEFAULT_RANDOM = 24
DEFAULT_SECTION3 = 16


def default_spec(n_random: int | None = None, seed: int = 0, n_section3: int | None = None,
                 name: str = "default") -> CampaignSpec:
    """The campaign of `xcheck run`: random scenarios of the general and the section3 family
    (the one Basilisk expresses) and the edge-case library; the analytic solver and Basilisk
    against the oracle, and the analytic solution spaces against the sampling oracle (sized
    to finish in under two minutes on 2 cores)."""
    n = DEFAULT_RANDOM if n_random is None else n_random
    n3 = DEFAULT_SECTION3 if n_section3 is None else n_section3
    sources = [Source("random", {"n": n, "seed": seed}) if n else None,
               Source("random", {"n": n3, "seed": seed, "family": "section3"}) if n3 else None,
               Source("edge_cases", {"frames": RUN_EDGE_FRAMES})]
    return CampaignSpec(name, tuple(s for s in sources if s is not None),
                        ("analytic", "basilisk"), spaces=("analytic",))


ACCEPTANCE_RANDOM = 2000
ACCEPTANCE_SECTION3 = 500
ACCEPTANCE_ADVERSARIAL = 400
"""Scenarios of each adversarial truth family (generators.ADVERSARIAL_FAMILIES) in the
acceptance campaign."""


def acceptance_spec(seed: int = 0) -> CampaignSpec:
    """The acceptance campaign: 2000 random scenarios, 500 of the section3 family, the
    edge-case library (with its generic-frame variants), the whole singular-geometry library
    (Basilisk's unit-test grid included) and 400 of each adversarial truth family, judged as
    `xcheck run` judges them."""
    from comparisons.generators import ADVERSARIAL_FAMILIES

    spec = default_spec(ACCEPTANCE_RANDOM, seed, ACCEPTANCE_SECTION3, name="acceptance")
    adversarial = tuple(Source("random", {"n": ACCEPTANCE_ADVERSARIAL, "seed": seed,
                                          "family": family}) for family in ADVERSARIAL_FAMILIES)
    return replace(spec, sources=(*spec.sources, Source("degenerate", {"n": 0, "seed": seed}),
                                  *adversarial))


def build_scenarios(spec: CampaignSpec) -> list[Any]:
    """The campaign's scenarios, source by source, deterministic for a given spec."""
    return build_campaign(spec)[0]


def build_campaign(spec: CampaignSpec) -> tuple[list[Any], list[Frame | None]]:
    """The campaign's scenarios, source by source, each followed by its frame variants, and
    per scenario the Frame it is a variant of (None for a scenario as its source wrote it)."""
    from comparisons import variants

    out: list[Any] = []
    frames: list[Frame | None] = []
    for i, src in enumerate(spec.sources):
        o = src.options
        try:
            n_frames = int(o.get("frames", 0))
            seed = int(o.get("frames_seed", 0))
        except (TypeError, ValueError):
            raise InputError(f"sources[{i}].frames", f"expected an integer, got {o!r}") from None
        if n_frames < 0:
            raise InputError(f"sources[{i}].frames", f"must be >= 0, got {n_frames}")
        try:
            ulps = tuple(int(k) for k in o.get("ulps", ()))
        except (TypeError, ValueError):
            raise InputError(f"sources[{i}].ulps", f"expected integers, got {o!r}") from None
        for s in _source_scenarios(i, src):
            frames.append(None)
            out.append(s)
            base = len(out) - 1
            for v in variants.frame_variants(s, n_frames, seed=seed + base):
                out.append(v.scenario)
                frames.append(Frame(base, _rows(v.Q_B), _rows(v.Q_N)))
            near = ulp_neighbours(s, ulps)
            out += near
            frames += [None] * len(near)
    if not out:
        raise InputError("sources", "the campaign has no scenarios")
    if spec.tolerances:
        out = [replace(s, tolerances=replace(s.tolerances, **spec.tolerances)) for s in out]
    return out, frames


def _nudged(values: tuple[float, ...], i: int, k: int) -> tuple[float, ...]:
    import numpy as np

    v = list(values)
    for _ in range(abs(k)):
        v[i] = float(np.nextafter(v[i], np.inf if k > 0 else -np.inf))
    return tuple(v)


def ulp_neighbours(s: Any, ulps: Sequence[int]) -> list[Any]:
    """The scenario with one component of one inertial vector, or of sigma_BN, moved by k
    units in the last place, for each k of `ulps` (named `NAME@ulpK-FIELD-I`); a vector whose
    norm leaves 1 by more than the Scenario keeps is renormalised on the way in."""
    out = []
    for k in ulps:
        for i in range(3):
            out.append(replace(s, name=f"{s.name}@ulp{k:+d}-sigma-{i}",
                               sigma_BN=_nudged(s.sigma_BN, i, k)))
            for j, r in enumerate(s.requirements):
                req = replace(r, inertial_N=_nudged(r.inertial_N, i, k))
                out.append(replace(s, name=f"{s.name}@ulp{k:+d}-req{j}-{i}", requirements=(
                    *s.requirements[:j], req, *s.requirements[j + 1 :])))
    return out


def _rows(Q: Any) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(float(x) for x in row) for row in Q)


def _source_scenarios(i: int, src: Source) -> list[Any]:
    from comparisons import degenerate, edge_cases, generators, scenario

    o = src.options
    out: list[Any] = []
    try:
        if src.kind == "random":
            out += generators.random_scenarios(int(o["n"]), seed=int(o.get("seed", 0)),
                                               family=str(o.get("family", "general")))
        elif src.kind == "edge_cases":
            out += edge_cases.library()[:: int(o.get("stride", 1))]
        elif src.kind == "degenerate":
            n = int(o.get("n", degenerate.DEFAULT_SIZE))
            out += degenerate.library(int(o.get("seed", 0)), n or None)
        elif src.kind == "bsk_grid":
            out += degenerate.bsk_grid()
        elif src.kind == "two_vector":
            from comparisons import peers

            out += peers.library(int(o["n"]), seed=int(o.get("seed", 0)),
                                 degenerate=bool(o.get("degenerate", True)))
        elif src.kind == "figure2":
            out += generators.figure2_grid(int(o["n_beta"]), int(o.get("n_delta",
                                                                      o["n_beta"])))
        elif src.kind == "k_sweep":
            K = [k / max(int(o["n"]) - 1, 1) for k in range(int(o["n"]))]
            out += generators.k_sweep(float(o["A"]), float(o["B"]), float(o["C"]), K)
        elif src.kind == "files":
            out += [scenario.Scenario.load(p) for p in o["paths"]]
        elif src.kind == "inline":
            for j, d in enumerate(o["scenarios"]):
                try:
                    out.append(scenario.from_dict(d))
                except InputError as err:
                    raise InputError(f"scenarios[{j}].{err.field}", err.problem) from None
        elif src.kind == "disperse":
            from comparisons import dispersions

            out += dispersions.plan({k: v for k, v in o.items()
                                     if k not in VARIANT_OPTIONS}).scenarios()
        else:
            raise InputError(f"sources[{i}].kind", f"unknown source kind {src.kind!r}")
    except InputError as err:
        if src.kind in ("inline", "disperse"):
            raise InputError(f"sources[{i}].{err.field}", err.problem) from None
        raise
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"sources[{i}]", f"bad options {o!r} for {src.kind} ({exc})") from None
    return out


# ------------------------------------------------------------------------- spec files

SPEC_KEYS = ("name", "solvers", "truth", "spaces", "chunk_size", "tolerances", "seed", "out",
             "sources")
"""The keys of a campaign spec file (TOML; docs/campaigns.md)."""
SEEDED = ("random", "degenerate", "two_vector", "disperse")
"""Source kinds whose `seed` defaults to the spec file's `seed` (as `--seed` sets it)."""


def _typed(data: dict[str, Any], key: str, kind: type, default: Any) -> Any:
    value = data.get(key, default)
    if isinstance(value, bool) or not isinstance(value, kind):
        raise InputError(key, f"expected {getattr(kind, '__name__', 'a value')}, got "
                         f"{value!r:.80}")
    return value


def _names(data: dict[str, Any], key: str, default: list[str]) -> tuple[str, ...]:
    value = _typed(data, key, list, default)
    if not all(isinstance(v, str) and v for v in value):
        raise InputError(key, f"expected a list of solver names, got {value!r:.80}")
    return tuple(value)


def _file_source(i: int, table: Any, folder: Any, seed: int) -> Source:
    """A `[[sources]]` table of a spec file as a Source: `kind` and its options side by side,
    paths relative to the spec file's folder, `seed` defaulting to the file's."""
    from comparisons import dispersions, scenario

    where = f"sources[{i}]"
    if not isinstance(table, dict) or not isinstance(table.get("kind"), str):
        raise InputError(f"{where}.kind", "each [[sources]] table needs a kind")
    options = {k: v for k, v in table.items() if k != "kind"}
    kind = table["kind"]
    if "frames" in options:
        options.setdefault("frames_seed", seed)
    if kind == "files":
        paths = options.get("paths")
        if not isinstance(paths, list) or not all(isinstance(p, str) for p in paths):
            raise InputError(f"{where}.paths", "expected a list of scenario files or names")
        options["paths"] = [scenario.source_name(dispersions.relative(
            p, folder, scenario.builtin_names())) for p in paths]
    elif kind == "disperse":
        try:
            found = _dispersion_options(options, folder, seed)
        except InputError as err:
            raise InputError(f"{where}.{err.field}", err.problem) from None
        options = {**found, **{k: options[k] for k in VARIANT_OPTIONS if k in options}}
    if kind in SEEDED:
        options.setdefault("seed", seed)
    return Source(kind, options)


def _dispersion_options(table: dict[str, Any], folder: Any, seed: int) -> dict[str, Any]:
    """A `disperse` source's options from its `[[sources]]` table: the dispersion file it
    names (`file`; its seed unless the table gives one) or the dispersion keys inline."""
    from comparisons import dispersions

    own = {k: v for k, v in table.items() if k not in VARIANT_OPTIONS}
    if "file" not in own:
        return dispersions.options_from_data({"seed": seed, **own}, folder)
    extra = sorted(set(own) - {"file", "seed"})
    if extra:
        raise InputError(extra[0], "give the dispersions in the file or in this table, not both")
    found = dispersions.options_from_file(dispersions.relative(
        own["file"], folder, dispersions.builtin_names()), seed)
    return {**found, **({"seed": own["seed"]} if "seed" in own else {})}


def spec_from_data(data: dict[str, Any], folder: Any) -> tuple[CampaignSpec, Any]:
    """A campaign spec file's content as (CampaignSpec, out folder or None); relative paths
    (scenario files, dispersion files, out) are relative to `folder`. Validated."""
    import os
    from pathlib import Path

    folder = Path(folder)
    unknown = sorted(set(data) - set(SPEC_KEYS))
    if unknown:
        raise InputError(unknown[0], f"unknown key; allowed: {', '.join(SPEC_KEYS)}")
    seed = _typed(data, "seed", int, 0)
    tables = _typed(data, "sources", list, [])
    spec = CampaignSpec(
        name=_typed(data, "name", str, "campaign"),
        sources=tuple(_file_source(i, t, folder, seed) for i, t in enumerate(tables)),
        solvers=_names(data, "solvers", ["analytic"]),
        truth=_typed(data, "truth", str, "oracle"),
        chunk_size=_typed(data, "chunk_size", int, 8),
        spaces=_names(data, "spaces", []),
        tolerances=check_tolerances(_typed(data, "tolerances", dict, {})),
    )
    spec.validate()
    out = data.get("out")
    if out is not None and not isinstance(out, str):
        raise InputError("out", f"expected a folder name, got {out!r:.80}")
    return spec, (Path(os.path.normpath(folder / out)) if out is not None else None)


def load_spec(path: Any) -> tuple[CampaignSpec, Any]:
    """spec_from_data of a campaign spec file (TOML); InputError fields name the file."""
    import tomllib
    from pathlib import Path

    from comparisons.userfiles import read_text

    path = Path(path)
    text = read_text(path, "spec")
    try:
        return spec_from_data(tomllib.loads(text), path.parent)
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"{path}", f"malformed TOML: {err}") from None
    except InputError as err:
        raise InputError(f"{path}: {err.field}", err.problem) from None
