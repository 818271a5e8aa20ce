"""Campaign folders that cannot be written: `--out` on a read-only file system, a campaign
folder that became read-only before its resume (a real read-only mount: a read-only bind
mount in a private mount namespace, `unshare -m`, which needs root), and a folder without
write permission for a user who is not root (`setpriv` to `nobody`). Each is one line on
stderr and exit 2, no traceback; no row is lost, and once the folder is writable again the
resume gives the rows of an uninterrupted run.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from reliability_helpers import ROOT

from comparisons import campaign, cli

K_SWEEP = ["campaign", "--k-sweep", "0.2", "0.1", "-0.3", "3", "--truth", "sampling",
           "--chunk-size", "1", "--workers", "0", "--quiet"]
FINISHED = (cli.EXIT_OK, cli.EXIT_DISAGREE)
NOBODY = 65534


def namespace_problem() -> str | None:
    """Why a read-only mount cannot be made here (None: it can)."""
    if os.geteuid() != 0:
        return "a mount namespace needs root"
    if shutil.which("unshare") is None:
        return "no unshare(1)"
    probe = subprocess.run(["unshare", "-m", "--propagation", "private", "true"],
                           capture_output=True, text=True)
    if probe.returncode:
        return f"unshare -m refused: {probe.stderr.strip()}"
    return None


def run_read_only(folder: Path, *args: str) -> subprocess.CompletedProcess:
    """`python -m comparisons.cli ARGS` in a private mount namespace in which `folder` is a
    read-only bind mount of itself (outside it, the folder stays writable)."""
    script = 'mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" && shift && exec "$@"'
    return subprocess.run(
        ["unshare", "-m", "--propagation", "private", "sh", "-c", script, "sh", str(folder),
         sys.executable, "-m", "comparisons.cli", *args],
        cwd=ROOT, capture_output=True, text=True, timeout=300)


def one_line_exit_2(done: subprocess.CompletedProcess, reason: str) -> None:
    assert done.returncode == cli.EXIT_INPUT, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
    assert reason in done.stderr, done.stderr


def contents(folder: Path) -> dict[str, bytes]:
    """Every file below `folder`, by its relative path."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def rows(folder: Path) -> list[tuple]:
    """The rows of a campaign folder without their timings (and the checksum covering them)."""
    drop = ("seconds", "truth_seconds", "checksum")
    out, clean = campaign.read_results(folder / campaign.RESULTS)
    assert clean
    return sorted(tuple(sorted((k, repr(v)) for k, v in r.items() if k not in drop)) for r in out)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> list[tuple]:
    out = tmp_path_factory.mktemp("read-only-reference") / "run"
    assert cli.main([*K_SWEEP, "--out", str(out)]) in FINISHED
    return rows(out)


@pytest.fixture
def read_only_mounts():
    problem = namespace_problem()
    if problem:
        pytest.skip(f"no read-only mount: {problem}")


@pytest.mark.parametrize("where", ["new", "."], ids=["a-new-folder-in-it", "the-mount-itself"])
def test_out_on_a_read_only_file_system_is_one_line_exit_2(tmp_path, read_only_mounts, where):
    mount = tmp_path / "mount"
    mount.mkdir()
    done = run_read_only(mount, *K_SWEEP, "--out", str(mount / where))
    one_line_exit_2(done, "Read-only file system")
    assert not any(mount.iterdir())


@pytest.mark.parametrize(("chunks", "again"), [(1, ()), (3, ()), (1, ("--fresh",))],
                         ids=["partial", "finished", "partial-fresh"])
def test_resume_into_a_folder_made_read_only_loses_no_row(tmp_path, read_only_mounts,
                                                          uninterrupted, chunks, again):
    """A campaign run for 1 of its 3 chunks (or all 3), its folder then read-only: the resume
    (or a `--fresh` start) is one line, exit 2, and leaves every byte of the folder as it was;
    writable again, the resume ends with the uninterrupted rows."""
    out = tmp_path / "run"
    assert cli.main([*K_SWEEP, "--out", str(out), "--max-chunks", str(chunks)]) in FINISHED
    before = contents(out)
    one_line_exit_2(run_read_only(out, *K_SWEEP, "--out", str(out), *again),
                    "Read-only file system")
    assert contents(out) == before
    assert cli.main([*K_SWEEP, "--out", str(out)]) in FINISHED
    assert rows(out) == uninterrupted


def nobody_problem() -> str | None:
    """Why the CLI cannot run as `nobody` here (None: it can)."""
    if os.geteuid() != 0:
        return "switching to another user needs root (a non-root run is its own such user)"
    if shutil.which("setpriv") is None:
        return "no setpriv(1)"
    probe = subprocess.run(["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}",
                            "--clear-groups", *nobody_python(), "-c", "import numpy"],
                           capture_output=True, text=True, env=nobody_env(Path("/tmp")))
    if probe.returncode:
        return f"nobody cannot run an interpreter with the packages: {probe.stderr.strip()}"
    return None


def nobody_python() -> list[str]:
    """An interpreter `nobody` may run: this one if it can reach it, else the system's of the
    same version (the packages come from this interpreter's path, through PYTHONPATH)."""
    base = Path(sys.base_prefix)
    if all(os.stat(p).st_mode & 0o005 == 0o005 for p in [base, *base.parents]):
        return [sys.executable]
    return [f"/usr/bin/python{sys.version_info.major}.{sys.version_info.minor}"]


def nobody_env(home: Path) -> dict[str, str]:
    """This interpreter's packages (the checkout first), a home `nobody` can write."""
    paths = [str(ROOT), *(p for p in sys.path if p and "site-packages" in p)]
    return {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(home),
            "NUMBA_CACHE_DIR": str(home / "numba"), "PYTHONPATH": os.pathsep.join(paths)}


def run_as_nobody(home: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}",
                           "--clear-groups", *nobody_python(), "-m", "comparisons.cli", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=300,
                          env=nobody_env(home))


@pytest.fixture
def shared_folder():
    """A folder every user can enter (pytest's tmp_path is root's alone) and `nobody`'s home
    in it, removed afterwards."""
    problem = nobody_problem()
    if problem:
        pytest.skip(f"no run as another user: {problem}")
    base = Path(tempfile.mkdtemp(prefix="xcheck-perm-"))
    base.chmod(0o755)
    home = base / "home"
    home.mkdir()
    os.chown(home, NOBODY, NOBODY)
    yield base, home
    shutil.rmtree(base)


def test_a_folder_without_write_permission_is_one_line_exit_2(shared_folder, uninterrupted):
    """As `nobody`: `--out` inside root's folder, and the resume of root's partial campaign;
    then root resumes it to the uninterrupted rows."""
    base, home = shared_folder
    one_line_exit_2(run_as_nobody(home, *K_SWEEP, "--out", str(base / "new")),
                    "Permission denied")
    assert not (base / "new").exists()
    out = base / "run"
    assert cli.main([*K_SWEEP, "--out", str(out), "--max-chunks", "1"]) in FINISHED
    before = contents(out)
    one_line_exit_2(run_as_nobody(home, *K_SWEEP, "--out", str(out)), "Permission denied")
    assert contents(out) == before
    assert cli.main([*K_SWEEP, "--out", str(out)]) in FINISHED
    assert rows(out) == uninterrupted
