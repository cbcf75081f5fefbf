"""The global event log as memory: append-only, totally ordered, crash-safe JSON Lines.

:class:`EventLog` is usable without the bus. Every appended event gets the next
sequence number (from 0, no gaps) and a simulated time that never goes backwards, so
ordering by ``seq`` and by ``t`` agree.

Durability contract
    :meth:`EventLog.append` writes the whole batch with one ``write``, flushes it and
    (with ``fsync=True``, the default) calls ``os.fsync`` once for the batch before it
    returns. An event is *acknowledged* when ``append`` has returned: it survives a
    ``kill -9`` of the process and, with ``fsync=True``, a power loss. Batching is the
    group commit: callers that gather several events per ``append`` pay one fsync.

Recovery
    :meth:`EventLog.open` reads the file back. A torn last line (a crash in the middle of
    a write: no final newline, or undecodable lines at the very end) is truncated away;
    such events were never acknowledged. A bad line followed by good ones is corruption
    and raises :class:`EventLogError` rather than silently dropping history. The sequence
    continues after the last good line, so a restart gives neither gaps nor duplicates.

Untrusted text
    Text from outside the plant (tags, task and order text, workpiece descriptions) is
    quoted inside event sentences as ``«« text »»`` by :func:`quote_untrusted`;
    :func:`unquote` gives back the bare sentence (e.g. to compare with reference logs).
"""

from __future__ import annotations

import logging
import os
import re
import threading
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from pydantic import ValidationError

from shopfloor.events import MAX_UNTRUSTED_CHARS, Event, Untrusted

log = logging.getLogger("shopfloor.eventlog")

UNTRUSTED_OPEN = "««"
UNTRUSTED_CLOSE = "»»"
_CONTROL = re.compile(r"[\x00-\x1f\x7f\u2028\u2029]+")
_QUOTED = re.compile(r"«« (.*?) »»", re.S)


def single_line(text: str) -> str:
    """``text`` with newlines and control characters turned into single spaces.

    An event is one line: a newline inside a sentence could forge a second event line.
    """
    return _CONTROL.sub(" ", text)


def untrusted_value(value: object, limit: int = MAX_UNTRUSTED_CHARS) -> Untrusted:
    """Outside text as carried in ``Event.data``: one line, capped, marker characters defused."""
    if isinstance(value, Untrusted):
        value = value.untrusted
    elif isinstance(value, dict) and set(value) == {"untrusted"}:
        value = value["untrusted"]
    text = single_line(str(value)).replace("«", "‹").replace("»", "›").strip()
    return Untrusted.of(text, limit)


def quote_untrusted(value: object, limit: int = MAX_UNTRUSTED_CHARS) -> str:
    """``«« text »»`` for outside text: capped, one line, and unable to close its own quote."""
    return f"{UNTRUSTED_OPEN} {untrusted_value(value, limit).untrusted} {UNTRUSTED_CLOSE}"


def first_quoted(text: str) -> str | None:
    """The first untrusted part of a sentence (inside ``«« »»``), or None if it has none."""
    m = _QUOTED.search(text)
    return m.group(1).strip() if m else None


def unquote(text: str) -> str:
    """The sentence without the ``«« »»`` markers around untrusted parts."""
    return _QUOTED.sub(r"\1", text)


class EventLogError(RuntimeError):
    """The log file cannot be used as it is (corrupt in the middle, out of order)."""


