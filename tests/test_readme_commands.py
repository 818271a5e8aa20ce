"""Every command of README.md runs and checks something: each is listed here (a README command
that is not fails `test_every_readme_command_is_listed`), run through `xcheck`'s entry point in
a fresh folder, and judged by its exit code and a property of its output.

A command runs as written unless its entry names a smaller equivalent and why. The general
rules of the equivalents:
- a command that runs chunks gets `--workers 0` (in this process): starting a pool of worker
  processes, each loading the kernels and the oracle, costs more than these sizes;
- sizes are cut to a few scenarios (`--random 2000` to `--random 4`, and so on); where the
  size is not an option (`xcheck run`'s campaigns, `xcheck regress`'s fixed campaign) the spec
  is replaced by a small one of the same sources and solvers (`small_specs`);
- `.venv/bin/xcheck` is `comparisons.cli.main` (the console script's target).
"""

from __future__ import annotations

import json
import re
import shlex
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from comparisons import campaign, cli, regress

ROOT = Path(__file__).resolve().parents[1]
XCHECK = ".venv/bin/xcheck"


def readme_commands(text: str) -> list[str]:
    """The commands of the ```bash blocks of a README: continuation lines joined, comments
    (also comment-only continuation lines) dropped, whitespace collapsed."""
    out = []
    for block in re.findall(r"```bash\n(.*?)```", text, flags=re.S):
        command = ""
        for line in block.splitlines():
            code = re.sub(r"(^|\s)#.*$", "", line).rstrip()
            if not code.strip():
                continue
            command += " " + code.rstrip("\\").strip()
            if not code.endswith("\\"):
                out.append(" ".join(command.split()))
                command = ""
    return out


@dataclass(frozen=True)
class Case:
    """How a README command is checked: `argv` (after `xcheck`; None: not run here, `why`
    says what covers it), `why` the equivalent's reason when argv differs from the README,
    and `check(code, out, folder)` on the exit code, stdout and the working folder."""

    argv: list[str] | None
    check: Callable[[int, str, Path], None] | None = None
    why: str = ""


def report_of(folder: Path, *sections: str) -> Callable[[int, str, Path], None]:
    """A check: exit 0 or 1 (verdicts), the campaign's report.md under `folder` holding the
    given section headings and a summary whose counts add up to its rows."""
    def check(code: int, out: str, cwd: Path) -> None:
        assert code in (0, 1), out
        summary = json.loads((cwd / folder / "summary.json").read_text())
        assert summary["rows"] == sum(s["rows"] for s in summary["solvers"].values())
        for s in summary["solvers"].values():
            assert sum(s["verdicts"].values()) == s["rows"]
        bad = sum(s["disagreements"] for s in summary["solvers"].values())
        assert f"{bad} disagreements" in out
        if sections:
            text = (cwd / folder / "report.md").read_text()
            for heading in sections:
                assert heading in text
    return check


def summary_of(folder: str, solvers: set[str]) -> Callable[[int, str, Path], None]:
    """A check: exit 0 or 1, `folder`'s summary with rows of exactly these solvers."""
    def check(code: int, out: str, cwd: Path) -> None:
        assert code in (0, 1), out
        summary = json.loads((cwd / "runs" / folder / "summary.json").read_text())
        assert set(summary["solvers"]) == solvers and summary["complete"]
    return check


def solved_text(code: int, out: str, cwd: Path) -> None:
    assert code == 0
    q = [float(x) for x in re.search(r"q_RN\s+\[([^\]]*)\]", out).group(1).split(",")]
    assert abs(sum(x * x for x in q) - 1.0) < 1e-12
    assert "requirement" in out and "NO" not in out.split("requirement", 1)[1]


def solved_json(code: int, out: str, cwd: Path) -> None:
    assert code == 0
    data = json.loads(out)
    assert data["schema_version"] >= 1 and data["scenario"] == "earth-antenna"
    assert abs(sum(x * x for x in data["q_RN"]) - 1.0) < 1e-12


def listed(code: int, out: str, cwd: Path) -> None:
    from comparisons.scenario import builtin_names

    assert code == 0
    assert [line.split()[0] for line in out.splitlines()] == list(builtin_names())


def searched(code: int, out: str, cwd: Path) -> None:
    assert code in (0, 1)
    folder = next((cwd / "runs").glob("search-*"))
    assert (folder / "convergence.png").read_bytes().startswith(b"\x89PNG")


