"""The child process of solvers.isolated.IsolatedSolver: it imports the user's solver named in
the first message (solvers.registry.load_user) and answers each batch it is sent, checked
(solvers.registry.solve_checked), over the pipes of solvers.isolated.

The child's life is its parent's business: it ignores Ctrl-C (SIGINT reaches the whole process
group; the parent stops the child), and it ends as soon as its parent is gone, whatever the
user's code does. On Linux the kernel SIGKILLs it when its parent dies (`prctl` with
PR_SET_PDEATHSIG, set first thing; a parent that died before that is seen by the parent pid
having changed), even while the user's code holds the GIL in C and no Python thread can run.
Everywhere, a thread reads the parent's messages and exits the process when the pipe from the
parent reaches its end (the parent killed, a pool or a Dask worker stopped). The user's code
sees /dev/null as its stdin, so it cannot read the parent's messages.
"""

from __future__ import annotations

import ctypes
import os
import queue
import signal
import sys
import threading
from typing import Any, BinaryIO

from comparisons.errors import InputError
from comparisons.solvers import registry
from comparisons.solvers.isolated import receive, send


def _read(from_parent: BinaryIO, inbox: queue.SimpleQueue) -> None:
    """Put each message of the parent into `inbox`; end the process when the parent is gone."""
    while True:
        try:
            message: Any = receive(from_parent)
        except (EOFError, OSError):
            os._exit(0)
        inbox.put(message)


def _private_stdin() -> BinaryIO:
    """The pipe from the parent on a descriptor of its own; stdin becomes /dev/null."""
    from_parent = os.fdopen(os.dup(0), "rb")
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.close(devnull)
    return from_parent


PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal the kernel sends this process when its parent (the thread
that started it) dies (linux/prctl.h)."""


def die_with_parent(parent: int) -> None:
    """Have the kernel SIGKILL this process when its parent dies (Linux), and end it now if
    the parent `parent` (its pid, as the parent passed it) has already died: after that, the
    kernel would not signal, and this process has another parent."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if os.getppid() != parent:
        os._exit(0)


def serve(to_parent: BinaryIO, parent: int) -> None:
    """The child of process `parent`: load the solver named in the first message, then
    answer each batch."""
    die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    inbox: queue.SimpleQueue = queue.SimpleQueue()
    threading.Thread(target=_read, args=(_private_stdin(), inbox), daemon=True).start()
    spec, path = inbox.get()
    sys.path[:] = path
    try:
        solver = registry.load_user(spec)
    except BaseException as exc:  # the user's module may even call sys.exit on import
        detail = exc.problem if isinstance(exc, InputError) else f"{type(exc).__name__}: {exc}"
        send(to_parent, ("error", registry.cap(detail)))
        return
    name = getattr(solver, "name", spec)
    module = sys.modules.get(spec.partition(":")[0])
    send(to_parent, ("ready", (name if isinstance(name, str) else spec,
                               getattr(module, "__file__", None))))
    while True:
        send(to_parent, registry.solve_checked(solver, spec, inbox.get()))


if __name__ == "__main__":
    serve(os.fdopen(int(sys.argv[1]), "wb"), int(sys.argv[2]))
