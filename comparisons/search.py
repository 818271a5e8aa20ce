"""Adversarial search: the scenario of a family where a candidate is worst against the truth.

A point x of the unit cube [0, 1]^DIM is a scenario (`scenario_of`): the alignment h1_B on
hR1_N, a power requirement (drive axis a_B, Sun s_N, bound K) with its array, optionally one
keep-in or keep-out cone, in either priority order, written in body and inertial frames
Q_B, Q_N. The dependent vectors sit at an angle eps = pi/2 * 10^(-17 t) from a signed target
(a_B from +-h1_B, s_N from +-hR1_N, the current attitude's h1 from +-hR1_N, the cone's axes
from +-h1_B and +-hR1_N or +-s_N) with eps = 0 exactly past t = 16.5/17, so that the
singular geometry of comparisons.degenerate and every offset down to the last bit are
reachable; K is free, zero, or 10^(-17 t) past a tangency of Eq. 31. The `section3` family is
the problem Basilisk's modules express (K = 0, the cone about the Sun).

The objective is the candidate's excess over the truth (comparisons.shrink.excess): at the
first level where they differ beyond the tolerance, the candidate's amount worse (rad for the
alignment, cosine units otherwise; 0 when the candidate is better there); without such a
level, the largest sub-tolerance excess (a gradient for the optimiser); pi when the candidate
gives no attitude.
scipy's differential evolution (method `de`) or a seeded (mu + lambda) evolutionary loop
(method `evolution`, `_evolve`) maximises it, started from a population of which half is
pinned singular geometry (every exponent at an exact pin or an ulp-scale offset) and half
random draws (`initial_population`), each generation's population evaluated in chunks through
comparisons.campaign.executors.map_chunks (in process, the pool, or Dask). docs/search.md
compares the two at equal budgets.

A run folder holds `log.jsonl` (a header with the schema version, the code version and the
configuration, then one line per evaluation: x, excess, outcome, level), `worst/` (the worst
scenarios as reproducer TOML files, with their shrunk `.min.toml`), `convergence.png` and
`summary.json`. The optimiser is deterministic for a seed; re-running the same command replays
it, taking evaluations already in the log from the log, and continues.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution
from scipy.spatial.transform import Rotation

from comparisons import frames, variants, versions
from comparisons.errors import InputError
from comparisons.scenario import ArrayGeometry, Requirement, Scenario
from comparisons.shrink import excess

SCHEMA_VERSION = 1
LOG = "log.jsonl"
DIM = 34
"""Coordinates of a search point (see `scenario_of`)."""
EXPONENT_SPAN = 17.0
"""t in [0, 1] puts a vector pi/2 * 10^(-17 t) rad from its target: 90 deg down to 1e-17 rad."""
EXACT_FROM = 16.5 / EXPONENT_SPAN
"""t past this: the vector on its target exactly."""
FAMILIES = ("general", "section3")
METHODS = ("de", "evolution")
"""Optimisers: scipy's differential evolution, or `_evolve`."""
EXPONENTS = (9, 12, 15, 19, 22, 25)
"""Coordinates that are offset exponents (1.0: exactly on the target)."""
WORST_KEPT = 5
SHRINK_EVALS = 16
"""Scenarios the shrinker may solve per worst scenario of a search."""


@dataclass(frozen=True)
class SearchConfig:
    """What a search is: the candidate, the truth, the family, the seed, the budget and the
    optimiser's population; a re-run resumes only into the same configuration (the budget
    may grow)."""

    candidate: str
    truth: str = "oracle"
    family: str = "general"
    seed: int = 0
    population: int = 32
    chunk_size: int = 8
    method: str = "de"

    def validate(self) -> None:
        """Raise InputError naming the field if the search cannot run."""
        if self.family not in FAMILIES:
            raise InputError("family", f"expected one of {FAMILIES}, got {self.family!r}")
        if self.method not in METHODS:
            raise InputError("method", f"expected one of {METHODS}, got {self.method!r}")
        if self.population < 5:
            raise InputError("population", f"must be >= 5, got {self.population}")
        if self.chunk_size < 1:
            raise InputError("chunk_size", f"must be >= 1, got {self.chunk_size}")
        if self.truth == self.candidate:
            raise InputError("truth", "the truth cannot also be the candidate")