def written(code: int, out: str, cwd: Path) -> None:
    """A check: exit 0 and every file of the `written: ...` line there and not empty."""
    assert code == 0, out
    paths = out.rsplit("written: ", 1)[1].splitlines()[0].split(", ")
    assert paths and all((cwd / p).stat().st_size > 0 for p in paths)


def drawn(code: int, out: str, cwd: Path) -> None:
    assert code == 0
    for n in (2, 4, 5):
        assert (cwd / "runs" / "figures" / f"figure{n}.png").read_bytes().startswith(b"\x89PNG")
        assert re.search(rf"figure {n}: .* \d+\.\d s, ", out)


def regressed(code: int, out: str, cwd: Path) -> None:
    assert code == 0, out
    assert "0 verdicts changed, 0 metrics drifted" in out


def regressed_json(code: int, out: str, cwd: Path) -> None:
    from comparisons import schemas

    doc = json.loads(out)
    schemas.validate("regress-output", doc)
    assert code == doc["exit_code"] == 0 and doc["spec_matches"] and not doc["updated"]


def updated(code: int, out: str, cwd: Path) -> None:
    assert code == 0 and "baseline rewritten" in out
    for name in (regress.BASELINE_FILE, regress.METRICS_FILE):
        assert json.loads((cwd / "baseline" / name).read_text())["spec"]


def followed(code: int, out: str, cwd: Path) -> None:
    assert code in (0, 1)
    folder = cwd / "runs" / "timeline-psyche-spiral"
    assert "## Timeline psyche-spiral" in (folder / "timeline.md").read_text()
    assert len((folder / "timeline.csv").read_text().splitlines()) == 122  # 121 steps
    assert re.search(r"(\d+) disagreements", out)
    assert code == (1 if int(re.search(r"(\d+) disagreements", out).group(1)) else 0)


