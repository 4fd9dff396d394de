"""Diagnostics in the GCC/Clang form that editors and CI logs parse.

    scene.mdsl:12:9: error: unknown command '\\densty'
       12 | \\densty{1000}
          |         ^~~~~~~
    help: did you mean '\\density'?

Every phase collects all of its errors in a `DiagnosticSink` before the pipeline stops, so a user
sees every mistake of a phase at once (chibicc stops at the first; we do better).
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Iterable, List, Optional, Sequence, Tuple


@dataclass(frozen=True)
class Span:
    """A range in one line of a source file. Lines and columns count from 1; `end_col` is
    exclusive, so a one-character span has `end_col == col + 1`. `line == 0` means the file as a
    whole (for example a required command that is missing)."""
    file: str
    line: int
    col: int
    end_col: int

    def __post_init__(self) -> None:
        if self.end_col <= self.col:
            object.__setattr__(self, "end_col", self.col + 1)


@dataclass(frozen=True)
class Diagnostic:
    severity: str                      # "error" | "warning"
    message: str
    span: Optional[Span] = None        # None: about the whole file (e.g. a missing command)
    notes: Tuple[str, ...] = ()
    helps: Tuple[str, ...] = ()


class UserError(Exception):
    """Raised when a phase has found errors; the CLI prints them and exits 1."""

    def __init__(self, diagnostics: Sequence[Diagnostic]):
        super().__init__(f"{len(diagnostics)} error(s)")
        self.diagnostics = tuple(diagnostics)


@dataclass
class DiagnosticSink:
    """Collects the diagnostics of one compilation. Not shared between compilations."""
    items: List[Diagnostic] = field(default_factory=list)

    def error(self, message: str, span: Optional[Span] = None, *,
              notes: Iterable[str] = (), helps: Iterable[str] = ()) -> None:
        self.items.append(Diagnostic("error", message, span, tuple(notes), tuple(helps)))

    def warning(self, message: str, span: Optional[Span] = None, *,
                notes: Iterable[str] = (), helps: Iterable[str] = ()) -> None:
        self.items.append(Diagnostic("warning", message, span, tuple(notes), tuple(helps)))

    @property
    def errors(self) -> List[Diagnostic]:
        return [d for d in self.items if d.severity == "error"]

    def raise_if_errors(self) -> None:
        """End of a phase: stop the pipeline if this phase (or an earlier one) found errors."""
        if self.errors:
            raise UserError(self.items)


def closest(word: str, candidates: Iterable[str]) -> Optional[str]:
    """The candidate closest to `word`, or None when nothing is close."""
    best = difflib.get_close_matches(word, sorted(set(candidates)), n=1, cutoff=0.6)
    return best[0] if best else None


def did_you_mean(word: str, candidates: Iterable[str], *, prefix: str = "") -> Optional[str]:
    """`help:` text for the closest candidate, or None when nothing is close."""
    best = closest(word, candidates)
    return f"did you mean '{prefix}{best}'?" if best else None


def render(diag: Diagnostic, source_lines: Optional[Sequence[str]] = None) -> str:
    """One diagnostic as text: location, message, source line with a caret, notes and helps."""
    out = []
    if diag.span is not None:
        s = diag.span
        where = f"{s.file}:{s.line}:{s.col}" if s.line > 0 else s.file
        out.append(f"{where}: {diag.severity}: {diag.message}")
        if s.line > 0 and source_lines is not None and 1 <= s.line <= len(source_lines):
            text = source_lines[s.line - 1].rstrip("\n").expandtabs(1)
            gutter = f"{s.line:5d}"
            width = max(1, min(s.end_col, len(text) + 1) - s.col)
            out.append(f"{gutter} | {text}")
            out.append(f"{' ' * len(gutter)} | {' ' * (s.col - 1)}^{'~' * (width - 1)}")
    else:
        out.append(f"{diag.severity}: {diag.message}" if diag.severity else diag.message)
    out.extend(f"note: {n}" for n in diag.notes)
    out.extend(f"help: {h}" for h in diag.helps)
    return "\n".join(out)


def render_all(diags: Sequence[Diagnostic], sources: dict) -> str:
    """All diagnostics, each followed by a blank line, and a closing count of errors.

    `sources` maps a file name to its text, for the source lines under each message."""
    lines_of = {f: t.splitlines() for f, t in sources.items()}
    parts = []
    for d in diags:
        file_lines = lines_of.get(d.span.file) if d.span else None
        parts.append(render(d, file_lines))
    n_err = sum(d.severity == "error" for d in diags)
    n_warn = sum(d.severity == "warning" for d in diags)
    tail = []
    if n_err:
        tail.append(f"{n_err} error{'s' if n_err != 1 else ''}")
    if n_warn:
        tail.append(f"{n_warn} warning{'s' if n_warn != 1 else ''}")
    text = "\n".join(parts)
    if tail:
        text += "\n" + " and ".join(tail) + " generated."
    return text


def whole_file(file: str) -> Span:
    """The span of a diagnostic about the file as a whole."""
    return Span(file, 0, 0, 1)
