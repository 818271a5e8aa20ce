"""The one error type of the harness for bad input (scenario files, CLI arguments, solvers)."""

from __future__ import annotations

import reprlib

MAX_FIELD = 200
MAX_PROBLEM = 600
"""Characters kept of an error's field and problem; the rest is cut, its length said."""

_EXCERPT = reprlib.Repr()
_EXCERPT.maxlist = _EXCERPT.maxtuple = 8
_EXCERPT.maxdict = 6
_EXCERPT.maxstring = _EXCERPT.maxother = 80
_EXCERPT.maxlevel = 3


def excerpt(value: object) -> str:
    """A short repr of an offending value for a message (at most 8 items, 80 characters of a
    string, 3 levels deep), however large the value."""
    return _EXCERPT.repr(value)


def one_line(text: str, limit: int) -> str:
    """`text` safe to print on one terminal line: characters that are not printable (control
    characters, line breaks, lone surrogates) in backslash form, cut after `limit`."""
    if not text.isprintable():
        text = "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in text)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


class InputError(ValueError):
    """Bad input: `field` names the offending input, the message says what is wrong (both on
    one printable line of bounded length, whatever the input)."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = one_line(str(field), MAX_FIELD)
        self.problem = one_line(str(problem), MAX_PROBLEM)
        super().__init__(f"{self.field}: {self.problem}")