SETUP = "bash .ci/setup"
W0 = ["--workers", "0"]
CASES: dict[str, Case] = {
    f"{SETUP} && {XCHECK} run": Case(
        None, why="`.ci/setup` builds the environment this test runs in (CI's `.ci/run` runs "
        "it first); its `xcheck run` is the `xcheck run` entry"),
    f"{SETUP} && .venv/bin/python -m pytest -n 2 -q": Case(
        None, why="the test suite, of which this test is part (CI runs it)"),
    f"{XCHECK} solve": Case(["solve"], solved_text),
    f"{XCHECK} scenarios": Case(["scenarios"], listed),
    f"{XCHECK} solve earth-antenna --json": Case(["solve", "earth-antenna", "--json"],
                                                  solved_json),
    f"{XCHECK} run": Case(
        ["run", *W0, "--no-peers", "--no-figures"],
        report_of(Path("runs/default"), "## Verdicts", "## Seconds per scenario"),
        "the default campaign's spec cut to 2 random, 2 Section 3 and every 25th edge "
        "case (small_specs); no peer campaign (tests/comparisons/test_peers_table.py runs "
        "`xcheck run` with it) and no figures (the `xcheck figures` entry draws them)"),
    f"{XCHECK} run --acceptance": Case(
        ["run", "--acceptance", *W0, "--no-peers", "--no-figures"],
        report_of(Path("runs/acceptance"), "## Verdicts"),
        "an hour or more: its spec cut to 2 random, 2 Section 3, every 25th edge case, 2 "
        "singular geometries and 2 of each adversarial family (small_specs); no peers, no "
        "figures, as in the `xcheck run` entry"),
    f"{XCHECK} campaign --name big --random 2000 --edge-cases --solver analytic --solver "
    "basilisk --spaces analytic --report": Case(
        ["campaign", "--name", "big", "--random", "4", "--solver", "analytic", "--solver",
         "basilisk", "--spaces", "analytic", "--report", *W0],
        report_of(Path("runs/big"), "## Verdicts"),
        "2000 random scenarios and 1625 edge cases: 4 random, no edge cases"),
    f"{XCHECK} campaign --name s3 --section3 500 --solver basilisk --solver analytic": Case(
        ["campaign", "--name", "s3", "--section3", "4", "--solver", "basilisk", "--solver",
         "analytic", *W0], summary_of("s3", {"basilisk", "analytic"}), "500 scenarios: 4"),
    f"{XCHECK} campaign --name bk --k-sweep 0.777 -1.112 -0.826 21 --solver "
    "basilisk:max_power_for_k": Case(
        ["campaign", "--name", "bk", "--k-sweep", "0.777", "-1.112", "-0.826", "5",
         "--solver", "basilisk:max_power_for_k", *W0],
        summary_of("bk", {"basilisk:max_power_for_k"}), "21 values of K: 5"),
    f"{XCHECK} campaign --name dg --degenerate 200 --edge-cases --frames 12 --ulps --solver "
    "analytic --solver basilisk": Case(
        ["campaign", "--name", "dg", "--degenerate", "1", "--frames", "1", "--ulps",
         "--solver", "analytic", "--solver", "basilisk", *W0],
        summary_of("dg", {"analytic", "basilisk"}),
        "200 singular geometries and the edge cases in 12 frames with their ulp neighbours "
        "(tens of thousands of scenarios): 1 singular geometry in 1 frame with its ulp "
        "neighbours"),
    f"{XCHECK} campaign --name adv --adversarial 100 --solver analytic": Case(
        ["campaign", "--name", "adv", "--adversarial", "1", "--solver", "analytic", *W0],
        summary_of("adv", {"analytic"}), "100 of each of 5 families: 1 of each"),
    f"{XCHECK} search --solver basilisk --budget-seconds 600 --seed 1": Case(
        ["search", "--solver", "basilisk", "--budget-evals", "5", "--population", "5",
         "--seed", "1", *W0], searched, "600 s of search: 5 evaluations of a population of 5 "
        "(its least)"),
    f"{XCHECK} campaign --name peers --two-vector 200 --solver orekit --solver "
    "basilisk-twobody --solver wahba-baseline --solver analytic --report": Case(
        ["campaign", "--name", "peers", "--two-vector", "1", "--solver", "orekit", "--solver",
         "basilisk-twobody", "--solver", "wahba-baseline", "--solver", "analytic",
         "--report", "--truth", "sampling", *W0],
        report_of(Path("runs/peers"), "## Side by side"),
        "200 random two-vector problems: 1, with the 25 degenerate ones, judged by the "
        "sampling oracle (the IPOPT oracle takes minutes on the degenerate ones)"),
    f"{XCHECK} experiment --wahba --random 40": Case(
        ["experiment", "--wahba", "--random", "2"], written,
        "40 scenarios per weight ratio: 2"),
    f"{XCHECK} campaign --name k --k-sweep 0.777 -1.112 -0.826 21 --dask local:2": Case(
        ["campaign", "--name", "k", "--k-sweep", "0.777", "-1.112", "-0.826", "3", "--dask",
         "local:1"], summary_of("k", {"analytic"}),
        "21 values of K on 2 workers: 3 on 1 worker (a second worker's start is all it adds)"),
    f"{XCHECK} cluster --workers 2 --address-file runs/cluster &": Case(
        None, why="started, on 1 worker and a free port, by the next entry, which runs on it"),
    f"{XCHECK} regress --dask runs/cluster": Case(
        ["regress", "--dask", "runs/cluster", "--baseline", "baseline"], regressed,
        "the regression campaign cut to every 25th edge case and 2 random (small_specs), "
        "against a baseline this test records first (`regress --update --baseline "
        "baseline`), on a cluster of 1 worker started as the README's previous line does"),
    f"{XCHECK} campaign --name mine --scenario my.toml --solver mypkg.mymod:solve --report":
        Case(["campaign", "--name", "mine", "--scenario", "my.toml", "--solver",
              "mypkg.mymod:solve", "--report", *W0],
             report_of(Path("runs/mine"), "## Verdicts"),
             "my.toml and mypkg.mymod are the user's: the test writes them (psyche-cruise "
             "from `xcheck scenarios`, a solver calling the analytic one)"),
    f"{XCHECK} figures": Case(
        ["figures", "--grid", "19", "--oracle-grid", "3", "--oracle-k", "3", *W0], drawn,
        "Figure 2 on 181 x 181 with the oracle on 13 x 13: 19 x 19 and 3 x 3; the oracle "
        "at 3 K in Figures 4 and 5"),
    f"{XCHECK} experiment --random 24": Case(
        ["experiment", "--random", "2", *W0], written, "24 scenarios: 2"),
    f"{XCHECK} regress": Case(
        ["regress", *W0, "--baseline", "baseline"], regressed,
        "the regression campaign cut to every 25th edge case and 2 random (small_specs), "
        "against a baseline this test records first; the committed baseline's own check is "
        "tests/comparisons/test_regress.py"),
    f"{XCHECK} regress --json": Case(
        ["regress", "--json", *W0, "--baseline", "baseline"], regressed_json,
        "the campaign and its baseline as in the `xcheck regress` entry"),
    f"{XCHECK} regress --update": Case(
        ["regress", "--update", *W0, "--baseline", "baseline"], updated,
        "into a folder of this test instead of the committed baseline; the campaign as in "
        "the `xcheck regress` entry"),
    f"{XCHECK} timeline psyche-spiral": Case(
        ["timeline", "psyche-spiral", "--oracle-stride", "40"], followed,
        "the oracle at every step (121 IPOPT solves): every 40th"),
}


