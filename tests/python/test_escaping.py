"""Text from the user reaches the generated C++ only as data: never as code.

The scene's path was pasted into a C++ string and a comment; a folder named
`x";static int pwned = std::system("echo INJECTED");const char* y="` ran a command in every
solver built from it. These tests check the printers on arbitrary strings (Hypothesis), check the
literal printer against a real compiler, check that no path can change the code a scene generates
(a small C++ lexer compares the code outside literals and comments), and build and run one solver
from a folder with a hostile name.
"""
from __future__ import annotations

import os
import random
import re
import shutil
import subprocess

import pytest
from hypothesis import given, settings, strategies as st

from mdsl.backend import codegen
from mdsl import pipeline

from conftest import EXAMPLES, mdslc

SEED = EXAMPLES / "seed_dam_break.mdsl"
PROPERTY = settings(max_examples=300, deadline=None, derandomize=True, database=None)
INJECTION = 'x";static int pwned = std::system("echo INJECTED");const char* y="'

# Paths as Python holds them: any text, and any bytes (a file name that is not UTF-8 arrives as
# surrogate escapes, as os.fsdecode gives it).
paths = st.one_of(st.text(), st.binary().map(lambda b: b.decode("utf-8", "surrogateescape")))

HOSTILE = [INJECTION, "a\"b", "back\\slash", "new\nline", "cr\rreturn", "\\x41BC", "\\1234",
           "tri??/graph", "end\\", "tab\there", "*/ /* //", "é水\u2028\u2029\x85", "nul\x00",
           "\udcff\udc80 not utf-8", "'quote'", "\x1b[2J", "${HOME} $(id) `id`"]


# --- a C++ string-literal reader -------------------------------------------------------------

_SIMPLE = {"n": 10, "t": 9, "r": 13, '"': 34, "\\": 92, "?": 63, "'": 39, "a": 7, "b": 8,
           "f": 12, "v": 11, "0": 0}


def read_literal(code: str, i: int = 0):
    """(bytes, index after) of the C++ narrow string literal starting at code[i] == '"'."""
    assert code[i] == '"'
    out, i = bytearray(), i + 1
    while True:
        c = code[i]
        if c == '"':
            return bytes(out), i + 1
        assert c != "\n", "a raw newline inside a string literal"
        if c != "\\":
            out += c.encode()
            i += 1
            continue
        e = code[i + 1]
        if e in "01234567":
            m = re.match(r"[0-7]{1,3}", code[i + 1:])
            out.append(int(m.group(), 8))
            i += 1 + len(m.group())
        elif e == "x":                       # greedy: every hex digit that follows
            m = re.match(r"[0-9a-fA-F]+", code[i + 2:])
            out.append(int(m.group(), 16) & 0xFF)
            i += 2 + len(m.group())
        else:
            out.append(_SIMPLE[e])
            i += 2


def code_outside_literals(cpp: str) -> str:
    """The C++ with every comment removed and every string or character literal replaced by a
    placeholder: what the compiler sees as code. A lone CR ends a line as a newline does (GCC),
    and line splices (backslash-newline) are applied first, as translation phase 2 does."""
    assert "\x00" not in cpp, "a NUL byte in the generated code"
    text = cpp.replace("\r\n", "\n").replace("\r", "\n").replace("\\\n", "")
    out, i = [], 0
    while i < len(text):
        if text.startswith("//", i):
            i = text.find("\n", i)
            i = len(text) if i < 0 else i
        elif text.startswith("/*", i):
            i = text.index("*/", i + 2) + 2
            out.append(" ")
        elif text[i] == '"':
            _, i = read_literal(text, i)
            out.append('"STR"')
        elif text[i] == "'" and re.match(r"'(\\.|[^'\\])'", text[i:]):
            m = re.match(r"'(\\.|[^'\\])'", text[i:])
            out.append("'C'")
            i += len(m.group())
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


# --- the printers ----------------------------------------------------------------------------

@PROPERTY
@given(paths)
def test_string_literal_holds_exactly_the_bytes(text):
    literal = codegen.cpp_string_literal(text)
    assert all(" " <= ch <= "~" for ch in literal), "only printable ASCII in the generated code"
    data, end = read_literal(literal)
    assert end == len(literal)
    assert data == text.encode("utf-8", "surrogateescape")


@PROPERTY
@given(paths)
def test_comment_quote_cannot_leave_the_comment(text):
    quoted = codegen.cpp_comment_quote(text)
    assert quoted.startswith("'") and quoted.endswith("'")
    assert all(ch.isprintable() for ch in quoted)          # no newline, CR, control, U+2028
    assert not any(0xD800 <= ord(ch) <= 0xDFFF for ch in quoted)
    quoted.encode("utf-8")                                   # a .cpp file can hold it
    cpp = f"int a; // scene {quoted}\nint b;\n"
    assert code_outside_literals(cpp) == "int a; \nint b;\n"


