"""The bookkeeping of active and pending faults (the kinds: :mod:`shopfloor.plant.faults`).

A fault is declared in a scenario (by time, by the n-th call of a function, or by the
next time a sensor should fire) or put on the bus as a ``FaultInjection``. The twin's
behaviours and effects ask :meth:`FaultBook.active` whether one applies and then produce
the physical effect and the failure outcome.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from shopfloor.plant.faults import FAULTS, FaultKind

__all__ = ["FAULTS", "FaultKind", "ActiveFault", "PendingFault", "FaultBook"]


@dataclass
class ActiveFault:
    kind: str
    module: str
    component: str | None
    since: float
    until: float | None
    params: dict[str, Any] = field(default_factory=dict)


@dataclass
class PendingFault:
    kind: str
    module: str
    component: str | None
    duration: float | None
    params: dict[str, Any]
    at: float | None = None  # absolute time
    call: tuple[str, str, int] | None = None  # (module, function, n)
    sensor: tuple[str, str] | None = None  # (module, sensor id)


class FaultBook:
    """Active faults, keyed by (kind, module, component)."""

    def __init__(self) -> None:
        self.active_faults: dict[tuple[str, str, str | None], ActiveFault] = {}
        self.pending: list[PendingFault] = []
        #: Every fault that became active, in order (expired ones too).
        self.history: list[ActiveFault] = []

    def active(self, kind: str, module: str, component: str | None = None) -> ActiveFault | None:
        return self.active_faults.get((kind, module, component))

    def activate(
        self,
        kind: str,
        module: str,
        component: str | None,
        now: float,
        duration: float | None,
        params: dict[str, Any] | None = None,
    ) -> ActiveFault:
        f = ActiveFault(kind, module, component, now, None if duration is None else now + duration, dict(params or {}))
        self.active_faults[(kind, module, component)] = f
        self.history.append(f)
        return f

    def expire(self, now: float) -> list[ActiveFault]:
        gone = [f for f in self.active_faults.values() if f.until is not None and f.until <= now + 1e-9]
        for f in gone:
            del self.active_faults[(f.kind, f.module, f.component)]
        return gone

    def due_by_time(self, now: float) -> list[PendingFault]:
        due = [p for p in self.pending if p.at is not None and p.at <= now + 1e-9]
        for p in due:
            self.pending.remove(p)
        return due

    def due_by_call(self, module: str, function: str, count: int) -> list[PendingFault]:
        due = [p for p in self.pending if p.call == (module, function, count)]
        for p in due:
            self.pending.remove(p)
        return due

    def due_by_sensor(self, module: str, sensor: str) -> list[PendingFault]:
        due = [p for p in self.pending if p.sensor == (module, sensor)]
        for p in due:
            self.pending.remove(p)
        return due

    def has_sensor_triggers(self) -> bool:
        return any(p.sensor is not None for p in self.pending)
