"""The data observer: twin observations → event sentences, and the global event log.

- :class:`Observer` (core, no bus): feed observations and task assignments, get events.
- :class:`ObserverService`: the same on the bus, keeping the persistent log and
  answering history queries.
- :class:`EventLogClient`: history then live for one agent, without gaps or repeats.
- :func:`tail_log`, :func:`export_log`: what ``shopfloor log tail/export`` do.
"""

from __future__ import annotations

from pathlib import Path

import zenoh

from services.observer.core import BUILTIN_RULES, Observer
from services.observer.rules import MAIN_STATE, UNTRUSTED_DATA_KEYS, RuleBook
from services.observer.service import ObserverService
from services.observer.tools import LOG_FILE, export_log, resolve_log_path, tail_log
from shopfloor.bus.filters import agent_filter, scope_filter
from shopfloor.bus.keys import Keys
from shopfloor.bus.logclient import (
    EventLogClient,
    EventLogUnavailable,
    fetch_history,
    log_head,
    query_events,
)
from shopfloor.plant.loader import LoadedPlant


def build_observer_service(
    loaded: LoadedPlant, session: zenoh.Session, keys: Keys, log_path: str | Path | None, **options
) -> ObserverService:
    """The observer service for ``loaded`` on ``session``, logging to ``log_path`` (not started).

    ``log_path`` may be a run directory (the log is ``events.jsonl`` in it), a file, or
    None for a log kept in memory only. ``options`` go to :class:`ObserverService`.
    """
    if log_path is not None:
        p = Path(log_path)
        if p.is_dir() or (not p.suffix and not p.exists()):
            p = p / LOG_FILE
        log_path = p
    return ObserverService(session, keys, loaded, log_path, **options)


__all__ = [
    "BUILTIN_RULES",
    "EventLogClient",
    "EventLogUnavailable",
    "LOG_FILE",
    "MAIN_STATE",
    "Observer",
    "ObserverService",
    "RuleBook",
    "UNTRUSTED_DATA_KEYS",
    "agent_filter",
    "build_observer_service",
    "export_log",
    "fetch_history",
    "log_head",
    "query_events",
    "resolve_log_path",
    "scope_filter",
    "tail_log",
]
