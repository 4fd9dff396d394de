"""Reading a scene: a file (or standard input) -> its text, before the parser sees it.

A scene is a few kilobytes of commands, so the reader takes at most `MAX_SCENE_BYTES` and refuses
anything that is not a regular file: `/dev/zero` would otherwise fill the memory, and a FIFO
nobody writes to would block mdslc forever. `-` reads standard input (the same cap applies); its
diagnostics name the file `<stdin>`.

The text is UTF-8. A byte-order mark at the start (some Windows editors write one) is dropped, and
a byte that is not UTF-8 is reported like any other mistake, at its line and column.
"""
from __future__ import annotations

import codecs
import os
import stat
import sys
from typing import Tuple

from ..diagnostics import Diagnostic, Span, UserError, split_lines

#: The largest scene file mdslc reads: 1 MiB, some hundred times the largest real scene.
MAX_SCENE_BYTES = 1 << 20
#: The scene argument that means standard input, and the file name its diagnostics use.
STDIN = "-"
STDIN_NAME = "<stdin>"

_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"))


class SourceError(Exception):
    """The scene could not be read at all; the message says why (the CLI prints it, exits 1)."""


def display_name(path: str) -> str:
    """The name diagnostics give the scene `path`."""
    return STDIN_NAME if path == STDIN else path


def read_scene(path: str) -> Tuple[str, str]:
    """(name for diagnostics, text) of the scene at `path` ('-': standard input).

    Raises `SourceError` when it cannot be read, `UserError` (a located diagnostic) when it is
    not UTF-8."""
    if path == STDIN:
        data = _read_capped(sys.stdin.buffer if sys.stdin is not None else None, path)
        return STDIN_NAME, decode(data, STDIN_NAME)
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer before we can refuse it.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as e:
        raise SourceError(f"cannot read '{path}': {e.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = next((what for test, what in _KINDS if test(mode)), "not a regular file")
            raise SourceError(f"cannot read '{path}': it is {kind}, not a scene file "
                              "(give a .mdsl file, or '-' to read standard input)")
    except BaseException:
        os.close(fd)
        raise
    with os.fdopen(fd, "rb", buffering=0) as f:
        data = _read_capped(f, path)
    return path, decode(data, path)


def _read_capped(f, path: str) -> bytes:
    if f is None:
        raise SourceError("cannot read the scene from standard input: it is closed")
    chunks, size = [], 0
    try:
        while size <= MAX_SCENE_BYTES:
            chunk = f.read(MAX_SCENE_BYTES + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as e:
        raise SourceError(f"cannot read '{display_name(path)}': {e.strerror}") from None
    if size > MAX_SCENE_BYTES:
        raise SourceError(f"'{display_name(path)}' is larger than {MAX_SCENE_BYTES} bytes (1 MiB), "
                          "the limit of a scene file; a scene is a few kilobytes of commands")
    return b"".join(chunks)


def decode(data: bytes, name: str) -> str:
    """The UTF-8 text of a scene (without a leading byte-order mark), or `UserError` pointing at
    the first byte that is not UTF-8."""
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8):]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        before = split_lines(data[:e.start].decode("utf-8") + "|")   # "|": the line goes on
        line, col = len(before), len(before[-1])
        shown = data.decode("utf-8", errors="replace")
        bad = " ".join(f"0x{b:02x}" for b in data[e.start:e.end])
        diag = Diagnostic(
            "error", f"the file is not UTF-8 text: byte {bad} here ({e.reason})",
            Span(name, line, col, col + 1),
            helps=("save the scene as UTF-8, the encoding of .mdsl files (most editors offer it "
                   "under 'Save with encoding'); non-ASCII text is only allowed in comments",))
        raise UserError([diag], {name: shown}) from None
