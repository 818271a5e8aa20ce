"""Hostile input files (the corpus of `hostile.py`, built at test time in tmp_path) through
`scenario.load` and through the CLI as a user runs it: `xcheck solve FILE` and
`xcheck campaign --scenario FILE`, each with a time limit (a FIFO must not hang it) and an
address-space limit (/dev/zero must not fill memory). A refused file gives exit 2 and one
line on stderr naming the field; an accepted one solves (exit 0); nothing gives a traceback.

Every case runs the CLI in a process of its own forked from this one (`cli.main` with fresh
stdout and stderr as a new interpreter has them: UTF-8, strict and backslashreplace; the
default warning filters), so that the corpus costs the work, not 200 interpreter starts; a
sample of the cases runs as real `python -m comparisons.cli` processes too. The accepted
files run in one campaign together (its contract is per row); each refused file needs a
campaign of its own, since a campaign stops at the first bad file.
"""

from __future__ import annotations

import io
import json
import multiprocessing
import multiprocessing.connection
import os
import resource
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hostile import BASE, CASES, Refused, build, variant
from reliability_helpers import ROOT
from scipy.spatial.transform import Rotation

from comparisons import cli, scenario
from comparisons.errors import InputError

TIME_LIMIT = 300.0
"""Seconds after which a CLI run counts as hung (far above the second or so it takes)."""
MEMORY_LIMIT = 3 * 2**30 // 2
"""Address space of each CLI process, bytes (a campaign of the oracle needs under 1 GiB)."""
CONCURRENCY = 2
REFUSED = sorted(c for c, (_, want) in CASES.items() if want is not None)
ACCEPTED = sorted(c for c, (_, want) in CASES.items() if want is None)
REAL_PROCESSES = ["fifo-toml", "dev-zero-link", "symlink-loop", "txt-link-to-toml",
                  "name-lone-high-surrogate", "json-duplicate-K", "body-150000-components",
                  "missing-not-utf8", "file-name-not-utf8", "q-1e200"]
"""Cases also run as real interpreter processes (argv as bytes, the interpreter's streams)."""
Outcome = tuple[int, str, str]


def limit_memory(above_current: bool = False) -> None:
    """Cap the address space at MEMORY_LIMIT, or (in a forked child, which inherits whatever
    the test process has mapped: a JVM of an earlier Orekit test reserves gigabytes) at
    MEMORY_LIMIT above what is mapped now, so that growth is bounded either way."""
    limit = MEMORY_LIMIT
    if above_current:
        pages = int(Path("/proc/self/statm").read_text().split()[0])
        limit += pages * resource.getpagesize()
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def decode(data: bytes) -> str:
    return data.decode("utf-8", "backslashreplace")


def _forked_main(argv: list[str], out: int, err: int) -> None:
    """In the forked child: the streams and warning filters of a new interpreter, the memory
    limit, then the CLI; its exit code is the process's, an escaping exception a traceback."""
    limit_memory(above_current=True)
    os.dup2(out, 1)
    os.dup2(err, 2)
    sys.stdout = io.TextIOWrapper(io.FileIO(1, "w", closefd=False), encoding="utf-8")
    sys.stderr = io.TextIOWrapper(io.FileIO(2, "w", closefd=False), encoding="utf-8",
                                  errors="backslashreplace", line_buffering=True)
    warnings.resetwarnings()
    for category in (DeprecationWarning, PendingDeprecationWarning, ImportWarning,
                     ResourceWarning):
        warnings.simplefilter("ignore", category)
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    except BaseException:
        sys.excepthook(*sys.exc_info())
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


class Forked:
    """The CLI with `argv` in a process forked from this one (from the main thread, so that
    no lock of another thread is held in the child); its output in temporary files."""

    def __init__(self, argv: list[str | bytes]) -> None:
        self.argv = [os.fsdecode(a) for a in argv]
        self.out, self.err = tempfile.TemporaryFile(), tempfile.TemporaryFile()
        self.child = multiprocessing.get_context("fork").Process(
            target=_forked_main, args=(self.argv, self.out.fileno(), self.err.fileno()))
        self.child.start()

    def result(self) -> Outcome:
        self.child.join()
        with self.out, self.err:
            self.out.seek(0)
            self.err.seek(0)
            return self.child.exitcode, decode(self.out.read()), decode(self.err.read())


