"""The bus side of the lockstep barrier, for the service that holds a plant's clock: the twin, or
the OPC UA bridge that steps a simulated line (``shopfloor.interfaces.opcua_bridge``).

:class:`LockstepHost` is a mixin for a :class:`shopfloor.bus.service.Service`: it feeds the
participants' flags, the observer's watermark and who left the bus into a
:class:`shopfloor.lockstep.LockstepBarrier` (the rule, pure), and publishes the decision turns
the barrier grants. The host calls :meth:`_declare_lockstep` from ``_on_start``,
:meth:`_lockstep_gate` before each step, and ``barrier.on_published`` / ``barrier.on_task`` as it
publishes observations and receives tasks.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Sequence
from typing import Any

import zenoh

from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import LockstepFlag, ObserverWatermark, PayloadError, decode, encode
from shopfloor.lockstep import LockstepBarrier, LockstepStart

log = logging.getLogger("shopfloor.lockstep")


class LockstepHost:
    """See the module docstring. The host class provides ``session``, ``keys``, ``name``, ``_lock``,
    ``_declared``, ``declare_publisher``, ``declare_subscriber`` and ``guard`` (a Service)."""

    session: zenoh.Session
    keys: Keys
    name: str
    _lock: Any
    _declared: list[Any]

    def _init_lockstep(
        self,
        operators: Sequence[str],
        *,
        start: LockstepStart,
        timeout: float,
        max_decisions: int,
        stepped: bool = False,
    ) -> None:
        #: The lockstep rule and its inputs (under self._lock; see shopfloor.lockstep).
        self.barrier = LockstepBarrier(
            operators, start=start, timeout=timeout, max_decisions=max_decisions, stepped=stepped
        )
        self._changed = threading.Event()  # barrier input arrived: re-evaluate now
        self._listening: set[str] = set()  # observers alive when the host started

    def _declare_lockstep(self, lockstep: bool) -> None:
        k = self.keys
        self._pub_turn = self.declare_publisher(k.lockstep_turn)  # type: ignore[attr-defined]
        self.declare_subscriber(k.lockstep_all, self._on_lockstep)  # type: ignore[attr-defined]
        self.declare_subscriber(k.lockstep_watermark, self._on_watermark)  # type: ignore[attr-defined]
        guard = self.guard  # type: ignore[attr-defined]
        alive = self.session.liveliness().declare_subscriber(k.alive_all, guard(self._on_alive))
        self._declared.append(alive)
        if lockstep:
            self._listening = self._observers_alive()

    @property
    def flags(self) -> dict[str, LockstepFlag]:
        """The lockstep flags of the participants, by agent."""
        return self.barrier.flags

    @property
    def barrier_timeouts(self) -> int:
        """Times the barrier was given up after its timeout (time advanced anyway)."""
        return self.barrier.timeouts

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

    def _on_lockstep(self, sample: zenoh.Sample) -> None:
        try:
            flag = decode(LockstepFlag, sample.payload.to_bytes())
        except PayloadError as exc:
            log.warning("%s: %s", self.name, exc)
            return
        with self._lock:
            self.barrier.on_flag(flag)
        self._changed.set()

    def _on_watermark(self, sample: zenoh.Sample) -> None:
        try:
            wm = decode(ObserverWatermark, sample.payload.to_bytes())
        except PayloadError as exc:
            log.warning("%s: %s", self.name, exc)
            return
        with self._lock:
            if self.barrier.on_watermark(wm, listening=wm.observer in self._listening):
                log.info(
                    "%s: observer %s registered after tseq %d was published",
                    self.name,
                    wm.observer,
                    self.barrier.published_tseq,
                )
        self._changed.set()

    def _on_alive(self, sample: zenoh.Sample) -> None:
        if sample.kind != zenoh.SampleKind.DELETE:
            return
        parts = str(sample.key_expr).split("/")
        if len(parts) < 2:
            return
        service = "/".join(parts[-2:])
        with self._lock:
            if service.startswith("observer/"):
                self._listening.discard(service.split("/", 1)[1])
            gone = self.barrier.leave(service)
        if gone:
            log.info("%s: %s left the lockstep barrier", self.name, ", ".join(gone))
        self._changed.set()

    def blockers(self) -> list[str]:
        """What the lockstep barrier waits for now (empty: settled)."""
        with self._lock:
            return self.barrier.blockers()

    def _lockstep_gate(self, sim_t: float) -> bool:
        """Whether the lockstep clock may take a tick now; grants decision turns on the way."""
        with self._lock:
            verdict = self.barrier.gate(time.monotonic(), sim_t)
        if verdict.timed_out is not None:
            log.warning(
                "%s: lockstep barrier not settled after %.0f s (waiting for %s); advancing anyway",
                self.name,
                verdict.timed_out,
                "; ".join(verdict.waiting_for),
            )
        if verdict.kind == "turn":
            assert verdict.turn is not None
            self._pub_turn.put(encode(verdict.turn))
        elif verdict.kind == "again":
            self._changed.set()  # the next pass, at once
        return verdict.kind == "advance"
