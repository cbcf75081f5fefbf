"""What the twin tells the world: observations in causal order, component states, snapshots.

Every observation gets the next ``tseq`` and the twin's current time. Observations wait
in a buffer until :meth:`Reporter.drain`; with ``keep_history`` they are also kept in
``history`` (tests and in-process episodes read it). Components whose state changed are
remembered until :meth:`Reporter.changed_states`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import mujoco

from shopfloor.bus.payloads import (
    ComponentState,
    Fault,
    Outcome,
    Request,
    Snapshot,
    StateChange,
    WorkpieceState,
)

if TYPE_CHECKING:
    from services.twin_mujoco.behaviours import Behaviour
    from services.twin_mujoco.core import Twin


def clean(v: Any) -> Any:
    """Outcome data as the event texts want it: 13.0 → 13."""
    if isinstance(v, float) and math.isfinite(v) and v.is_integer():
        return int(v)
    if isinstance(v, dict):
        return {k: clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [clean(x) for x in v]
    return v


class Reporter:
    """The twin's observations and state reports (see the module docstring)."""

    def __init__(self, twin: Twin, keep_history: bool = True) -> None:
        self.twin = twin
        self.keep_history = keep_history
        self.history: list = []
        #: Observations not drained yet, oldest first (read it; :meth:`drain` takes them).
        self.undrained: list = []
        self._tseq = 0
        self._dirty: dict[str, Behaviour] = {}
        #: Called with every observation as it is made (the command gateway's interlocks).
        self.listeners: list = []

    # --- observations -------------------------------------------------------------------
    def emit(self, cls, **fields):
        """Record one observation of payload class ``cls`` at the twin's time."""
        self._tseq += 1
        obs = cls(tseq=self._tseq, t=self.twin.now, **fields)
        self.undrained.append(obs)
        if self.keep_history:
            self.history.append(obs)
        for listener in self.listeners:
            listener(obs)
        return obs

    def drain(self) -> list:
        """The observations since the last drain, in causal order."""
        out, self.undrained = self.undrained, []
        return out

    def state_change(self, b: Behaviour, field: str, old, new, data: dict) -> None:
        self.emit(StateChange, module=b.module, component=b.id, field=field, old=old, new=new, data=clean(data))
        self.mark_dirty(b)

    def outcome(
        self,
        module: str,
        component: str | None,
        function: str | None,
        outcome: str,
        data: dict | None = None,
        request_id: str | None = None,
    ) -> None:
        self.emit(
            Outcome,
            module=module,
            component=component,
            function=function,
            outcome=outcome,
            data=clean(dict(data or {})),
            request_id=request_id,
        )

    def request(self, target: str, data: dict) -> None:
        self.emit(Request, module=target, data=clean(data))

    def fault(self, module: str, fault: str, data: dict | None = None) -> None:
        self.emit(Fault, module=module, fault=fault, data=clean(dict(data or {})))

    # --- states -------------------------------------------------------------------------
    def mark_dirty(self, b: Behaviour) -> None:
        self._dirty[b.name] = b

    def component_state(self, b: Behaviour) -> ComponentState:
        st = dict(b.state())
        if b.module in self.twin.unpowered:
            st["powered"] = False
        return ComponentState(t=self.twin.now, module=b.module, component=b.id, kind=b.kind, state=clean(st))

    def changed_states(self) -> list[ComponentState]:
        """States of the components that changed since the last call."""
        out = [self.component_state(b) for b in self._dirty.values()]
        self._dirty.clear()
        return out

    def states(self) -> list[ComponentState]:
        return [self.component_state(b) for b in self.twin.behaviours.values()]

    def workpieces(self) -> list[WorkpieceState]:
        d = self.twin.d
        out = []
        for o in self.twin.objects:
            if not o.active:
                continue
            p = o.pos(d)
            out.append(
                WorkpieceState(
                    id=o.id,
                    kind=o.kind,
                    position=(round(float(p[0]), 5), round(float(p[1]), 5), round(float(p[2]), 5)),
                    data=dict(o.data),
                )
            )
        return out

    def snapshot(self) -> Snapshot:
        return Snapshot(t=self.twin.now, components=self.states(), workpieces=self.workpieces())

    def warnings(self) -> dict[str, int]:
        """MuJoCo warning counters that are not zero (name → count)."""
        d = self.twin.d
        out = {}
        for i in range(len(d.warning)):
            n = int(d.warning[i].number)
            if n:
                out[mujoco.mjtWarning(i).name] = n
        return out
