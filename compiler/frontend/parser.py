"""Parser: `.mdsl` text -> `ast.File`.

The syntax is small enough for a hand-written scanner, which recovers from each mistake and
goes on, so that one run reports every syntax error of the file:

    \\name{arg}{arg}...     a command; zero or more brace arguments on the same line,
                           optionally separated by spaces
    # ...   or   % ...     a comment, to the end of the line, anywhere on a line
    blank lines

An argument is raw text without braces; it ends on the line where it starts. Lines end at "\n",
"\r\n" or "\r" only (`diagnostics.split_lines`), as in every editor. A command with a
syntax error is left out of the tree (the pipeline stops after this phase anyway).
"""
from __future__ import annotations

import re
from typing import List, Optional

from . import ast
from ..diagnostics import DiagnosticSink, Span, split_lines

_NAME = re.compile(r"[A-Za-z0-9_]+")
_COMMENT = re.compile(r"[#%]")


def parse(text: str, file: str, sink: DiagnosticSink) -> ast.File:
    """Parse a whole file; syntax errors go to `sink`, the tree holds the well-formed commands."""
    commands: List[ast.Command] = []
    for number, line in enumerate(split_lines(text), start=1):
        _LineParser(line, number, file, sink, commands).run()
    return ast.File(file, tuple(commands))


class _LineParser:
    """Scans one line. Commands never span lines, so each line is parsed on its own."""

    def __init__(self, line: str, number: int, file: str, sink: DiagnosticSink,
                 out: List[ast.Command]):
        comment = _COMMENT.search(line)
        self.comment: Optional[str] = comment.group() if comment else None  # '#' or '%'
        self.code = line if comment is None else line[:comment.start()]
        self.number, self.file, self.sink, self.out = number, file, sink, out

    def span(self, start: int, end: int) -> Span:
        """Span of `code[start:end]` (0-based indices -> 1-based columns)."""
        return Span(self.file, self.number, start + 1, end + 1)

    def run(self) -> None:
        code, i = self.code, 0
        while i < len(code):
            c = code[i]
            if c.isspace():
                i += 1
            elif c == "\\":
                i = self.command(i)
            elif c == "}":
                self.sink.error("unmatched '}'", self.span(i, i + 1),
                                helps=["remove it, or open its argument with '{'"])
                i += 1
            else:
                i = self.stray_text(i)

    def stray_text(self, i: int) -> int:
        """Text that is neither a command nor a comment: one error up to the next command."""
        end = self.code.find("\\", i)
        end = len(self.code) if end < 0 else end
        text = self.code[i:end].rstrip()
        if _NAME.match(text):
            helps = [f"commands start with a backslash: write '\\{text}'"]
        else:
            helps = ["comments start with '#' or '%'"]
        self.sink.error("expected a command starting with '\\'",
                        self.span(i, i + len(text)), helps=helps)
        return end

    def command(self, start: int) -> int:
        """`\\name{...}{...}` starting at the backslash; returns the index after it."""
        code = self.code
        m = _NAME.match(code, start + 1)
        ok = m is not None
        if not ok:
            self.sink.error("expected a command name after '\\'", self.span(start, start + 1),
                            helps=["command names are letters, digits and '_', "
                                   "for example '\\density{1000}'"])
        end = m.end() if m else start + 1
        name_span = self.span(start, end)
        args: List[ast.Arg] = []
        while True:
            k = end
            while k < len(code) and code[k] in " \t":
                k += 1
            if k >= len(code) or code[k] != "{":
                break
            arg, end = self.argument(k)
            ok = ok and arg is not None
            if arg is not None:
                args.append(arg)
        if ok:
            self.out.append(ast.Command(m.group(), name_span, tuple(args),
                                        self.span(start, end)))
        return end

    def argument(self, open_at: int):
        """The brace argument opening at `open_at`: (Arg or None on error, index after it)."""
        code, depth, ok = self.code, 0, True
        for j in range(open_at + 1, len(code)):
            if code[j] == "{":
                if depth == 0:
                    self.sink.error("'{' inside an argument: arguments cannot contain braces",
                                    self.span(j, j + 1),
                                    helps=["remove the inner braces, for example "
                                           "'\\constraint{x}{0, 1}'"])
                depth, ok = depth + 1, False
            elif code[j] == "}":
                if depth == 0:
                    text = code[open_at + 1:j]
                    span = self.span(open_at + 1, j) if text else self.span(open_at, j + 1)
                    return (ast.Arg(text, span) if ok else None), j + 1
                depth -= 1
        notes = []
        if self.comment is not None:
            notes.append(f"'{self.comment}' starts a comment, so the rest of the line is not "
                         "part of the argument")
        self.sink.error("unterminated '{': no matching '}' on this line",
                        self.span(open_at, open_at + 1), notes=notes,
                        helps=["close the argument with '}' on the same line"])
        return None, len(code)
