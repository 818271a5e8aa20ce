"""What a campaign is: its scenario sources, the solvers checked, the truth, the chunk size;
the built-in specs of `xcheck run`; the scenarios a spec stands for.

Rows of `<solver>/spaces` judge a candidate's solution spaces (arcs of psi, rad) against the
sampling oracle; the other rows judge its attitude against the truth solver.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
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

    kind: `random` (options n, seed, family: `general` or `section3`, see
    generators.random_scenarios), `edge_cases` (option stride: every stride-th case of
    the library, default 1), `figure2` (options n_beta, n_delta), `k_sweep` (options A, B,
    C, n: K evenly over [0, 1]) or `files` (option paths).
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
               Source("edge_cases")]
    return CampaignSpec(name, tuple(s for s in sources if s is not None),
                        ("analytic", "basilisk"), spaces=("analytic",))


ACCEPTANCE_RANDOM = 2000
ACCEPTANCE_SECTION3 = 500


def acceptance_spec(seed: int = 0) -> CampaignSpec:
    """The acceptance campaign: 2000 random scenarios, 500 of the section3 family
    and the edge-case library, judged as `xcheck run` judges them."""
    return default_spec(ACCEPTANCE_RANDOM, seed, ACCEPTANCE_SECTION3, name="acceptance")


def build_scenarios(spec: CampaignSpec) -> list[Any]:
    """The campaign's scenarios, source by source, deterministic for a given spec."""
    from comparisons import edge_cases, generators, scenario

    out: list[Any] = []
    for i, src in enumerate(spec.sources):
        o = src.options
        try:
            if src.kind == "random":
                out += generators.random_scenarios(int(o["n"]), seed=int(o.get("seed", 0)),
                                                   family=str(o.get("family", "general")))
            elif src.kind == "edge_cases":
                out += edge_cases.library()[:: int(o.get("stride", 1))]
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
        except (KeyError, TypeError) as exc:
            raise InputError(f"sources[{i}]", f"bad options {o!r} for {src.kind} ({exc})") from None
    if not out:
        raise InputError("sources", "the campaign has no scenarios")
    return out
