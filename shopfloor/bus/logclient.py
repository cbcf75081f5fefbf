"""Reading the global event log over the bus: history, then live, nothing missed or repeated.

:class:`EventLogClient` is what an agent uses to follow the log::

    client = EventLogClient(session, keys, plant, agent="inspection_operator")
    client.start(on_event)       # history since since_seq, then the live stream
    ...
    client.stop()

How it keeps the stream whole:

1. it subscribes to the live stream (``keys.events``) *first* and only buffers;
2. it queries the history (``keys.event_log``) page by page, filtered by the agent's
   subscription on the observer's side;
3. it then delivers the buffered and following live events, dropping those at or below
   the position the history covered (dedup by ``seq``), filtering them locally;
4. when a live event's ``seq`` jumps past the next expected one, the missing events are
   fetched from the queryable before it is delivered (``gaps_filled`` counts that); when
   the stream has been quiet for ``idle_check_s`` it asks the log for anything newer,
   so a lost *last* batch is recovered too.

Callbacks run on the client's own thread, in ``seq`` order, never on a Zenoh thread.
If the live buffer grows past ``max_buffer`` batches the client cannot keep up: it drops
the buffer, sets ``lagging``, counts ``overruns``, logs a warning and catches up from the
queryable instead, so even then no event is lost silently.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections import deque
from collections.abc import Callable

import zenoh

from shopfloor.bus.filters import EventFilter, agent_filter, both
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import EventBatch, EventQuery, EventQueryReply, PayloadError, decode, encode
from shopfloor.bus.service import Service
from shopfloor.events import Event
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Plant

log = logging.getLogger("shopfloor.observer.client")


class EventLogUnavailable(RuntimeError):
    """No event log answered the query (is the observer running?)."""


def query_events(
    session: zenoh.Session,
    keys: Keys,
    since_seq: int = -1,
    agent: str | None = None,
    limit: int = 2000,
    timeout: float = 5.0,
) -> EventQueryReply:
    """One page of history from the observer's queryable; raises :class:`EventLogUnavailable`."""
    payload = encode(EventQuery(since_seq=since_seq, agent=agent, limit=limit))
    error = None
    for reply in session.get(keys.event_log, payload=payload, timeout=timeout):
        if reply.ok is not None:
            try:
                return decode(EventQueryReply, reply.ok.payload.to_bytes())
            except PayloadError as exc:
                error = str(exc)
        else:
            error = reply.err.payload.to_string()
    raise EventLogUnavailable(
        f"the event log on {keys.event_log!r} "
        + (f"refused the query: {error}" if error else f"did not answer within {timeout}s; is the observer running?")
    )


def fetch_history(
    session: zenoh.Session,
    keys: Keys,
    since_seq: int = -1,
    agent: str | None = None,
    page: int = 2000,
    timeout: float = 5.0,
) -> tuple[list[Event], int]:
    """All events after ``since_seq`` (for ``agent``), and the position they cover."""
    out: list[Event] = []
    pos = since_seq
    while True:
        reply = query_events(session, keys, pos, agent, page, timeout)
        out.extend(reply.events)
        pos = max(pos, reply.last_seq)
        if not reply.more:
            return out, pos


def log_head(session: zenoh.Session, keys: Keys, timeout: float = 5.0) -> int:
    """The sequence number of the newest published event (-1 when the log is empty)."""
    return query_events(session, keys, since_seq=2**62, limit=1, timeout=timeout).last_seq