def run_all(jobs: dict[tuple[str, str], list[str | bytes]]) -> dict[tuple[str, str], Outcome]:
    """Every job, CONCURRENCY at a time; a job that runs TIME_LIMIT s without any job ending
    is killed and fails the test as hung."""
    pending, running, done = list(jobs.items()), {}, {}
    while pending or running:
        while pending and len(running) < CONCURRENCY:
            key, argv = pending.pop(0)
            running[key] = Forked(argv)
        ready = multiprocessing.connection.wait([r.child.sentinel for r in running.values()],
                                                timeout=TIME_LIMIT)
        if not ready:
            for r in running.values():
                r.child.kill()
            pytest.fail(f"still running after {TIME_LIMIT} s: {sorted(running)}")
        for key in [k for k, r in running.items() if r.child.sentinel in ready]:
            done[key] = running.pop(key).result()
    return done


def run_process(*args: str | bytes) -> Outcome:
    """The same as a real `python -m comparisons.cli ARGS` process."""
    env = {**os.environ, "PYTHONHASHSEED": "0", "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-m", "comparisons.cli", *args], cwd=ROOT,
                          capture_output=True, timeout=TIME_LIMIT, env=env,
                          preexec_fn=limit_memory)
    return proc.returncode, decode(proc.stdout), decode(proc.stderr)


def campaign_args(out: Path, *paths: str | bytes) -> list[str | bytes]:
    files = [a for p in paths for a in ("--scenario", p)]
    return ["campaign", *files, "--out", str(out), "--workers", "0", "--quiet"]


@pytest.fixture(scope="module")
def corpus(tmp_path_factory) -> tuple[Path, dict[str, str | bytes]]:
    root = tmp_path_factory.mktemp("hostile")
    return root, {case: build(case, root / case) for case in CASES}


@pytest.fixture(scope="module")
def outcomes(corpus) -> dict[tuple[str, str], Outcome]:
    """(case, "solve" | "campaign") -> (exit, stdout, stderr); the accepted cases share one
    campaign, under the key ("ALL", "campaign")."""
    root, paths = corpus
    jobs = {(c, "solve"): ["solve", paths[c]] for c in CASES}
    jobs |= {(c, "campaign"): campaign_args(root / c / "out", paths[c]) for c in REFUSED}
    jobs[("ALL", "campaign")] = campaign_args(root / "accepted", *(paths[c] for c in ACCEPTED))
    return run_all(jobs)


def test_the_corpus_is_large_and_mixed():
    assert len(CASES) >= 80
    assert len(ACCEPTED) >= 15 and len(REFUSED) >= 65


@pytest.mark.parametrize("case", sorted(CASES))
def test_load_refuses_naming_the_field_or_accepts(case, tmp_path):
    path = build(case, tmp_path / "in")
    want = CASES[case][1]
    if want is None:
        assert isinstance(scenario.load(os.fsdecode(path)), scenario.Scenario)
        return
    with pytest.raises(InputError) as info:
        scenario.load(os.fsdecode(path))
    err = info.value
    assert want.field in err.field and want.fragment.lower() in str(err).lower()
    assert str(err).isprintable() and len(str(err)) <= 1000


def one_line_naming(stderr: str, want: Refused) -> None:
    lines = stderr.splitlines()
    assert len(lines) == 1 and stderr.endswith("\n"), stderr[:2000]
    assert "Traceback" not in stderr and lines[0].isprintable()
    assert want.field in lines[0], lines[0]


@pytest.mark.parametrize("case", REFUSED)
def test_solve_and_campaign_refuse_in_one_line(case, outcomes):
    want = CASES[case][1]
    for command in ("solve", "campaign"):
        code, out, err = outcomes[(case, command)]
        assert code == 2, f"{command}: exit {code}; stderr: {err[-2000:]}"
        assert out == "", out[:2000]
        one_line_naming(err, want)
        assert err.startswith(f"xcheck {command}: error: ")


@pytest.mark.parametrize("case", ACCEPTED)
def test_solve_accepts(case, outcomes):
    code, out, err = outcomes[(case, "solve")]
    assert code == 0, err[-2000:]
    assert "Traceback" not in err and out


def test_one_campaign_of_every_accepted_file(outcomes):
    code, out, err = outcomes[("ALL", "campaign")]
    assert code in (0, 1), err[-2000:]  # finished (1: some disagreement found)
    assert "Traceback" not in err
    assert f"analytic: {len(ACCEPTED)} scenarios" in out, out


