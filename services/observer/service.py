"""The observer service: observations and tasks from the bus, events to the bus and the log.

Inputs (subscribers): ``keys.observations`` (ObservationBatch), ``keys.tasks_all``
(TaskAssignment), ``keys.clock`` (Clock: advances simulated time for inactivity
timeouts), ``keys.order_status`` (OrderStatus: closes finished tasks).
Outputs: ``keys.events`` (EventBatch, reliable, congestion control BLOCK), the
queryable ``keys.event_log`` (EventQuery → EventQueryReply) and ``keys.lockstep_watermark``
(ObserverWatermark).

Watermark (the observer's part of the lockstep barrier, see
``services/twin_mujoco/service.py``): after every batch it has handled, and once at start,
the worker publishes what it has handled: the last twin ``tseq``, the last event ``seq``
(published before the watermark), how many task assignments and order statuses it has
processed, the newest clock time, and the next inactivity deadline. The twin compares
these with what it and the manager have sent, so it knows when every input has become
events; the participants' flags then say when every event has been reacted to.

Zenoh callbacks only enqueue the raw payloads, in arrival order. One worker thread
drains the queue, turns everything it took into events, appends them to the log in one
write (group commit), and only then publishes them, as one EventBatch per drain, in
sequence order. So a published event is always in the log, and a subscriber that sees a
gap in ``seq`` can fetch the missing events from the queryable.

``durability``: ``"flush"`` (default) publishes as soon as the write has reached the OS,
which a crash of this process (``kill -9`` included) cannot undo, and a background
thread fsyncs right after (one fsync for all that was written meanwhile); only a power
loss or kernel crash in that window of a few milliseconds could lose events that were
already published. ``"fsync"`` publishes only after the fsync, for power-loss
durability of every published event, at the price of the disk's fsync time on every
event's path (measured here: p90 9.5 ms against 1.1 ms, ``benchmarks/event_latency.py``).
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Literal

import zenoh

from services.observer.core import Observer
from shopfloor.bus.filters import agent_filter
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import (
    Clock,
    EventBatch,
    EventQuery,
    EventQueryReply,
    ObservationBatch,
    ObserverWatermark,
    OrderStatus,
    PayloadError,
    TaskAssignment,
    decode,
    encode,
)
from shopfloor.bus.service import Service
from shopfloor.eventlog import EventLog
from shopfloor.events import Event
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Plant

log = logging.getLogger("shopfloor.observer")

_STOP = object()
_DECODERS = {"obs": ObservationBatch, "task": TaskAssignment, "clock": Clock, "status": OrderStatus}


def batch_payload(event_texts: list[str]) -> bytes:
    """The EventBatch payload of events given as their JSON (same bytes as ``encode``)."""
    return ('{"v":1,"events":[' + ",".join(event_texts) + "]}").encode()


class ObserverService(Service):
    """The data observer and keeper of the global event log (see the module docstring)."""

    kind = "observer"

    def __init__(
        self,
        session: zenoh.Session,
        keys: Keys,
        loaded: LoadedPlant | Plant,
        log_path: str | Path | EventLog | None,
        *,
        name: str | None = None,
        durability: Literal["fsync", "flush"] = "flush",
        max_drain: int = 4096,
        queue_size: int = 100_000,
        publish_chunk: int = 2000,
        mark_untrusted: bool = True,
    ) -> None:
        super().__init__(session, keys, name)
        if durability not in ("fsync", "flush"):
            raise ValueError(f"durability must be 'fsync' or 'flush', not {durability!r}")
        self.plant: Plant = loaded.plant if isinstance(loaded, LoadedPlant) else loaded
        self.log = log_path if isinstance(log_path, EventLog) else EventLog(log_path)
        self.durability = durability
        self.max_drain = max_drain
        self.publish_chunk = publish_chunk
        self.mark_untrusted = mark_untrusted
        self.observer: Observer | None = None
        self.stats: Counter[str] = Counter()
        self._queue: queue.Queue = queue.Queue(maxsize=queue_size)
        self._worker: threading.Thread | None = None
        self._inputs: list[zenoh.Subscriber] = []
        self._publisher: zenoh.Publisher | None = None
        self._wm_publisher: zenoh.Publisher | None = None
        self._filters: dict[str, object] = {}
        self._published_seq = -1
        self._sync_wanted = threading.Event()
        self._syncer: threading.Thread | None = None
        self._syncing = False

    # --- lifecycle --------------------------------------------------------------------
    def _on_start(self) -> None:
        self.log.open()
        self.observer = Observer(self.plant, self.log, mark_untrusted=self.mark_untrusted)
        self._published_seq = self.log.last_seq
        self._publisher = self.declare_publisher(self.keys.events)
        self._wm_publisher = self.declare_publisher(self.keys.lockstep_watermark)
        self.declare_queryable(self.keys.event_log, self._on_query)
        self._worker = threading.Thread(target=self._run, name=f"observer-{self.name}", daemon=True)
        self._worker.start()
        if self.durability == "flush":
            self._syncing = True
            self._syncer = threading.Thread(target=self._sync_loop, name=f"observer-sync-{self.name}", daemon=True)
            self._syncer.start()
        for key, tag in (
            (self.keys.observations, "obs"),
            (self.keys.tasks_all, "task"),
            (self.keys.clock, "clock"),
            (self.keys.order_status, "status"),
        ):
            self._inputs.append(self.declare_subscriber(key, self._enqueuer(tag)))
        self._queue.put(("noop", None))  # the first watermark registers this observer with a lockstep twin
        self.watch_alive("twin", lambda _name: self._queue.put(("noop", None)))  # and with a later one

    def _on_stop(self) -> None:
        # Stop the inputs first, then let the worker finish what it has, then close the log.
        for sub in self._inputs:
            try:
                sub.undeclare()
            except Exception as exc:  # noqa: BLE001 - a closed session already dropped it
                log.debug("undeclare failed: %s", exc)
            if sub in self._declared:
                self._declared.remove(sub)
        self._inputs.clear()
        if self._worker is not None:
            self._queue.put(_STOP)
            self._worker.join(timeout=30)
            self._worker = None
        if self._syncer is not None:
            self._syncing = False
            self._sync_wanted.set()
            self._syncer.join(timeout=30)
            self._syncer = None
        self.log.close()

    # --- inputs -----------------------------------------------------------------------
    def _enqueuer(self, tag: str):
        def on_sample(sample: zenoh.Sample) -> None:
            item = (tag, sample.payload.to_bytes())
            try:
                self._queue.put_nowait(item)
            except queue.Full:
                # Block the Zenoh thread: with reliable BLOCK publishers the pressure
                # reaches the sender instead of losing input.
                self.stats["input_backpressure"] += 1
                while self._running:
                    try:
                        self._queue.put(item, timeout=0.5)
                        return
                    except queue.Full:
                        continue
                self.stats["input_dropped_at_stop"] += 1

        on_sample.__name__ = f"on_{tag}"
        return on_sample

    def submit(self, item: ObservationBatch | TaskAssignment | Clock | OrderStatus) -> None:
        """Hand an input to the worker directly (same path as the bus, for in-process use)."""
        tag = {ObservationBatch: "obs", TaskAssignment: "task", Clock: "clock", OrderStatus: "status"}[type(item)]
        self._queue.put((tag, item))

    # --- the worker -------------------------------------------------------------------
    def _run(self) -> None:
        assert self.observer is not None
        stopping = False
        while not stopping:
            first = self._queue.get()
            taken = 1
            items = []
            if first is _STOP:
                stopping = True
            else:
                items.append(first)
            while len(items) < self.max_drain and not stopping:
                try:
                    more = self._queue.get_nowait()
                except queue.Empty:
                    break
                taken += 1
                if more is _STOP:
                    stopping = True
                else:
                    items.append(more)
            try:
                if items:
                    self._handle(items)
            except Exception:  # noqa: BLE001 - the worker must survive anything
                msg = "observer worker: error handling a batch"
                log.exception(msg)
                with self._lock:
                    self.errors.append(msg)
            finally:
                for _ in range(taken):
                    self._queue.task_done()

    def _handle(self, items: list[tuple[str, object]]) -> None:
        assert self.observer is not None
        events: list[Event] = []
        for tag, raw in items:
            if tag == "noop":
                continue
            try:
                payload = raw if not isinstance(raw, bytes) else decode(_DECODERS[tag], raw)
            except PayloadError as exc:
                self.stats["bad_payloads"] += 1
                self.observer.report(f"ignored a malformed {tag} payload: {exc}")
                continue
            self.stats[f"in_{tag}"] += 1
            events.extend(self.observer.process(payload))  # type: ignore[arg-type]
        if events:
            durable = self.durability == "fsync"
            stamped, texts = self.log.append_json(events, sync=durable)
            self._publish(stamped, texts)
            if not durable:
                self._sync_wanted.set()
        self._publish_watermark()

    def watermark(self) -> ObserverWatermark:
        """What this observer has handled so far (see :class:`ObserverWatermark`)."""
        assert self.observer is not None
        return ObserverWatermark(
            observer=self.name,
            tseq=self.observer.last_tseq,
            seq=self._published_seq,
            tasks=self.stats["in_task"],
            statuses=self.stats["in_status"],
            clock_t=self.observer.clock_t,
            next_deadline=self.observer.next_deadline(),
            t=self.observer.now,
        )

    def _publish_watermark(self) -> None:
        """After the events of a batch: the lockstep twin's barrier waits for this."""
        if self._wm_publisher is not None:
            self._wm_publisher.put(encode(self.watermark()))
            self.stats["watermarks_published"] += 1

    def _sync_loop(self) -> None:
        """``flush`` durability: fsync soon after publishing, off the worker's path.

        Requests made while an fsync runs are served by the next one (group commit).
        """
        while True:
            self._sync_wanted.wait()
            self._sync_wanted.clear()
            try:
                self.log.sync()
                self.stats["background_fsyncs"] += 1
            except OSError:
                msg = "observer: fsync of the event log failed"
                log.exception(msg)
                with self._lock:
                    self.errors.append(msg)
            if not self._syncing:
                return

    def _publish(self, events: list[Event], texts: list[str] | None = None) -> None:
        """Publish ``events`` (already logged) as EventBatch payloads, in order.

        ``texts`` are the events' JSON as the log wrote them: the batch payload is put
        together from them instead of serialising every event a second time.
        """
        assert self._publisher is not None
        for i in range(0, len(events), self.publish_chunk):
            chunk = events[i : i + self.publish_chunk]
            if texts is not None:
                payload = batch_payload(texts[i : i + self.publish_chunk])
            else:
                payload = encode(EventBatch(events=chunk))
            # Set first: a subscriber that sees this batch and queries for a gap before
            # it must find everything up to here in the queryable's answer.
            self._published_seq = chunk[-1].seq
            self._publisher.put(payload)
            self.stats["batches_published"] += 1
            self.stats["events_published"] += len(chunk)

    # --- the queryable ----------------------------------------------------------------
    def _on_query(self, query: zenoh.Query) -> None:
        try:
            req = decode(EventQuery, query.payload.to_bytes()) if query.payload is not None else EventQuery()
        except PayloadError as exc:
            query.reply_err(str(exc).encode())
            return
        where = None
        if req.agent is not None:
            try:
                where = self._filter_for(req.agent)
            except KeyError as exc:
                query.reply_err(str(exc.args[0]).encode())
                return
        # Answer only what is already published: a client that continues on the live
        # stream from ``last_seq`` then neither misses nor repeats an event.
        events, last, more = self.log.scan(req.since_seq, req.limit, where)
        published = self._published_seq
        if last > published:
            # Scanning is in order, so every published position was covered.
            events = [e for e in events if e.seq <= published]
            last, more = published, False
        self.stats["queries"] += 1
        query.reply(self.keys.event_log, encode(EventQueryReply(events=events, last_seq=last, more=more)))

    def _filter_for(self, agent: str):
        f = self._filters.get(agent)
        if f is None:
            f = agent_filter(self.plant, agent)
            self._filters[agent] = f
        return f

    # --- introspection ----------------------------------------------------------------
    @property
    def problems(self) -> list[str]:
        return list(self.observer.problems) if self.observer is not None else []

    def wait_idle(self, timeout: float = 5.0) -> bool:
        """Wait until everything queued so far is handled (logged and published)."""
        deadline = time.monotonic() + timeout
        while self._queue.unfinished_tasks:
            if time.monotonic() > deadline:
                return False
            time.sleep(0.002)
        return True
