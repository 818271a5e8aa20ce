"""A user's `module:function` solver run in a child process of its own, so that nothing it
does takes a campaign down: an exception, `sys.exit`, `os._exit`, a segfault, a hang past the
time limit, output on stdout or stderr, a malformed answer, or changes to its input scenarios
(the child works on copies) all become `failed` Solutions naming the cause. The child lives
as long as its parent's solver and is started again after it dies.

Messages between the two are length-prefixed pickles over the child's stdin and a spare pipe
(the child's own stdout and stderr go to /dev/null); the child is trusted as much as the user's
code it imports: it is the user's. Ctrl-C is the parent's to handle: the child ignores it,
and an interrupt of the parent mid-batch stops the child; a child whose parent has gone ends
at once, even inside C code that holds the GIL (solvers.isolated_child).
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import struct
import subprocess
import sys
import time
from typing import Any, BinaryIO

from comparisons.errors import InputError
from comparisons.solvers import Solution

TIMEOUT_ENV = "XCHECK_SOLVER_TIMEOUT"
DEFAULT_TIMEOUT = 300.0
"""Seconds per scenario a user's solver may take before it is stopped (`--solver-timeout`
sets TIMEOUT_ENV, which worker processes inherit): the oracle takes about 0.1 s."""
START_TIMEOUT = 120.0
"""Seconds for the child to start and import the user's module."""
_HEADER = struct.Struct("!Q")


def timeout_per_scenario() -> float:
    """TIMEOUT_ENV as seconds (DEFAULT_TIMEOUT when unset or not a positive number)."""
    try:
        value = float(os.environ.get(TIMEOUT_ENV, DEFAULT_TIMEOUT))
    except ValueError:
        return DEFAULT_TIMEOUT
    return value if value > 0 else DEFAULT_TIMEOUT


def send(fh: BinaryIO, obj: Any) -> None:
    """Write one message."""
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    fh.write(_HEADER.pack(len(data)) + data)
    fh.flush()


def receive(fh: BinaryIO, deadline: float | None = None) -> Any:
    """Read one message; TimeoutError past `deadline` (time.monotonic), EOFError when the
    other side is gone."""
    if deadline is not None:
        while not select.select([fh], [], [], max(0.0, deadline - time.monotonic()))[0]:
            if time.monotonic() >= deadline:
                raise TimeoutError
    header = fh.read(_HEADER.size)
    if len(header) < _HEADER.size:
        raise EOFError
    data = fh.read(_HEADER.unpack(header)[0])
    return pickle.loads(data)


def _cause(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exited with code {code}"


class IsolatedSolver:
    """The solver `spec` (`module:function` or `module:Class`) in a child process; `source` is
    the file of its module (None if it has none)."""

    def __init__(self, spec: str, timeout: float | None = None) -> None:
        self.name = spec
        self.timeout = timeout_per_scenario() if timeout is None else timeout
        self._child: subprocess.Popen | None = None
        self._start()  # a module that does not import fails here, before any chunk

    def supports(self, scenario: Any) -> bool:
        """The child answers `unsupported` itself where it must."""
        return True

    def _start(self) -> None:
        read_fd, write_fd = os.pipe()
        child = subprocess.Popen(
            [sys.executable, "-m", "comparisons.solvers.isolated_child", str(write_fd),
             str(os.getpid())],
            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            pass_fds=(write_fd,), close_fds=True,
        )
        os.close(write_fd)
        self._child, self._from_child = child, os.fdopen(read_fd, "rb")
        try:
            send(child.stdin, (self.name, list(sys.path)))
            kind, payload = receive(self._from_child, time.monotonic() + START_TIMEOUT)
        except (EOFError, OSError, TimeoutError, pickle.UnpicklingError):
            kind, payload = "error", f"the solver's process {self._stop()}"
        except BaseException:  # Ctrl-C while it starts: the child goes with this process
            self._stop()
            raise
        if kind != "ready":
            self._stop()
            raise InputError("solver", payload)
        self.name, self.source = payload

    def _stop(self) -> str:
        """Kill the child (if alive); what ended it."""
        child, self._child = self._child, None
        if child is None:
            return "is gone"
        if child.poll() is None:
            child.kill()
        code = child.wait()
        for fh in (child.stdin, self._from_child):
            try:
                fh.close()
            except OSError:
                pass
        return _cause(code)

    def solve(self, scenarios: list[Any]) -> list[Solution]:
        """The child's Solutions, or failed ones naming why the child gave none. A child that
        died between batches is started afresh (the kernel ends it with the thread that
        started it, isolated_child.die_with_parent)."""
        if self._child is not None and self._child.poll() is not None:
            self._stop()
        if self._child is None:
            try:
                self._start()
            except InputError as exc:
                return [Solution("failed", message=exc.problem) for _ in scenarios]
        limit = self.timeout * max(len(scenarios), 1)
        try:
            send(self._child.stdin, list(scenarios))
            return receive(self._from_child, time.monotonic() + limit)
        except TimeoutError:
            self._stop()
            why = f"{self.name} exceeded the time limit of {self.timeout:g} s per scenario"
        except (EOFError, OSError, pickle.UnpicklingError, AttributeError, ImportError):
            why = f"{self.name}'s process {self._stop()} while solving"
        except BaseException:  # Ctrl-C mid-batch: stop the child now (its answer would be
            self._stop()       # read as the next batch's), and let the interrupt through
            raise
        return [Solution("failed", message=why) for _ in scenarios]

    def __del__(self) -> None:
        if getattr(self, "_child", None) is not None:
            try:
                self._stop()
            except Exception:  # at interpreter exit, modules may be half torn down
                pass