def test_every_readme_command_is_listed():
    commands = readme_commands((ROOT / "README.md").read_text(encoding="utf-8"))
    assert len(commands) == len(set(commands))
    missing = [c for c in commands if c not in CASES]
    stale = [c for c in CASES if c not in commands]
    assert not missing, f"README commands this test does not run: {missing}"
    assert not stale, f"commands listed here that the README no longer has: {stale}"


def test_the_parser_reads_continuations_and_comments():
    text = "```bash\na --x \\\n    --y   # why\n                # more why\nb  # c\n```\n"
    assert readme_commands(text) == ["a --x --y", "b"]


def test_every_equivalent_says_why():
    for command, case in CASES.items():
        argv = shlex.split(command.removeprefix(XCHECK).strip())
        if case.argv != argv:
            assert case.why, f"{command}: runs differently and does not say why"


@pytest.fixture
def small_specs(monkeypatch: pytest.MonkeyPatch) -> None:
    """`xcheck run`'s, the acceptance and the regression campaigns with their sources and
    solvers but a few scenarios."""
    def cut(spec: campaign.CampaignSpec) -> campaign.CampaignSpec:
        sources = []
        for s in spec.sources:
            o = dict(s.options)
            if "n" in o:  # a degenerate source's n = 0 is the whole library
                o["n"] = min(int(o["n"]), 2) or 2
            if s.kind == "edge_cases":
                o["stride"] = 25
            o.pop("frames", None)
            sources.append(campaign.Source(s.kind, o))
        return campaign.CampaignSpec(spec.name, tuple(sources), spec.solvers, spec.truth,
                                     spec.chunk_size, spec.spaces)

    default, acceptance = campaign.default_spec, campaign.acceptance_spec
    monkeypatch.setattr(campaign, "default_spec", lambda *a, **k: cut(default(*a, **k)))
    monkeypatch.setattr(campaign, "acceptance_spec", lambda *a, **k: cut(acceptance(*a, **k)))
    monkeypatch.setattr(regress, "REGRESSION_SPEC", cut(regress.REGRESSION_SPEC))


def user_files(folder: Path) -> None:
    """my.toml and mypkg/mymod.py of the README's own-solver command."""
    from comparisons.scenario import builtin_text

    (folder / "my.toml").write_text(builtin_text("psyche-cruise"))
    (folder / "mypkg").mkdir()
    (folder / "mypkg" / "__init__.py").write_text("")
    (folder / "mypkg" / "mymod.py").write_text(
        "from comparisons.solvers import registry\n\n\n"
        "def solve(scenarios):\n"
        "    return registry.get('analytic').solve(scenarios)\n")


@pytest.mark.parametrize("command", [c for c, case in CASES.items() if case.argv is not None])
def test_readme_command(command: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                        capsys: pytest.CaptureFixture[str], small_specs: Any) -> None:
    case = CASES[command]
    monkeypatch.chdir(tmp_path)
    if "regress" in command and "--update" not in command:
        assert cli.main(["regress", "--update", *W0, "--baseline", "baseline"]) == 0
    if "mypkg" in command:
        user_files(tmp_path)
        monkeypatch.syspath_prepend(str(tmp_path))
        monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    capsys.readouterr()
    if "--dask" in case.argv and "runs/cluster" in case.argv:
        from tests.comparisons.test_cli import cluster_command

        with cluster_command(tmp_path, "--workers", "1") as (_, address):
            (tmp_path / "runs").mkdir(exist_ok=True)
            (tmp_path / "runs" / "cluster").write_text(Path(address).read_text())
            code = cli.main(case.argv)
    else:
        code = cli.main(case.argv)
    assert case.check is not None
    case.check(code, capsys.readouterr().out, tmp_path)
