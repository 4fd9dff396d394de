"""Reading a scene and showing its mistakes: what a hostile or unusual file does to mdslc.

Each class of the issue has a test that builds many members of the class: every kind of error
flood is capped, every line break Python knows but editors do not is tested, every position of a
bad byte is located, every kind of file that is not a scene is refused without blocking.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
from hypothesis import given, settings, strategies as st

from mdsl import diagnostics, pipeline
from mdsl.frontend import source
from mdsl.diagnostics import (DEFAULT_MAX_ERRORS, SOURCE_WIDTH, Diagnostic, Span, UserError,
                              render, split_lines)

from conftest import EXAMPLES, REPO, mdslc

SEED = EXAMPLES / "seed_dam_break.mdsl"
COMPILER = REPO / "compiler"
PROPERTY = settings(max_examples=200, deadline=None, derandomize=True, database=None)


def compile_errors(text: str, **kw):
    try:
        pipeline.compile_program(text, "t.mdsl", **kw)
    except UserError as e:
        return e.diagnostics
    return ()


# --- error floods ------------------------------------------------------------------------------

# One mistake of each phase, to be repeated: parser (stray '}', stray text, unterminated '{'),
# checker (unknown command, bad number, command before its region).
FLOODS = {
    "unmatched_brace": "}" * 500,
    "stray_words": "word \\x " * 500,
    "unterminated": "\\density{1\n" * 500,
    "unknown_command": "\\densty{1}\n" * 500,
    "bad_number": "\\system{s}\n" + "\\region{r}{box}\n\\constraint{x}{0, a}\n" * 500,
    "constraint_first": "\\constraint{x}{0, 1}\n" * 500,
}


@pytest.mark.parametrize("name", sorted(FLOODS))
def test_every_kind_of_error_flood_stops_at_the_limit(name):
    diags = compile_errors(FLOODS[name])
    errors = [d for d in diags if d.severity == "error"]
    assert len(errors) == DEFAULT_MAX_ERRORS
    assert diags[-1].severity == "fatal error"
    assert diags[-1].message == "too many errors emitted, stopping now"
    assert "--max-errors 0" in diags[-1].helps[0]


def test_max_errors_option_sets_the_limit_and_zero_lifts_it(tmp_path):
    scene = tmp_path / "flood.mdsl"
    scene.write_text("}" * 60 + "\n")
    for option, expected in (("5", 5), ("0", 60), ("100", 60)):
        result = mdslc(scene, "--max-errors", option)
        assert result.returncode == 1
        assert result.stderr.count(": error: unmatched '}'") == expected
        assert ("fatal error: too many errors" in result.stderr) == (expected < 60)
        assert f"{expected} error{'s' if expected > 1 else ''} generated." in result.stderr
    bad = mdslc(scene, "--max-errors", "-1")
    assert bad.returncode == 1 and "expected a whole number" in bad.stderr


def test_a_long_line_of_garbage_prints_little(tmp_path):
    # The case: 20 000 '}' gave 20 000 errors and 602 MB on stderr.
    scene = tmp_path / "long.mdsl"
    scene.write_text("}" * 20_000 + "\n")
    result = mdslc(scene)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert len(result.stderr) < 20 * 4 * (SOURCE_WIDTH + 40)
    assert result.stderr.count("error: unmatched '}'") == DEFAULT_MAX_ERRORS


# --- echoed source lines -----------------------------------------------------------------------

def _caret_column(rendered: str) -> int:
    """0-based column, in the echoed text, of the caret under it."""
    caret_line = rendered.splitlines()[2]
    return caret_line.index("^") - caret_line.index("|") - 2


@PROPERTY
@given(line=st.text(alphabet=st.characters(codec="utf-8"), min_size=1, max_size=3000),
       data=st.data())
def test_echoed_lines_are_short_and_the_caret_is_under_the_span(line, data):
    line = line.replace("\n", " ").replace("\r", " ")
    col = data.draw(st.integers(1, len(line)))
    end = data.draw(st.integers(col + 1, len(line) + 1))
    text = render(Diagnostic("error", "m", Span("f", 1, col, end)), [line])
    shown = text.splitlines()[1].split(" | ", 1)[1]
    assert len(shown) <= SOURCE_WIDTH + 2            # the window and two '…'
    offset = _caret_column(text)
    # The character above the caret is the one the span starts at (control characters are
    # shown as '?', tabs as one space).
    expected = line[col - 1]
    expected = " " if expected == "\t" else expected
    if diagnostics._CONTROL.match(expected):
        expected = "?"
    assert shown[offset] == expected
    assert shown.startswith("…") == (len(line) > SOURCE_WIDTH and shown[0] == "…")


def test_a_long_line_is_cut_around_the_caret_with_marks():
    line = " " * 5000 + "\\densty{1}  # " + "y" * 5000
    diags = compile_errors(line + "\n")
    text = diagnostics.render_all(diags, {"t.mdsl": line})
    shown = text.splitlines()[1].split(" | ", 1)[1]
    assert shown.startswith("…") and shown.endswith("…") and "\\densty{1}" in shown
    assert "t.mdsl:1:5001: error: unknown command '\\densty'" in text
    assert shown[_caret_column(text):].startswith("\\densty")


def test_control_characters_in_a_line_do_not_reach_the_terminal():
    line = "\\densty{1} # \x1b[2J\x07 bell"
    diags = compile_errors(line + "\n")
    text = diagnostics.render_all(diags, {"t.mdsl": line})
    assert "\x1b" not in text and "\x07" not in text


# --- what is read ------------------------------------------------------------------------------

def test_files_that_are_not_scenes_are_refused_at_once(tmp_path):
    fifo = tmp_path / "fifo.mdsl"
    os.mkfifo(fifo)
    cases = {"/dev/zero": "a character device", str(fifo): "a FIFO (named pipe)",
             str(tmp_path): "a directory"}
    for path, kind in cases.items():
        # A FIFO nobody writes to blocked mdslc forever, /dev/zero filled the memory.
        result = subprocess.run([sys.executable, "-m", "mdsl", path], capture_output=True,
                                text=True, timeout=60)
        assert result.returncode == 1, path
        assert f"cannot read '{path}': it is {kind}, not a scene file" in result.stderr


def test_the_size_of_a_scene_is_capped(tmp_path):
    big = tmp_path / "big.mdsl"
    big.write_bytes(b"#" * source.MAX_SCENE_BYTES + b"\n")
    result = mdslc(big)
    assert result.returncode == 1
    assert f"larger than {source.MAX_SCENE_BYTES} bytes (1 MiB)" in result.stderr
    at_limit = tmp_path / "ok.mdsl"
    at_limit.write_bytes(SEED.read_bytes().ljust(source.MAX_SCENE_BYTES, b" "))
    assert mdslc(at_limit, "--emit", "ir").returncode == 0


def test_standard_input_is_a_scene_named_stdin(tmp_path):
    good = subprocess.run([sys.executable, "-m", "mdsl", "-", "-o", str(tmp_path / "s.cpp")],
                          input=SEED.read_bytes(), capture_output=True)
    assert good.returncode == 0
    assert "<stdin>" in (tmp_path / "s.cpp").read_text().splitlines()[3]
    to_stdout = subprocess.run([sys.executable, "-m", "mdsl", "-"], input=SEED.read_bytes(),
                               capture_output=True)
    assert to_stdout.returncode == 0 and to_stdout.stdout.startswith(b"// ====")
    bad = subprocess.run([sys.executable, "-m", "mdsl", "-"], capture_output=True, text=True,
                         input=SEED.read_text().replace("\\density", "\\densty"))
    assert bad.returncode == 1 and "<stdin>:15:1: error: unknown command '\\densty'" in bad.stderr
    exe = subprocess.run([sys.executable, "-m", "mdsl", "-", "--emit", "exe"],
                         input=SEED.read_text(), capture_output=True, text=True)
    assert exe.returncode == 1 and "--emit exe needs a file name for -o" in exe.stderr


def test_a_byte_order_mark_is_accepted_and_shifts_nothing(tmp_path):
    scene = tmp_path / "bom.mdsl"
    scene.write_bytes(b"\xef\xbb\xbf" + SEED.read_bytes())
    assert mdslc(scene, "--emit", "ir").returncode == 0
    scene.write_bytes(b"\xef\xbb\xbf\\systm{x}\n")
    result = mdslc(scene)
    assert f"{scene}:1:1: error: unknown command '\\systm'" in result.stderr


@PROPERTY
@given(st.data())
def test_the_first_byte_that_is_not_utf8_is_located_like_an_editor(data):
    text = SEED.read_text().replace("\n", data.draw(st.sampled_from(["\n", "\r\n", "\r"])))
    at = data.draw(st.integers(0, len(text)))
    bad = data.draw(st.sampled_from([b"\xff", b"\xe9", b"\xc3(", b"\x80"]))
    raw = text[:at].encode() + bad + text[at:].encode()
    with pytest.raises(UserError) as e:
        source.decode(raw, "t.mdsl")
    (diag,) = e.value.diagnostics
    # Where an editor shows the byte: lines end at \n, \r\n, \r; columns count characters.
    before = re.split(r"\r\n|\r|\n", text[:at])
    assert (diag.span.line, diag.span.col) == (len(before), len(before[-1]) + 1)
    assert diag.message.startswith(f"the file is not UTF-8 text: byte 0x{bad[0]:02x}")
    shown = diagnostics.render_all(e.value.diagnostics, e.value.sources)
    assert f"t.mdsl:{len(before)}:{len(before[-1]) + 1}: error:" in shown
    assert "position" not in shown and "offset" not in shown


def test_bad_utf8_through_mdslc_is_a_diagnostic(tmp_path):
    scene = tmp_path / "latin1.mdsl"
    scene.write_bytes(SEED.read_bytes().replace(b"water column", b"colonne d'eau \xe9"))
    result = mdslc(scene)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    # '# Define fluid region (colonne d'eau ' is 37 characters: the byte is in column 38.
    assert f"{scene}:3:38: error: the file is not UTF-8 text: byte 0xe9" in result.stderr


# --- line counting -----------------------------------------------------------------------------

# Every character str.splitlines() takes as a line break besides \n, \r\n and \r.
NOT_LINE_BREAKS = ["\x0b", "\x0c", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"]


def test_no_module_counts_lines_with_splitlines():
    """The next place that counts lines must use diagnostics.split_lines too."""
    offenders = [f"{p.name}:{n}" for p in sorted(COMPILER.rglob("*.py"))
                 for n, line in enumerate(p.read_text().splitlines(), 1)
                 if ".splitlines(" in line and not line.lstrip().startswith("#")
                 and "`str.splitlines`" not in line]
    assert offenders == []


@pytest.mark.parametrize("char", NOT_LINE_BREAKS, ids=[hex(ord(c)) for c in NOT_LINE_BREAKS])
def test_only_newlines_end_lines(char):
    text = f"\\system{{s}}  # a comment with {char} inside\n\\densty{{1}}\n"
    (diag, *_) = compile_errors(text)
    assert (diag.message, diag.span.line, diag.span.col) == ("unknown command '\\densty'", 2, 1)
    shown = diagnostics.render_all([diag], {"t.mdsl": text})
    assert "    2 | \\densty{1}" in shown
    assert split_lines(text) == text.split("\n")[:-1]


@pytest.mark.parametrize("ending", ["\n", "\r\n", "\r"])
def test_each_real_line_ending_counts(ending):
    text = ending.join(["\\system{s}", "", "\\densty{1}", ""])
    (diag, *_) = compile_errors(text)
    assert diag.span.line == 3


# --- what a number and a name are ----------------------------------------------------------------

@pytest.mark.parametrize("digits", ["١٠٠٠", "１０００", "१०००", "１e3", "1\u0660"])
def test_only_ascii_digits_make_numbers(digits):
    text = SEED.read_text().replace("\\density{1000}", f"\\density{{{digits}}}")
    (diag, *_) = compile_errors(text)
    assert diag.message == f"expected a number, found '{digits}'"
    assert diag.helps == ("write numbers with the ASCII digits 0-9",)


@pytest.mark.parametrize("name", ["ｗａｔｅｒ", "wäter", "水", "x\u0660"])
def test_only_ascii_names(name):
    text = SEED.read_text().replace("\\system{dam_break}", f"\\system{{{name}}}")
    (diag, *_) = compile_errors(text)
    assert diag.message.startswith("expected a system name")


def test_no_regex_of_the_compiler_matches_unicode_classes():
    """\\d, \\w, \\s and \\b match far more than ASCII in Python; the next regex written with
    one of them must say re.ASCII (or spell its class out)."""
    offenders = []
    for p in sorted(COMPILER.rglob("*.py")):
        for n, line in enumerate(p.read_text().splitlines(), 1):
            if re.search(r"\bre\.\w+\(", line) and re.search(r"\\[dwsbDWSB]", line) \
                    and "re.ASCII" not in line and "re.A)" not in line:
                offenders.append(f"{p.name}:{n}: {line.strip()}")
    assert offenders == []


# --- region notes ------------------------------------------------------------------------------

CORPUS = REPO / "tests" / "diagnostics"


def test_every_error_at_a_region_use_points_at_its_definition():
    """Each corpus error reported on a \\fluid, \\boundary or \\domain line that names a region
    of the file carries 'region x defined here' at that region's \\region line."""
    checked = 0
    for case in sorted(CORPUS.glob("*.mdsl")):
        try:
            text = source.decode(case.read_bytes(), case.name)
        except UserError:
            continue                                  # not UTF-8: no region to speak of
        try:
            diags = pipeline.compile_program(text, case.name).warnings
        except UserError as e:
            diags = e.diagnostics
        lines = split_lines(text)
        defined = {m.group(1): n for n, line in enumerate(lines, 1)
                   if (m := re.match(r"\s*\\region\{(\w+)\}", line))}
        for d in diags:
            if d.span is None or d.span.line == 0:
                continue
            if not re.match(r"\s*\\(fluid|boundary|domain)\{", lines[d.span.line - 1]):
                continue
            for name in set(re.findall(r"'(\w+)'", d.message)) & set(defined):
                notes = [n for n in d.notes if isinstance(n, diagnostics.Note)]
                assert any(n.message == f"region '{name}' defined here"
                           and n.span.line == defined[name] for n in notes), (case.name, d)
                checked += 1
    assert checked >= 10
