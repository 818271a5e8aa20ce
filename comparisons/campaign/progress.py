"""Campaign progress on stderr: a bar on a terminal, one line every few seconds in a log, and
an ETA from the scenarios completed after the run's first chunk.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

LOG_INTERVAL = 5.0
"""Seconds between progress lines when the stream is not a terminal (a log file, CI)."""

TERMINAL_FORMAT = ("{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} scenarios "
                   "[{elapsed}{postfix}]")
"""tqdm's bar_format on a terminal; the postfix is the ETA once known."""
LOG_FORMAT = "{desc}: {percentage:3.0f}% {n_fmt}/{total_fmt} scenarios, {elapsed} elapsed{postfix}"
"""The same as one line of a log."""


def eta_seconds(done: int, total: int, first_done: int, since_first_s: float) -> float | None:
    """Seconds left at the rate of the scenarios completed since the run's first chunk
    finished (`first_done` scenarios were done then, `since_first_s` seconds ago); None until
    another chunk has finished. The first chunk carries the start-up (workers starting,
    imports, solvers built), so its own rate says little about the rest."""
    if done <= first_done or since_first_s <= 0.0:
        return None
    return (total - done) * since_first_s / (done - first_done)


class _Lines:
    """A stream for tqdm outside a terminal: every redraw (a carriage return and the status)
    becomes one line of its own; a redraw of the same status (tqdm's close) is dropped."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.last = ""

    def write(self, text: str) -> None:
        line = text.replace("\r", "").rstrip()
        if line and line != self.last:
            self.stream.write(line + "\n")
            self.last = line

    def flush(self) -> None:
        self.stream.flush()


class Progress:
    """A campaign's progress over scenarios: a tqdm bar when `stream` is a terminal, otherwise
    a line at most every LOG_INTERVAL seconds (and one at the end); silent when not enabled.
    The ETA (`eta_seconds`) appears once a chunk after the first has finished."""

    def __init__(self, total: int, initial: int, enabled: bool,
                 stream: TextIO | None = None) -> None:
        from tqdm import tqdm

        stream = sys.stderr if stream is None else stream
        terminal = stream.isatty()
        self._bar = tqdm(total=total, initial=initial, desc="campaign", disable=not enabled,
                         file=stream if terminal else _Lines(stream),
                         bar_format=TERMINAL_FORMAT if terminal else LOG_FORMAT,
                         mininterval=0.1 if terminal else LOG_INTERVAL)
        self._first: tuple[float, int] | None = None

    def update(self, scenarios: int) -> None:
        """Count `scenarios` more as done (one finished chunk)."""
        from tqdm import tqdm

        now, done = time.perf_counter(), self._bar.n + scenarios
        if self._first is None:
            self._first = (now, done)
        eta = eta_seconds(done, self._bar.total, self._first[1], now - self._first[0])
        if eta is not None:
            self._bar.set_postfix_str(f"ETA {tqdm.format_interval(eta)}", refresh=False)
        self._bar.update(scenarios)

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: Any) -> None:
        self._bar.close()
