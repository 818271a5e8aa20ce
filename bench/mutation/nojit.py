"""A pytest plugin (`-p nojit`, with bench/mutation on PYTHONPATH) that runs analytic.kernels as
plain Python, so that a mutant of the kernel source is exercised without a 90 s numba compile.

numba's own switch (`numba.config.DISABLE_JIT`) makes `njit` return the undecorated function;
kernels.py also reads `.py_func` and `.targetoptions` of its dispatchers (the one-thread copy
`solve_aligned_serial`), so the plain function is given those two attributes. prange runs as
range. Loaded before any test module imports analytic.
"""

from __future__ import annotations

from collections.abc import Callable

import numba


def _plain(options: dict) -> Callable[[Callable], Callable]:
    def decorate(function: Callable) -> Callable:
        function.py_func = function
        function.targetoptions = {k: v for k, v in options.items() if k == "parallel"}
        return function
    return decorate


def njit(*args: object, **options: object) -> object:
    """numba.njit with the JIT off: the function itself, with py_func and targetoptions."""
    if len(args) == 1 and callable(args[0]) and not options:
        return _plain({})(args[0])
    return _plain(options)


numba.config.DISABLE_JIT = True
numba.njit = njit