def test_string_literals_compile_to_the_same_bytes(tmp_path):
    """The printer against g++: greedy \\x escapes, octal escapes followed by digits, trigraphs."""
    cxx = shutil.which(os.environ.get("CXX", "g++")) or shutil.which("c++")
    if cxx is None:
        pytest.skip("no C++ compiler")
    rng = random.Random(6)
    alphabet = "0123456789abcdefABCDEFx?\\\"'\n\r\t /é水\x01\x7f"
    cases = HOSTILE[:13] + ["".join(rng.choice(alphabet) for _ in range(rng.randint(1, 20)))
                            for _ in range(300)]
    body = ",\n".join(f"{{{codegen.cpp_string_literal(c)}, sizeof({codegen.cpp_string_literal(c)}) - 1}}"
                      for c in cases)
    program = tmp_path / "literals.cpp"
    program.write_text("#include <cstdio>\nstruct S { const char* s; unsigned long n; };\n"
                       f"static const S cases[] = {{\n{body}\n}};\n"
                       "int main() { for (const S& c : cases) { std::printf(\"%lu:\", c.n);"
                       " std::fwrite(c.s, 1, c.n, stdout); } }\n")
    subprocess.run([cxx, "-std=c++17", "-trigraphs", "-o", str(tmp_path / "literals"),
                    str(program)], check=True, capture_output=True)
    out = subprocess.run([str(tmp_path / "literals")], check=True, capture_output=True).stdout
    got, i = [], 0
    while i < len(out):
        colon = out.index(b":", i)
        n = int(out[i:colon])
        got.append(out[colon + 1:colon + 1 + n])
        i = colon + 1 + n
    assert got == [c.encode("utf-8", "surrogateescape") for c in cases]


# --- no path changes the code ----------------------------------------------------------------

def generate(path: str) -> str:
    cpp, _ = pipeline.compile_to_cpp(SEED.read_text(), path)
    return cpp


BENIGN = generate("scene.mdsl")


def _check_render(path: str) -> None:
    cpp = generate(path)
    cpp.encode("utf-8")
    assert code_outside_literals(cpp) == code_outside_literals(BENIGN)
    assert cpp.count("info.scene_file = ") == 1
    at = cpp.index("info.scene_file = ") + len("info.scene_file = ")
    assert read_literal(cpp, at)[0] == path.encode("utf-8", "surrogateescape")


@pytest.mark.parametrize("path", HOSTILE, ids=range(len(HOSTILE)))
def test_hostile_paths_change_no_code(path):
    _check_render(path)


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(paths)
def test_no_path_changes_the_code(path):
    _check_render(path)


def test_only_identifiers_reach_the_code_unquoted():
    """Names are identifiers by check.py; codegen refuses anything else as a bug (exit 2),
    and every other string of the template context is built from mdslc's own texts."""
    compiled = pipeline.compile_program(SEED.read_text(), "s.mdsl")
    program = compiled.program
    with pytest.raises(ValueError, match="not an identifier"):
        codegen.context(program.replace(name='x";system("id");"'))
    walls = tuple(s if s.role == "fluid" else s.__class__(**{**s.__dict__, "region": "a'b"})
                  for s in program.sources)
    with pytest.raises(ValueError, match="not an identifier"):
        codegen.context(program.replace(sources=walls))


def test_depfile_paths_are_escaped_or_refused(tmp_path):
    odd = tmp_path / "a b#c$d"
    odd.mkdir()
    scene = odd / "s.mdsl"
    scene.write_bytes(SEED.read_bytes())
    dep = tmp_path / "s.d"
    mdslc(scene, "-o", tmp_path / "s.cpp", "--depfile", dep, check=True)
    first = dep.read_text().splitlines()[1].strip().rstrip("\\").strip()
    assert first == str(scene).replace("$", "$$").replace("#", "\\#").replace(" ", "\\ ")
    nl = tmp_path / "new\nline"
    nl.mkdir()
    (nl / "s.mdsl").write_bytes(SEED.read_bytes())
    result = mdslc(nl / "s.mdsl", "-o", tmp_path / "t.cpp", "--depfile", tmp_path / "t.d")
    assert result.returncode == 1 and "Make cannot read a path with a line break" in result.stderr
    assert not (tmp_path / "t.cpp").exists() and not (tmp_path / "t.d").exists()


# --- end to end ------------------------------------------------------------------------------

def test_a_solver_built_in_a_hostile_folder_runs_no_command(tmp_path):
    """The issue's folder name, with a second folder of quotes, backslashes, a hex escape, a
    trigraph and a newline below it: the solver builds, runs nothing, and prints the path."""
    folder = tmp_path / INJECTION / "b\\x41 ??/ \"q\" 'é'\nline two"
    folder.mkdir(parents=True)
    scene = folder / "scene.mdsl"
    scene.write_bytes(SEED.read_bytes())
    exe = tmp_path / "solver"
    result = mdslc(scene, "--emit", "exe", "-o", exe, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    mask = os.umask(0)
    os.umask(mask)
    assert exe.stat().st_mode & 0o777 == 0o777 & ~mask      # as the linker would make it
    help_text = subprocess.run([str(exe), "--help"], capture_output=True, text=True, cwd=tmp_path,
                               timeout=60)
    assert help_text.returncode == 0
    # The folder's name holds the words 'echo INJECTED'; run, echo would print a line of its own.
    assert "INJECTED" not in (help_text.stdout + help_text.stderr).splitlines()
    assert f"({scene}," in help_text.stdout             # cli.hpp: "... scene 'x' (path, 2D)"
    run = subprocess.run([str(exe), "--t-end", "0.0005", "--out", "out"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "INJECTED" not in (run.stdout + run.stderr).splitlines()
    assert str(scene) in run.stdout + run.stderr         # the start banner names the scene
