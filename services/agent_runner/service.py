"""The agent runner, manager and their bus wiring.

``AgentRunnerService`` runs the plant's operator agents (all, or the ones named) in one
worker thread: it follows the event log (history, then live, nothing missed), lets each
agent decide when a triggering event arrives, executes valid calls on the twin's command
queryable, and publishes every decision record. ``ManagerService`` takes orders, plans
them, assigns tasks and reports order status. In lockstep mode each agent raises its
flag while a decision is pending, so the twin's clock waits for it.
"""
from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable

import zenoh

from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import (CommandReply, CommandRequest, LockstepFlag, Order, OrderStatus,
                                    PayloadError, TaskAssignment, decode, encode)
from shopfloor.bus.service import Service
from shopfloor.events import Event
from shopfloor.plant.loader import LoadedPlant
from shopfloor.prompts import PromptRenderer
from services.agent_runner.backend import ModelBackend
from services.agent_runner.manager import Manager
from services.agent_runner.operator import OperatorAgent

log = logging.getLogger("shopfloor.runner")


def bus_executor(session: zenoh.Session, keys: Keys, timeout: float = 10.0) -> Callable[[CommandRequest], CommandReply]:
    """Execute a call on the twin's command queryable; a missing or broken twin is a rejection."""

    def execute(request: CommandRequest) -> CommandReply:
        try:
            replies = session.get(keys.command(request.module), payload=encode(request), timeout=timeout)
            for reply in replies:
                if reply.ok is not None:
                    return decode(CommandReply, reply.ok.payload.to_bytes())
                return CommandReply(request_id=request.request_id, accepted=False, error_code="twin_error",
                                    message=reply.err.payload.to_string())
        except (zenoh.ZError, PayloadError) as exc:
            return CommandReply(request_id=request.request_id, accepted=False, error_code="bus",
                                message=f"command not delivered: {exc}")
        return CommandReply(request_id=request.request_id, accepted=False, error_code="no_twin",
                            message=f"no twin answered on {keys.command(request.module)} within {timeout}s")

    return execute


class AgentRunnerService(Service):
    kind = "agent_runner"

    def __init__(self, session: zenoh.Session, keys: Keys, loaded: LoadedPlant,
                 backend_for: Callable[[str], ModelBackend], agents: list[str] | None = None,
                 lockstep: bool = False, name: str = "operators", command_timeout: float = 30.0) -> None:
        super().__init__(session, keys, name)
        self.loaded = loaded
        renderer = PromptRenderer(loaded)
        ids = agents or [a for a, ag in loaded.plant.agents.items() if ag.role == "operator"]
        self.agents = [OperatorAgent(loaded, a, backend_for(loaded.plant.resolve_model(loaded.plant.agents[a].model)),
                                     renderer) for a in ids]
        self.lockstep = lockstep
        self.command_timeout = command_timeout
        self._queue: queue.Queue[Event | None] = queue.Queue()
        self._thread: threading.Thread | None = None
        self._client = None
        self.decisions = 0
        self.on_decision: Callable | None = None

    def _on_start(self) -> None:
        from services.observer.client import EventLogClient

        self._pubs = {a.agent_id: self.declare_publisher(self.keys.decisions(a.agent_id)) for a in self.agents}
        self._flags = {a.agent_id: self.declare_publisher(self.keys.lockstep(a.agent_id)) for a in self.agents}
        for a in self.agents:
            self._flag(a, pending=False)
        self._execute = bus_executor(self.session, self.keys, self.command_timeout)
        self._thread = threading.Thread(target=self.guard(self._run), name="agent-runner", daemon=True)
        self._thread.start()
        self._client = EventLogClient(self.session, self.keys, self.loaded).start(self._queue.put)

    def _on_stop(self) -> None:
        if self._client is not None:
            self._client.stop()
        self._queue.put(None)
        if self._thread is not None:
            self._thread.join(timeout=30)

    def _flag(self, agent: OperatorAgent, pending: bool) -> None:
        self._flags[agent.agent_id].put(encode(LockstepFlag(agent=agent.agent_id, pending=pending,
                                                            answers_seq=agent.last_seq)))

    def _run(self) -> None:
        while True:
            first = self._queue.get()
            if first is None:
                return
            batch = [first]
            while True:  # events that arrived together are one batch
                try:
                    nxt = self._queue.get_nowait()
                except queue.Empty:
                    break
                if nxt is None:
                    self._queue.put(None)
                    break
                batch.append(nxt)
            for agent in self.agents:
                agent.observe(batch)
                if agent.pending and self.lockstep:
                    self._flag(agent, pending=True)
            for agent in self.agents:
                if not agent.pending:
                    if self.lockstep:
                        self._flag(agent, pending=False)
                    continue
                outcome = agent.decide(self._execute, t=batch[-1].t)
                self.decisions += 1
                self._pubs[agent.agent_id].put(encode(outcome.decision))
                if self.on_decision is not None:
                    self.on_decision(outcome.decision)
                if self.lockstep:
                    self._flag(agent, pending=False)


class ManagerService(Service):
    kind = "manager"

    def __init__(self, session: zenoh.Session, keys: Keys, loaded: LoadedPlant, backend: ModelBackend,
                 name: str = "manager") -> None:
        super().__init__(session, keys, name)
        self.loaded = loaded
        self.manager = Manager(loaded, backend)
        self._queue: queue.Queue = queue.Queue()
        self._thread: threading.Thread | None = None
        self._client = None
        self._last_seq = -1
        self.statuses: list[OrderStatus] = []

    def _on_start(self) -> None:
        from services.observer.client import EventLogClient

        self._task_pubs = {mid: self.declare_publisher(self.keys.tasks(mid)) for mid in self.loaded.plant.modules}
        self._status_pub = self.declare_publisher(self.keys.order_status)
        self.declare_subscriber(self.keys.orders, self._on_order)
        self._thread = threading.Thread(target=self.guard(self._run), name="manager", daemon=True)
        self._thread.start()
        self._client = EventLogClient(self.session, self.keys, self.loaded).start(
            lambda e: self._queue.put(("event", e)))

    def _on_stop(self) -> None:
        if self._client is not None:
            self._client.stop()
        self._queue.put(None)
        if self._thread is not None:
            self._thread.join(timeout=30)

    def _on_order(self, sample: zenoh.Sample) -> None:
        self._queue.put(("order", decode(Order, sample.payload.to_bytes())))

    def _publish(self, order_id: str) -> None:
        status = self.manager.orders[order_id].status()
        self.statuses.append(status)
        self._status_pub.put(encode(status))

    def _assign(self, tasks: list[TaskAssignment]) -> None:
        for t in tasks:
            self.manager.mark_assigned(t.order_id, t.task_id, self._last_seq)
            self._task_pubs[t.module].put(encode(t))

    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            kind, value = item
            if kind == "order":
                state = self.manager.plan(value.text, value.order_id)
                self._publish(value.order_id)
                if state.state == "planning":
                    self._assign(self.manager.start(value.order_id))
                    self._publish(value.order_id)
            else:
                self._last_seq = max(self._last_seq, value.seq)
                before = {o: s.state for o, s in self.manager.orders.items()}
                due = self.manager.observe([value])
                self._assign(due)
                for oid, s in self.manager.orders.items():
                    if due and any(t.order_id == oid for t in due) or before.get(oid) != s.state:
                        self._publish(oid)
