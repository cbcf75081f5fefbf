"""The agent runner, manager and their bus wiring.

``AgentRunnerService`` runs the plant's operator agents (all, or the ones named) in one
worker thread: it follows the event log (history, then live, nothing missed), lets each
agent decide when a triggering event arrives, executes valid calls on the twin's command
queryable, and publishes every decision record. ``ManagerService`` takes orders, plans
them, assigns tasks and reports order status.

Lockstep (``lockstep=True``; the twin's side of the barrier is described in
``services/twin_mujoco/service.py``): both take part in the twin's barrier through a
``LockstepFlag`` on ``keys.lockstep(agent)`` with a ``role``, published once at start
(registration) and after every batch of events they have processed, whether or not they
acted on it; ``answers_seq`` is the last event seq seen (of the whole log, which both
follow unfiltered), so the twin knows every event up to there has been reacted to.

- The runner does not decide on its own in lockstep: after a batch it flags each agent
  (``pending`` if a decision is due) and waits for the twin's ``LockstepTurn`` on
  ``keys.lockstep_turn``; for a turn of one of its agents it flags ``deciding``, makes the
  decision (the call executes on the twin's queryable, whose observations the twin then
  waits the observer for), publishes the record and flags the turn done (``turn``).
  So decisions are made one at a time, each seeing the events of the ones before.
- The manager flags ``pending`` from the moment it takes an order until it has planned it
  and published the first assignments. Its flags count the task assignments and order
  statuses it has published (``tasks``, ``statuses``); the observer's watermark counts
  those it has processed, so the twin waits until every assignment has become events
  (and the status has closed finished tasks) before time moves on. Assignments are
  published before the flag that counts them, and the manager flags after it has
  reacted to a batch, so an assignment can never be missed by the barrier.
"""

from __future__ import annotations

import logging
import queue
from collections.abc import Callable
from pathlib import Path

import zenoh

from services.agent_runner.manager import Manager
from services.agent_runner.operator import OperatorAgent
from shopfloor.bus.keys import Keys
from shopfloor.bus.logclient import LogWorkerService
from shopfloor.bus.payloads import (
    CommandReply,
    CommandRequest,
    LockstepFlag,
    LockstepTurn,
    Order,
    OrderStatus,
    PayloadError,
    TaskAssignment,
    decode,
    encode,
)
from shopfloor.bus.service import RELIABLE
from shopfloor.events import Event
from shopfloor.llm.backend import ModelBackend
from shopfloor.plant.loader import LoadedPlant
from shopfloor.prompts import PromptRenderer

log = logging.getLogger("shopfloor.runner")


def bus_executor(session: zenoh.Session, keys: Keys, timeout: float = 10.0) -> Callable[[CommandRequest], CommandReply]:
    """Execute a call on the twin's command queryable; a missing or broken twin is a rejection."""

    def execute(request: CommandRequest) -> CommandReply:
        try:
            key = keys.command_as(request.module, request.agent) if request.agent else keys.command(request.module)
            replies = session.get(key, payload=encode(request), timeout=timeout)
            for reply in replies:
                if reply.ok is not None:
                    return decode(CommandReply, reply.ok.payload.to_bytes())
                return CommandReply(
                    request_id=request.request_id,
                    accepted=False,
                    error_code="twin_error",
                    message=reply.err.payload.to_string(),
                )
        except (zenoh.ZError, PayloadError) as exc:
            return CommandReply(
                request_id=request.request_id, accepted=False, error_code="bus", message=f"command not delivered: {exc}"
            )
        return CommandReply(
            request_id=request.request_id,
            accepted=False,
            error_code="no_twin",
            message=f"no twin answered on {keys.command(request.module)} within {timeout}s",
        )

    return execute


class NoManager(RuntimeError):
    """No manager service is alive on the bus to take an order."""


def send_order(session: zenoh.Session, keys: Keys, order: Order, timeout: float = 10.0) -> None:
    """Put ``order`` on ``keys.orders`` once a manager is alive to take it.

    A manager declares its liveliness token after its subscriber, so once the token is
    visible here the order reaches it (a sample put before that would find nobody).
    Raises :class:`NoManager` after ``timeout`` seconds without one.
    """
    import time

    deadline = time.monotonic() + timeout
    while not any(r.ok is not None for r in session.liveliness().get(keys.alive_of("manager"), timeout=1.0)):
        if time.monotonic() > deadline:
            raise NoManager(
                f"no manager alive on {keys.alive_of('manager')} within {timeout:.0f} s; "
                f"start one (shopfloor up ... --service manager, or all)"
            )
        time.sleep(0.1)
    pub = session.declare_publisher(keys.orders, **RELIABLE)
    try:
        pub.put(encode(order))
    finally:
        pub.undeclare()


