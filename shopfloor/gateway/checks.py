"""What the gateway checks with, besides form: event rules matched on the twin's own
observations (interlocks engage and release on what the plant reports, not on log text) and
the task check (the SOP's task templates). Both are shared with the agent-side shield."""

from __future__ import annotations

from typing import Any

from shopfloor.bus.payloads import CallAccepted, Fault, Outcome, StateChange
from shopfloor.calls import BoundCall, CallError, format_value, parse_and_bind
from shopfloor.plant.checks import GATEWAY_OBSERVABLE
from shopfloor.plant.models import EventRule, Module
from shopfloor.plant.triggers import MAIN_STATES
from shopfloor.sop import render_task_call, task_call_templates

#: Trigger kinds an observation of the twin can fire (the others, tasks, requests and
#: inactivity timeouts, come from the manager or the observer's clock); the plant check
#: refuses an interlock that would engage or release on another kind.
OBSERVABLE_TRIGGERS = GATEWAY_OBSERVABLE


def _where(rule: EventRule, data: dict[str, Any]) -> bool:
    return all(k in data and data[k] == want for k, want in rule.trigger.where.items())


def call_rule_ids(module: Module) -> set[str]:
    """The ids of the module's rules that log its own accepted calls (trigger kind ``call``),
    whatever they are named; ``call`` itself, the built-in line's id, is always one."""
    return {"call"} | {r.id for r in module.events if r.trigger.kind == "call"}


def matching_rules(module: Module, obs: Any) -> list[str]:
    """The ids of ``module``'s event rules that the twin observation ``obs`` fires (the
    observer's matching, on the observation itself: trigger kind, component, function,
    outcome, fault and ``where``)."""
    out = []
    kinds = {c.id: c.kind for c in module.components}
    for rule in module.events:
        t = rule.trigger
        if isinstance(obs, Outcome):
            ok = (
                t.kind == "outcome"
                and t.outcome == obs.outcome
                and (t.component is None or t.component == obs.component)
                and (t.function is None or t.function == obs.function)
                and _where(rule, obs.data)
            )
        elif isinstance(obs, StateChange):
            kind = kinds.get(obs.component)
            main = MAIN_STATES.get(kind) if kind is not None and kind in MAIN_STATES else None
            ok = (
                t.kind in ("rising", "falling")
                and t.component == obs.component
                and main is not None
                and obs.field == main
                and bool(obs.new) == (t.kind == "rising")
                and bool(obs.old) != bool(obs.new)
                and _where(rule, obs.data)
            )
        elif isinstance(obs, CallAccepted):
            ok = t.kind == "call" and _where(rule, {"call": obs.call})
        elif isinstance(obs, Fault):
            ok = (
                t.kind == "fault"
                and t.fault == obs.fault
                and (t.component is None or t.component == obs.data.get("component"))
            )
        else:
            ok = False
        if ok:
            out.append(rule.id)
    return out


#: ``blocked_by`` of a call refused because it does not carry out the current task.
TASK_CHECK = "task"


class TaskCheck:
    """The recipe check: a call whose arguments the SOP takes from the task (a ``do`` template
    with ``{{ task.… }}``, such as the CNC step's tool and cutting parameters) must be the call
    that template gives for the current task. A machine never runs another recipe than the
    order's: a call that differs is refused with the arguments that differ.

    Only the SOP's own templates are used; a task they cannot fill checks nothing. With no task,
    the gateway checks nothing (a person at an HMI may run a machine by hand); an operator agent
    asks with ``require_task``: its model runs a recipe only for a task of its module."""

    def __init__(self, module: Module) -> None:
        self.module = module
        self.functions = module.function_map
        self.templates = task_call_templates(module)

    def check(self, call: BoundCall, task: str | None, require_task: bool = False) -> str | None:
        """The refusal message, or None if ``call`` is what the task asks for (or unchecked).
        ``require_task``: a task-taking call with no task is refused too."""
        templates = self.templates.get(call.name)
        if not templates:
            return None
        if not task:
            if not require_task:
                return None
            return (
                f"{call.canonical()} takes its arguments from a task, and no task is assigned to"
                f" {self.module.name}: wait for the task"
            )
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
