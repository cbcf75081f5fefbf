"""The twin on the bus: :class:`TwinService` wraps a :class:`~services.twin_mujoco.core.Twin`.

On ``start()`` it declares:

- a queryable per module on ``keys.command(module)``: ``CommandRequest`` → ``CommandReply``;
- publishers for ``keys.observations`` (``ObservationBatch``, in ``tseq`` order),
  ``keys.state(module, component)`` (``ComponentState`` when it changes),
  ``keys.snapshot`` (periodic ``Snapshot``), ``keys.clock`` (``Clock``) and
  ``keys.lockstep_turn`` (``LockstepTurn``);
- subscribers for ``keys.faults`` (``FaultInjection``), ``keys.lockstep_all``
  (``LockstepFlag``), ``keys.lockstep_watermark`` (``ObserverWatermark``), ``keys.tasks_all``
  (``TaskAssignment``, the text verification effects check against) and the liveliness
  of ``keys.alive_all`` (participants that go away leave the barrier);

and runs the simulation in a thread. Clock modes: ``realtime`` (simulated time follows the
wall clock, times ``realtime_factor``), ``fast`` (as fast as it goes) and ``lockstep``.

Lockstep: a barrier, not a wall-clock grace
-------------------------------------------
In lockstep the twin is the coordinator of a deterministic loop. It takes one control
tick only when the plant is *settled*, and it hands out decisions one at a time, in the
same order as the in-process :class:`~shopfloor.orchestration.episode.Episode`, so the same
seed, scenario and answers give the same event log whatever the wall-clock latencies.

Participants register by publishing a ``LockstepFlag`` with a ``role`` on
``keys.lockstep(agent)`` (the agent runner for each operator, the manager for itself);
the observer registers with its first ``ObserverWatermark``. The plant is settled when

1. the observer has handled everything sent to it: its watermark's ``tseq`` is the last
   observation tseq this twin published, its ``clock_t`` the last clock time it
   published, its ``tasks`` / ``statuses`` counts reach what the manager's flag says it
   published (and this twin has received those tasks too);
2. every participant has reacted to every event: its ``answers_seq`` is at least the
   watermark's ``seq`` (so the manager's assignments in reaction to them are already
   counted in 1.), and no manager is ``pending`` (planning an order);
3. the last decision turn was answered (the operator's flag has ``turn`` >= it).

Settled, the twin looks at the operators' ``pending``: in plant order, as the episode's
passes do, it grants the next pending operator a ``LockstepTurn`` (at most
``lockstep_max_decisions`` at one simulated time, then time moves on anyway, like the
episode). The operator decides, executes its call on the command queryable (whose
observations raise the tseq the observer must reach) and flags ``turn`` done; the
barrier then waits again. With no operator pending the twin steps one tick. A step's
``ObservationBatch`` carries ``clock`` (the time after the step, as the episode feeds
its observer a ``Clock`` after each step), so tasks assigned in reaction to it are
stamped with that time; a step without observations publishes nothing, unless the
watermark's ``next_deadline`` (the earliest inactivity timeout) is due by then: then an
empty batch with ``clock`` makes the timeout fire in that step, as in the episode.

``lockstep_start="task"`` keeps time at the start until the first task assignment has
been handled (a manager flag with ``tasks`` > 0, or any task when there is no manager),
so wall time spent before the order does not leak into the run. A plain flag (no
``role``, e.g. a tool or a person) holds the clock while ``pending``, as before.

Safety: if the barrier is not settled for ``lockstep_timeout`` wall seconds while nobody
reports being busy (a manager planning, an operator deciding its turn), the twin logs a
warning with what it waits for, counts it in ``barrier_timeouts`` and advances one tick.
A participant whose liveliness token goes away leaves the barrier; an observer that
started after this twin (or restarted) is only held to what was sent after it
registered. One observer per plant is assumed. In ``fast`` and ``realtime`` modes none of this applies.
"""
from __future__ import annotations

import logging
import threading
import time
from collections import Counter
from typing import Literal

import zenoh

from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import (
    Clock, CommandReply, CommandRequest, FaultInjection, LockstepFlag, LockstepTurn, ObservationBatch,
    ObserverWatermark, PayloadError, TaskAssignment, decode, encode,
)
from shopfloor.bus.service import Service
from services.twin_mujoco.core import Twin

log = logging.getLogger("shopfloor.twin")

