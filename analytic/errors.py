"""The analytic package's error types: bad input, and a valid order without a closed form."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: `field` names the offending input, the message says what is wrong."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}")


class UnsupportedOrder(InputError):
    """A valid priority order that has no closed form here (`analytic.supports` says so before
    solving); field "requirements", `kinds` the order. An InputError, so that callers that
    catch bad input catch it too."""

    def __init__(self, kinds: tuple[str, ...], problem: str) -> None:
        self.kinds = kinds
        super().__init__("requirements", problem)
