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
the observer registers with its first ``ObserverWatermark``. The rule is
:class:`shopfloor.lockstep.LockstepBarrier`, whose passes are the episode's own
:class:`~shopfloor.lockstep.TurnScheduler`: the plant is settled when the observer has
handled everything sent to it (tseq, clock, tasks, statuses), every participant has
reacted to every event and no manager is planning, and the last turn was answered.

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
import re
import threading
import time
from collections import Counter
from typing import Literal

import zenoh

from services.twin_mujoco.core import Twin
from shopfloor.bus.keys import Keys
from shopfloor.bus.lockstep_host import LockstepHost
from shopfloor.bus.payloads import (
    ApprovalReply,
    Clock,
    CommandReply,
    CommandRequest,
    FaultInjection,
    ObservationBatch,
    ObserverWatermark,
    PayloadError,
    TaskAssignment,
    approval_request,
    decode,
    encode,
)
from shopfloor.bus.service import Service
from shopfloor.gateway import GatewayError

#: The identity of a bus request that names none: it may command nothing.
ANONYMOUS = "anonymous"
_LITERAL = re.compile(r"^[A-Za-z0-9_\-]+$")

log = logging.getLogger("shopfloor.twin")

ClockMode = Literal["realtime", "fast", "lockstep"]
CLOCK_MODES = ("realtime", "fast", "lockstep")
LOCKSTEP_STARTS = ("now", "task")


