"""Faults put into the running plant, and what each does to it when it starts and ends.

A fault comes from the scenario (at a time, at the n-th call of a function, at a
sensor's next rising edge) or from the bus (``FaultInjection``). The bookkeeping of
active and pending faults is :class:`~services.twin_mujoco.faults.FaultBook`; this
module schedules them, checks an injection against the plant, and applies the physical
side (power off, belts stopped, a holder kept closed, a sensor chattering).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from services.twin_mujoco.faults import FAULTS, ActiveFault, PendingFault
from shopfloor.bus.payloads import FaultInjection
from shopfloor.registry import UnknownName, did_you_mean

if TYPE_CHECKING:
    from services.twin_mujoco.core import Twin


class FaultInjector:
    """Starts and ends the twin's faults (see the module docstring)."""

    def __init__(self, twin: Twin) -> None:
        self.twin = twin

    def add(
        self,
        kind: str,
        module: str,
        component: str | None,
        duration: float | None,
        params: dict,
        at: float | None = None,
        call=None,
        sensor=None,
    ) -> None:
        """A scenario's fault: at time ``at`` (now if None), or on a call or a sensor."""
        tw = self.twin
        FAULTS.get(kind)
        if call is None and sensor is None:
            tw.schedule_at(
                tw.now if at is None else at, lambda: self.activate(kind, module, component, duration, params)
            )
        else:
            tw.faults.pending.append(PendingFault(kind, module, component, duration, params, None, call, sensor))

    def inject(self, injection: FaultInjection) -> None:
        """A runtime fault (``FaultInjection``); params may hold duration, on_call, on_sensor."""
        tw = self.twin
        spec = FAULTS.get(injection.fault)
        if injection.module not in tw.plant.modules:
            raise UnknownName(
                f"unknown module {injection.module!r}.{did_you_mean(injection.module, list(tw.plant.modules))}"
            )
        if spec.component_kind is not None:
            b = tw.behaviours.get((injection.module, injection.component or ""))
            if b is None or b.kind != spec.component_kind:
                ok = [
                    c for (m, c), x in tw.behaviours.items() if m == injection.module and x.kind == spec.component_kind
                ]
                raise UnknownName(
                    f"fault {injection.fault!r} needs a {spec.component_kind} of {injection.module!r} "
                    f"as component, one of: {', '.join(ok) or '(none)'}"
                )
        p = dict(injection.params)
        duration = p.pop("duration", None)
        call = p.pop("on_call", None)
        sensor = p.pop("on_sensor", None)
        if call is not None:
            call = (call.get("module") or injection.module, call["function"], int(call.get("n", 1)))
        if sensor is not None:
            sensor = (injection.module, sensor)
        if call is None and sensor is None:
            self.activate(injection.fault, injection.module, injection.component, duration, p)
        else:
            tw.faults.pending.append(
                PendingFault(injection.fault, injection.module, injection.component, duration, p, None, call, sensor)
            )

    def activate(
        self, kind: str, module: str, component: str | None, duration: float | None, params: dict | None = None
    ) -> None:
        """The fault starts now (for ``duration`` simulated seconds, or until the end)."""
        tw = self.twin
        spec = FAULTS.get(kind)
        tw.faults.activate(kind, module, component, tw.now, duration, params)
        if spec.announce:
            tw.fault_observation(module, kind, {"component": component} if component else {})
        if kind == "electrical":
            tw.unpowered.add(module)
            for c in tw.conveyors:
                if c.module == module and not c.always_on:
                    c.stop()
        elif kind == "conveyor_stuck":
            c = tw.behaviours[(module, component)]
            c.stop()
        elif kind == "holder_stuck":
            h = tw.behaviours[(module, component)]
            if h.open:
                h.closing_due = True
        elif kind == "sensor_chatter":
            tw.sensing.start_chatter(tw.behaviours[(module, component)], tw.now)
        if duration is not None:
            tw.schedule(duration, lambda: None)  # wake the timer loop so expiry is seen on time

    def expire(self) -> None:
        """End the faults whose time is up."""
        tw = self.twin
        for f in tw.faults.expire(tw.now):
            self._cleared(f)

    def _cleared(self, f: ActiveFault) -> None:
        tw = self.twin
        if f.kind == "electrical":
            tw.unpowered.discard(f.module)
            tw.sensing.reread(f.module)
        elif f.kind == "sensor_chatter":
            tw.sensing.stop_chatter(tw.behaviours[(f.module, f.component)])