# ------------------------------------------------------------------------ the parametrisation


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _direction(z: float, lon: float) -> np.ndarray:
    """A unit vector from z = 2u - 1 and the longitude 2 pi v (uniform on the sphere)."""
    z = 2.0 * z - 1.0
    r = math.sqrt(max(0.0, 1.0 - z * z))
    return np.array([r * math.cos(2 * math.pi * lon), r * math.sin(2 * math.pi * lon), z])


def _rotation(u: Sequence[float]) -> np.ndarray:
    """A rotation matrix from three uniforms (Shoemake's uniform quaternion)."""
    u1, u2, u3 = (min(max(float(x), 0.0), 1.0) for x in u)
    a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
    q = [a * math.sin(2 * math.pi * u2), a * math.cos(2 * math.pi * u2),
         b * math.sin(2 * math.pi * u3), b * math.cos(2 * math.pi * u3)]
    return Rotation.from_quat(q).as_matrix()


def offset_angle(t: float) -> float:
    """The angle from the target, rad: pi/2 * 10^(-17 t), 0 past EXACT_FROM."""
    return 0.0 if t >= EXACT_FROM else 0.5 * math.pi * 10.0 ** (-EXPONENT_SPAN * t)


def _near(target: np.ndarray, sign: float, t: float, phi: float) -> np.ndarray:
    """+-target tilted by offset_angle(t) toward the direction at angle 2 pi phi about it
    (the same floats as the target when the angle is 0)."""
    v = np.array(target if sign < 0.5 else -target, dtype=float)
    eps = offset_angle(t)
    if eps == 0.0:
        return v
    e1 = _unit(np.cross(v, [1.0, 0.0, 0.0] if abs(v[0]) < 0.9 else [0.0, 1.0, 0.0]))
    e2 = np.cross(v, e1)
    p = math.cos(2 * math.pi * phi) * e1 + math.sin(2 * math.pi * phi) * e2
    return _unit(math.cos(eps) * v + math.sin(eps) * p)


def _circle_range(u_B: np.ndarray, v_N: np.ndarray, h1_B: np.ndarray, hR1_N: np.ndarray
                  ) -> tuple[float, float]:
    """(min, max) of u_B . RN v_N over the attitudes with h1 on hR1."""
    beta = frames.vector_angle(u_B, h1_B)
    delta = frames.vector_angle(v_N, hR1_N)
    return math.cos(beta + delta), math.cos(beta - delta)


def _bound_K(x: np.ndarray, a_B: np.ndarray, s_N: np.ndarray, h1_B: np.ndarray,
             hR1_N: np.ndarray) -> float:
    """K from x[17:20]: free (x[18]), zero, or 10^(-17 x[19]) past (x[18] < 0.5: below) the
    upper or the lower tangency of Eq. 31."""
    mode, u, t = x[17], x[18], x[19]
    if mode < 0.25:
        return float(u)
    if mode < 0.5:
        return 0.0
    lo, hi = _circle_range(a_B, s_N, h1_B, hR1_N)
    K = abs(hi if mode < 0.75 else lo)
    step = 0.0 if t >= EXACT_FROM else 10.0 ** (-EXPONENT_SPAN * t)
    return min(max(K + (step if u >= 0.5 else -step), 0.0), 1.0)


def scenario_of(x: Sequence[float], family: str = "general", name: str = "search") -> Scenario:
    """The scenario at point x of [0, 1]^DIM.

    x[0] order (power first from 0.5); x[1:3] h1_B, x[3:5] hR1_N; x[5:8] a base attitude;
    x[8:11] its h1 turned near +-hR1_N (sign, exponent, direction); x[11:14] a_B near +-h1_B;
    x[14:17] s_N near +-hR1_N; x[17:20] K; x[20] the cone (none below 0.5, keep-out below 0.75,
    else keep-in); x[21:24] its body axis near +-h1_B; x[24:27] its inertial axis near +-hR1_N
    (x[27] < 0.5) or +-s_N; x[27] also its half-angle; x[28:31] Q_B, x[31:34] Q_N.
    In the section3 family K = 0 and the cone's inertial axis is exactly +-s_N.
    """
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    if x.shape != (DIM,):
        raise InputError("x", f"expected {DIM} coordinates, got {x.shape}")
    h1_B, hR1_N = _direction(x[1], x[2]), _direction(x[3], x[4])
    BN = _turned(_rotation(x[5:8]), h1_B, _near(hR1_N, x[8], x[9], x[10]))
    a_B = _near(h1_B, x[11], x[12], x[13])
    s_N = _near(hR1_N, x[14], x[15], x[16])
    K = 0.0 if family == "section3" else _bound_K(x, a_B, s_N, h1_B, hR1_N)
    reqs = [Requirement("align", tuple(h1_B), tuple(hR1_N), name="h1"),
            Requirement("power", tuple(a_B), tuple(s_N), K=K, name="array")]
    if x[0] >= 0.5:
        reqs.reverse()
    if x[20] >= 0.5:
        c_B = _near(h1_B, x[21], x[22], x[23])
        if family == "section3":
            c_N = s_N if x[24] < 0.5 else -s_N
        else:
            c_N = _near(hR1_N if x[27] < 0.5 else s_N, x[24], x[25], x[26])
        theta = float(min(max(math.pi * x[27], 1e-3), math.pi - 1e-3))
        kind = "keep_out" if x[20] < 0.75 else "keep_in"
        reqs.append(Requirement(kind, tuple(c_B), tuple(c_N), theta=theta, name="cone"))
    zero_B = _unit(np.cross(a_B, _perpendicular_to(a_B)))
    base = Scenario(name, tuple(float(v) for v in frames.dcm_to_mrp(BN)), tuple(reqs),
                    array=ArrayGeometry(tuple(float(v) for v in zero_B)),
                    notes=f"adversarial search point ({family} family)")
    return variants.rotate_scenario(base, _rotation(x[28:31]), _rotation(x[31:34]))