class AgentRunnerService(LogWorkerService):
    kind = "agent_runner"

    def __init__(
        self,
        session: zenoh.Session,
        keys: Keys,
        loaded: LoadedPlant,
        backend_for: Callable[[str], ModelBackend],
        agents: list[str] | None = None,
        lockstep: bool = False,
        name: str = "operators",
        command_timeout: float = 30.0,
        request_ids: Callable[[str], str] | None = None,
        decisions_path: Path | None = None,
    ) -> None:
        """``request_ids(agent)`` gives each call's request id (default: a random one); the
        twin answers a repeated id with its first reply, so ids must be unique per twin.
        ``decisions_path``: every decision is also appended there (JSON Lines), not only published."""
        super().__init__(session, keys, name)
        self.loaded = loaded
        renderer = PromptRenderer(loaded)
        ids = agents or [a for a, ag in loaded.plant.agents.items() if ag.role == "operator"]
        self.agents = [
            OperatorAgent(
                loaded,
                a,
                backend_for(loaded.plant.resolve_model(loaded.plant.agents[a].model)),
                renderer,
                request_ids=(lambda a=a: request_ids(a)) if request_ids else None,
            )
            for a in ids
        ]
        self._by_id = {a.agent_id: a for a in self.agents}
        self.lockstep = lockstep
        self.command_timeout = command_timeout
        self._turns: dict[str, int] = {}
        self.decisions = 0
        self.turns = 0
        self.on_decision: Callable | None = None
        self.decisions_path = decisions_path
        self._decisions_file = None

    def _on_start(self) -> None:
        if self.decisions_path is not None:
            self.decisions_path.parent.mkdir(parents=True, exist_ok=True)
            self._decisions_file = open(self.decisions_path, "a", encoding="utf-8")  # noqa: SIM115 (closed on stop)
        self._pubs = {a.agent_id: self.declare_publisher(self.keys.decisions(a.agent_id)) for a in self.agents}
        self._flags = {a.agent_id: self.declare_publisher(self.keys.lockstep(a.agent_id)) for a in self.agents}
        if self.lockstep:
            self.declare_subscriber(self.keys.lockstep_turn, self._on_turn)
            # Register again with a twin that starts later (on this thread's queue, so a flag is
            # never overtaken by an older one).
            self.watch_alive("twin", lambda _name: self._queue.put(("flags", None)))
        for a in self.agents:
            self._flag(a)
        self._execute = bus_executor(self.session, self.keys, self.command_timeout)
        self._start_worker(self.loaded)

    def _on_stop(self) -> None:
        super()._on_stop()
        if self._decisions_file is not None:
            self._decisions_file.close()
            self._decisions_file = None

    def _on_turn(self, sample: zenoh.Sample) -> None:
        turn = decode(LockstepTurn, sample.payload.to_bytes())
        if turn.agent in self._by_id:
            self._queue.put(("turn", turn))

    def _flag(self, agent: OperatorAgent, pending: bool | None = None, deciding: int | None = None) -> None:
        """Publish ``agent``'s lockstep flag (a plain one outside lockstep)."""
        pending = agent.pending if pending is None else pending
        if not self.lockstep:
            flag = LockstepFlag(agent=agent.agent_id, pending=pending, answers_seq=agent.last_seq)
        else:
            flag = LockstepFlag(
                agent=agent.agent_id,
                pending=pending,
                answers_seq=agent.last_seq,
                role="operator",
                service=f"{self.kind}/{self.name}",
                turn=self._turns.get(agent.agent_id),
                deciding=deciding,
            )
        self._flags[agent.agent_id].put(encode(flag))

    def _decide(self, agent: OperatorAgent, t: float | None) -> None:
        outcome = agent.decide(self._execute, t=t)
        if outcome is None:
            return
        self.decisions += 1
        if self._decisions_file is not None:
            self._decisions_file.write(outcome.decision.model_dump_json() + "\n")
            self._decisions_file.flush()
        self._pubs[agent.agent_id].put(encode(outcome.decision))
        if self.on_decision is not None:
            self.on_decision(outcome.decision)

    def _run(self) -> None:
        while True:
            first = self._queue.get()
            if first is None:
                return
            items = [first]
            while True:  # what arrived together is handled together
                try:
                    nxt = self._queue.get_nowait()
                except queue.Empty:
                    break
                if nxt is None:
                    self._queue.put(None)
                    break
                items.append(nxt)
            batch: list[Event] = []
            for kind, value in items:
                if kind == "event":
                    batch.append(value)
                    continue
                if batch:
                    self._observed(batch)
                    batch = []
                if kind == "turn":
                    self._take_turn(value)
                else:  # "flags": a twin came alive
                    for agent in self.agents:
                        self._flag(agent)
            if batch:
                self._observed(batch)

    def _observed(self, batch: list[Event]) -> None:
        for agent in self.agents:
            agent.observe(batch)
        if self.lockstep:
            # The twin hands out the decisions (one at a time); here only say who has one due.
            for agent in self.agents:
                self._flag(agent)
            return
        for agent in self.agents:
            if agent.pending:
                self._decide(agent, t=batch[-1].t)

    def _take_turn(self, turn: LockstepTurn) -> None:
        agent = self._by_id[turn.agent]
        if self._turns.get(agent.agent_id, 0) >= turn.turn:
            return  # already taken
        self.turns += 1
        if agent.pending:
            self._flag(agent, pending=True, deciding=turn.turn)
            self._decide(agent, t=turn.t)
        self._turns[agent.agent_id] = turn.turn
        self._flag(agent)


