"""The safety shield: the module's interlocks (plant YAML), checked before a call is executed.

A model's answer can be well formed and still unsafe now: placing while the arm is still
picking, loading a machine that is running. The twin (like a real controller) would refuse
with an exception, and the module would then be off its SOP. The shield refuses such a call
before it reaches the plant: the decision is recorded as blocked, nothing is executed and
the agent waits for its next triggering event.

The command gateway (:mod:`shopfloor.gateway`, in front of the twin) is the one that decides;
this early refusal lets the model hear why before its call goes out. Its state comes only
from the event log (the module's logged calls and outcome events),
so a runner that starts late or restarts rebuilds it from the log's history, and an agent
in another process sees the same state.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from shopfloor.events import Event
from shopfloor.gateway.checks import TASK_CHECK, TaskCheck, call_rule_ids
from shopfloor.plant.models import Interlock, Module

log = logging.getLogger("shopfloor.shield")

__all__ = ["TASK_CHECK", "Engaged", "Shield", "TaskCheck"]


@dataclass
class Engaged:
    by: str  # the call or event text that engaged it
    t: float


class Shield:
    def __init__(self, module_id: str, module: Module) -> None:
        self.module_id = module_id
        self.interlocks: list[Interlock] = list(module.interlocks)
        self.engaged: dict[str, Engaged] = {}
        # The module's own call lines, whatever their rule is named (not only ``call``).
        self.call_rules = call_rule_ids(module)

    def observe(self, event: Event) -> None:
        """Feed every event of the global log (in order); only this module's ones count."""
        if event.module != self.module_id or not self.interlocks:
            return
        called = None
        if event.rule in self.call_rules:  # the module's logged call: data.call is its text
            called = str(event.data.get("call", "")).split("(", 1)[0].strip() or None
        for lock in self.interlocks:
            if event.rule in lock.until:
                self.engaged.pop(lock.id, None)
            elif (called is not None and called in lock.on_calls) or (
                event.rule is not None and event.rule in lock.on_events
            ):
                self.engaged[lock.id] = Engaged(by=event.text, t=event.t)

    def check(self, function: str, t: float | None) -> tuple[str, str] | None:
        """``(interlock id, message)`` if a call to ``function`` must not be executed now."""
        for lock in self.interlocks:
            state = self.engaged.get(lock.id)
            if state is None or function not in lock.blocks:
                continue
            if t is not None and t - state.t > lock.timeout_s:
                log.warning(
                    "%s: interlock %s released by its %.0f s watchdog (no %s event)",
                    self.module_id,
                    lock.id,
                    lock.timeout_s,
                    " / ".join(lock.until),
                )
                del self.engaged[lock.id]
                continue
            return lock.id, (
                f"blocked by interlock {lock.id!r}: {lock.text} (engaged by "
                f"{state.by!r}; released by {', '.join(lock.until)})"
            )
        return None
