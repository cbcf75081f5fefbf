"""The manager (MES) agent: order → plan of module tasks → assignment as predecessors complete.

The model writes the plan (``{"reason", "tasks": [{"module", "task"}]}``); the manager
validates it against the plant, groups it into stages (a module declared
``task_start: with_previous`` joins the preceding task's stage), assigns a stage's tasks
when the previous stage has completed, and recognises completion from the event log: a
task is done when an event of one of its procedure's ``done`` rules appears after it was
assigned. An alert from any module stops the order.
"""

from __future__ import annotations

import logging
import re
import time
import uuid
from dataclasses import dataclass, field

from shopfloor.bus.payloads import OrderStatus, TaskAssignment
from shopfloor.events import Event
from shopfloor.llm.answer import AnswerError, parse_json_object
from shopfloor.llm.backend import ModelBackend, ModelRequest
from shopfloor.llm.capabilities import capability
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Decoding
from shopfloor.prompts import PromptRenderer
from shopfloor.registry import did_you_mean
from shopfloor.sop import SopProgram, compile_rule, task_variables

log = logging.getLogger("shopfloor.manager")

MAX_TASKS = 20
MAX_TASK_CHARS = 300


PLAN_EXPECTED = '{"reason": "...", "tasks": [{"module": "<id>", "task": "<text>"}, ...]}'


class PlanError(ValueError):
    pass


@dataclass
class TaskProgress:
    assignment: TaskAssignment
    done_rules: list  # CompiledRule
    assigned_seq: int | None = None
    done: bool = False


@dataclass
class OrderState:
    order_id: str
    text: str
    stages: list[list[TaskProgress]] = field(default_factory=list)
    stage: int = -1
    state: str = "planning"
    message: str = ""
    plan_raw: str = ""
    plan_latency_s: float = 0.0

    def status(self) -> OrderStatus:
        tasks = [t.assignment for st in self.stages for t in st]
        return OrderStatus(
            order_id=self.order_id,
            state=self.state,
            text=self.text,
            message=self.message,
            tasks=tasks,
            current=self.stage if self.stage >= 0 else None,
        )


def _clean_task(text: str) -> str:
    text = re.sub(r"[«»]", "", str(text)).strip()
    while text.endswith("."):
        text = text[:-1].rstrip()
    return text


