"""`mdslc`: the command line of the compiler.

Exit statuses: 0 success, 1 an error in the user's scene, files or build environment (with a
diagnostic that says what to fix, never a traceback), 2 a bug in mdslc itself.

Outputs are written atomically (a temporary file in the same folder, then a rename), so a run that
fails never leaves a half-written file, and no output may be the scene itself or another output.
"""
from __future__ import annotations

import argparse
import os
import shlex
import stat
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

from . import pipeline
from .backend import build, codegen, resources
from .frontend import source
from ._version import __version__
from .diagnostics import DEFAULT_MAX_ERRORS, UserError, render_all
from .limits import DEFAULT_MAX_CELLS, DEFAULT_MAX_PARTICLES, PRECISIONS, Limits

EXIT_OK, EXIT_USER, EXIT_BUG = 0, 1, 2

DESCRIPTION = """\
Compile an SPH scene description (.mdsl) into a standalone C++/OpenMP solver.

  mdslc dam_break.mdsl -o sph_solver.cpp      write the solver's C++ source
  mdslc dam_break.mdsl --emit exe -o solver   build the solver executable directly
  mdslc dam_break.mdsl --emit ir              print the solver IR as JSON
  mdslc - -o solver.cpp < dam_break.mdsl      read the scene from standard input
  mdslc sweep study.toml [--run-local]        a parameter study: one solver per distinct
                                              compile-time values, a Slurm job array and a
                                              local runner (mdslc sweep --help, docs/batch.md)

The language is described in docs/language.md. The generated solver has its own --help
(run time, output interval, HDF5/XDMF snapshots, CSV, statistics, threads)."""

EPILOG = f"""\
limits: a scene file is at most {source.MAX_SCENE_BYTES} bytes (1 MiB). Scenes needing more than
--max-particles particles or --max-cells neighbour-grid cells are refused (raise the limits with
those options); the counts are in the generated file's header and in --emit ir.

exit status: 0 success, 1 error in the scene or the build environment, 2 a bug in mdslc.
environment for --emit exe: CXX, CXXFLAGS, HDF5_ROOT, EIGEN3_INCLUDE_DIR."""

#: Options whose value may start with '-' (compiler flags): `--cxxflags -O2` is read as
#: `--cxxflags=-O2`, because argparse would take '-O2' for an option of its own.
_DASH_VALUE_OPTIONS = ("--cxxflags",)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse would exit 2, which means "bug" here
        self.print_usage(sys.stderr)
        _stderr(f"mdslc: error: {message}\n(run 'mdslc --help' for the options)\n")
        raise SystemExit(EXIT_USER)


def _count(text: str) -> int:
    """A whole number >= 0 for the --max-* options; '1e8' and '100_000_000' are fine too."""
    try:
        value = float(text.replace("_", "")) if text.strip() else -1.0
    except ValueError:
        value = -1.0
    if not (value >= 0 and value == int(value)):
        raise argparse.ArgumentTypeError(f"expected a whole number 0 or more, found '{text}'")
    return int(value)