class EventLogClient:
    """Follows the global event log for one agent (or everything, with ``agent=None``)."""

    def __init__(
        self,
        session: zenoh.Session,
        keys: Keys,
        plant: LoadedPlant | Plant,
        agent: str | None = None,
        *,
        since_seq: int = -1,
        where: EventFilter | None = None,
        page: int = 2000,
        query_timeout: float = 5.0,
        idle_check_s: float = 1.0,
        max_buffer: int = 10_000,
        lag_warning: int = 1000,
    ) -> None:
        self.session = session
        self.keys = keys
        self.agent = agent
        self._filter = both(agent_filter(plant, agent) if agent is not None else None, where)
        self._local_only = where  # applied to history too (the queryable filters by agent only)
        self.position = since_seq  # every event at or below this seq was handled
        self.page = page
        self.query_timeout = query_timeout
        self.idle_check_s = idle_check_s
        self.max_buffer = max_buffer
        self.lag_warning = lag_warning
        self.delivered = 0
        self.duplicates = 0
        self.gaps_filled = 0
        self.overruns = 0
        self.lagging = False
        self.errors: list[str] = []
        self._callback: Callable[[Event], None] | None = None
        self._buffer: deque[bytes] = deque()
        self._cond = threading.Condition()
        self._catch_up = True
        self._running = False
        self._sub: zenoh.Subscriber | None = None
        self._thread: threading.Thread | None = None
        self.history_done = threading.Event()

    # --- lifecycle --------------------------------------------------------------------
    def start(self, callback: Callable[[Event], None]) -> EventLogClient:
        if self._running:
            return self
        self._callback = callback
        self._running = True
        self._sub = self.session.declare_subscriber(self.keys.events, self._on_live)
        self._thread = threading.Thread(target=self._run, name=f"eventlog-client-{self.agent}", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        if not self._running:
            return
        self._running = False
        with self._cond:
            self._cond.notify_all()
        if self._sub is not None:
            try:
                self._sub.undeclare()
            except Exception as exc:  # noqa: BLE001 - a closed session already dropped it
                log.debug("undeclare failed: %s", exc)
            self._sub = None
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=10)
        self._thread = None

    def __enter__(self) -> EventLogClient:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def wait_for(self, seq: int, timeout: float = 5.0) -> bool:
        """Whether the client has handled the log up to ``seq`` within ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while self.position < seq:
            if time.monotonic() > deadline:
                return False
            time.sleep(0.002)
        return True

    # --- live stream (Zenoh thread: buffer only) --------------------------------------
    def _on_live(self, sample: zenoh.Sample) -> None:
        try:
            data = sample.payload.to_bytes()
            with self._cond:
                if len(self._buffer) >= self.max_buffer:
                    self._buffer.clear()
                    self.overruns += 1
                    self.lagging = True
                    self._catch_up = True
                    log.warning(
                        "event log client %s cannot keep up: dropped %d buffered batches, "
                        "catching up from the event log",
                        self.agent,
                        self.max_buffer,
                    )
                self._buffer.append(data)
                if len(self._buffer) > self.lag_warning and not self.lagging:
                    self.lagging = True
                    log.warning("event log client %s is lagging: %d batches waiting", self.agent, len(self._buffer))
                self._cond.notify()
        except Exception:  # noqa: BLE001 - never raise into Zenoh
            log.exception("event log client: live callback failed")

    # --- delivery thread --------------------------------------------------------------
    def _run(self) -> None:
        while self._running:
            try:
                with self._cond:
                    if not self._buffer and not self._catch_up:
                        self._cond.wait(self.idle_check_s)
                    if not self._running:
                        return
                    data = self._buffer.popleft() if self._buffer else None
                    catch_up = self._catch_up or data is None
                    self._catch_up = False
                    if self.lagging and len(self._buffer) <= self.lag_warning // 2:
                        self.lagging = False
                if catch_up:
                    self._fill(None)
                    self.history_done.set()
                if data is not None:
                    self._live(data)
            except Exception as exc:  # noqa: BLE001 - keep following the log
                self._error(f"event log client {self.agent}: {exc}")
                with self._cond:
                    self._catch_up = True
                time.sleep(0.2)

    def _live(self, data: bytes) -> None:
        try:
            batch = decode(EventBatch, data)
        except PayloadError as exc:
            self._error(f"ignored a malformed event batch: {exc}")
            return
        for ev in batch.events:
            if ev.seq <= self.position:
                self.duplicates += 1
                continue
            if ev.seq > self.position + 1:
                self.gaps_filled += 1
                log.info(
                    "event log client %s: gap %d..%d on the live stream, fetching it",
                    self.agent,
                    self.position + 1,
                    ev.seq - 1,
                )
                self._fill(ev.seq - 1)
                if ev.seq <= self.position:
                    self.duplicates += 1
                    continue
            self._deliver(ev, self._filter)

    def _fill(self, until: int | None) -> None:
        """Fetch history after ``position`` (up to ``until``, or everything published)."""
        while self._running:
            reply = query_events(self.session, self.keys, self.position, self.agent, self.page, self.query_timeout)
            for ev in reply.events:
                if ev.seq > self.position and (until is None or ev.seq <= until):
                    self._deliver(ev, self._local_only)
            covered = reply.last_seq if until is None else min(reply.last_seq, until)
            self.position = max(self.position, covered)
            if until is not None and self.position >= until:
                return
            if not reply.more:
                if until is not None:
                    self._error(
                        f"event log client {self.agent}: the log has no events "
                        f"{self.position + 1}..{until} that the live stream skipped"
                    )
                    self.position = until
                return

    def _deliver(self, ev: Event, where: EventFilter | None) -> None:
        self.position = ev.seq
        if where is not None and not where(ev):
            return
        self.delivered += 1
        assert self._callback is not None
        try:
            self._callback(ev)
        except Exception as exc:  # noqa: BLE001 - a bad callback must not stop the stream
            self._error(f"event log client {self.agent}: callback failed on seq {ev.seq}: {exc!r}")

    def _error(self, msg: str) -> None:
        log.warning(msg)
        if len(self.errors) < 1000:
            self.errors.append(msg)


class LogWorkerService(Service):
    """A service whose work happens in one thread fed by a queue, with the event log
    followed into that queue as ``("event", Event)`` items (history, then live).

    Subclasses put their own items on ``self._queue``, call :meth:`_start_worker` last in
    ``_on_start`` and implement ``_run`` (which returns on a ``None`` item).
    """

    join_timeout = 30.0

    def __init__(self, session: zenoh.Session, keys: Keys, name: str | None = None) -> None:
        super().__init__(session, keys, name)
        self._queue: queue.Queue = queue.Queue()
        self._thread: threading.Thread | None = None
        self._client: EventLogClient | None = None

    def _start_worker(self, plant: LoadedPlant | Plant) -> None:
        self._thread = threading.Thread(target=self.guard(self._run), name=self.kind, daemon=True)
        self._thread.start()
        self._client = EventLogClient(self.session, self.keys, plant).start(lambda e: self._queue.put(("event", e)))

    def _on_stop(self) -> None:
        if self._client is not None:
            self._client.stop()
        self._queue.put(None)
        if self._thread is not None:
            self._thread.join(timeout=self.join_timeout)

    def _run(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError
