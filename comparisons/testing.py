"""Checking your own solver in your own test suite (pytest), against the oracle.

`check_against_truth` runs a small campaign in this process and raises AssertionError whose
text lists the worst disagreements, each with its reproducer file, when the candidate
disagrees with the truth or supports none of the scenarios (a check of nothing is a failure).
Installed with attref-xcheck, this module is a pytest plugin (entry point `xcheck` in
`pytest11`) that provides the `xcheck_campaign` fixture: the same check, its campaign folder
under the test's `tmp_path`, which pytest keeps after a failure so that the reproducers stay.
docs/testing-in-your-ci.md has an example to copy.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import pytest

WORST_SHOWN = 5
"""Disagreements listed in the assertion text, worst first."""


def scenario_sources(scenarios: Iterable[Any], folder: Path) -> list[str]:
    """The campaign's `files` paths for scenarios given as paths, built-in names or Scenario
    objects (written as canonical TOML into folder)."""
    from comparisons.scenario import Scenario, dump, source_name

    paths = []
    for i, item in enumerate(scenarios):
        if isinstance(item, Scenario):
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / f"{i:05d}-{item.name}.toml"
            dump(item, path)
            paths.append(str(path))
        else:
            paths.append(source_name(item))
    return paths


def failure_text(result: Any, solver: str, truth: str, worst: int = WORST_SHOWN) -> str | None:
    """Why a campaign result fails the check (None: it passes): the disagreements counted,
    the worst ones, each with its verdict and reproducer path; or that nothing was checked."""
    from comparisons.campaign import worst_first

    mine = [r for r in result.records if r["solver"] == solver]
    bad = sorted((r for r in mine if r["disagreement"]), key=worst_first)
    where = f"(campaign folder {result.directory})"
    if not bad:
        if mine and all(r["verdict"]["outcome"] == "unsupported" for r in mine):
            reason = mine[0]["message"] or mine[0]["verdict"]["reason"]
            return (f"{solver} supports none of the {len(mine)} scenarios, so nothing was "
                    f"checked: {reason} {where}")
        return None
    reproducers = result.summary.get("reproducers", {})
    lines = [f"{solver} disagrees with {truth} on {len(bad)} of {len(mine)} scenarios {where}; "
             f"worst first:"]
    for r in bad[:worst]:
        v = r["verdict"]
        at = f" at {v['level_name']}" if v.get("level_name") else ""
        by = f" by {v['amount']:.3g}" if isinstance(v.get("amount"), int | float) else ""
        reason = " ".join(str(v.get("reason") or r.get("message", "")).split())
        lines.append(f"  {r['scenario']}: {v['outcome']}{at}{by}: {reason}")
        path = reproducers.get(f"{r['scenario']}|{solver}")
        if path:
            lines.append(f"    reproducer: {result.directory / path}")
    if len(bad) > worst:
        lines.append(f"  ... and {len(bad) - worst} more in {result.directory / 'summary.json'}")
    return "\n".join(lines)


def check_against_truth(
    scenarios: Sequence[Any],
    solver: str = "analytic",
    folder: Path | str = Path("xcheck-campaign"),
    *,
    truth: str = "oracle",
    worst: int = WORST_SHOWN,
) -> Any:
    """Run `solver` (a registered name or module:function) on scenarios (paths, built-in
    names or Scenario objects) against `truth`, in this process, into folder; return the
    CampaignResult, or raise AssertionError listing the worst disagreements.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     result = check_against_truth(["psyche-cruise"], "analytic", folder,
    ...                                  truth="sampling")
    >>> result.summary["solvers"]["analytic"]["verdicts"]
    {'agree': 1}
    """
    from comparisons.campaign import CampaignSpec, Source, run_campaign

    folder = Path(folder)
    paths = scenario_sources(scenarios, folder / "inputs")
    spec = CampaignSpec("check", (Source("files", {"paths": paths}),), (solver,), truth)
    result = run_campaign(spec, folder / "campaign", workers=0)
    text = failure_text(result, solver, truth, worst)
    if text is not None:
        raise AssertionError(text)
    return result


@pytest.fixture
def xcheck_campaign(tmp_path: Path) -> Callable[..., Any]:
    """check_against_truth with its campaign folder in the test's tmp_path:
    `xcheck_campaign(scenarios, solver="analytic", truth="oracle")`."""

    def check(scenarios: Sequence[Any], solver: str = "analytic", **options: Any) -> Any:
        __tracebackhide__ = True
        try:
            return check_against_truth(scenarios, solver, tmp_path / "xcheck", **options)
        except AssertionError as err:
            pytest.fail(str(err), pytrace=False)

    return check
