"""`mdslc --emit exe`: build a generated solver directly, without a build system.

Finds a C++17 compiler, OpenMP, HDF5 and Eigen the way a user's machine has them (environment
variables first, then pkg-config, then the usual install folders) and says what to install or set
when one is missing.
"""
from __future__ import annotations

import os
import shlex
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import List, Mapping, Optional, Sequence, Tuple

from . import resources

#: Flags of a quick optimised build; `--cxxflags` adds to them.
DEFAULT_FLAGS = ("-std=c++17", "-O3", "-march=native", "-DNDEBUG")


class BuildError(Exception):
    """A build that could not be set up or failed; the message says what to do."""


@dataclass(frozen=True)
class Toolchain:
    cxx: str
    compile_flags: Tuple[str, ...]
    link_flags: Tuple[str, ...]


def _pkg_config(names: Sequence[str], what: str) -> Optional[Tuple[List[str], List[str]]]:
    if shutil.which("pkg-config") is None:
        return None
    for name in names:
        try:
            cflags = subprocess.run(["pkg-config", "--cflags", name], capture_output=True, text=True)
            libs = subprocess.run(["pkg-config", "--libs", name], capture_output=True, text=True)
        except OSError:
            return None
        if cflags.returncode == 0 and libs.returncode == 0:
            return shlex.split(cflags.stdout), shlex.split(libs.stdout) if what == "libs" else []
    return None


def _as_system(flags: List[str]) -> List[str]:
    """-I of third-party headers as -isystem: their own warnings are not the user's business."""
    out = []
    for f in flags:
        if f.startswith("-I"):
            if f[2:].rstrip("/") in ("/usr/include", "/usr/local/include"):
                continue  # already searched; -isystem on them breaks #include_next in libstdc++
            f = "-isystem" + f[2:]
        out.append(f)
    return out


def split_words(text: str, what: str) -> List[str]:
    """`text` split into words as a shell would; a `BuildError` naming `what` if its quotes do
    not close (`CXXFLAGS='-O2` would otherwise be a traceback)."""
    try:
        return shlex.split(text)
    except ValueError as e:
        raise BuildError(f"cannot split {what} into words: {e} ({what} is {text!r}); "
                         "check its quotes") from None


def _find_compiler(env: Mapping[str, str]) -> str:
    if env.get("CXX", "").strip():
        cxx = env["CXX"]
        if shutil.which(split_words(cxx, "CXX")[0]) is None:
            raise BuildError(f"the compiler named by CXX ('{cxx}') was not found")
        return cxx
    for candidate in ("g++", "c++", "clang++"):
        if shutil.which(candidate):
            return candidate
    raise BuildError("no C++ compiler found; install g++ (Debian: apt-get install g++) or set CXX")


def _find_hdf5(env: Mapping[str, str]) -> Tuple[List[str], List[str]]:
    root = env.get("HDF5_ROOT") or env.get("HDF5_DIR")
    if root:
        inc, lib = Path(root) / "include", Path(root) / "lib"
        if not (inc / "hdf5.h").is_file():
            raise BuildError(f"HDF5_ROOT={root} has no include/hdf5.h")
        return [f"-isystem{inc}"], [f"-L{lib}", f"-Wl,-rpath,{lib}", "-lhdf5"]
    found = _pkg_config(["hdf5", "hdf5-serial"], "libs")
    if found:
        return _as_system(found[0]), found[1]
    for inc, lib in (("/usr/include/hdf5/serial", "/usr/lib/x86_64-linux-gnu/hdf5/serial"),
                     ("/usr/include", "/usr/lib64"), ("/usr/local/include", "/usr/local/lib")):
        if Path(inc, "hdf5.h").is_file():
            return _as_system([f"-I{inc}"]), [f"-L{lib}", "-lhdf5"]
    raise BuildError("HDF5 was not found; install it (Debian: apt-get install libhdf5-dev) "
                     "or set HDF5_ROOT to its prefix")


def _find_eigen(env: Mapping[str, str]) -> List[str]:
    explicit = env.get("EIGEN3_INCLUDE_DIR")
    if explicit:
        if not Path(explicit, "Eigen", "Core").is_file():
            raise BuildError(f"EIGEN3_INCLUDE_DIR={explicit} has no Eigen/Core")
        return [f"-isystem{explicit}"]
    found = _pkg_config(["eigen3"], "cflags")
    if found:
        return _as_system(found[0])
    for inc in ("/usr/include/eigen3", "/usr/local/include/eigen3"):
        if Path(inc, "Eigen", "Core").is_file():
            return [f"-isystem{inc}"]
    raise BuildError("Eigen 3 was not found; install it (Debian: apt-get install libeigen3-dev) "
                     "or set EIGEN3_INCLUDE_DIR")


def find_toolchain(env: Optional[Mapping[str, str]] = None, *, openmp: bool = True,
                   extra_flags: Sequence[str] = ()) -> Toolchain:
    env = os.environ if env is None else env
    cxx = _find_compiler(env)
    hdf5_c, hdf5_l = _find_hdf5(env)
    eigen_c = _find_eigen(env)
    compile_flags = list(DEFAULT_FLAGS) + [f"-I{resources.include_dir()}"] + hdf5_c + eigen_c
    link_flags = hdf5_l
    if openmp:
        compile_flags.append("-fopenmp")
        link_flags = ["-fopenmp"] + link_flags
    compile_flags += split_words(env.get("CXXFLAGS", ""), "CXXFLAGS") + list(extra_flags)
    return Toolchain(cxx, tuple(compile_flags), tuple(link_flags))


def build_executable(cpp_file: Path, exe: Path, toolchain: Toolchain) -> List[str]:
    """Compile and link one generated solver. Returns the command that ran."""
    command = split_words(toolchain.cxx, "CXX") + list(toolchain.compile_flags) + \
        [str(cpp_file), "-o", str(exe)] + list(toolchain.link_flags)
    try:
        result = subprocess.run(command, capture_output=True, text=True, errors="replace")
    except OSError as e:
        raise BuildError(f"cannot run the compiler '{command[0]}': {e.strerror}") from None
    if result.returncode != 0:
        hint = ""
        if "omp" in result.stderr.lower():
            hint = ("\nhelp: the compiler may lack OpenMP (Debian: apt-get install libgomp1; "
                    "for clang, libomp-dev), or build with --no-openmp")
        raise BuildError("building the solver failed:\n  " + " ".join(shlex.quote(c) for c in command)
                         + "\n" + result.stderr.strip() + hint)
    return command
