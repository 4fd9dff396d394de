"""The progress bar of `simulate_sph` (mechanics_dsl._inprocess.simulate).

In a terminal: one line on stderr, rewritten in place (`\\r`); in a notebook (an ipykernel
kernel): a display updated in place (IPython.display), or plain lines where IPython's display is
not importable; elsewhere (a log, a pipe): a line at most every 10 s. `simulate(progress=False)`
draws nothing. The solver calls `update` at most ten times a second (include/mdsl/inprocess.hpp).

    t = 0.0120 / 0.0500 s [#######.................]  24% | step 412 | 3.1e+06 particle-steps/s | ETA 0:03
"""
from __future__ import annotations

import math
import sys
import time
from typing import Optional, TextIO


def in_notebook() -> bool:
    """Whether this process is a Jupyter kernel (ipykernel)."""
    if "ipykernel" not in sys.modules:
        return False
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and "IPKernelApp" in getattr(shell, "config", {})


def _clock(s: float) -> str:
    if not math.isfinite(s) or s < 0 or s > 1e7:
        return "--:--"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class ProgressBar:
    """update(t, t_end, dt, step, n_particles) during a run, close() at its end."""

    WIDTH = 24

    def __init__(self, t_end: float, *, label: str = "", stream: Optional[TextIO] = None,
                 notebook: Optional[bool] = None):
        self.t_end = float(t_end)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.notebook = in_notebook() if notebook is None else notebook
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty()) and not self.notebook
        self.started = time.perf_counter()
        self._last_print = -math.inf
        self._last_len = 0
        self._last = (0.0, 0.0, 0, 0)  # t, dt, step, n
        self._handle = None
        self._drawn = False

    def text(self, t: float, dt: float, step: int, n: int, *, final: bool = False) -> str:
        frac = min(max(t / self.t_end, 0.0), 1.0) if self.t_end > 0 else 1.0
        filled = int(round(frac * self.WIDTH))
        wall = time.perf_counter() - self.started
        rate = step * n / wall if wall > 0 else 0.0
        tail = f"elapsed {_clock(wall)}" if final else \
            f"ETA {_clock(wall * (1 - frac) / frac if frac > 0 else math.inf)}"
        head = f"{self.label}: " if self.label else ""
        return (f"{head}t = {t:.4f} / {self.t_end:.4f} s [{'#' * filled}{'.' * (self.WIDTH - filled)}] "
                f"{100 * frac:3.0f}% | dt {dt:.2e} s | step {step} | {rate:.1e} particle-steps/s | {tail}")

    def update(self, t: float, t_end: float = None, dt: float = 0.0, step: int = 0, n: int = 0) -> None:
        if t_end is not None:
            self.t_end = float(t_end)
        self._last = (float(t), float(dt), int(step), int(n))
        now = time.perf_counter()
        if now - self._last_print < (0.2 if (self.tty or self.notebook) else 10.0):
            return
        self._last_print = now
        self._draw(self.text(*self._last))

    def done(self, t: float, step: int, n: int) -> None:
        """The end state of the run (the last update may have come a little before it)."""
        self._last = (float(t), self._last[1], int(step), int(n))

    def close(self) -> None:
        if not self._drawn and self._last[2] == 0:
            return  # nothing ran (a run that failed at once): no bar
        self._draw(self.text(*self._last, final=True), final=True)

    def _draw(self, line: str, final: bool = False) -> None:
        self._drawn = True
        if self.notebook:
            try:
                from IPython.display import display
            except ImportError:
                print(line, file=self.stream, flush=True)
                return
            if self._handle is None:
                self._handle = display({"text/plain": line}, raw=True, display_id=True)
            else:
                self._handle.update({"text/plain": line}, raw=True)
            return
        if self.tty:
            pad = max(0, self._last_len - len(line))
            self.stream.write("\r" + line + " " * pad + ("\n" if final else ""))
            self._last_len = len(line)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
