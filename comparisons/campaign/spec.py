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
    `k_sweep` (options A, B, C, n: K evenly over [0, 1]) or `files` (option paths).

    Every source takes the option `frames` (with `frames_seed`): that many seeded random
    body and inertial frame variants of each of its scenarios (comparisons.variants), run
    right after it (`xcheck campaign --edge-cases` asks for EDGE_FRAMES of them). The option
    `ulps` (a list such as [1, -1, 2, -2]) adds each scenario's ulp neighbours: every
    component of every inertial vector and of the current attitude's MRP moved by that many
    units in the last place, one at a time (`ulp_neighbours`).
    """

    kind: str
    options: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class CampaignSpec:
    """A campaign: the scenario sources, the solvers checked, the truth, the chunk size.

    spaces: candidates whose solution spaces (arcs of psi per level) are also judged against
    the sampling oracle (verdict_spaces.judge_spaces), as extra rows named `<solver>/spaces`.
    """

    name: str
    sources: tuple[Source, ...]
    solvers: tuple[str, ...]
    truth: str = "oracle"
    chunk_size: int = 8
    spaces: tuple[str, ...] = ()

    @property
    def row_solvers(self) -> tuple[str, ...]:
        """The solver column of the rows of each scenario."""
        return row_solvers(self.solvers, self.spaces)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form written to the manifest."""
        return json.loads(json.dumps(asdict(self)))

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
        else:
            raise InputError(f"sources[{i}].kind", f"unknown source kind {src.kind!r}")
    except InputError:
        raise
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"sources[{i}]", f"bad options {o!r} for {src.kind} ({exc})") from None
    return out