class TwinService(LockstepHost, Service):
    kind = "twin"
    MIN_SNAPSHOT_WALL = 0.2  # s: at most five snapshots a wall second, whatever the clock

    def __init__(
        self,
        session: zenoh.Session,
        keys: Keys,
        twin: Twin,
        clock: ClockMode = "fast",
        name: str | None = None,
        *,
        realtime_factor: float = 1.0,
        snapshot_period: float = 1.0,
        lockstep_grace: float | None = None,
        lockstep_start: Literal["now", "task"] = "now",
        lockstep_timeout: float = 120.0,
        lockstep_max_decisions: int = 12,
        keyed_identity: bool = False,
        stepped: bool = False,
    ) -> None:
        """``lockstep_grace`` is accepted for compatibility and ignored (the barrier replaced it).
        ``keyed_identity``: accept commands only on ``cmd/<module>/<identity>`` (a secured bus,
        whose router's access control binds each such key to a certificate); the bare
        ``cmd/<module>``, where the sender names itself, is refused. ``stepped`` (lockstep only):
        time advances only as far as a stepping client's flag allows (``LockstepFlag.until_t``,
        the OPC UA server's ``Step``), and the clock is published where each step ends."""
        super().__init__(session, keys, name)
        if clock not in CLOCK_MODES:
            raise ValueError(f"unknown clock mode {clock!r}; one of {', '.join(CLOCK_MODES)}")
        if realtime_factor <= 0:
            raise ValueError("realtime_factor must be positive")
        if lockstep_start not in LOCKSTEP_STARTS:
            raise ValueError(f"lockstep_start must be one of {', '.join(LOCKSTEP_STARTS)}, not {lockstep_start!r}")
        if lockstep_timeout <= 0:
            raise ValueError("lockstep_timeout must be positive")
        if stepped and clock != "lockstep":
            raise ValueError("a stepped twin runs the lockstep clock")
        self.twin = twin
        self.keyed_identity = keyed_identity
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
        self._init_lockstep(
            [a for a, ag in twin.plant.agents.items() if ag.role == "operator"],
            start=lockstep_start,
            timeout=lockstep_timeout,
            max_decisions=lockstep_max_decisions,
            stepped=stepped,
        )
        self.stats: Counter[str] = self.barrier.stats

    @property
    def _wm(self) -> ObserverWatermark | None:
        return self.barrier.watermark

    # --- lifecycle --------------------------------------------------------------------
    def _on_start(self) -> None:
        k = self.keys
        self._pub_obs = self.declare_publisher(k.observations)
        self._pub_clock = self.declare_publisher(k.clock)
        self._pub_snapshot = self.declare_publisher(k.snapshot)
        for b in self.twin.behaviours.values():
            self._state_pubs[(b.module, b.id)] = self.declare_publisher(k.state(b.module, b.id))
        for mid in self.twin.plant.modules:
            self.declare_queryable(k.command(mid), lambda q, mid=mid: self._on_command(mid, q))
            self.declare_queryable(k.command_any(mid), lambda q, mid=mid: self._on_command(mid, q))
        self.declare_queryable(k.approvals, self._on_approval)
        self.declare_subscriber(k.faults, self._on_fault)
        self.declare_subscriber(k.tasks_all, self._on_task)
        self._declare_lockstep(self.clock == "lockstep")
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
        if self.twin.gateway.audit is not None:
            self.twin.gateway.audit.close()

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
        # Who sends: the key's last chunk when the request came on ``cmd/<module>/<identity>``
        # (a router's access control by certificate decides who may use that key), else the
        # name the request gives itself.
        prefix = self.keys.command(module)
        key = str(query.key_expr)
        keyed = key[len(prefix) + 1 :] if key.startswith(prefix + "/") else None
        identity = keyed if keyed is not None else (req.agent or ANONYMOUS)
        if req.module != module:
            reply = CommandReply(
                request_id=req.request_id,
                accepted=False,
                error_code="module_mismatch",
                message=f"the request names module {req.module!r} but was sent to {module!r}",
            )
        elif (keyed is None and self.keyed_identity) or (
            keyed is not None and (not _LITERAL.match(keyed) or (req.agent is not None and req.agent != keyed))
        ):
            reply = CommandReply(
                request_id=req.request_id,
                accepted=False,
                error_code="identity_mismatch",
                check="scope",
                message=f"sent on {key} as {req.agent!r}: the key's identity must be one literal name, the sender's",
            )
        else:
            with self.sim_lock:
                # The sender's identity as it names itself, until the bus authenticates it
                # (an mTLS session's certificate): the gateway's scope check reads it.
                reply = self.twin.execute(
                    req.call,
                    module,
                    req.request_id,
                    req.agent,
                    identity=identity,
                    reason=req.reason,
                    context=req.context,
                )
                self._publish()
                with self._lock:  # what the call did is published up to here
                    reply = reply.model_copy(update={"tseq": self.barrier.published_tseq})
        query.reply(query.key_expr, encode(reply))

    def _on_approval(self, query: zenoh.Query) -> None:
        """The gateway's humans: list pending approvals, approve / reject one, clear an interlock."""
        req = approval_request(query)
        if req is None:
            return
        gw = self.twin.gateway
        ok, message, executed = True, "", None
        try:
            with self.sim_lock:
                by = req.by or ANONYMOUS
                if req.action == "approve":
                    executed = self.twin.approve(req.approval_id or "", req.call_hash or "", by=by)
                    ok, message = executed.accepted, executed.message
                elif req.action == "reject":
                    message = f"{self.twin.reject(req.approval_id or '', req.why or '', by=by).call} rejected"
                elif req.action == "clear":
                    self.twin.clear_interlock(req.module or "", req.interlock or "", by=by)
                    message = f"interlock {req.interlock} of {req.module} cleared"
                self._publish()
        except GatewayError as exc:
            ok, message = False, str(exc)
        with self.sim_lock:
            out = ApprovalReply(
                ok=ok,
                message=message,
                reply=executed,
                pending=[a.public() for a in gw.pending()],
                engaged=gw.summary()["engaged"],
            )
        self._changed.set()
        query.reply(query.key_expr, encode(out))

    def _on_fault(self, sample: zenoh.Sample) -> None:
        try:
            inj = decode(FaultInjection, sample.payload.to_bytes())
            with self.sim_lock:
                self.twin.inject(inj)
                self._publish()
        except (PayloadError, KeyError, ValueError) as exc:  # bad input is reported, never fatal
            log.warning("twin/%s: fault injection ignored: %s", self.name, exc)
            self.rejected_faults.append(str(exc))

    def _on_task(self, sample: zenoh.Sample) -> None:
        try:
            task = decode(TaskAssignment, sample.payload.to_bytes())
        except PayloadError as exc:
            log.warning("twin/%s: %s", self.name, exc)
            return
        with self.sim_lock:
            self.twin.set_task(task.module, task.task)
        with self._lock:
            self.barrier.on_task()
        self._changed.set()

    # --- the lockstep barrier -------------------------------------------------------------
    def _held(self) -> bool:
        """Paused: held by :meth:`pause`, or (lockstep) while a flag says a decision is pending."""
        if self._hold.is_set():
            return True
        if self.clock != "lockstep":
            return False
        with self._lock:
            return self.barrier.holding()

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
                # In lockstep the clock waits for a human deciding a pending approval.
                go = (
                    (not self._hold.is_set() and self._lockstep_gate(tw.now) and not self.twin.gateway.pending())
                    if lockstep
                    else not held
                )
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
                            wm = self.barrier.watermark
                            due = wm.next_deadline if wm is not None else None
                            ended = self.barrier.step_reached(tw.now)  # a stepping client waits for it
                        if obs or (due is not None and due <= tw.now) or ended:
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
            self.barrier.on_published(clock=t)

    def _publish(self, obs: list | None = None, clock: float | None = None) -> None:
        """Publish pending observations, changed states, and the snapshot when due (lock held)."""
        tw = self.twin
        items = (obs or []) + tw.drain()
        if items or clock is not None:
            self._pub_obs.put(encode(ObservationBatch(items=items, clock=clock)))
            with self._lock:
                self.barrier.on_published(tseq=items[-1].tseq if items else None, clock=clock)
        for st in tw.changed_states():
            pub = self._state_pubs.get((st.module, st.component))
            if pub is not None:
                pub.put(encode(st))
        wall = time.monotonic()
        if (
            tw.now - self._last_snapshot >= self.snapshot_period - 1e-9
            and wall - self._last_snapshot_wall >= self.MIN_SNAPSHOT_WALL
        ):
            self._last_snapshot = tw.now
            self._last_snapshot_wall = wall
            self._pub_snapshot.put(encode(tw.snapshot()))
            self._put_clock(paused=self._paused)