class Manager:
    def __init__(
        self,
        loaded: LoadedPlant,
        backend: ModelBackend,
        renderer: PromptRenderer | None = None,
        agent_id: str | None = None,
    ) -> None:
        self.loaded = loaded
        self.plant = loaded.plant
        self.backend = backend
        self.renderer = renderer or PromptRenderer(loaded)
        self.agent_id = agent_id or next((a for a, ag in self.plant.agents.items() if ag.role == "manager"), None)
        agent = self.plant.agents.get(self.agent_id) if self.agent_id else None

        self.decoding = agent.decoding if agent else Decoding()
        self.model = self.plant.resolve_model(agent.model if agent else "default")
        self.orders: dict[str, OrderState] = {}
        #: Called with each task as it completes (e.g. to close the module's open task).
        self.on_task_done = None
        self._programs = {mid: SopProgram(loaded, mid) for mid in self.plant.modules}

    # --- planning -----------------------------------------------------------------
    def plan(self, order_text: str, order_id: str | None = None) -> OrderState:
        """Ask the model for a plan and validate it; the order fails (honestly) if it is invalid."""
        order_id = order_id or uuid.uuid4().hex[:8]
        state = OrderState(order_id, order_text)
        self.orders[order_id] = state
        prefix, rest = self.renderer.manager_parts(order_text)
        request = ModelRequest(
            model=self.model,
            prefix=prefix,
            rest=rest,
            functions=None,
            decoding=self.decoding,
            role="manager",
            response="plan",
            extra={
                "order": order_text,
                "modules": list(self.plant.modules),
                "capabilities": {mid: list(m.capabilities) for mid, m in self.plant.modules.items() if m.sop},
            },
        )
        t0 = time.monotonic()
        try:
            reply = self.backend.complete(request)
            state.plan_raw = reply.text
            state.stages = self._stages(self.route(self.accept(reply.text)), order_id)
        except PlanError as exc:
            state.state, state.message = "failed", f"the plan is invalid: {exc}"
        except Exception as exc:  # model errors
            state.state, state.message = "failed", f"the manager's model failed: {exc}"
        state.plan_latency_s = time.monotonic() - t0
        return state

    def accept(self, raw: str) -> list[tuple[str, str]]:
        """The plan in a model reply as (module, task) pairs, each checked against the plant;
        raise :class:`PlanError` saying what is wrong."""
        try:
            obj = parse_json_object(raw, expected=PLAN_EXPECTED)
        except AnswerError as exc:
            raise PlanError(str(exc)) from None
        tasks = obj.get("tasks")
        if not isinstance(tasks, list) or not tasks:
            raise PlanError('the answer has no non-empty "tasks" list')
        if len(tasks) > MAX_TASKS:
            raise PlanError(f"{len(tasks)} tasks; at most {MAX_TASKS}")
        out = []
        for i, t in enumerate(tasks):
            if not isinstance(t, dict) or not isinstance(t.get("module"), str) or not isinstance(t.get("task"), str):
                raise PlanError(f'task {i} must be {{"module": "<id>", "task": "<text>"}}')
            mid = t["module"].strip()
            if mid not in self.plant.modules:
                found = self.plant.module_by_name(mid)
                if found is None:
                    raise PlanError(f"task {i}: unknown module {mid!r}.{did_you_mean(mid, list(self.plant.modules))}")
                mid = found[0]
            text = _clean_task(t["task"])
            if not text or len(text) > MAX_TASK_CHARS:
                raise PlanError(f"task {i}: the task text must have 1 to {MAX_TASK_CHARS} characters")
            if not self.plant.modules[mid].sop:
                raise PlanError(f"task {i}: module {mid!r} has no procedure to carry out a task")
            out.append((mid, text))
        return out

    # --- routing --------------------------------------------------------------------------
    def _linked(self, a: str, b: str) -> bool:
        """Whether a conveyor of module ``a`` feeds module ``b`` (no transport needed)."""
        for c in self.plant.modules[a].components:
            feeds = getattr(c, "feeds", None)
            if feeds and "." in feeds and feeds.split(".", 1)[0] == b:
                return True
        return False

    def _transfer(self, src: str, dst: str) -> tuple[str, str] | None:
        """The transfer task from ``src`` to ``dst`` (display names or places) of a transport
        module, written with its declared transfer template (``Module.transfer``): the first
        one whose origin and destination slots accept both (a slot of alternatives lists what
        it accepts), else the first transport module; None if there is none."""
        fallback = None
        for mid, m in self.plant.modules.items():
            spec = m.transfer
            if not m.transport or spec.capability >= len(m.capabilities):
                continue
            cap = capability(m.capabilities[spec.capability])
            if max(spec.origin_slot, spec.destination_slot) >= len(cap.slots):
                continue  # the loader refuses this; a plant built in code may still have it
            fill = {spec.origin_slot: src, spec.destination_slot: dst}
            task = (mid, cap.fill(fill))
            if all(cap.slots[i].accepts(v) for i, v in fill.items()):
                return task
            fallback = fallback or task
        return fallback

    def route(self, tasks: list[tuple[str, str]]) -> list[tuple[str, str]]:
        """The MES's logistics: between two consecutive module tasks that no conveyor links,
        a transfer task of a transport module from the first to the second; the plan's own
        transport tasks are replaced by these, and a final one (to a place outside the plant,
        e.g. the user) keeps its destination with the right origin."""
        if self._transfer("", "") is None:
            return tasks
        names = {m.name for m in self.plant.modules.values()}
        stations = [(mid, text) for mid, text in tasks if not self.plant.modules[mid].transport]
        final = None
        if tasks and self.plant.modules[tasks[-1][0]].transport:
            last = self.plant.modules[tasks[-1][0]]
            dest = task_variables(tasks[-1][1], patterns=last).get(last.transfer.destination_variable)
            if dest and dest not in names:
                final = dest
        out: list[tuple[str, str]] = []
        for i, (mid, text) in enumerate(stations):
            out.append((mid, text))
            if i + 1 < len(stations):
                nxt = stations[i + 1][0]
                if nxt != mid and not self._linked(mid, nxt):
                    out.append(self._transfer(self.plant.modules[mid].name, self.plant.modules[nxt].name))
        if final and stations:
            out.append(self._transfer(self.plant.modules[stations[-1][0]].name, final))
        return out

    def _done_rules(self, mid: str, text: str) -> list:
        proc = self._programs[mid]._procedure(text)
        rules = []
        for ref in proc.done if proc else []:
            owner, rid = ref.split(".", 1) if "." in ref else (mid, ref)
            rule = self.plant.modules[owner].event_map[rid]
            scopes = rule.scopes or [self.plant.modules[owner].name]
            rules.append((compile_rule(ref, rule), set(scopes)))
        return rules

    def _stages(self, tasks: list[tuple[str, str]], order_id: str) -> list[list[TaskProgress]]:
        stages: list[list[TaskProgress]] = []
        for i, (mid, text) in enumerate(tasks):
            planned = TaskProgress(
                TaskAssignment(order_id=order_id, task_id=f"{order_id}-{i}", module=mid, task=text),
                self._done_rules(mid, text),
            )
            if stages and self.plant.modules[mid].task_start == "with_previous":
                stages[-1].append(planned)
            else:
                stages.append([planned])
        return stages

    # --- running ------------------------------------------------------------------
    def start(self, order_id: str) -> list[TaskAssignment]:
        """Begin a planned order: the assignments of its first stage."""
        state = self.orders[order_id]
        if state.state != "planning" or not state.stages:
            return []
        state.state = "running"
        return self._advance(state)

    def _advance(self, state: OrderState) -> list[TaskAssignment]:
        state.stage += 1
        if state.stage >= len(state.stages):
            state.state, state.message = "completed", "all tasks completed"
            return []
        return [t.assignment for t in state.stages[state.stage]]

    def mark_assigned(self, order_id: str, task_id: str, seq: int) -> None:
        for t in self.orders[order_id].stages[self.orders[order_id].stage]:
            if t.assignment.task_id == task_id:
                t.assigned_seq = seq

    def observe(self, events: list[Event]) -> list[TaskAssignment]:
        """Read new events; return the assignments that are due now."""
        due: list[TaskAssignment] = []
        alert_rules = {
            (m.name, r.id)
            for m in self.plant.modules.values()
            for r in m.events
            if r.trigger.kind == "outcome"
            and r.trigger.function is not None
            and m.function_map.get(r.trigger.function) is not None
            and m.function_map[r.trigger.function].effect.type in ("alert", "emergency_stop")
        }
        for state in self.orders.values():
            if state.state != "running":
                continue
            for e in events:
                if (e.scope, e.rule) in alert_rules:
                    state.state = "stopped"
                    state.message = f"stopped by an alert: [{e.scope}] {e.text}"
                    break
                stage = state.stages[state.stage]
                for t in stage:
                    if t.done or (t.assigned_seq is not None and e.seq <= t.assigned_seq):
                        continue
                    if any(e.scope in scopes and rule.match(e.text) is not None for rule, scopes in t.done_rules):
                        t.done = True
                        log.info("task done: %s (%s)", t.assignment.task, e.text)
                        if self.on_task_done is not None:
                            self.on_task_done(t.assignment)
                if all(t.done for t in stage):
                    due.extend(self._advance(state))
                    if state.state != "running":
                        break
        return due
