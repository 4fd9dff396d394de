"""The whole compiler in order: parse -> check -> lower -> passes -> render.

Each stage is a module of its own; this file only says in which order they run. A stage that
finds user errors raises `UserError` (through its `DiagnosticSink`) and the later ones do not run.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Tuple

from . import check, codegen, ir, lower, parser, passes
from .diagnostics import Diagnostic, DiagnosticSink
from .scene import Scene

#: The IR passes, in the order they run; each is a pure function Program -> Program.
PASSES: Tuple[Callable[[ir.Program], ir.Program], ...] = (
    passes.prune_unused_terms,   # [Program with every term] -> [Program with the scene's terms]
    passes.fold_constants,       # [Program] -> [Program with its constexpr table]
)


@dataclass(frozen=True)
class Compiled:
    scene: Scene
    program: ir.Program          # after all passes
    warnings: Tuple[Diagnostic, ...]


def front_end(text: str, file: str, sink: DiagnosticSink) -> Scene:
    """Source text -> checked Scene (or UserError with every error of the failing phase)."""
    tree = parser.parse(text, file, sink)      # [text] -> [AST with spans]
    sink.raise_if_errors()
    scene = check.check(tree, sink)            # [AST] -> [Scene: validated, defaults resolved]
    sink.raise_if_errors()
    assert scene is not None, "check() returned no scene but reported no error"
    return scene


def compile_program(text: str, file: str) -> Compiled:
    """Source text -> folded IR Program."""
    sink = DiagnosticSink()
    scene = front_end(text, file, sink)
    program = lower.lower(scene, sink)         # [Scene] -> [Program with every term of the method]
    sink.raise_if_errors()
    assert program is not None
    for run_pass in PASSES:                    # [Program] -> [Program], see PASSES
        program = run_pass(program)
    warnings = tuple(d for d in sink.items if d.severity == "warning")
    return Compiled(scene, program, warnings)


def compile_to_cpp(text: str, file: str) -> Tuple[str, Compiled]:
    """Source text -> C++ solver source."""
    compiled = compile_program(text, file)
    return codegen.render(compiled.program), compiled   # [Program] -> [C++ text]

