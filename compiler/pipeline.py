"""The whole compiler in order: parse -> check -> lower -> passes -> render.

Each stage is a module of its own; this file only says in which order they run. A stage that
finds user errors raises `UserError` (through its `DiagnosticSink`) and the later ones do not run.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, Tuple

from . import ir
from .backend import codegen
from .frontend import check, parser, source
from .ir import lower, passes, quantities
from .diagnostics import DEFAULT_MAX_ERRORS, Diagnostic, DiagnosticSink
from .limits import Limits
from .frontend.scene import Scene

#: The IR passes, in the order they run; each is a pure function Program -> Program.
PASSES: Tuple[Callable[[ir.Program], ir.Program], ...] = (
    passes.prune_unused_models,  # [Program with every chosen model] -> [the models with weight]
    passes.fold_constants,       # [Program] -> [Program with its constexpr table]
    passes.count_particles,      # [Program] -> [Program with its particle and cell counts]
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


def compile_program(text: str, file: str, *, limits: Limits = Limits(),
                    max_errors: int = DEFAULT_MAX_ERRORS) -> Compiled:
    """Source text -> folded IR Program."""
    sink = DiagnosticSink(max_errors=max_errors)
    scene = front_end(text, file, sink)
    program = lower.lower(scene, sink)         # [Scene] -> [Program with every term of the method]
    sink.raise_if_errors()
    assert program is not None
    for run_pass in PASSES:                    # [Program] -> [Program], see PASSES
        program = run_pass(program)
    quantities.check(program, limits, sink)    # [Program] -> [its derived numbers, or errors]
    sink.raise_if_errors()
    warnings = tuple(d for d in sink.items if d.severity == "warning")
    return Compiled(scene, program, warnings)


def compile_to_cpp(text: str, file: str, *, limits: Limits = Limits(),
                   max_errors: int = DEFAULT_MAX_ERRORS, cell_index: str = "auto",
                   pairs: str = codegen.DEFAULT_PAIR_LOOP) -> Tuple[str, Compiled]:
    """Source text -> C++ solver source (`cell_index`: auto, dense or hashed; codegen.cell_index;
    `pairs`: the default pair loop, float, double or scalar; codegen.pair_loop)."""
    compiled = compile_program(text, file, limits=limits, max_errors=max_errors)
    return codegen.render(compiled.program, cell_index, pairs), compiled   # [Program] -> [C++ text]



def runtime_parameters(path) -> Dict[str, float]:
    """The run-time parameters of a scene file (its `\\runtime{name}` commands) and their
    defaults (the scene's \\parameter value, or the model's default), in the order the scene
    marks them: what the solver's `--set name=VALUE` takes. {} for a scene without any.
    Raises UserError, with the diagnostics, for a scene that does not compile."""
    name = str(path)
    compiled = compile_program(source.decode(Path(path).read_bytes(), name), name)
    values = {c.name: c.value for c in compiled.program.constants}
    return {n: values[n] for n in compiled.program.runtime_names}
