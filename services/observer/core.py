"""The observer core: twin observations and task assignments in, event sentences out.

Usable in-process without the bus::

    obs = Observer(load_plant("plants/lab.yaml"))          # in-memory log
    obs.feed(TaskAssignment(...), StateChange(...), ...)   # -> stamped events
    obs.log.since(-1)                                       # the whole log

What produces events (each through the plant's event rules, in declaration order):

- ``StateChange`` of a component's main state (``MAIN_STATE``): ``rising`` when it turns
  on, ``falling`` when it turns off. ``object`` comes from ``data['object']``; on a
  falling edge without it, the object seen at the rising edge is used.
- ``Outcome``: ``outcome`` rules matching component, function and ``where``.
- ``CallAccepted``: ``call`` rules (``call`` = canonical call text, ``caller`` = agent id
  or module name).
- ``Request``: ``request`` rules of the target module.
- ``Fault``: ``fault`` rules with that fault name.
- ``TaskAssignment``: ``task_assigned`` rules, then ``task_received`` rules, at the
  observer's current simulated time (the newest time it has seen).
- Inactivity: a module has an *open task* from its assignment until a new assignment
  replaces it, :meth:`Observer.close_task` is called, or an ``OrderStatus`` says the task
  is done (the order is completed/failed/stopped/timed out, ``current`` moved past it, or
  it is in ``done``). When a module with an open task has had no event in its scope for
  ``after`` simulated seconds, each ``timeout`` rule fires once, stamped at the deadline;
  it fires again only after new activity. Simulated time advances with observations and ``Clock`` (or an
  ``ObservationBatch`` with ``clock`` set); :meth:`Observer.next_deadline` says when the
  next timeout is due.

A module without any ``call`` (or ``task_assigned``) rule still logs calls (tasks) with
the built-in sentences of :data:`BUILTIN_RULES`, so the log holds everything that
happened. Events whose rendered scope is unknown, and templates that fail, are not
logged but reported: counted in ``stats`` and kept in ``problems`` (and logged).
"""

from __future__ import annotations

import logging
from collections import Counter, deque
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from services.observer.rules import (
    MAIN_STATE,
    UNTRUSTED_DATA_KEYS,
    CompiledRule,
    Rendering,
    RuleBook,
    compile_template,
)
from shopfloor.bus.payloads import (
    FINAL_ORDER_STATES,
    CallAccepted,
    Clock,
    Fault,
    GatewayNotice,
    ObservationBatch,
    OrderStatus,
    Outcome,
    Request,
    StateChange,
    TaskAssignment,
)
from shopfloor.eventlog import EventLog
from shopfloor.events import Event, parse_clock
from shopfloor.gateway import SILENT_NOTICES
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import BUILTIN_CALL_TEXT, TASK_TRIGGER_KINDS, EventRule, Plant, Trigger

log = logging.getLogger("shopfloor.observer")

Observation = StateChange | Outcome | CallAccepted | Request | Fault | GatewayNotice
Item = Observation | ObservationBatch | TaskAssignment | OrderStatus | Clock

#: Sentences used for modules whose plant declares no rule of that kind.
BUILTIN_RULES: dict[str, EventRule] = {
    "call": EventRule(
        id="builtin_call",
        trigger=Trigger(kind="call"),
        source="Operator",
        text=BUILTIN_CALL_TEXT,
    ),
    "gateway": EventRule(
        id="builtin_gateway",
        trigger=Trigger(kind="gateway"),
        source="System",
        text="Gateway: {{ message }}",
    ),
    "task_assigned": EventRule(
        id="builtin_task_assigned",
        trigger=Trigger(kind="task_assigned"),
        source="Manager",
        level="planning",
        text="task assigned: {{ task }}.",
    ),
}


#: The sentence of a gateway notice logged in the manager's scope (pending, approved, cleared).
GATEWAY_INFO_RULE = EventRule(
    id="builtin_gateway_info",
    trigger=Trigger(kind="gateway"),
    source="System",
    text="Gateway: {{ module }}: {{ message }}",
)


