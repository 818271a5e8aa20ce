"""A campaign's start-up: the analytic kernels compiled once per machine, in the runner
before any worker starts, announced before the progress bar; the progress in a log and its
ETA."""

from __future__ import annotations

import collections
import io
import os
import re
import subprocess
import sys

import pytest

from comparisons.campaign import progress


@pytest.mark.slow
def test_a_cold_cache_is_compiled_once_before_two_workers_start_and_announced_first(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "NUMBA_DEBUG_CACHE": "1"}
    done = subprocess.run(
        [sys.executable, "-m", "comparisons.cli", "campaign", "--random", "48", "--workers",
         "2", "--out", str(tmp_path / "run")],
        env=env, capture_output=True, text=True, check=False, timeout=1800)
    assert done.returncode in (0, 1), done.stderr[-2000:]
    # numba logs every cache write and read of every process (runner and workers) on stdout
    saved = collections.Counter(re.findall(r"data saved to '([^']+)'", done.stdout))
    loaded = re.findall(r"data loaded from '([^']+)'", done.stdout)
    assert saved and all(k == 1 for k in saved.values()), saved
    assert any("solve_aligned" in path for path in loaded)  # the workers loaded, not compiled
    # the set kernels, compiled beside the large one by a second process, though unused here
    assert any("solution_space_serial" in path for path in saved), saved
    notice = done.stderr.index("compiling kernels (first run only")
    assert notice < done.stderr.index("campaign:")


def test_the_second_compile_process_is_waited_for_and_killed_when_the_runner_fails():
    import gc
    import signal

    from comparisons.campaign.executors import compiled_beside

    with compiled_beside(gc.collect) as child:  # returns at once
        pass
    assert child.exitcode == 0
    with pytest.raises(KeyboardInterrupt), compiled_beside(signal.pause) as child:  # never returns
        raise KeyboardInterrupt
    assert child.exitcode == -signal.SIGKILL


def test_a_log_gets_progress_lines_not_frames_and_the_final_count():
    stream = io.StringIO()  # not a terminal
    with progress.Progress(40, 8, True, stream) as bar:
        for _ in range(4):
            bar.update(8)
    text = stream.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    assert lines[0].startswith("campaign:  20% 8/40 scenarios")
    assert lines[-1].startswith("campaign: 100% 40/40 scenarios")
    assert len(lines) == len(set(lines))


def test_a_disabled_progress_writes_nothing():
    stream = io.StringIO()
    with progress.Progress(40, 0, False, stream) as bar:
        bar.update(8)
    assert stream.getvalue() == ""


@pytest.mark.parametrize(("done", "first_done", "since", "left"), [
    (8, 8, 5.0, None),       # only the first chunk: its start-up says nothing of the rest
    (16, 8, 2.0, 6.0),       # 8 scenarios in 2 s after it: 24 left take 6 s
    (40, 8, 4.0, 0.0),
    (32, 24, 2.0, 2.0),      # a resumed run (16 done before) counts from its own first chunk
])
def test_eta_is_the_rate_after_the_first_chunk(done, first_done, since, left):
    assert progress.eta_seconds(done, 40, first_done, since) == left