def make_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mdslc", description=DESCRIPTION, epilog=EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", nargs="?", help="the scene file (.mdsl), or '-' for standard input")
    p.add_argument("-o", "--output", metavar="PATH",
                   help="output file ('-' for standard output); default: the scene's name with "
                        ".cpp (cpp), no suffix (exe), standard output (ir, and cpp of a scene "
                        "read from standard input)")
    p.add_argument("--emit", choices=("cpp", "ir", "exe"), default="cpp",
                   help="what to produce (default: cpp)")
    p.add_argument("--depfile", metavar="FILE",
                   help="also write a Makefile-style dependency file listing the scene, the "
                        "templates and the runtime headers the output depends on")
    p.add_argument("--cxxflags", metavar="FLAGS", default="",
                   help="extra compiler flags for --emit exe, split like a shell would, e.g. "
                        "--cxxflags '-march=x86-64-v3 -g'")
    p.add_argument("--no-openmp", action="store_true", help="build without OpenMP (--emit exe)")
    p.add_argument("--precision", choices=PRECISIONS, default="double",
                   help="the solver's floating-point type (default: double); every constant of "
                        "the scene is checked to fit it, and --emit exe with float builds with "
                        "-DMDSL_REAL=float")
    p.add_argument("--cell-index", choices=("auto", "dense", "hashed"), default="auto",
                   help="the neighbour grid's cell index: dense (every cell of the domain box), "
                        "hashed (only cells with particles and their neighbours: memory follows "
                        "the particles), or auto (default): hashed where the box has more than 2 "
                        "cells per particle")
    p.add_argument("--pairs", choices=tuple(codegen.PAIR_LOOPS), default=codegen.DEFAULT_PAIR_LOOP,
                   help="the pair loop the solver gets by default: float (default) SIMD lanes in "
                        "float on positions relative to each cell, double lanes, or scalar; a "
                        "scene with a model that has no lane form gets the scalar loop. Compiling "
                        "with -DMDSL_PAIRS=0/1/2 overrides it (scalar/float/double)")
    p.add_argument("--max-particles", metavar="N", type=_count, default=DEFAULT_MAX_PARTICLES,
                   help=f"refuse a scene with more than N particles (default: "
                        f"{DEFAULT_MAX_PARTICLES}, about 190 bytes each); for a larger run raise "
                        f"it, e.g. --max-particles {10 * DEFAULT_MAX_PARTICLES} (0: only the "
                        "solver's own limit, 2^32-1)")
    p.add_argument("--max-cells", metavar="N", type=_count, default=DEFAULT_MAX_CELLS,
                   help=f"refuse a scene whose neighbour grid (cells of side the kernel support, "
                        f"2h or 3h, over the domain) has more than N cells (default: "
                        f"{DEFAULT_MAX_CELLS}); for a larger "
                        f"domain raise it, e.g. --max-cells {10 * DEFAULT_MAX_CELLS} (0: only "
                        "the solver's own limit, 2^31-1)")
    p.add_argument("--max-errors", metavar="N", type=_count, default=DEFAULT_MAX_ERRORS,
                   help=f"stop after N errors (default: {DEFAULT_MAX_ERRORS}; 0: no limit)")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="say what is being done: the particle and cell counts, and for --emit "
                        "exe the compiler command and the time it took (without -v, --emit "
                        "exe prints one line when standard error is a terminal)")
    p.add_argument("--print-include-dir", action="store_true",
                   help="print the folder holding the runtime headers (mdsl/*.hpp) and exit")
    p.add_argument("--version", action="version", version=f"mdslc {__version__}")
    return p


