"""PySPH 1.0b2 in its own virtual environment (bench/.venv-pysph), for bench/speed.py.

    python bench/pysph_env.py        # create it if missing; prints the python to use, or why not

PySPH 1.0b2 builds its Cython extensions at install time against the numpy it finds, and its
setup.py imports numpy, Cython and mako; so these go in first (numpy < 2 and setuptools < 70,
which 1.0b2's build still needs), then PySPH without build isolation. About 3 minutes on 2 cores.
A marker file records a finished install; a second call does nothing.
"""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
VENV = HERE / ".venv-pysph"
PYTHON = VENV / "bin" / "python"
MARKER = VENV / ".pysph-1.0b2-installed"
PYSPH = "pysph==1.0b2"
FIRST = ["numpy<2", "setuptools<70", "wheel", "cython", "mako", "cyarray", "compyle", "h5py"]


def ensure(log=sys.stderr) -> tuple[Path | None, str]:
    """(python of the venv, '') when PySPH is importable there, else (None, the reason)."""
    if MARKER.exists() and PYTHON.exists():
        return PYTHON, ""
    start = time.time()
    logfile = HERE / ".venv-pysph.log"
    steps = [
        [sys.executable, "-m", "venv", str(VENV)],
        [str(PYTHON), "-m", "pip", "install", "-q", "--upgrade", "pip"],
        [str(PYTHON), "-m", "pip", "install", "-q", *FIRST],
        [str(PYTHON), "-m", "pip", "install", "-q", "--no-build-isolation", PYSPH],
        [str(PYTHON), "-c", "import pysph, pysph.examples.dam_break_2d, pysph.examples.dam_break_3d"],
    ]
    print(f"installing {PYSPH} into {VENV.relative_to(HERE.parent)} (about 3 minutes; log in "
          f"{logfile.relative_to(HERE.parent)})", file=log, flush=True)
    with open(logfile, "w") as out:
        for cmd in steps:
            if cmd[1:3] == ["-m", "venv"] and PYTHON.exists():
                continue
            out.write("$ " + " ".join(cmd) + "\n")
            out.flush()
            r = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT)
            if r.returncode != 0:
                return None, (f"'{' '.join(cmd[-3:])}' failed (exit {r.returncode}); see "
                              f"{logfile.relative_to(HERE.parent)}")
    MARKER.write_text(PYSPH + "\n")
    print(f"  {PYSPH} installed in {time.time() - start:.0f} s", file=log, flush=True)
    return PYTHON, ""


if __name__ == "__main__":
    python, why = ensure()
    if python is None:
        print(f"PySPH not available: {why}", file=sys.stderr)
        sys.exit(1)
    print(python)
