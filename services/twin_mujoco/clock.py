"""Simulated time of the twin: control ticks since the plant's ``clock_start``, and timers.

Time is seconds since midnight. It moves only when the twin takes a tick
(:meth:`SimClock.advance`); a timer runs at the first tick whose time reaches its due
time, in (due, scheduling order), so one seed gives one order of effects.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable


class Timer:
    """A callback due at a simulated time; ``cancelled`` ones are skipped."""

    __slots__ = ("due", "seq", "fn", "module", "cancelled")

    def __init__(self, due: float, seq: int, fn: Callable[[], None], module: str | None) -> None:
        self.due, self.seq, self.fn, self.module, self.cancelled = due, seq, fn, module, False

    def __lt__(self, other: Timer) -> bool:
        return (self.due, self.seq) < (other.due, other.seq)


class SimClock:
    """The simulated clock (``now``) and the timers that fall due as it moves."""

    def __init__(self, t0: float, control_dt: float) -> None:
        self.t0 = t0
        self.control_dt = control_dt
        self.ticks = 0
        self._timers: list[Timer] = []
        self._seq = 0

    @property
    def now(self) -> float:
        """Simulated seconds since midnight."""
        return self.t0 + self.ticks * self.control_dt

    @property
    def elapsed(self) -> float:
        """Simulated seconds since the start."""
        return self.ticks * self.control_dt

    def advance(self) -> None:
        """One control tick later."""
        self.ticks += 1

    def schedule(self, delay: float, fn: Callable[[], None], module: str | None = None) -> Timer:
        """Run ``fn`` ``delay`` simulated seconds from now (at once if not positive)."""
        return self.schedule_at(self.now + max(0.0, delay), fn, module)

    def schedule_at(self, due: float, fn: Callable[[], None], module: str | None = None) -> Timer:
        """Run ``fn`` at simulated time ``due``; ``module`` tags it for :meth:`cancel_module`."""
        self._seq += 1
        t = Timer(due, self._seq, fn, module)
        heapq.heappush(self._timers, t)
        return t

    @staticmethod
    def cancel(timer: Timer | None) -> None:
        if timer is not None:
            timer.cancelled = True

    def cancel_module(self, module: str) -> None:
        """Cancel every pending timer scheduled for ``module`` (an emergency stop)."""
        for t in self._timers:
            if t.module == module:
                t.cancelled = True

    def run_due(self) -> None:
        """Run the timers due by now, in order; timers they schedule for now run too."""
        now = self.now + 1e-9
        timers = self._timers
        while timers and timers[0].due <= now:
            t = heapq.heappop(timers)
            if not t.cancelled:
                t.fn()
