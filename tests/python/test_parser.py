"""Parser: the seed scene's tree, comments, spans, and recovery after syntax errors."""
from __future__ import annotations

from pathlib import Path

import pytest

from mdsl.frontend import ast
from mdsl.diagnostics import DiagnosticSink, Span
from mdsl.frontend.parser import parse

# The seed scene, unchanged (docs/language.md); it must always compile exactly as written.
SEED = Path(__file__).resolve().parents[2] / "examples" / "seed_dam_break.mdsl"


def seed_text() -> str:
    return SEED.read_text()


def parse_ok(text: str, file: str = "t.mdsl") -> ast.File:
    sink = DiagnosticSink()
    tree = parse(text, file, sink)
    assert sink.items == []
    return tree


def parse_errors(text: str):
    sink = DiagnosticSink()
    tree = parse(text, "t.mdsl", sink)
    return tree, [(d.message, d.span.line, d.span.col) for d in sink.items]


def test_seed_parses_to_its_thirteen_commands():
    tree = parse_ok(seed_text(), "dam_break.mdsl")
    assert tree.path == "dam_break.mdsl"
    assert [c.name for c in tree.commands] == [
        "system", "region", "constraint", "constraint", "region", "constraint", "constraint",
        "fluid", "density", "viscosity", "smoothing", "boundary", "parameter"]
    assert [a.text for a in tree.commands[2].args] == ["x", "0, 0.5"]
    assert [a.text for a in tree.commands[7].args] == ["water", "fluid_zone"]


def test_seed_spans_point_at_the_text():
    tree = parse_ok(seed_text(), "dam_break.mdsl")
    density = tree.commands[8]                       # "\density{1000}        # kg/m^3"
    assert density.name_span == Span("dam_break.mdsl", 15, 1, 9)
    assert density.args[0].span == Span("dam_break.mdsl", 15, 10, 14)
    assert density.span == Span("dam_break.mdsl", 15, 1, 15)   # the comment is not part of it


def test_comments_with_hash_and_percent_anywhere():
    tree = parse_ok("% a LaTeX-style comment\n"
                    "\\system{s} % trailing\n"
                    "   # indented comment\n"
                    "\\density{1000}# no space before it\n"
                    "\n\t\n")
    assert [(c.name, c.args[0].text) for c in tree.commands] == [("system", "s"),
                                                                 ("density", "1000")]


def test_arguments_keep_their_raw_text_and_may_be_separated_by_spaces():
    tree = parse_ok("\\parameter {g}  {  9.81 }\n")
    (cmd,) = tree.commands
    assert [a.text for a in cmd.args] == ["g", "  9.81 "]
    assert cmd.args[1].span == Span("t.mdsl", 1, 18, 25)


def test_empty_argument_spans_its_braces():
    (cmd,) = parse_ok("\\system{}\n").commands
    assert cmd.args == (ast.Arg("", Span("t.mdsl", 1, 8, 10)),)


def test_command_without_arguments_and_several_per_line():
    tree = parse_ok("\\a \\b{1}\\c{2}{3}\n")
    assert [(c.name, len(c.args)) for c in tree.commands] == [("a", 0), ("b", 1), ("c", 2)]


def test_windows_line_endings():
    tree = parse_ok("\\system{s}\r\n\\density{1000}\r\n")
    assert [c.args[0].text for c in tree.commands] == ["s", "1000"]


@pytest.mark.parametrize("text, message, col", [
    ("\\density{1000\n", "unterminated '{': no matching '}' on this line", 9),
    ("\\density{1000}}\n", "unmatched '}'", 15),
    ("density{1000}\n", "expected a command starting with '\\'", 1),
    ("\\constraint{x}{{0, 1}}\n", "'{' inside an argument: arguments cannot contain braces", 16),
    ("\\ {x}\n", "expected a command name after '\\'", 1),
    ("\\system{s} trailing words\n", "expected a command starting with '\\'", 12),
])
def test_each_syntax_error(text, message, col):
    tree, errors = parse_errors(text)
    assert errors == [(message, 1, col)]


def test_unterminated_argument_explains_the_comment_that_cut_it():
    sink = DiagnosticSink()
    parse("\\density{1000 % kg/m^3}\n", "t.mdsl", sink)
    (d,) = sink.items
    assert d.notes == ("'%' starts a comment, so the rest of the line is not part of the argument",)


def test_all_errors_are_reported_and_good_commands_kept():
    tree, errors = parse_errors("\\system{s\n"
                                "}\n"
                                "\\density{1000}\n"
                                "smoothing{0.02}\n"
                                "\\viscosity{{0}}\n")
    assert [(line, col) for _, line, col in errors] == [(1, 8), (2, 1), (4, 1), (5, 12)]
    assert [c.name for c in tree.commands] == ["density"]


def test_missing_backslash_help_shows_the_fix():
    sink = DiagnosticSink()
    parse("density{1000}\n", "t.mdsl", sink)
    assert sink.items[0].helps == ("commands start with a backslash: write '\\density{1000}'",)