@dataclass
class OpenTask:
    task_id: str
    order_id: str
    since: float
    last_activity: float
    fired: set[str] = field(default_factory=set)


class Observer:
    """Turns observations into events of the global log (see the module docstring).

    ``process(item)`` returns the events of one input without sequence numbers;
    ``feed(*items)`` processes and appends them to ``log`` (an in-memory
    :class:`EventLog` unless one is given) and returns them stamped.
    """

    def __init__(
        self,
        loaded: LoadedPlant | Plant,
        log: EventLog | None = None,
        *,
        mark_untrusted: bool = True,
        untrusted_keys: Iterable[str] = UNTRUSTED_DATA_KEYS,
        max_problems: int = 1000,
    ) -> None:
        self.plant: Plant = loaded.plant if isinstance(loaded, LoadedPlant) else loaded
        self.rules = RuleBook(self.plant, mark_untrusted=mark_untrusted, untrusted_keys=untrusted_keys)
        self.log = log if log is not None else EventLog(None).open()
        self.now: float = parse_clock(self.plant.plant.clock_start)
        if self.log.last_t is not None:
            self.now = max(self.now, self.log.last_t)
        self.stats: Counter[str] = Counter()
        self.problems: deque[str] = deque(maxlen=max_problems)
        self._seen_problems: set[str] = set()
        self._tasks: dict[str, OpenTask] = {}
        self._objects: dict[tuple[str, str], Any] = {}
        self._last_tseq = -1
        #: The newest time a ``Clock`` (or a batch's ``clock``) moved this observer to.
        self.clock_t: float | None = None
        self._builtin: dict[tuple[str, str], CompiledRule] = {}
        for problem in self.rules.problems:
            self.report(problem)
        for kind, rule in BUILTIN_RULES.items():
            for mid in self.plant.modules:
                if not self.rules.has_rules(kind, mid):
                    self._builtin[(kind, mid)] = self._compile_builtin(mid, rule, self.plant.modules[mid].name)
        # A call waiting for a human (or approved) is news for the plant's people, not for the
        # operator whose call it is: logged in the manager's scope, out of the operators' window.
        for mid in self.plant.modules:
            if not self.rules.has_rules("gateway", mid):
                self._builtin[("gateway_info", mid)] = self._compile_builtin(
                    mid, GATEWAY_INFO_RULE, self.plant.plant.manager_scope
                )

    def _compile_builtin(self, mid: str, rule: EventRule, scope: str) -> CompiledRule:
        return CompiledRule(
            mid, rule, -1, compile_template(self.rules.env, rule.text), (scope,), (self.rules.resolve_scope(scope),)
        )

    # --- in-process use -------------------------------------------------------------
    def feed(self, *items: Item | Iterable[Item]) -> list[Event]:
        """Process inputs in order, append their events to the log, return them stamped."""
        events: list[Event] = []
        for item in items:
            if isinstance(item, (list, tuple)):
                for sub in item:
                    events.extend(self.process(sub))
            else:
                events.extend(self.process(item))
        return self.log.append(events)

    def process(self, item: Item) -> list[Event]:
        """The events one input produces (unstamped: ``seq`` is -1)."""
        if isinstance(item, ObservationBatch):
            out: list[Event] = []
            for obs in item.items:
                out.extend(self.observe(obs))
            if item.clock is not None:
                out.extend(self._clock(item.clock))
            return out
        if isinstance(item, TaskAssignment):
            return self.assign(item)
        if isinstance(item, OrderStatus):
            return self.order_status(item)
        if isinstance(item, Clock):
            return self._clock(item.t)
        return self.observe(item)

    def _clock(self, t: float) -> list[Event]:
        self.clock_t = t if self.clock_t is None else max(self.clock_t, t)
        return self.advance(t)

    # --- inputs ---------------------------------------------------------------------
    def observe(self, obs: Observation) -> list[Event]:
        out = Rendering()
        events = self.advance(obs.t, inclusive=False)
        self.now = max(self.now, obs.t)
        self.stats["observations"] += 1
        if obs.tseq <= self._last_tseq:
            # The twin numbers its observations in causal order; one from the past means
            # the transport reordered them or the twin restarted.
            self.stats["tseq_regressions"] += 1
            self.report(
                f"observation tseq {obs.tseq} after {self._last_tseq} (twin restarted, or "
                f"observations arrived out of order)",
                once=True,
            )
        self._last_tseq = obs.tseq
        if obs.module not in self.plant.modules:
            self.report(
                f"observation for unknown module {obs.module!r} ({obs.type}); known: {', '.join(self.plant.modules)}",
                once=True,
            )
            self.stats["unknown_module"] += 1
            return events
        handler = _HANDLERS[obs.type]
        matched = handler(self, obs, out)
        if not matched:
            self.stats["unmatched"] += 1
        return events + self._finish(out)

    def assign(self, task: TaskAssignment, t: float | None = None) -> list[Event]:
        """A task assignment: ``task_assigned`` then ``task_received`` events; opens the task."""
        t = self.now if t is None else max(t, self.now)
        events = self.advance(t)
        self.stats["tasks"] += 1
        mid = task.module
        if mid not in self.plant.modules:
            found = self.plant.module_by_name(mid)
            if found is None:
                self.report(f"task {task.task_id!r} for unknown module {mid!r}; known: {', '.join(self.plant.modules)}")
                self.stats["unknown_module"] += 1
                return events
            mid = found[0]
        self._tasks[mid] = OpenTask(task.task_id, task.order_id, t, t)
        shown, carried = self.rules.untrusted_text(task.task)
        data = {"origin": mid, "task": carried, "task_id": task.task_id, "order_id": task.order_id}
        if task.params:
            data["params"] = task.params
        text_vars = {"task": shown, "params": task.params, "task_id": task.task_id, "order_id": task.order_id}
        out = Rendering()
        for kind in TASK_TRIGGER_KINDS:
            rules = self.rules.lookup(kind, mid) or self._builtins(kind, mid)
            for rule in rules:
                self.rules.render(rule, t, text_vars, text_vars, data, out)
        return events + self._finish(out)

    def order_status(self, status: OrderStatus) -> list[Event]:
        """Closes the tasks an order status says are done (produces no event itself)."""
        done: set[str] = set()
        if status.state in FINAL_ORDER_STATES:
            done = {t.task_id for t in status.tasks} or {"*"}
        elif status.current is not None:
            done = {t.task_id for t in status.tasks[: status.current]}
        done |= set(status.done)
        for mid, open_task in list(self._tasks.items()):
            if open_task.order_id == status.order_id and (open_task.task_id in done or "*" in done):
                del self._tasks[mid]
        return []

    def close_task(self, module_id: str) -> None:
        """The module's task is done: no more inactivity timeouts for it."""
        self._tasks.pop(module_id, None)

    def open_tasks(self) -> dict[str, OpenTask]:
        return dict(self._tasks)

    @property
    def last_tseq(self) -> int:
        """The twin sequence number of the last observation processed (-1: none)."""
        return self._last_tseq

    def next_deadline(self) -> float | None:
        """The earliest simulated time at which an inactivity timeout would fire (None: none).

        A ``Clock`` at or after it (``advance``) fires it; the lockstep twin uses this to
        tell the observer the time exactly when a timeout is due, not at every step.
        """
        best = None
        for mid, open_task in self._tasks.items():
            for rule in self.rules.timeouts.get(mid, ()):
                if rule.id in open_task.fired:
                    continue
                deadline = open_task.last_activity + float(rule.rule.trigger.after or 0.0)
                if best is None or deadline < best:
                    best = deadline
        return best

    def advance(self, t: float, inclusive: bool = True) -> list[Event]:
        """Move simulated time to ``t``; inactivity timeouts due by then fire (at their deadline)."""
        due: list[tuple[float, int, str, CompiledRule]] = []
        for mid, open_task in self._tasks.items():
            for rule in self.rules.timeouts.get(mid, ()):
                if rule.id in open_task.fired:
                    continue
                deadline = open_task.last_activity + float(rule.rule.trigger.after or 0.0)
                if deadline < t or (inclusive and deadline <= t):
                    due.append((deadline, rule.order, mid, rule))
        if inclusive:
            self.now = max(self.now, t)
        if not due:
            return []
        due.sort(key=lambda d: (d[0], d[2], d[1]))
        out = Rendering()
        for deadline, _, mid, rule in due:
            open_task = self._tasks[mid]
            open_task.fired.add(rule.id)
            after = float(rule.rule.trigger.after or 0.0)
            text_vars = {"after": after, "idle": deadline - open_task.last_activity, "task_id": open_task.task_id}
            data = {"origin": mid, "task_id": open_task.task_id, "after": after}
            self.rules.render(rule, deadline, text_vars, text_vars, data, out)
        self.stats["timeouts"] += len(out.events)
        return self._finish(out, activity=False)

    # --- observation kinds ------------------------------------------------------------
    def _on_state(self, obs: StateChange, out: Rendering) -> bool:
        module = self.plant.modules[obs.module]
        comp = module.component_map.get(obs.component)
        if comp is None:
            self.report(f"state change of unknown component {obs.module}.{obs.component}", once=True)
            return False
        kind = getattr(comp, "kind", None)
        if kind not in MAIN_STATE or MAIN_STATE.get(kind) != obs.field:
            return False
        old, new = bool(obs.old), bool(obs.new)
        if old == new:
            return False
        edge = "rising" if new else "falling"
        key = (obs.module, obs.component)
        obj = obs.data.get("object")
        if edge == "rising":
            self._objects[key] = obj
        else:
            remembered = self._objects.pop(key, None)
            if obj is None:
                obj = remembered
        rules = self.rules.lookup(edge, obs.module, obs.component)
        if not rules:
            return False
        raw, shown, carried = self.rules.prepare_data(obs.module, None, obs.data)
        data = {"origin": obs.module, "tseq": obs.tseq, "component": obs.component}
        if carried:
            data["data"] = carried
        text_vars = {"component": obs.component, "data": shown, "field": obs.field, "old": obs.old, "new": obs.new}
        if obj is not None:
            text_vars["object"] = obj
            data["object"] = obj
        scope_vars = dict(text_vars, data=raw)
        for rule in rules:
            self.rules.render(rule, obs.t, text_vars, scope_vars, data, out)
        return True

    def _on_outcome(self, obs: Outcome, out: Rendering) -> bool:
        raw, shown, carried = self.rules.prepare_data(obs.module, obs.function, obs.data)
        rules = self.rules.outcome_rules(obs.module, obs.outcome, obs.component, obs.function, raw)
        if not rules:
            return False
        data: dict[str, Any] = {"origin": obs.module, "tseq": obs.tseq, "outcome": obs.outcome}
        if obs.component is not None:
            data["component"] = obs.component
        if obs.function is not None:
            data["function"] = obs.function
        if obs.request_id is not None:
            data["request_id"] = obs.request_id
        if carried:
            data["data"] = carried
        text_vars: dict[str, Any] = {"data": shown, "outcome": obs.outcome, "function": obs.function}
        if obs.component is not None:
            text_vars["component"] = obs.component
        scope_vars = dict(text_vars, data=raw)
        for rule in rules:
            self.rules.render(rule, obs.t, text_vars, scope_vars, data, out)
        return True

    def _on_call(self, obs: CallAccepted, out: Rendering) -> bool:
        rules = self.rules.lookup("call", obs.module) or self._builtins("call", obs.module)
        caller = obs.agent or self.plant.modules[obs.module].name
        text_vars = {"call": obs.call, "caller": caller, "agent": obs.agent}
        data: dict[str, Any] = {"origin": obs.module, "tseq": obs.tseq, "call": obs.call, "request_id": obs.request_id}
        if obs.agent is not None:
            data["agent"] = obs.agent
        for rule in rules:
            self.rules.render(rule, obs.t, text_vars, text_vars, data, out)
        return bool(rules)

    def _on_request(self, obs: Request, out: Rendering) -> bool:
        rules = self.rules.lookup("request", obs.module)
        if not rules:
            return False
        raw, shown, carried = self.rules.prepare_data(obs.module, None, obs.data)
        data: dict[str, Any] = {"origin": obs.module, "tseq": obs.tseq}
        if carried:
            data["data"] = carried
        for rule in rules:
            self.rules.render(rule, obs.t, {"data": shown}, {"data": raw}, data, out)
        return True

    def _on_fault(self, obs: Fault, out: Rendering) -> bool:
        rules = self.rules.lookup("fault", obs.module, obs.fault)
        if not rules:
            self.report(f"fault {obs.fault!r} in {obs.module} has no event rule; not logged", once=True)
            return False
        raw, shown, carried = self.rules.prepare_data(obs.module, None, obs.data)
        data: dict[str, Any] = {"origin": obs.module, "tseq": obs.tseq, "fault": obs.fault}
        if carried:
            data["data"] = carried
        text_vars = {"data": shown, "fault": obs.fault}
        for rule in rules:
            self.rules.render(rule, obs.t, text_vars, dict(text_vars, data=raw), data, out)
        return True

    def _on_gateway(self, obs: GatewayNotice, out: Rendering) -> bool:
        rules = [
            r
            for r in (
                self.rules.lookup("gateway", obs.module)
                or self._builtins("gateway_info" if obs.kind in SILENT_NOTICES else "gateway", obs.module)
            )
            if all({"kind": obs.kind, **obs.data}.get(k) == v for k, v in r.rule.trigger.where.items())
        ]
        data: dict[str, Any] = {"origin": obs.module, "tseq": obs.tseq, "gateway": obs.kind, **obs.data}
        text_vars = {"message": obs.message, "kind": obs.kind, "data": obs.data}
        for rule in rules:
            self.rules.render(rule, obs.t, text_vars, text_vars, data, out)
        return bool(rules)

    # --- helpers ----------------------------------------------------------------------
    def _builtins(self, kind: str, mid: str) -> list[CompiledRule]:
        rule = self._builtin.get((kind, mid))
        return [rule] if rule is not None else []

    def _finish(self, out: Rendering, activity: bool = True) -> list[Event]:
        for problem in out.problems:
            self.stats["not_logged"] += 1
            self.report(problem)
        if activity:
            for ev in out.events:
                if ev.module is not None:
                    open_task = self._tasks.get(ev.module)
                    if open_task is not None:
                        open_task.last_activity = max(open_task.last_activity, ev.t)
                        open_task.fired.clear()
        self.stats["events"] += len(out.events)
        return out.events

    def report(self, problem: str, once: bool = False) -> None:
        """Keep ``problem`` and log it (a warning the first time, debug after)."""
        first = problem not in self._seen_problems
        if first and len(self._seen_problems) < 10_000:
            self._seen_problems.add(problem)
        if once and not first:
            return
        self.problems.append(problem)
        if first:
            log.warning("observer: %s", problem)
        else:
            log.debug("observer: %s", problem)


_HANDLERS = {
    "gateway": Observer._on_gateway,
    "state": Observer._on_state,
    "outcome": Observer._on_outcome,
    "call": Observer._on_call,
    "request": Observer._on_request,
    "fault": Observer._on_fault,
}
