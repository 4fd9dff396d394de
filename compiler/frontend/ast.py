"""Syntax tree of a `.mdsl` file: commands and their raw brace arguments, each with its span.

The tree knows nothing about what commands mean; `check.py` gives them meaning. Keeping the
argument text raw (numbers are not parsed here) lets the checker point at the exact piece of an
argument that is wrong, e.g. the second number of `\\constraint{x}{0, abc}`.

    \\constraint{x}{0, 0.5}
    -> Command(name="constraint", args=(Arg("x", ...), Arg("0, 0.5", ...)), ...)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

from ..diagnostics import Span


@dataclass(frozen=True)
class Arg:
    """The text between one pair of braces, exactly as written (not stripped).

    `span` covers that text; for an empty `{}` it covers the two braces, so a caret can still
    point somewhere."""
    text: str
    span: Span


@dataclass(frozen=True)
class Command:
    """`\\name{arg}{arg}...` on one line. `name` is without the backslash; `name_span` covers the
    backslash and the name; `span` runs from the backslash to the last closing brace."""
    name: str
    name_span: Span
    args: Tuple[Arg, ...]
    span: Span


@dataclass(frozen=True)
class File:
    """A parsed file: its path (as given, used in every span) and its commands in source order."""
    path: str
    commands: Tuple[Command, ...]
