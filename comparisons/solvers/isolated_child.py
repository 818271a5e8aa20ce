"""The child process of solvers.isolated.IsolatedSolver: it imports the user's solver named in
the first message (solvers.registry.load_user) and answers each batch it is sent, checked
(solvers.registry.solve_checked), over the pipes of solvers.isolated.
"""

from __future__ import annotations

import os
import sys
from typing import BinaryIO

from comparisons.errors import InputError
from comparisons.solvers import registry
from comparisons.solvers.isolated import receive, send


def serve(to_parent: BinaryIO) -> None:
    """The child: load the solver named in the first message, then answer each batch."""
    spec, path = receive(sys.stdin.buffer)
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
        try:
            scenarios = receive(sys.stdin.buffer)
        except EOFError:
            return
        send(to_parent, registry.solve_checked(solver, spec, scenarios))


if __name__ == "__main__":
    serve(os.fdopen(int(sys.argv[1]), "wb"))