class EventLog:
    """The global, totally ordered event log (file-backed, or in memory with ``path=None``).

    Thread-safe. The constructor does no I/O; :meth:`open` (or ``with``) recovers the
    file and opens it for appending.
    """

    def __init__(self, path: str | Path | None = None, *, fsync: bool = True) -> None:
        self.path = Path(path) if path is not None else None
        self.fsync = fsync
        self._events: list[Event] = []
        self._lock = threading.RLock()
        self._fh = None
        self._size = 0
        self._last_t = float("-inf")
        self._opened = False
        self.recovered_torn_bytes = 0  # bytes cut off the tail at the last open
        self.fsyncs = 0

    # --- lifecycle ------------------------------------------------------------------
    def open(self) -> EventLog:
        with self._lock:
            if self._opened:
                return self
            if self.path is not None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                events, good_size, torn = _read(self.path)
                if torn:
                    log.warning("%s: cutting a torn tail of %d bytes (never acknowledged)", self.path, torn)
                    with open(self.path, "r+b") as fh:
                        fh.truncate(good_size)
                        fh.flush()
                        os.fsync(fh.fileno())
                self.recovered_torn_bytes = torn
                self._events = events
                self._size = good_size
                self._last_t = events[-1].t if events else float("-inf")
                self._fh = open(self.path, "ab", buffering=0)
                if torn or not events:
                    _fsync_dir(self.path.parent)
            self._opened = True
            return self

    def close(self) -> None:
        with self._lock:
            if self._fh is not None:
                try:
                    if self.fsync:
                        os.fsync(self._fh.fileno())
                finally:
                    self._fh.close()
                    self._fh = None
            self._opened = False

    def __enter__(self) -> EventLog:
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()

    # --- writing --------------------------------------------------------------------
    def append(self, events: Iterable[Event], *, sync: bool | None = None) -> list[Event]:
        """Give ``events`` the next sequence numbers, write them durably, return them stamped.

        The batch is written with a single write and one fsync (``sync`` overrides the
        log's ``fsync`` setting for this call). When this returns, the events are
        acknowledged. On a write error nothing of the batch is kept.
        """
        return self.append_json(events, sync=sync)[0]

    def append_json(self, events: Iterable[Event], *, sync: bool | None = None) -> tuple[list[Event], list[str]]:
        """:meth:`append`, also returning each stamped event's JSON (as written to the file)."""
        events = list(events)
        if not events:
            return [], []
        with self._lock:
            if not self._opened:
                raise EventLogError("the event log is not open (call open() or use `with`)")
            seq = len(self._events)
            last_t = self._last_t
            stamped = []
            for ev in events:
                last_t = max(ev.t, last_t)
                stamped.append(ev.model_copy(update={"seq": seq, "t": last_t}))
                seq += 1
            texts = [e.model_dump_json() for e in stamped]
            if self._fh is not None:
                blob = ("\n".join(texts) + "\n").encode("utf-8")
                try:
                    view = memoryview(blob)
                    while view:
                        n = self._fh.write(view)
                        view = view[n:]
                    if self.fsync if sync is None else sync:
                        os.fsync(self._fh.fileno())
                        self.fsyncs += 1
                except OSError:
                    # Keep file and index in step: cut what this batch may have written.
                    try:
                        os.ftruncate(self._fh.fileno(), self._size)
                    except OSError:
                        log.exception("%s: cannot cut a failed write back", self.path)
                    raise
                self._size += len(blob)
            self._events.extend(stamped)
            self._last_t = last_t
            return stamped, texts

    def sync(self) -> None:
        """fsync what was appended with ``sync=False``.

        The fsync runs outside the log's lock, so appends and reads go on meanwhile;
        do not call it concurrently with :meth:`close`.
        """
        with self._lock:
            fh = self._fh
            if fh is None:
                return
            fd = fh.fileno()
        os.fsync(fd)
        self.fsyncs += 1

    # --- reading --------------------------------------------------------------------
    @property
    def last_seq(self) -> int:
        """Sequence number of the newest event; -1 when the log is empty."""
        return len(self._events) - 1

    @property
    def last_t(self) -> float | None:
        return self._events[-1].t if self._events else None

    def __len__(self) -> int:
        return len(self._events)

    def __iter__(self) -> Iterator[Event]:
        return iter(self.since(-1))

    def get(self, seq: int) -> Event:
        return self._events[seq]

    def since(
        self, seq: int = -1, limit: int | None = None, where: Callable[[Event], bool] | None = None
    ) -> list[Event]:
        """Events with sequence number above ``seq`` (optionally filtered), oldest first."""
        return self.scan(seq, limit, where)[0]

    def scan(
        self, since_seq: int = -1, limit: int | None = None, where: Callable[[Event], bool] | None = None
    ) -> tuple[list[Event], int, bool]:
        """(events after ``since_seq`` matching ``where``, last seq scanned, more to come).

        The second value is the position the answer covers: a caller that continues from
        it (with the same filter) misses nothing, whether or not events matched. The index
        is the sequence number itself, so the start costs nothing whatever the log size.
        """
        with self._lock:
            start = max(since_seq + 1, 0)
            head = len(self._events) - 1
            if where is None:
                end = head + 1 if limit is None else min(head + 1, start + limit)
                if end <= start:
                    return [], head, False
                return self._events[start:end], end - 1, end - 1 < head
            out = []
            for pos in range(start, head + 1):
                ev = self._events[pos]
                if where(ev):
                    out.append(ev)
                    if limit is not None and len(out) >= limit:
                        return out, pos, pos < head
            return out, head, False

    @staticmethod
    def read(path: str | Path) -> list[Event]:
        """The events of a log file, read-only (a torn tail is ignored, not cut)."""
        return _read(Path(path))[0]


def _read(path: Path) -> tuple[list[Event], int, int]:
    """(events, size of the good prefix, torn bytes after it) of a log file."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return [], 0, 0
    events: list[Event] = []
    offset = 0
    bad: tuple[int, int, str] | None = None  # (line number, offset, reason) of a bad line
    lines = data.split(b"\n")
    lines.pop()  # after the last newline: empty, or a torn line
    for number, raw in enumerate(lines, 1):
        end = offset + len(raw) + 1
        try:
            if not raw.strip():
                raise ValueError("empty line")
            ev = Event.model_validate_json(raw)
        except (ValidationError, ValueError, UnicodeDecodeError) as exc:
            if bad is None:
                bad = (number, offset, str(exc).splitlines()[0])
            offset = end
            continue
        if bad is not None:
            raise EventLogError(
                f"{path}:{bad[0]}: unreadable event line ({bad[2]}) followed by good ones at "
                f"line {number}: the log is corrupt. Keep a copy, then cut or repair line {bad[0]}."
            )
        if ev.seq != len(events):
            raise EventLogError(
                f"{path}:{number}: sequence number {ev.seq} where {len(events)} "
                f"was expected: the file was edited or two writers shared it."
            )
        events.append(ev)
        offset = end
    good = bad[1] if bad is not None else offset
    return events, good, len(data) - good


def _fsync_dir(folder: Path) -> None:
    """Make a created or truncated file's directory entry durable (POSIX)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def export_events(events: Iterable[Event], fmt: str) -> str:
    """Events as text: ``lines`` (``[scope][source][HH:MM:SS] text``) or ``jsonl``."""
    if fmt == "lines":
        rows = [e.line() for e in events]
    elif fmt == "jsonl":
        rows = [e.model_dump_json() for e in events]
    else:
        raise ValueError(f"unknown export format {fmt!r}; expected 'lines' or 'jsonl'")
    return "\n".join(rows) + ("\n" if rows else "")


__all__ = [
    "EventLog",
    "EventLogError",
    "UNTRUSTED_OPEN",
    "UNTRUSTED_CLOSE",
    "export_events",
    "quote_untrusted",
    "single_line",
    "unquote",
    "untrusted_value",
]
