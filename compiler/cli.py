"""`mdslc`: the command line of the compiler.

Exit statuses: 0 success, 1 an error in the user's scene, files or build environment (with a
diagnostic that says what to fix, never a traceback), 2 a bug in mdslc itself.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import traceback
from pathlib import Path
from typing import List, Optional, Sequence

from . import build, codegen, pipeline, resources
from ._version import __version__
from .diagnostics import UserError, render_all

EXIT_OK, EXIT_USER, EXIT_BUG = 0, 1, 2

DESCRIPTION = """\
Compile an SPH scene description (.mdsl) into a standalone C++/OpenMP solver.

  mdslc dam_break.mdsl -o sph_solver.cpp      write the solver's C++ source
  mdslc dam_break.mdsl --emit exe -o solver   build the solver executable directly
  mdslc dam_break.mdsl --emit ir              print the solver IR as JSON

The language is described in docs/language.md. The generated solver has its own --help
(run time, output interval, HDF5/XDMF snapshots, CSV, statistics, threads)."""

EPILOG = """\
exit status: 0 success, 1 error in the scene or the build environment, 2 a bug in mdslc.
environment for --emit exe: CXX, CXXFLAGS, HDF5_ROOT, EIGEN3_INCLUDE_DIR."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse would exit 2, which means "bug" here
        self.print_usage(sys.stderr)
        sys.stderr.write(f"mdslc: error: {message}\n(run 'mdslc --help' for the options)\n")
        raise SystemExit(EXIT_USER)


def make_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mdslc", description=DESCRIPTION, epilog=EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", nargs="?", help="the scene file (.mdsl)")
    p.add_argument("-o", "--output", metavar="PATH",
                   help="output file ('-' for standard output); default: the scene's name with "
                        ".cpp (cpp), no suffix (exe), standard output (ir)")
    p.add_argument("--emit", choices=("cpp", "ir", "exe"), default="cpp",
                   help="what to produce (default: cpp)")
    p.add_argument("--depfile", metavar="FILE",
                   help="also write a Makefile-style dependency file listing the scene, the "
                        "templates and the runtime headers the output depends on")
    p.add_argument("--cxxflags", metavar="FLAGS", default="",
                   help="extra compiler flags for --emit exe, e.g. '-march=x86-64-v3'")
    p.add_argument("--no-openmp", action="store_true", help="build without OpenMP (--emit exe)")
    p.add_argument("--print-include-dir", action="store_true",
                   help="print the folder holding the runtime headers (mdsl/*.hpp) and exit")
    p.add_argument("--version", action="version", version=f"mdslc {__version__}")
    return p


def _default_output(scene: Path, emit: str) -> str:
    if emit == "ir":
        return "-"
    return scene.stem + (".cpp" if emit == "cpp" else "")


def _write_text(path: str, text: str) -> None:
    if path == "-":
        sys.stdout.write(text)
        return
    Path(path).write_text(text)


def _write_depfile(depfile: str, target: str, scene: str) -> None:
    deps = [scene] + codegen.template_files()
    deps += sorted(str(p) for p in resources.include_dir().rglob("*.hpp"))
    deps += sorted(str(p) for p in Path(__file__).resolve().parent.glob("*.py"))
    escaped = [d.replace(" ", "\\ ") for d in deps]
    Path(depfile).write_text(f"{target.replace(' ', chr(92) + ' ')}: \\\n  " + " \\\n  ".join(escaped) + "\n")


def run(argv: Sequence[str]) -> int:
    args = make_parser().parse_args(list(argv))
    try:
        return _run(args)
    except resources.InstallationError as e:
        sys.stderr.write(f"mdslc: error: {e}\n")
        return EXIT_USER


def _run(args: argparse.Namespace) -> int:
    if args.print_include_dir:
        print(resources.include_dir())
        return EXIT_OK
    if not args.scene:
        make_parser().error("no scene file given")
    scene_path = Path(args.scene)
    try:
        text = scene_path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        sys.stderr.write(f"mdslc: error: cannot read '{args.scene}': {getattr(e, 'strerror', None) or e}\n")
        return EXIT_USER

    try:
        cpp, compiled = pipeline.compile_to_cpp(text, args.scene)
    except UserError as e:
        sys.stderr.write(render_all(e.diagnostics, {args.scene: text}) + "\n")
        return EXIT_USER
    if compiled.warnings:
        sys.stderr.write(render_all(compiled.warnings, {args.scene: text}) + "\n")

    output = args.output or _default_output(scene_path, args.emit)
    try:
        if args.emit == "ir":
            _write_text(output, compiled.program.to_json() + "\n")
        elif args.emit == "cpp":
            _write_text(output, cpp)
        else:
            if output == "-":
                sys.stderr.write("mdslc: error: --emit exe needs a file name for -o\n")
                return EXIT_USER
            toolchain = build.find_toolchain(openmp=not args.no_openmp,
                                             extra_flags=args.cxxflags.split())
            with tempfile.TemporaryDirectory(prefix="mdslc-") as tmp:
                cpp_file = Path(tmp) / f"{compiled.program.name}.cpp"
                cpp_file.write_text(cpp)
                build.build_executable(cpp_file, Path(output), toolchain)
        if args.depfile:
            _write_depfile(args.depfile, output, args.scene)
    except build.BuildError as e:
        sys.stderr.write(f"mdslc: error: {e}\n")
        return EXIT_USER
    except OSError as e:
        sys.stderr.write(f"mdslc: error: cannot write '{e.filename or output}': {e.strerror}\n")
        return EXIT_USER
    return EXIT_OK


def main(argv: Optional[List[str]] = None) -> int:
    try:
        return run(sys.argv[1:] if argv is None else argv)
    except SystemExit:
        raise
    except KeyboardInterrupt:
        sys.stderr.write("mdslc: interrupted\n")
        return 130
    except Exception:  # a bug in mdslc: say so, show where, exit 2
        sys.stderr.write("mdslc: internal compiler error: this is a bug in mdslc, not in your scene.\n"
                         "Please report it with the scene file and this message:\n")
        traceback.print_exc()
        return EXIT_BUG


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
