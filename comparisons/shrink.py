"""Minimal reproducers: shrink a disagreeing scenario while the disagreement persists.

As a property-testing shrinker does, `shrink` tries simpler forms of the scenario, one edit
at a time in a fixed order, and keeps the first that still disagrees (the candidate's excess
over the truth, `excess`, at least `threshold`): fewer requirements, no
array, then rounder numbers (each vector's components, the current attitude's MRP, K and
theta rounded to 0, 1, 2, ... decimals; the current attitude also the identity). A pass over
all edits repeats until none is kept or `max_evals` scenarios were solved. Edits are solved
BATCH at a time; the result is deterministic for a given scenario, candidate and truth.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

from comparisons import scenario
from comparisons.errors import InputError
from comparisons.scenario import Scenario, dump

DECIMALS: tuple[int, ...] = (0, 1, 2, 3, 4, 6, 8)
"""Roundings tried, coarsest first."""
NO_ATTITUDE = math.pi
"""Excess of a candidate that gives no attitude where the truth does."""
MAX_EVALS = 120
BATCH = 8
"""Edits solved together; the first of a batch that keeps the disagreement is taken."""


def _rounded(values: tuple[float, ...], d: int) -> tuple[float, ...]:
    return tuple(round(v, d) + 0.0 for v in values)


def _with(s: Scenario, i: int, **changes: Any) -> Scenario:
    """s with requirement i changed."""
    reqs = s.requirements
    return replace(s, requirements=(*reqs[:i], replace(reqs[i], **changes), *reqs[i + 1 :]))


def edits(s: Scenario) -> Iterator[Scenario]:
    """Simpler forms of s, simplest first; those that do not form a valid scenario are
    skipped."""
    reqs = s.requirements
    tries: list[Any] = []
    if len(reqs) > 1:
        tries += [lambda i=i: replace(s, requirements=(*reqs[:i], *reqs[i + 1 :]))
                  for i in reversed(range(len(reqs)))]
    if s.array is not None:
        tries.append(lambda: replace(s, array=None))
    tries.append(lambda: replace(s, sigma_BN=(0.0, 0.0, 0.0)))
    for d in DECIMALS:
        tries.append(lambda d=d: replace(s, sigma_BN=_rounded(s.sigma_BN, d)))
        for i, r in enumerate(reqs):
            for f in ("body_B", "inertial_N"):
                tries.append(lambda i=i, r=r, f=f, d=d: _with(s, i, **{f: _rounded(getattr(r, f),
                                                                                   d)}))
            for f in ("K", "theta"):
                if getattr(r, f):
                    tries.append(lambda i=i, r=r, f=f, d=d: _with(s, i, **{f: round(getattr(r, f),
                                                                                      d)}))
        if s.array is not None:
            tries.append(lambda d=d: replace(s, array=replace(s.array, zero_B=_rounded(
                s.array.zero_B, d))))
    for make in tries:
        try:
            t = make()
        except (InputError, ValueError, ZeroDivisionError):
            continue
        if t != s:
            yield t


def _levels(m: dict[str, Any], scenario: Scenario) -> tuple[list[float], list[float]]:
    """Per level the value the verdict compares (rad for the alignment, else the violation)
    and its tolerance."""
    tol = scenario.tolerances
    out, tols = [], []
    for d in m["requirements"]:
        align = d["kind"] == "align"
        out.append(d["angle_rad"] if align else d["violation"])
        tols.append(tol.alignment_rad if align else tol.violation)
    return out, tols


def excess(scenario: Scenario, candidate: Any, truth: Any) -> tuple[float, str, int | None]:
    """(excess, verdict outcome, level): the candidate's amount worse than the truth at the
    first level where they differ beyond tolerance (0 if it is better there), else its
    largest sub-tolerance excess; NO_ATTITUDE when it gives no attitude; 0 when the truth
    fails or the candidate does not express the scenario. A truth that makes no claim of
    certification (certified None, as the analytic solver) is taken at its word."""
    from comparisons import verdict

    if truth.certified is None:
        truth = replace(truth, certified=True)
    m_c = verdict.solution_metrics(scenario, candidate)
    m_t = verdict.solution_metrics(scenario, truth)
    outcome = verdict.judge_metrics(scenario, candidate, truth, m_c, m_t).outcome
    if outcome == "solver_error":
        return NO_ATTITUDE, outcome, None
    if m_c is None or m_t is None or outcome in ("unsupported", "truth_uncertified"):
        return 0.0, outcome, None
    v_c, tols = _levels(m_c, scenario)
    v_t, _ = _levels(m_t, scenario)
    diffs = [c - t for c, t in zip(v_c, v_t, strict=True)]
    for k, (d, tol) in enumerate(zip(diffs, tols, strict=True)):
        if abs(d) > tol:
            return max(d, 0.0), outcome, k
    return max(0.0, *diffs), outcome, None


def excesses(scenarios: list[Scenario], candidate: str, truth: str) -> list[float]:
    """The candidate's excess over the truth on each scenario (`excess`)."""
    from comparisons.campaign.chunks import solve_safely

    truths = solve_safely(truth, scenarios)
    cands = solve_safely(candidate, scenarios)
    return [excess(s, c, t)[0] for s, c, t in zip(scenarios, cands, truths, strict=True)]


def shrink(s: Scenario, candidate: str, truth: str, threshold: float,
           max_evals: int = MAX_EVALS) -> tuple[Scenario, float, int]:
    """(the smallest form found, its excess, scenarios solved): edits kept while the excess
    stays >= threshold."""
    evals = 0
    best = None
    progress = True
    while progress and evals < max_evals:
        progress = False
        todo = list(edits(s))
        for i in range(0, len(todo), BATCH):
            batch = todo[i : i + BATCH][: max_evals - evals]
            if not batch:
                break
            evals += len(batch)
            kept = next(((t, e) for t, e in zip(batch, excesses(batch, candidate, truth),
                                               strict=True) if e >= threshold), None)
            if kept is not None:
                s, best = kept
                progress = True
                break
    return s, (best if best is not None else float("nan")), evals


def shrink_file(path: Path, candidate: str, truth: str, threshold: float | None = None,
                max_evals: int = MAX_EVALS) -> Path | None:
    """Shrink the scenario file at `path` and write `NAME.min.toml` beside it; threshold
    (default: half the file's own excess) is the excess that must persist. None when the
    file shows no disagreement to shrink."""
    s = scenario.load(path)
    (own,) = excesses([s], candidate, truth)
    if own <= 0.0:
        return None
    limit = own / 2 if threshold is None else threshold
    small, e, evals = shrink(s, candidate, truth, limit, max_evals)
    out = path.with_name(path.name.removesuffix(".toml") + ".min.toml")
    note = (f"shrunk from {path.name} ({evals} scenarios tried): {candidate} excess over "
            f"{truth} {e if e == e else own:.3g} (original {own:.3g})")
    dump(replace(small, name=f"{s.name}.min", notes="\n".join(x for x in (s.notes, note) if x)),
         out)
    return out
