"""The twin on the bus: :class:`TwinService` wraps a :class:`~services.twin_mujoco.core.Twin`.

On ``start()`` it declares:

- a queryable per module on ``keys.command(module)``: ``CommandRequest`` → ``CommandReply``;
- publishers for ``keys.observations`` (``ObservationBatch``, in ``tseq`` order),
  ``keys.state(module, component)`` (``ComponentState`` when it changes),
  ``keys.snapshot`` (periodic ``Snapshot``) and ``keys.clock`` (``Clock``);
- subscribers for ``keys.faults`` (``FaultInjection``), ``keys.lockstep_all``
  (``LockstepFlag``) and ``keys.tasks_all`` (``TaskAssignment``, the text verification
  effects check against);

and runs the simulation in a thread. Clock modes: ``realtime`` (simulated time follows the
wall clock, times ``realtime_factor``), ``fast`` (as fast as it goes) and ``lockstep``
(fast, but simulated time stands still while any agent's ``LockstepFlag`` is pending,
and for ``lockstep_grace`` wall seconds after each batch of observations, so that agents
can raise their flag before time moves on).
"""
from __future__ import annotations

import logging
import threading
import time
from typing import Literal

import zenoh

from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import (
    Clock, CommandReply, CommandRequest, FaultInjection, LockstepFlag, ObservationBatch, PayloadError,
    TaskAssignment, decode, encode,
)
from shopfloor.bus.service import Service
from services.twin_mujoco.core import Twin

log = logging.getLogger("shopfloor.twin")

ClockMode = Literal["realtime", "fast", "lockstep"]
CLOCK_MODES = ("realtime", "fast", "lockstep")


class TwinService(Service):
    kind = "twin"
    MIN_SNAPSHOT_WALL = 0.2  # s: at most five snapshots a wall second, whatever the clock

    def __init__(self, session: zenoh.Session, keys: Keys, twin: Twin, clock: ClockMode = "fast",
                 name: str | None = None, *, realtime_factor: float = 1.0, snapshot_period: float = 1.0,
                 lockstep_grace: float = 0.25) -> None:
        super().__init__(session, keys, name)
        if clock not in CLOCK_MODES:
            raise ValueError(f"unknown clock mode {clock!r}; one of {', '.join(CLOCK_MODES)}")
        if realtime_factor <= 0:
            raise ValueError("realtime_factor must be positive")
        self.twin = twin
        self.clock = clock
        self.realtime_factor = realtime_factor
        self.snapshot_period = snapshot_period
        self.lockstep_grace = lockstep_grace
        self.sim_lock = threading.RLock()
        self.pending: dict[str, bool] = {}
        self._grace_until = 0.0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._state_pubs: dict[tuple[str, str], zenoh.Publisher] = {}
        self._last_snapshot = float("-inf")
        self._last_snapshot_wall = float("-inf")
        self._paused = False
        self._hold = threading.Event()
        self.rejected_faults: list[str] = []  # set: the simulation thread does not advance (tests, pause())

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
        self.declare_subscriber(k.faults, self._on_fault)
        self.declare_subscriber(k.lockstep_all, self._on_lockstep)
        self.declare_subscriber(k.tasks_all, self._on_task)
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
        if self._thread is not None:
            self._thread.join(timeout=10)
            self._thread = None

    def pause(self) -> None:
        """Stop advancing simulated time (calls are still executed)."""
        self._hold.set()

    def resume(self) -> None:
        self._hold.clear()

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
            if flag.pending:
                self.pending[flag.agent] = True
            else:
                self.pending.pop(flag.agent, None)

    def _on_task(self, sample: zenoh.Sample) -> None:
        try:
            task = decode(TaskAssignment, sample.payload.to_bytes())
        except PayloadError as exc:
            log.warning("twin/%s: %s", self.name, exc)
            return
        with self.sim_lock:
            self.twin.set_task(task.module, task.task)

    # --- simulation thread -------------------------------------------------------------------
    def _held(self) -> bool:
        if self._hold.is_set():
            return True
        if self.clock != "lockstep":
            return False
        with self._lock:
            if self.pending:
                return True
        return time.monotonic() < self._grace_until

    def _run(self) -> None:
        tw = self.twin
        wall0 = time.monotonic()
        sim0 = tw.elapsed
        try:
            while not self._stop.is_set():
                held = self._held()
                if held != self._paused:
                    self._paused = held
                    with self.sim_lock:
                        self._pub_clock.put(encode(Clock(t=tw.now, mode=self.clock, paused=held)))
                if held:
                    wall0, sim0 = time.monotonic(), tw.elapsed  # realtime resumes from here
                    self._stop.wait(0.002)
                    continue
                if self.clock == "realtime":
                    ahead = (tw.elapsed - sim0) - (time.monotonic() - wall0) * self.realtime_factor
                    if ahead >= 0:
                        self._stop.wait(min(0.02, ahead / self.realtime_factor + 0.001))
                        continue
                with self.sim_lock:
                    obs = tw.step()
                    self._publish(obs)
                if obs and self.clock == "lockstep":
                    self._grace_until = time.monotonic() + self.lockstep_grace
                time.sleep(0)  # let callbacks take the lock
        except Exception:
            import traceback

            msg = f"twin/{self.name}: simulation thread failed:\n{traceback.format_exc()}"
            log.error(msg)
            with self._lock:
                self.errors.append(msg)

    def _publish(self, obs: list | None = None) -> None:
        """Publish pending observations, changed states, and the snapshot when due (lock held)."""
        tw = self.twin
        items = (obs or []) + tw.drain()
        if items:
            self._pub_obs.put(encode(ObservationBatch(items=items)))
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
            self._pub_clock.put(encode(Clock(t=tw.now, mode=self.clock, paused=self._paused)))
