"""The safety shield: the module's interlocks (plant YAML), checked before a call is executed.

A model's answer can be well formed and still unsafe now: placing while the arm is still
picking, loading a machine that is running. The twin (like a real controller) would refuse
with an exception, and the module would then be off its SOP. The shield refuses such a call
before it reaches the plant: the decision is recorded as blocked, nothing is executed and
the agent waits for its next triggering event.

Its state comes only from the event log (the module's logged calls and outcome events),
so a runner that starts late or restarts rebuilds it from the log's history, and an agent
in another process sees the same state.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from shopfloor.calls import BoundCall, CallError, format_value, parse_and_bind
from shopfloor.events import Event
from shopfloor.plant.models import Interlock, Module
from shopfloor.sop import render_task_call, task_call_templates

log = logging.getLogger("shopfloor.shield")


@dataclass
class Engaged:
    by: str  # the call or event text that engaged it
    t: float


class Shield:
    def __init__(self, module_id: str, module: Module) -> None:
        self.module_id = module_id
        self.interlocks: list[Interlock] = list(module.interlocks)
        self.engaged: dict[str, Engaged] = {}

    def observe(self, event: Event) -> None:
        """Feed every event of the global log (in order); only this module's ones count."""
        if event.module != self.module_id or not self.interlocks:
            return
        called = None
        if event.rule == "call":  # the module's logged call: data.call is its text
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


#: ``blocked_by`` of a call refused because it does not carry out the current task.
TASK_CHECK = "task"


class TaskCheck:
    """The recipe check: a call whose arguments the SOP takes from the task (a ``do`` template
    with ``{{ task.… }}``, such as the CNC step's tool and cutting parameters) must be the call
    that template gives for the current task. A machine never runs another recipe than the
    order's: a call that differs is refused with the arguments that differ, and the agent is
    asked again (:meth:`OperatorAgent.decide`).

    Only the SOP's own templates are used; a task they cannot fill checks nothing."""

    def __init__(self, module: Module) -> None:
        self.module = module
        self.functions = module.function_map
        self.templates = task_call_templates(module)

    def check(self, call: BoundCall, task: str | None) -> str | None:
        """The refusal message, or None if ``call`` is what the task asks for (or unchecked)."""
        templates = self.templates.get(call.name)
        if not templates or not task:
            return None
        wanted: list[BoundCall] = []
        for template in templates:
            text = render_task_call(template, task, self.module)
            if text is None:
                continue
            try:
                wanted.append(parse_and_bind(text, self.functions))
            except CallError:
                continue  # the task's values do not make a valid call: nothing to compare with
        if not wanted or call in wanted:
            return None
        want = wanted[0].as_dict()
        got = call.as_dict()
        diff = ", ".join(f"{k}={format_value(v)}" for k, v in want.items() if got.get(k) != v)
        return f"{call.canonical()} does not carry out the current task «« {task} »»: the task sets {diff}"
