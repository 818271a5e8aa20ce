"""The oracle's one error type for bad input."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: `field` names the offending input, the message says what is wrong."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}")
