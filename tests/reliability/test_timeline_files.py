"""Timeline files are read like scenario files: regular files only, bounded (a FIFO or a
device behind a timeline's name is refused in one line, never a hang)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LOAD = "import sys; from comparisons import timeline; timeline.load(sys.argv[1])"


def _load(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", LOAD, str(path)], cwd=ROOT, timeout=120,
                          capture_output=True, text=True)


@pytest.mark.parametrize("suffix", [".csv", ".toml"])
def test_a_fifo_named_as_a_timeline_is_refused(tmp_path: Path, suffix: str) -> None:
    fifo = tmp_path / f"samples{suffix}"
    os.mkfifo(fifo)
    out = _load(fifo)
    assert out.returncode != 0
    assert "a FIFO, not a regular file" in out.stderr


def test_a_device_behind_a_timeline_link_is_refused(tmp_path: Path) -> None:
    link = tmp_path / "zero.csv"
    link.symlink_to("/dev/zero")
    out = _load(link)
    assert "a character device, not a regular file" in out.stderr