def _turned(BN0: np.ndarray, h1_B: np.ndarray, h1_N: np.ndarray) -> np.ndarray:
    """BN0 turned by the smallest rotation that points its h1 at h1_N (as is when parallel
    or anti-parallel already)."""
    x = BN0 @ h1_N
    axis = np.cross(h1_B, x)
    n = np.linalg.norm(axis)
    return frames.prv(axis / n, frames.vector_angle(h1_B, x)) @ BN0 if n > 0.0 else BN0


def _perpendicular_to(v: np.ndarray) -> np.ndarray:
    return np.array([1.0, 0.0, 0.0]) if abs(v[0]) < 0.9 else np.array([0.0, 1.0, 0.0])


def initial_population(n: int, seed: int) -> np.ndarray:
    """n starting points: the first half pinned singular geometry (each exponent exactly on
    its target or 1e-16 to 1e-14 rad off, K at a tangency or zero), the rest uniform draws."""
    rng = np.random.default_rng([seed, 1])
    pop = rng.uniform(size=(n, DIM))
    pinned = pop[: n // 2]
    for j in (9, 12, 15, 22, 25):
        t = rng.choice([1.0, 16.0 / EXPONENT_SPAN, 15.0 / EXPONENT_SPAN, 14.0 / EXPONENT_SPAN],
                       size=len(pinned))
        pinned[:, j] = np.where(rng.uniform(size=len(pinned)) < 0.7, t, pinned[:, j])
    pinned[:, 17] = rng.choice([0.3, 0.6, 0.9], size=len(pinned))
    pinned[:, 19] = rng.choice([1.0, 15.0 / EXPONENT_SPAN, 12.0 / EXPONENT_SPAN],
                               size=len(pinned))
    return pop


# ------------------------------------------------------------------------------ the objective


@dataclass(frozen=True)
class EvalTask:
    """A chunk of search points for a worker (plain data, picklable)."""

    candidate: str
    truth: str
    family: str
    points: tuple[tuple[float, ...], ...]


def evaluate_points(task: EvalTask) -> list[dict[str, Any]]:
    """Solve the chunk's scenarios with the truth and the candidate; per point its excess,
    the verdict outcome and the level."""
    from comparisons.campaign.chunks import solve_safely

    scenarios = [scenario_of(x, task.family) for x in task.points]
    truths = solve_safely(task.truth, scenarios)
    candidates = solve_safely(task.candidate, scenarios)
    rows = []
    for x, sc, c, t in zip(task.points, scenarios, candidates, truths, strict=True):
        e, outcome, level = excess(sc, c, t)
        rows.append({"x": list(x), "excess": e, "outcome": outcome, "level": level})
    return rows


# ----------------------------------------------------------------------------- the log


def point_key(x: Sequence[float]) -> str:
    """A point's key in the log: a hash of its coordinates' exact bits."""
    return hashlib.sha1(np.asarray(x, dtype=float).tobytes()).hexdigest()[:16]


def read_log(path: Path, config: SearchConfig) -> list[dict[str, Any]]:
    """The evaluations of a previous run of the same configuration (a torn last line is
    dropped); InputError if the folder holds another search."""
    if not path.exists():
        return []
    lines = path.read_text().splitlines()
    try:
        header = json.loads(lines[0])
    except (IndexError, json.JSONDecodeError):
        return []
    logged = {"method": "de", **(header.get("config") or {})}  # logs from before `method`
    if logged != asdict(config) or header.get("schema_version") != SCHEMA_VERSION:
        raise InputError("out", f"{path} holds another search ({header.get('config')}); "
                         "use --fresh or another --name")
    out = []
    for line in lines[1:]:
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            break
    return out


def _append(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    with path.open("a") as fh:
        for r in rows:
            fh.write(json.dumps(r) + "\n")
        fh.flush()


# ----------------------------------------------------------------------------- the search


@dataclass
class SearchResult:
    """What a search leaves behind: every evaluation in order, and where."""

    directory: Path
    evaluations: list[dict[str, Any]]
    complete: bool

    def best_curve(self) -> np.ndarray:
        """The best excess after each evaluation."""
        return np.maximum.accumulate([e["excess"] for e in self.evaluations])

    def worst(self, k: int = WORST_KEPT) -> list[dict[str, Any]]:
        """The k evaluations of largest excess, distinct points, worst first."""
        seen, out = set(), []
        for e in sorted(self.evaluations, key=lambda e: -e["excess"]):
            if e["key"] not in seen and e["excess"] > 0.0:
                seen.add(e["key"])
                out.append(e)
        return out[:k]


class _Budget(Exception):
    """Raised inside the objective when the budget is spent (differential_evolution stops)."""


def run_search(config: SearchConfig, directory: Path, *, budget_evals: int | None = None,
               budget_seconds: float | None = None, workers: int | None = None,
               dask: str | None = None,
               on_generation: Callable[[int, float], None] | None = None) -> SearchResult:
    """Maximise the candidate's excess with the configured method until the budget is spent
    (evaluations, new seconds, or both; the one reached first); resume from the log."""
    config.validate()
    if budget_evals is None and budget_seconds is None:
        raise InputError("budget", "give --budget-evals N or --budget-seconds S")
    from comparisons.campaign.chunks import solver_by_name
    from comparisons.campaign.executors import map_chunks

    for name in (config.truth, config.candidate):
        solver_by_name(name)  # unknown names fail before any work
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / LOG
    logged = read_log(path, config)
    if not logged:
        path.write_text(json.dumps({"schema_version": SCHEMA_VERSION,
                                    "code": versions.code_version(),
                                    "config": asdict(config)}) + "\n")
    cache = {e["key"]: e for e in logged}
    logged_keys = set(cache)
    done: list[dict[str, Any]] = []
    start = time.monotonic()

    def spent() -> bool:
        over_evals = budget_evals is not None and len(done) >= budget_evals
        over_time = budget_seconds is not None and time.monotonic() - start >= budget_seconds
        return over_evals or over_time

    def objective(X: np.ndarray) -> np.ndarray:
        points = [tuple(float(v) for v in col) for col in np.atleast_2d(X.T)]
        if budget_evals is not None:
            points = points[: max(0, budget_evals - len(done))]
        keys = [point_key(p) for p in points]
        todo = [p for p, k in zip(points, keys, strict=True) if k not in cache]
        chunks = [EvalTask(config.candidate, config.truth, config.family,
                           tuple(todo[i : i + config.chunk_size]))
                  for i in range(0, len(todo), config.chunk_size)]
        for _, rows in map_chunks(evaluate_points, chunks, workers=workers, dask=dask):
            fresh = [{**r, "key": point_key(r["x"])} for r in rows]
            cache.update((r["key"], r) for r in fresh)
        new = list(dict.fromkeys(k for k in keys if k not in logged_keys))
        _append(path, [{**cache[k], "eval": len(logged_keys) + i} for i, k in enumerate(new)])
        logged_keys.update(new)
        done.extend(cache[k] for k in keys)
        if len(points) < X.shape[1] or spent():
            raise _Budget
        return np.array([-cache[k]["excess"] for k in keys])

    def callback(*_: Any) -> bool:
        if on_generation is not None:
            on_generation(len(done), max((e["excess"] for e in done), default=0.0))
        return spent()

    init = initial_population(config.population, config.seed)
    try:
        if config.method == "evolution":
            _evolve(objective, init, config.seed, callback)
        else:
            differential_evolution(objective, [(0.0, 1.0)] * DIM, init=init, seed=config.seed,
                                   vectorized=True, updating="deferred", maxiter=10**6,
                                   tol=0.0, atol=-1.0, polish=False, mutation=(0.5, 1.0),
                                   recombination=0.7, callback=callback)
    except _Budget:  # atol < 0: never "converged", only the budget stops the optimiser
        pass
    result = SearchResult(directory, done, True)
    write_outputs(result, config)
    return result


def _evolve(objective: Callable[[np.ndarray], np.ndarray], init: np.ndarray, seed: int,
            callback: Callable[[], bool]) -> None:
    """A seeded (mu + lambda) evolutionary loop minimising objective (vectorised: columns are
    points) until it raises _Budget or callback() says stop: each generation, as many children
    as the population, each a copy of one of the best quarter with one coordinate (and about
    one more) moved by a Gaussian step of log-uniform size 1e-4 to 0.3, and a moved offset
    exponent snapped onto its target (1.0) with probability 0.3; the best of parents and
    children survive (ties: the older)."""
    rng = np.random.default_rng([seed, 2])
    pop, n = init.copy(), len(init)
    fit = objective(pop.T)
    while not callback():
        parents = pop[np.argsort(fit, kind="stable")[: max(2, n // 4)]]
        kids = parents[rng.integers(len(parents), size=n)]
        moved = rng.uniform(size=kids.shape) < 1.0 / DIM
        moved[np.arange(n), rng.integers(DIM, size=n)] = True
        step = 10.0 ** rng.uniform(-4.0, -0.5, size=(n, 1)) * rng.normal(size=kids.shape)
        kids = np.where(moved, np.clip(kids + step, 0.0, 1.0), kids)
        snap = moved[:, EXPONENTS] & (rng.uniform(size=(n, len(EXPONENTS))) < 0.3)
        kids[:, EXPONENTS] = np.where(snap, 1.0, kids[:, EXPONENTS])
        pop, fit = np.concatenate([pop, kids]), np.concatenate([fit, objective(kids.T)])
        keep = np.argsort(fit, kind="stable")[:n]
        pop, fit = pop[keep], fit[keep]


def write_outputs(result: SearchResult, config: SearchConfig) -> None:
    """The worst scenarios as reproducers (and their shrunk forms), the convergence plot and
    summary.json."""
    from comparisons import shrink
    from comparisons.scenario import dump

    folder = result.directory / "worst"
    folder.mkdir(exist_ok=True)
    worst = []
    for rank, e in enumerate(result.worst()):
        s = scenario_of(e["x"], config.family, name=f"search-{config.seed}-{rank}")
        s = replace(s, notes=f"{s.notes}; {config.candidate} against {config.truth}: "
                             f"excess {e['excess']:.3g} ({e['outcome']}, level {e['level']})")
        path = folder / f"{s.name}.toml"
        dump(s, path)
        small = shrink.shrink_file(path, config.candidate, config.truth,
                                   threshold=e["excess"] / 2, max_evals=SHRINK_EVALS)
        worst.append({"file": str(path.relative_to(result.directory)),
                      "shrunk": str(small.relative_to(result.directory)) if small else None,
                      **{k: e[k] for k in ("excess", "outcome", "level", "eval", "key")
                         if k in e}})
    plot_convergence(result, result.directory / "convergence.png",
                     f"{config.candidate} against {config.truth}, seed {config.seed}")
    curve = result.best_curve()
    summary = {"schema_version": SCHEMA_VERSION, "code": versions.code_version(),
               "config": asdict(config), "evaluations": len(result.evaluations),
               "best_excess": float(curve[-1]) if len(curve) else 0.0,
               "first_reached": {f"{t:g}": _first_at(curve, t) for t in (1e-8, 1e-6, 1e-4,
                                                                            1e-3, 1e-2)},
               "worst": worst}
    (result.directory / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")


def _first_at(curve: np.ndarray, level: float) -> int | None:
    hits = np.flatnonzero(curve >= level)
    return int(hits[0]) + 1 if hits.size else None


def plot_convergence(result: SearchResult, path: Path, title: str) -> None:
    """The best excess against evaluations, log y (zeros drawn at 1e-17)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curve = result.best_curve()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogy(np.arange(1, len(curve) + 1), np.maximum(curve, 1e-17), lw=1.5)
    ax.scatter(np.arange(1, len(curve) + 1),
               np.maximum([e["excess"] for e in result.evaluations], 1e-17), s=3, c="0.6")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("excess over the truth (rad or cosine)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