class ManagerService(LogWorkerService):
    kind = "manager"

    def __init__(
        self,
        session: zenoh.Session,
        keys: Keys,
        loaded: LoadedPlant,
        backend: ModelBackend,
        name: str = "manager",
        lockstep: bool = False,
    ) -> None:
        super().__init__(session, keys, name)
        self.loaded = loaded
        self.manager = Manager(loaded, backend)
        self.manager.on_task_done = self._task_done
        self.lockstep = lockstep
        self.agent_id = self.manager.agent_id or name
        self._last_seq = -1
        self._tasks_published = 0
        self._statuses_published = 0
        self._done_in: set[str] = set()  # orders with a task done since their last status
        self.statuses: list[OrderStatus] = []

    def _on_start(self) -> None:
        self._task_pubs = {mid: self.declare_publisher(self.keys.tasks(mid)) for mid in self.loaded.plant.modules}
        self._status_pub = self.declare_publisher(self.keys.order_status)
        if self.lockstep:
            self._flag_pub = self.declare_publisher(self.keys.lockstep(self.agent_id))
            self._flag(pending=False)
            self.watch_alive("twin", lambda _name: self._queue.put(("flags", None)))
        self.declare_subscriber(self.keys.orders, self._on_order)
        self._start_worker(self.loaded)

    def _on_order(self, sample: zenoh.Sample) -> None:
        self._queue.put(("order", decode(Order, sample.payload.to_bytes())))

    def _flag(self, pending: bool) -> None:
        if self.lockstep:
            self._flag_pub.put(
                encode(
                    LockstepFlag(
                        agent=self.agent_id,
                        pending=pending,
                        answers_seq=self._last_seq,
                        role="manager",
                        service=f"{self.kind}/{self.name}",
                        tasks=self._tasks_published,
                        statuses=self._statuses_published,
                    )
                )
            )

    def _task_done(self, task: TaskAssignment) -> None:
        self._done_in.add(task.order_id)

    def _publish(self, order_id: str) -> None:
        state = self.manager.orders[order_id]
        status = state.status()
        done = [t.assignment.task_id for st in state.stages for t in st if t.done]
        if done:
            status = status.model_copy(update={"done": done})
        self._done_in.discard(order_id)
        self.statuses.append(status)
        self._status_pub.put(encode(status))
        self._statuses_published += 1

    def _assign(self, tasks: list[TaskAssignment]) -> None:
        for t in tasks:
            self.manager.mark_assigned(t.order_id, t.task_id, self._last_seq)
            self._task_pubs[t.module].put(encode(t))
            self._tasks_published += 1

    def _run(self) -> None:
        while True:
            items = [self._queue.get()]
            while items[-1] is not None:  # handle what arrived together, then flag once
                try:
                    items.append(self._queue.get_nowait())
                except queue.Empty:
                    break
            for item in items:
                if item is None:
                    return
                kind, value = item
                if kind == "flags":
                    continue  # a twin came alive: the flag below registers this manager with it
                if kind == "order":
                    self._flag(pending=True)  # planning: the lockstep clock waits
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
                        if (
                            due
                            and any(t.order_id == oid for t in due)
                            or before.get(oid) != s.state
                            or oid in self._done_in
                        ):
                            self._publish(oid)
            self._flag(pending=False)