ClockMode = Literal["realtime", "fast", "lockstep"]
CLOCK_MODES = ("realtime", "fast", "lockstep")
LOCKSTEP_STARTS = ("now", "task")


class TwinService(Service):
    kind = "twin"
    MIN_SNAPSHOT_WALL = 0.2  # s: at most five snapshots a wall second, whatever the clock

    def __init__(self, session: zenoh.Session, keys: Keys, twin: Twin, clock: ClockMode = "fast",
                 name: str | None = None, *, realtime_factor: float = 1.0, snapshot_period: float = 1.0,
                 lockstep_grace: float | None = None, lockstep_start: Literal["now", "task"] = "now",
                 lockstep_timeout: float = 120.0, lockstep_max_decisions: int = 12) -> None:
        """``lockstep_grace`` is accepted for compatibility and ignored (the barrier replaced it)."""
        super().__init__(session, keys, name)
        if clock not in CLOCK_MODES:
            raise ValueError(f"unknown clock mode {clock!r}; one of {', '.join(CLOCK_MODES)}")
        if realtime_factor <= 0:
            raise ValueError("realtime_factor must be positive")
        if lockstep_start not in LOCKSTEP_STARTS:
            raise ValueError(f"lockstep_start must be one of {', '.join(LOCKSTEP_STARTS)}, not {lockstep_start!r}")
        if lockstep_timeout <= 0:
            raise ValueError("lockstep_timeout must be positive")
        self.twin = twin
        self.clock = clock
        self.realtime_factor = realtime_factor
        self.snapshot_period = snapshot_period
        self.lockstep_start = lockstep_start
        self.lockstep_timeout = lockstep_timeout
        self.lockstep_max_decisions = lockstep_max_decisions
        self.sim_lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._state_pubs: dict[tuple[str, str], zenoh.Publisher] = {}
        self._last_snapshot = float("-inf")
        self._last_snapshot_wall = float("-inf")
        self._paused = False
        self._hold = threading.Event()  # set: the simulation thread does not advance (tests, pause())
        self.rejected_faults: list[str] = []
        # --- lockstep barrier (state under self._lock; see the module docstring) ---
        self.flags: dict[str, LockstepFlag] = {}
        self._wm: ObserverWatermark | None = None
        self._changed = threading.Event()  # barrier input arrived: re-evaluate now
        self._last_tseq = -1  # highest tseq published
        self._clock_pub_t: float | None = None  # newest clock time published to the observer
        self._forgiven_tseq = -1  # an observer that registered late is not held to these
        self._forgiven_clock: float | None = None
        self._forgiven_tasks = 0  # ... nor to the assignments and statuses sent before
        self._forgiven_statuses = 0
        self._tasks_seen = 0
        self._turn: LockstepTurn | None = None
        self._turns = 0
        self._in_pass = False
        self._cursor = 0
        self._at_once = 0
        self._started = lockstep_start == "now"
        self._wait_since: float | None = None
        self._listening: set[str] = set()  # observers alive when this twin started
        self._operators = [a for a, ag in twin.plant.agents.items() if ag.role == "operator"]
        #: Times the barrier was given up after ``lockstep_timeout`` (the twin advanced anyway).
        self.barrier_timeouts = 0
        self.stats: Counter[str] = Counter()

    # --- lifecycle --------------------------------------------------------------------
    def _on_start(self) -> None:
        k = self.keys
        self._pub_obs = self.declare_publisher(k.observations)
        self._pub_clock = self.declare_publisher(k.clock)
        self._pub_snapshot = self.declare_publisher(k.snapshot)
        self._pub_turn = self.declare_publisher(k.lockstep_turn)
        for b in self.twin.behaviours.values():
            self._state_pubs[(b.module, b.id)] = self.declare_publisher(k.state(b.module, b.id))
        for mid in self.twin.plant.modules:
            self.declare_queryable(k.command(mid), lambda q, mid=mid: self._on_command(mid, q))
        self.declare_subscriber(k.faults, self._on_fault)
        self.declare_subscriber(k.lockstep_all, self._on_lockstep)
        self.declare_subscriber(k.lockstep_watermark, self._on_watermark)
        self.declare_subscriber(k.tasks_all, self._on_task)
        alive = self.session.liveliness().declare_subscriber(k.alive_all, self.guard(self._on_alive))
        self._declared.append(alive)
        if self.clock == "lockstep":
            self._listening = self._observers_alive()
        with self.sim_lock:
            for st in self.twin.states():
                self._state_pubs[(st.module, st.component)].put(encode(st))
            self.twin.changed_states()
            self._publish()
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name=f"twin-{self.name}", daemon=True)
        self._thread.start()

    def _on_stop(self) -> None:
        self._stop.set()
        self._changed.set()
        if self._thread is not None:
            self._thread.join(timeout=10)
            self._thread = None

    def _observers_alive(self) -> set[str]:
        """Observers alive now: they subscribed before their token, so they see what follows."""
        names = set()
        try:
            for reply in self.session.liveliness().get(self.keys.alive_of("observer"), timeout=2.0):
                if reply.ok is not None:
                    names.add(str(reply.ok.key_expr).rsplit("/", 1)[-1])
        except zenoh.ZError as exc:  # noqa: PERF203 - best effort
            log.debug("liveliness query failed: %s", exc)
        return names

    def pause(self) -> None:
        """Stop advancing simulated time (calls are still executed)."""
        self._hold.set()

    def resume(self) -> None:
        self._hold.clear()
        self._changed.set()

    @property
    def pending(self) -> dict[str, bool]:
        """The agents whose flag is pending now."""
        with self._lock:
            return {a: True for a, f in self.flags.items() if f.pending}

    # --- callbacks ------------------------------------------------------------------------
    def _on_command(self, module: str, query: zenoh.Query) -> None:
        payload = query.payload
        try:
            if payload is None:
                raise PayloadError("a command query needs a CommandRequest payload")
            req = decode(CommandRequest, payload.to_bytes())
        except PayloadError as exc:
            reply = CommandReply(request_id="?", accepted=False, error_code="payload", message=str(exc))
            query.reply(query.key_expr, encode(reply))
            return
        if req.module != module:
            reply = CommandReply(request_id=req.request_id, accepted=False, error_code="module_mismatch",
                                 message=f"the request names module {req.module!r} but was sent to {module!r}")
        else:
            with self.sim_lock:
                reply = self.twin.execute(req.call, module, req.request_id, req.agent)
                self._publish()
        query.reply(query.key_expr, encode(reply))

    def _on_fault(self, sample: zenoh.Sample) -> None:
        try:
            inj = decode(FaultInjection, sample.payload.to_bytes())
            with self.sim_lock:
                self.twin.inject(inj)
                self._publish()
        except (PayloadError, KeyError, ValueError) as exc:  # bad input is reported, never fatal
            log.warning("twin/%s: fault injection ignored: %s", self.name, exc)
            self.rejected_faults.append(str(exc))

    def _on_lockstep(self, sample: zenoh.Sample) -> None:
        try:
            flag = decode(LockstepFlag, sample.payload.to_bytes())
        except PayloadError as exc:
            log.warning("twin/%s: %s", self.name, exc)
            return
        with self._lock:
            self.flags[flag.agent] = flag
        self._changed.set()

    def _on_watermark(self, sample: zenoh.Sample) -> None:
        try:
            wm = decode(ObserverWatermark, sample.payload.to_bytes())
        except PayloadError as exc:
            log.warning("twin/%s: %s", self.name, exc)
            return
        with self._lock:
            if (self._wm is None or self._wm.observer != wm.observer) and wm.observer not in self._listening:
                # An observer that started after this twin cannot have what was published
                # before it listened: it is held to what follows only.
                self._forgiven_tseq = self._last_tseq if wm.tseq < self._last_tseq else -1
                self._forgiven_clock = self._clock_pub_t
                managers = [f for f in self.flags.values() if f.role == "manager"]
                self._forgiven_tasks = sum(f.tasks or 0 for f in managers) - wm.tasks
                self._forgiven_statuses = sum(f.statuses or 0 for f in managers) - wm.statuses
                if wm.tseq < self._last_tseq:
                    log.info("twin/%s: observer %s registered after tseq %d was published", self.name,
                             wm.observer, self._last_tseq)
            self._wm = wm
        self._changed.set()

    def _on_alive(self, sample: zenoh.Sample) -> None:
        if sample.kind != zenoh.SampleKind.DELETE:
            return
        parts = str(sample.key_expr).split("/")
        if len(parts) < 2:
            return
        service = "/".join(parts[-2:])
        with self._lock:
            gone = [a for a, f in self.flags.items() if f.service == service]
            for a in gone:
                del self.flags[a]
            if self._turn is not None and self._turn.agent in gone:
                self._turn = None
            if service.startswith("observer/"):
                self._listening.discard(service.split("/", 1)[1])
            if self._wm is not None and service == f"observer/{self._wm.observer}":
                self._wm = None
                gone.append(service)
        if gone:
            log.info("twin/%s: %s left the lockstep barrier", self.name, ", ".join(gone))
        self._changed.set()

    def _on_task(self, sample: zenoh.Sample) -> None:
        try:
            task = decode(TaskAssignment, sample.payload.to_bytes())
        except PayloadError as exc:
            log.warning("twin/%s: %s", self.name, exc)
            return
        with self.sim_lock:
            self.twin.set_task(task.module, task.task)
        with self._lock:
            self._tasks_seen += 1
        self._changed.set()

    # --- the lockstep barrier -------------------------------------------------------------
    def _held(self) -> bool:
        """Paused: held by :meth:`pause`, or (lockstep) while a flag says a decision is pending."""
        if self._hold.is_set():
            return True
        if self.clock != "lockstep":
            return False
        with self._lock:
            return any(f.pending for f in self.flags.values())

    def blockers(self) -> list[str]:
        """What the lockstep barrier waits for now (empty: settled)."""
        with self._lock:
            return self._blockers()

    def _blockers(self) -> list[str]:
        out: list[str] = []
        flags = self.flags
        turn = self._turn
        if turn is not None:
            f = flags.get(turn.agent)
            if f is None or (f.turn is not None and f.turn >= turn.turn):
                self._turn = None  # answered (or its agent left)
            else:
                out.append(f"{turn.agent} to take turn {turn.turn}")
        managers = [f for f in flags.values() if f.role == "manager"]
        out += [f"{f.agent} to plan" for f in managers if f.pending]
        tasks = sum(f.tasks or 0 for f in managers)
        statuses = sum(f.statuses or 0 for f in managers)
        if self._tasks_seen < tasks:
            out.append(f"the twin to receive {tasks - self._tasks_seen} task(s)")
        wm = self._wm
        if wm is None:
            return out
        if wm.tseq < self._last_tseq and self._last_tseq > self._forgiven_tseq:
            out.append(f"observer at tseq {wm.tseq} < {self._last_tseq}")
        if (self._clock_pub_t is not None and self._clock_pub_t != self._forgiven_clock
                and (wm.clock_t is None or wm.clock_t < self._clock_pub_t)):
            out.append(f"observer at clock {wm.clock_t} < {self._clock_pub_t}")
        tasks -= self._forgiven_tasks
        statuses -= self._forgiven_statuses
        if wm.tasks < tasks or wm.statuses < statuses:
            out.append(f"observer at {wm.tasks}/{tasks} tasks, {wm.statuses}/{statuses} order statuses")
        for f in flags.values():
            if f.role is not None and (f.answers_seq if f.answers_seq is not None else -1) < wm.seq:
                out.append(f"{f.agent} at seq {f.answers_seq} < {wm.seq}")
        return out

    def _busy(self) -> bool:
        """Someone reports working (planning, deciding its turn): no safety timeout then."""
        turn = self._turn
        if turn is not None:
            f = self.flags.get(turn.agent)
            if f is not None and f.pending and f.deciding == turn.turn:
                return True
        return any(f.role == "manager" and f.pending for f in self.flags.values())

    def _lockstep_gate(self) -> bool:
        """Whether the lockstep clock may take a tick now; grants decision turns on the way."""
        if self._hold.is_set():
            return False
        turn = None
        with self._lock:
            go = self._gate_locked()
            if isinstance(go, LockstepTurn):
                turn, go = go, False
        if turn is not None:
            self._pub_turn.put(encode(turn))
        return go

    def _gate_locked(self) -> bool | LockstepTurn:
        flags = self.flags
        if any(f.role is None and f.pending for f in flags.values()):
            self._wait_since = None
            return False  # a plain hold flag
        if not self._started:
            managers = [f for f in flags.values() if f.role == "manager"]
            self._started = any((f.tasks or 0) > 0 for f in managers) if managers else self._tasks_seen > 0
            if not self._started:
                return False
        blockers = self._blockers()
        now = time.monotonic()
        if blockers:
            if self._busy() or self._wait_since is None:
                self._wait_since = now
            elif now - self._wait_since >= self.lockstep_timeout:
                self.barrier_timeouts += 1
                log.warning("twin/%s: lockstep barrier not settled after %.0f s (waiting for %s); advancing anyway",
                            self.name, now - self._wait_since, "; ".join(blockers))
                self._wait_since = None
                self._turn = None
                self._in_pass, self._at_once = False, 0
                return True
            return False
        self._wait_since = None
        # Settled: decisions one at a time, in passes over the operators in plant order.
        order = [a for a in self._operators if flags.get(a) is not None and flags[a].role == "operator"]
        order += sorted(a for a, f in flags.items() if f.role == "operator" and a not in self._operators)
        pending = [a for a in order if flags[a].pending]
        if pending and not self._in_pass and self._at_once < self.lockstep_max_decisions:
            self._in_pass, self._cursor = True, 0
        if self._in_pass:
            for i in range(self._cursor, len(order)):
                if order[i] in pending:
                    self._cursor = i + 1
                    return self._grant(order[i])
            self._in_pass = False
            if pending and self._at_once < self.lockstep_max_decisions:
                self._changed.set()  # the next pass, at once
                return False
        if pending:
            self.stats["decision_cap_steps"] += 1
        self._at_once = 0
        return True

    def _grant(self, agent: str) -> LockstepTurn:
        self._turns += 1
        self._at_once += 1
        self._turn = LockstepTurn(agent=agent, turn=self._turns, seq=self._wm.seq if self._wm else -1,
                                  t=self.twin.now)
        self.stats["turns"] += 1
        return self._turn

    # --- simulation thread -------------------------------------------------------------------
    def _run(self) -> None:
        tw = self.twin
        wall0 = time.monotonic()
        sim0 = tw.elapsed
        lockstep = self.clock == "lockstep"
        try:
            while not self._stop.is_set():
                self._changed.clear()
                held = self._held()
                if held != self._paused:
                    self._paused = held
                    with self.sim_lock:
                        self._put_clock(paused=held)
                go = self._lockstep_gate() if lockstep else not held
                if not go:
                    wall0, sim0 = time.monotonic(), tw.elapsed  # realtime resumes from here
                    self._changed.wait(0.05 if lockstep else 0.002)
                    continue
                if self.clock == "realtime":
                    ahead = (tw.elapsed - sim0) - (time.monotonic() - wall0) * self.realtime_factor
                    if ahead >= 0:
                        self._stop.wait(min(0.02, ahead / self.realtime_factor + 0.001))
                        continue
                with self.sim_lock:
                    obs = tw.step()
                    clock = None
                    if lockstep:
                        # The observer's clock follows this step (as the episode's does) when the
                        # step has observations, or an inactivity deadline is due by now.
                        with self._lock:
                            due = self._wm.next_deadline if self._wm is not None else None
                        if obs or (due is not None and due <= tw.now):
                            clock = tw.now
                    self._publish(obs, clock=clock)
                self.stats["steps"] += 1
                time.sleep(0)  # let callbacks take the lock
        except Exception:
            import traceback

            msg = f"twin/{self.name}: simulation thread failed:\n{traceback.format_exc()}"
            log.error(msg)
            with self._lock:
                self.errors.append(msg)

    def _put_clock(self, paused: bool) -> None:
        """Publish the clock (lock held); the observer's clock follows, so the barrier waits for it."""
        t = self.twin.now
        self._pub_clock.put(encode(Clock(t=t, mode=self.clock, paused=paused)))
        with self._lock:
            self._clock_pub_t = t if self._clock_pub_t is None else max(self._clock_pub_t, t)

    def _publish(self, obs: list | None = None, clock: float | None = None) -> None:
        """Publish pending observations, changed states, and the snapshot when due (lock held)."""
        tw = self.twin
        items = (obs or []) + tw.drain()
        if items or clock is not None:
            self._pub_obs.put(encode(ObservationBatch(items=items, clock=clock)))
            with self._lock:
                if items:
                    self._last_tseq = max(self._last_tseq, items[-1].tseq)
                if clock is not None:
                    self._clock_pub_t = clock if self._clock_pub_t is None else max(self._clock_pub_t, clock)
        for st in tw.changed_states():
            pub = self._state_pubs.get((st.module, st.component))
            if pub is not None:
                pub.put(encode(st))
        wall = time.monotonic()
        if (tw.now - self._last_snapshot >= self.snapshot_period - 1e-9
                and wall - self._last_snapshot_wall >= self.MIN_SNAPSHOT_WALL):
            self._last_snapshot = tw.now
            self._last_snapshot_wall = wall
            self._pub_snapshot.put(encode(tw.snapshot()))
            self._put_clock(paused=self._paused)
