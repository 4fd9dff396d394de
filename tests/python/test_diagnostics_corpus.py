"""Golden diagnostics: every `tests/diagnostics/*.mdsl` holds one mistake (or, in the `many_*`
files, several); its `.expected` is the exact text the compiler prints for it.

Each case runs through the real pipeline (parse, check, lower), which stops after the first phase
that found errors.
Update the golden files after a deliberate change of wording with

    MDSL_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/python/test_diagnostics_corpus.py

and review the diff before committing it.
"""
from __future__ import annotations

import difflib
import os
from pathlib import Path

import pytest

from mdsl import pipeline
from mdsl.frontend import source
from mdsl.diagnostics import UserError, render_all

CORPUS = Path(__file__).resolve().parents[1] / "diagnostics"
CASES = sorted(CORPUS.glob("*.mdsl"))
UPDATE = os.environ.get("MDSL_UPDATE_GOLDEN") == "1"


def front_end(path: Path):
    """(errors, rendered text) of compiling one case, read as mdslc reads a scene (bytes: some
    cases are not UTF-8 or start with a byte-order mark)."""
    text, sources = "", {}
    try:
        text = source.decode(path.read_bytes(), path.name)
        diagnostics = pipeline.compile_program(text, path.name).warnings
    except UserError as e:
        diagnostics, sources = e.diagnostics, e.sources
    errors = [d for d in diagnostics if d.severity in ("error", "fatal error")]
    return errors, render_all(diagnostics, {path.name: text, **sources}) + "\n"


def test_corpus_has_enough_cases():
    assert len(CASES) >= 20


def test_every_expected_file_has_its_case():
    orphans = [p.name for p in CORPUS.glob("*.expected") if not p.with_suffix(".mdsl").exists()]
    assert not orphans


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_diagnostics_match_golden(path: Path):
    errors, got = front_end(path)
    # A case that compiles cleanly tests nothing: each must hold a mistake.
    assert errors, f"{path.name} compiled without errors"
    golden = path.with_suffix(".expected")
    if UPDATE:
        golden.write_text(got)
        return
    assert golden.exists(), f"{golden.name} is missing; create it with MDSL_UPDATE_GOLDEN=1"
    want = golden.read_text()
    if got != want:
        diff = "".join(difflib.unified_diff(want.splitlines(True), got.splitlines(True),
                                            f"{golden.name} (expected)", f"{path.name} (got)"))
        pytest.fail(f"diagnostics of {path.name} differ from {golden.name}:\n{diff}",
                    pytrace=False)


def test_many_errors_reports_all_of_them():
    for name, at_least in (("many_errors.mdsl", 5), ("many_syntax_errors.mdsl", 5)):
        errors, _ = front_end(CORPUS / name)
        assert len(errors) >= at_least, name
