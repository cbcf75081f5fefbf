"""What ``shopfloor log tail`` and ``shopfloor log export`` do (the CLI only wires these)."""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path

import zenoh

from shopfloor.bus.filters import agent_filter, scope_filter
from shopfloor.bus.keys import Keys
from shopfloor.bus.logclient import EventLogClient, log_head
from shopfloor.eventlog import EventLog, export_events
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Plant

LOG_FILE = "events.jsonl"


def tail_log(
    session: zenoh.Session,
    keys: Keys,
    plant: LoadedPlant | Plant,
    scope: str | None = None,
    agent: str | None = None,
    out: Callable[[str], object] = print,
    stop_event: threading.Event | None = None,
    last: int = 0,
    timeout: float = 5.0,
) -> int:
    """Print new event lines (``[scope][source][HH:MM:SS] text``) as they are logged.

    ``scope`` keeps one scope, ``agent`` what that agent's subscription lets it see
    (both may be given). ``last`` first prints up to that many earlier lines. Runs until
    ``stop_event`` is set (or KeyboardInterrupt); returns the number of lines printed.
    Raises ``KeyError`` for an unknown scope or agent and ``EventLogUnavailable`` when
    no observer answers.
    """
    where = scope_filter(plant, scope) if scope is not None else None
    if agent is not None:
        agent_filter(plant, agent)  # fail early, naming the known agents
    head = log_head(session, keys, timeout=timeout)
    since = max(-1, head - last) if last > 0 else head
    printed = 0

    def show(event) -> None:
        nonlocal printed
        out(event.line())
        printed += 1

    stop = stop_event or threading.Event()
    client = EventLogClient(session, keys, plant, agent, since_seq=since, where=where, query_timeout=timeout)
    client.start(show)
    try:
        while not stop.wait(0.2):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        client.stop()
    return printed


def resolve_log_path(run: str | Path) -> Path:
    """``RUN/events.jsonl`` for a run directory, or the file itself."""
    path = Path(run)
    if path.is_dir():
        path = path / LOG_FILE
    if not path.is_file():
        raise FileNotFoundError(
            f"{path}: no event log here (give a run directory holding {LOG_FILE}, or the file itself)"
        )
    return path


def export_log(path: str | Path, fmt: str = "lines") -> str:
    """The log of a run as text: ``lines`` (reference format) or ``jsonl`` (one event a line).

    Read-only: a torn last line of a crashed run is skipped, not cut.
    """
    if fmt not in ("lines", "jsonl"):
        raise ValueError(f"unknown format {fmt!r}; expected 'lines' or 'jsonl'")
    return export_events(EventLog.read(resolve_log_path(path)), fmt)