@pytest.mark.parametrize("case", REAL_PROCESSES)
def test_real_processes_keep_the_contract(case, corpus):
    """A sample as `python -m comparisons.cli` processes: the same exit and stderr."""
    root, paths = corpus
    want = CASES[case][1]
    for command, args in (("solve", ["solve", paths[case]]),
                          ("campaign", campaign_args(root / case / "real", paths[case]))):
        code, out, err = run_process(*args)
        assert "Traceback" not in err, err[-2000:]
        if want is None:
            assert code in ((0,) if command == "solve" else (0, 1)), err[-2000:]
        else:
            assert code == 2 and out == "", err[-2000:]
            one_line_naming(err, want)


# --- the properties behind the corpus, checked against independent truth ---------------------

Q_UNIT = np.array([0.5, -0.5, 0.1, 0.7]) / np.linalg.norm([0.5, -0.5, 0.1, 0.7])


@pytest.mark.parametrize("scale", [1e-170, 1e-150, 1.0, 1e150, 1e200, 1e300, 1e307])
def test_quaternion_of_any_magnitude_loads_as_its_attitude(scale):
    """q_BN = scale * q is the attitude of q: the DCM from scipy (scalar-last, active, so
    transposed for the DCM BN) at every scale, not the identity (1e200: |q|^2 overflows)
    nor a zero quaternion (1e-170: |q|^2 underflows)."""
    sc = scenario.from_dict(variant(attitude={"q_BN": (scale * Q_UNIT).tolist()}))
    q0, *qv = Q_UNIT
    BN = Rotation.from_quat([*qv, q0]).as_matrix().T
    assert np.max(np.abs(sc.BN - BN)) < 1e-14


@pytest.mark.parametrize("scale", [1e-160, 0.5, 2.0, 1e160, 1e200, 1e300])
def test_mrp_of_any_magnitude_is_kept_or_replaced_by_its_shadow(scale):
    """sigma_BN = scale * e (e unit): kept for scale <= 1, else its shadow -e / scale, to
    rounding, with no |sigma|^2 overflowing to a zero shadow (1e160 and beyond)."""
    e = np.array([0.3, -1.2, 0.8]) / np.linalg.norm([0.3, -1.2, 0.8])
    sc = scenario.from_dict(variant(attitude={"sigma_BN": (scale * e).tolist()}))
    want = scale * e if scale <= 1.0 else -e / scale
    assert np.allclose(sc.sigma_BN, want, rtol=1e-15, atol=0.0)


def test_an_offending_value_is_excerpted_in_the_message():
    d = variant(**{"requirements.0.body_B": [1.0] * 150_000})
    with pytest.raises(InputError) as info:
        scenario.from_dict(d)
    message = str(info.value)
    assert info.value.field == "requirements[0].body_B" and len(message) < 200, len(message)
    assert "..." in message


def test_requirements_are_limited_with_a_clear_error():
    keep = {"kind": "keep_out", "body_B": [1.0, 0.0, 0.0], "inertial_N": [0.0, 0.0, 1.0],
            "theta": 0.1}

    def without_array(n_keep: int) -> dict:
        d = variant(requirements=[BASE["requirements"][0]] + [keep] * n_keep)
        del d["array"]
        return d

    sc = scenario.from_dict(without_array(scenario.MAX_REQUIREMENTS - 1))
    assert len(sc.requirements) == scenario.MAX_REQUIREMENTS == 64
    with pytest.raises(InputError, match="at most 64 requirements, got 65") as info:
        scenario.from_dict(without_array(64))
    assert info.value.field == "requirements"
    with pytest.raises(InputError, match="at most 64"):
        scenario.Scenario("s", (0.0, 0.0, 0.0), (sc.requirements[0],) * 65)


@pytest.mark.parametrize("text", ['{"name": "a", "name": "b"}',
                                  '{"requirements": [{"K": 0.1, "K": 0.2}]}',
                                  '{"attitude": {"q_BN": [1, 0, 0, 0], "q_BN": [0, 1, 0, 0]}}'])
def test_a_json_key_given_twice_is_refused(text):
    with pytest.raises(InputError, match="given twice") as info:
        scenario.loads_json(text)
    assert info.value.field == "file"
    assert scenario.loads_json(json.dumps(BASE)).name == BASE["name"]


@pytest.mark.parametrize("name", ["\ud800", "a\nb", "\x1b[31m", "x|y", "\u2028", "\x00"])
def test_a_name_that_would_reach_a_terminal_raw_is_refused(name):
    with pytest.raises(InputError, match="not allowed") as info:
        scenario.loads_json(json.dumps(variant(name=name)))
    assert info.value.field == "name" and str(info.value).isprintable()