def join_dash_values(argv: Sequence[str]) -> List[str]:
    """`--cxxflags -march=native` -> `--cxxflags=-march=native`, before argparse sees it."""
    out: List[str] = []
    args = list(argv)
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--":
            out += args[i:]
            break
        if a in _DASH_VALUE_OPTIONS and i + 1 < len(args):
            out.append(f"{a}={args[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


# --- writing -----------------------------------------------------------------------------------

class OutputError(Exception):
    """An output could not be written (or would clobber a file it must not)."""


def _stderr(text: str) -> None:
    """Messages to standard error; a closed or broken stderr must not turn into a traceback."""
    try:
        if sys.stderr is not None:
            sys.stderr.write(text)
            sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _write_stdout(data: bytes) -> None:
    out = sys.stdout
    if out is None:
        raise OutputError("cannot write to standard output: it is closed "
                          "(give a file with -o)")
    try:
        out.flush()
        if hasattr(out, "buffer"):
            out.buffer.write(data)
            out.buffer.flush()
        else:                                 # a text stream standing in for stdout
            out.write(data.decode(errors="surrogateescape"))
            out.flush()
    except OSError as e:
        # Point the descriptor at /dev/null, so the interpreter's own flush at exit stays quiet.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, out.fileno())
            os.close(devnull)
        except (OSError, ValueError):
            pass
        raise OutputError(f"cannot write to standard output: {e.strerror or e}") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _where_to_write(path: str) -> Tuple[Path, bool]:
    """(the file to write for `path`, whether to write it through a rename).

    A symlink is followed, so that the link stays and its target changes. A path that is a device,
    a FIFO or a socket (`-o /dev/null`) is written into directly: a rename would put a regular file
    in its place (as root, even in place of /dev/null itself)."""
    target = Path(os.path.realpath(path))
    try:
        special = not stat.S_ISREG(os.stat(target).st_mode)
    except FileNotFoundError:
        special = False
    except OSError as e:
        raise OutputError(f"cannot write '{path}': {e.strerror}") from None
    return target, not special


def _write_into(path: str, target: Path, data: bytes) -> None:
    try:
        with open(target, "wb") as f:
            f.write(data)
    except OSError as e:
        raise OutputError(f"cannot write '{path}': {e.strerror}") from None


def write_atomic(path: str, data: bytes) -> None:
    """Write `path` as a whole or not at all: a temporary file next to it, then a rename."""
    if path == "-":
        _write_stdout(data)
        return
    target, through_rename = _where_to_write(path)
    if not through_rename:
        _write_into(path, target, data)
        return
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp",
                                   dir=str(target.parent) if str(target.parent) else ".")
    except OSError as e:
        raise OutputError(f"cannot write '{path}': {e.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except OSError as e:
        _remove(tmp)
        raise OutputError(f"cannot write '{path}': {e.strerror}") from None
    except BaseException:
        _remove(tmp)
        raise


def _remove(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def _same_file(a: str, b: str) -> bool:
    """Whether two paths name one file: the same inode when both exist (hard links, symlinks),
    else the same resolved path (a file not written yet)."""
    try:
        if os.path.exists(a) and os.path.exists(b):
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def check_collisions(scene: str, outputs: Sequence[Tuple[str, str]]) -> None:
    """Refuse an output that is the scene, or two outputs that are one file. `outputs` are
    (what, path) pairs such as ("-o", "solver.cpp"); '-' (standard output) never collides."""
    files = [("the scene", scene)] if scene != source.STDIN else []
    files += [(what, path) for what, path in outputs if path and path != "-"]
    for i, (what_a, a) in enumerate(files):
        for what_b, b in files[i + 1:]:
            if not _same_file(a, b):
                continue
            if what_a == "the scene":
                raise OutputError(f"{what_b} '{b}' is the scene file itself; writing it would "
                                  "overwrite the scene (choose another output name)")
            raise OutputError(f"{what_a} '{a}' and {what_b} '{b}' are the same file; "
                              "give them different names")


def _make_path(path: str) -> str:
    """A path as Make and Ninja read a depfile: spaces and '#' escaped, '$' doubled. A line
    break cannot be written at all (it would end the rule and start another)."""
    if "\n" in path or "\r" in path:
        raise OutputError(f"cannot write a depfile naming {path!r}: Make cannot read a path "
                          "with a line break")
    return path.replace("$", "$$").replace("#", "\\#").replace(" ", "\\ ")


def _depfile_text(target: str, scene: str) -> str:
    deps = ([scene] if scene != source.STDIN else []) + codegen.template_files()
    deps += sorted(str(p) for p in resources.include_dir().rglob("*.hpp"))
    deps += sorted(str(p) for p in Path(__file__).resolve().parent.rglob("*.py"))
    return f"{_make_path(target)}: \\\n  " + " \\\n  ".join(map(_make_path, deps)) + "\n"


# --- the command ---------------------------------------------------------------------------------

def run(argv: Sequence[str]) -> int:
    if argv and argv[0] == "sweep":            # `mdslc sweep STUDY.toml` (a scene: ./sweep)
        from . import sweep
        return sweep.main(argv[1:])
    args = make_parser().parse_args(join_dash_values(argv))
    try:
        return _run(args)
    except resources.InstallationError as e:
        _stderr(f"mdslc: error: {e}\n")
        return EXIT_USER


def _default_output(scene: str, emit: str) -> str:
    if emit == "ir" or (scene == source.STDIN and emit == "cpp"):
        return "-"
    if scene == source.STDIN:
        return ""
    return Path(scene).stem + (".cpp" if emit == "cpp" else "")


def _run(args: argparse.Namespace) -> int:
    if args.print_include_dir:
        print(resources.include_dir())
        return EXIT_OK
    if not args.scene:
        make_parser().error("no scene file given")
    output = args.output or _default_output(args.scene, args.emit)
    if args.emit == "exe" and output in ("-", ""):
        _stderr("mdslc: error: --emit exe needs a file name for -o\n")
        return EXIT_USER
    outputs = [("-o" if args.output else "the output", output)]
    if args.depfile:
        outputs.append(("--depfile", args.depfile))
    try:
        check_collisions(args.scene, outputs)
    except OutputError as e:
        _stderr(f"mdslc: error: {e}\n")
        return EXIT_USER

    name = source.display_name(args.scene)
    text = ""
    try:
        name, text = source.read_scene(args.scene)
        limits = Limits(args.max_particles, args.max_cells, args.precision)
        cpp, compiled = pipeline.compile_to_cpp(text, name, limits=limits,
                                                max_errors=args.max_errors, cell_index=args.cell_index,
                                                pairs=args.pairs)
    except source.SourceError as e:
        _stderr(f"mdslc: error: {e}\n")
        return EXIT_USER
    except UserError as e:
        _stderr(render_all(e.diagnostics, {name: text, **e.sources}) + "\n")
        return EXIT_USER
    if compiled.warnings:
        _stderr(render_all(compiled.warnings, {name: text}) + "\n")
    if args.verbose:
        _stderr("".join(f"mdslc: {line}\n" for line in codegen.summary_lines(compiled.program)))

    try:
        # The depfile's text first: a path it cannot hold must stop mdslc before any output.
        depfile = _depfile_text(output, args.scene).encode(errors="surrogateescape") \
            if args.depfile else b""
        if args.emit == "ir":
            write_atomic(output, (compiled.program.to_json() + "\n").encode())
        elif args.emit == "cpp":
            write_atomic(output, cpp.encode())
        else:
            _build(args, compiled, cpp, output)
        if args.depfile:
            write_atomic(args.depfile, depfile)
    except build.BuildError as e:
        _stderr(f"mdslc: error: {e}\n")
        return EXIT_USER
    except OutputError as e:
        _stderr(f"mdslc: error: {e}\n")
        return EXIT_USER
    return EXIT_OK


def _build(args: argparse.Namespace, compiled: pipeline.Compiled, cpp: str, output: str) -> None:
    """`--emit exe`: compile in a temporary folder, link into a temporary file beside `output`,
    then rename it: a failed build leaves any earlier executable as it was."""
    extra = build.split_words(args.cxxflags, "--cxxflags")
    if args.precision == "float":
        extra = ["-DMDSL_REAL=float"] + extra
    toolchain = build.find_toolchain(openmp=not args.no_openmp, extra_flags=extra)
    name = compiled.program.name
    # A note on a terminal (or with -v): a build takes seconds, and silence looks like a hang.
    if args.verbose or (sys.stderr is not None and sys.stderr.isatty()):
        _stderr(f"mdslc: building solver '{name}' with {toolchain.cxx} "
                "(this takes a few seconds)\n")
    target, through_rename = _where_to_write(output)
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="mdslc-") as tmp:
        cpp_file = Path(tmp) / f"{name}.cpp"
        cpp_file.write_text(cpp)
        try:
            # Beside the output, so the rename stays on one file system; for a device, here.
            fd, partial = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp",
                                           dir=str(target.parent) if through_rename else tmp)
            os.close(fd)
        except OSError as e:
            raise OutputError(f"cannot write '{output}': {e.strerror}") from None
        try:
            command = build.build_executable(cpp_file, Path(partial), toolchain)
            if through_rename:
                # The linker keeps the mode of the (private) temporary file it wrote into.
                os.chmod(partial, 0o777 & ~_umask())
                os.replace(partial, target)
            else:
                _write_into(output, target, Path(partial).read_bytes())
        except OSError as e:
            raise OutputError(f"cannot write '{output}': {e.strerror}") from None
        finally:
            _remove(partial)
    if args.verbose:
        _stderr("mdslc: " + " ".join(shlex.quote(c) for c in command) + "\n")
        _stderr(f"mdslc: wrote {output} in {time.monotonic() - started:.1f} s\n")


def main(argv: Optional[List[str]] = None) -> int:
    try:
        return run(sys.argv[1:] if argv is None else argv)
    except SystemExit:
        raise
    except KeyboardInterrupt:
        _stderr("mdslc: interrupted\n")
        return 130
    except Exception:  # a bug in mdslc: say so, show where, exit 2
        _stderr("mdslc: internal compiler error: this is a bug in mdslc, not in your scene.\n"
                "Please report it with the scene file and this message:\n")
        _stderr(traceback.format_exc())
        return EXIT_BUG


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
