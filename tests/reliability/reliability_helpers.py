"""Shared helpers of the reliability tests: the CLI as a subprocess, waiting for an event, an
independent circle."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CORPUS = Path(__file__).resolve().parent / "malformed"


def wait_until(event: Callable[[], object], what: str, deadline: float) -> None:
    """Poll `event` until it holds; fail naming `what` if it has not after `deadline` seconds
    (a hang guard, not a timing: the event is what the test waits for)."""
    end = time.monotonic() + deadline
    while not event():
        if time.monotonic() > end:
            pytest.fail(f"no {what} within {deadline} s")
        time.sleep(0.01)


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 120.0):
    """`python -m comparisons.cli ARGS` in a fresh process; returns the CompletedProcess."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    return subprocess.run([sys.executable, "-m", "comparisons.cli", *args], cwd=cwd or ROOT,
                          capture_output=True, text=True, timeout=timeout, env=env)


def prv(e: np.ndarray, psi: float) -> np.ndarray:
    """Passive principal rotation about unit e by psi (docs/architecture.md), written here."""
    ex = np.array([[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]])
    return np.cos(psi) * np.eye(3) + (1.0 - np.cos(psi)) * np.outer(e, e) - np.sin(psi) * ex


def aligned_start(h1_B: np.ndarray, hR1_N: np.ndarray) -> np.ndarray:
    """Some attitude R0 with R0^T h1_B = hR1_N, built from two orthonormal triads."""

    def triad(x: np.ndarray) -> np.ndarray:
        x = x / np.linalg.norm(x)
        k = int(np.argmin(np.abs(x)))
        y = np.cross(x, np.eye(3)[k])
        y /= np.linalg.norm(y)
        return np.column_stack([x, y, np.cross(x, y)])

    return triad(h1_B) @ triad(hR1_N).T


def circle_cosines(u_B, v_N, h1_B, hR1_N, psi: np.ndarray) -> np.ndarray:
    """u_B . RN v_N at the aligned attitudes RN = PRV(h1_B, psi) R0 (R0 any aligned one)."""
    h = np.asarray(h1_B, float) / np.linalg.norm(h1_B)
    R0 = aligned_start(h, np.asarray(hR1_N, float))
    w = R0 @ (np.asarray(v_N, float) / np.linalg.norm(v_N))
    u = np.asarray(u_B, float) / np.linalg.norm(u_B)
    # PRV(h, psi) w = cos w + (1 - cos) (h.w) h - sin (h x w); dotted with u:
    return (np.cos(psi) * (u @ w) + (1 - np.cos(psi)) * (h @ w) * (u @ h)
            - np.sin(psi) * (u @ np.cross(h, w)))
