"""The code a result was computed with: this package's version and git commit, and the versions
of the numerical libraries that decide an answer (`code_version`); the content hash of input
files (`file_digest`). A campaign's manifest pins both, so that a resume never mixes rows of
different code or different inputs.
"""

from __future__ import annotations

import hashlib
import subprocess
from functools import cache
from importlib import metadata
from pathlib import Path

PACKAGE = "attref-xcheck"
LIBRARIES = ("numpy", "scipy", "casadi", "cvxpy", "clarabel", "scs", "numba", "bsk")
"""Distributions whose version is part of a result: the array and optimisation libraries, the
oracle's IPOPT (through CasADi), the convex solvers, the kernels' compiler, Basilisk."""


def distribution_version(name: str) -> str | None:
    """The installed version of a distribution, None when it is not installed (read from its
    metadata: nothing is imported)."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


CODE = ("analytic", "oracle", "comparisons")
"""The packages of this distribution, whose edits mark a checkout's commit `+dirty`."""


def git_commit(root: Path | None = None) -> str | None:
    """The commit of the checkout at `root` (default: the one holding this package), with
    `+dirty` when a tracked file of CODE differs from it; None outside a checkout or without
    git."""
    root = root or Path(__file__).resolve().parent.parent
    git = ["git", "-C", str(root)]
    try:
        head = subprocess.run([*git, "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run([*git, "status", "--porcelain", "--untracked-files=no", "--",
                                *CODE], capture_output=True, text=True, timeout=10,
                               check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("+dirty" if dirty else "") if head else None


@cache
def code_version() -> dict[str, str | None]:
    """This package's version and git commit (None when not a checkout) and the version of each
    of LIBRARIES (None when not installed), computed once per process."""
    return {PACKAGE: distribution_version(PACKAGE), "git": git_commit(),
            **{name: distribution_version(name) for name in LIBRARIES}}


def file_digest(path: Path, block: int = 1 << 20) -> str:
    """`sha256:<hex>` of a file's bytes."""
    digest = hashlib.sha256()
    with Path(path).open("rb") as fh:
        while chunk := fh.read(block):
            digest.update(chunk)
    return f"sha256:{digest.hexdigest()}"


def version_lines() -> list[str]:
    """`name version` lines of code_version (`-` for what is absent), for `xcheck --version`."""
    return [f"{name} {value or '-'}" for name, value in code_version().items()]
