"""Progress of long work on stderr: a live bar on a terminal, a plain line now and then elsewhere.

:class:`Progress` is what ``shopfloor eval`` (per case: n/N and the running accuracy) and
``shopfloor demo`` (per decision and plant time: :func:`episode_progress`) report through.
On a terminal the line is redrawn in place at most :attr:`Progress.redraw_s` apart; in a log
file or pipe (CI, ``make demo | tee``) a full line is written every :attr:`Progress.every_s`
seconds, and at the end.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

WIDTH = 24


class Progress:
    """``update(done, status)`` as work advances, ``close()`` at the end (or use ``with``).

    ``total`` None: no bar, only ``done`` and the status. ``enabled`` False: silent."""

    def __init__(
        self,
        label: str,
        total: float | None = None,
        *,
        unit: str = "",
        stream: TextIO | None = None,
        every_s: float = 10.0,
        redraw_s: float = 0.2,
        enabled: bool = True,
        tty: bool | None = None,
    ) -> None:
        self.label = label
        self.total = total
        self.unit = unit
        self.stream = stream or sys.stderr
        self.every_s = every_s
        self.redraw_s = redraw_s
        self.enabled = enabled
        self.tty = self.stream.isatty() if tty is None else tty
        self.start = time.monotonic()
        self.done: float = 0
        self.status = ""
        self._last_write = -1e9
        self._drawn = False

    def line(self) -> str:
        """The progress as one line: label, bar, done/total, elapsed time, status."""
        parts = [self.label]
        if self.total:
            filled = int(WIDTH * min(self.done / self.total, 1.0))
            parts.append(f"[{'#' * filled}{'.' * (WIDTH - filled)}]")
            parts.append(f"{_num(self.done)}/{_num(self.total)}{self.unit}")
        elif self.done:
            parts.append(f"{_num(self.done)}{self.unit}")
        parts.append(f"{time.monotonic() - self.start:.0f}s")
        if self.status:
            parts.append(self.status)
        return " ".join(parts)

    def update(self, done: float | None = None, status: str | None = None, *, force: bool = False) -> None:
        if done is not None:
            self.done = done
        if status is not None:
            self.status = status
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last_write < (self.redraw_s if self.tty else self.every_s):
            return
        self._last_write = now
        if self.tty:
            self.stream.write("\r\x1b[2K" + self.line())
            self._drawn = True
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        """Write the final state (once) and end the terminal line."""
        if not self.enabled:
            return
        self.update(force=True)
        if self.tty and self._drawn:
            self.stream.write("\n")
            self.stream.flush()
        self.enabled = False

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else f"{x:.1f}"


def episode_progress(progress: Progress):
    """An ``Episode(on_progress=...)`` callback reporting plant time, decisions and what runs now
    to ``progress`` (made with ``total=max_sim_s``, ``unit=" s plant time"``)."""

    def report(phase: str, sim_s: float, decisions: int, agent: str | None = None) -> None:
        what = {"planning": "planning the order", "deciding": f"{agent} deciding", "step": "plant running"}.get(
            phase, phase
        )
        # A model's answer can take minutes on a CPU: say so at once, not every_s later.
        progress.update(round(sim_s, 1), f"{decisions} decisions; {what}", force=phase != "step")

    return report
