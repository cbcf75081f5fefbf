"""Events of the global event log and their text form.

An :class:`Event` formats as ``[scope][source][HH:MM:SS] text`` and
:func:`parse_event_line` reads that form back, tolerating the spacing and case slips of
real logs (``[ Operator]``, ``[system]``).
"""

from __future__ import annotations

import re
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from shopfloor.plant.models import Level, Selector, Source, Subscription

SOURCES: tuple[Source, ...] = ("System", "Operator", "Manager")
MAX_UNTRUSTED_CHARS = 300


class Untrusted(BaseModel):
    """Text from the outside world (RFID tags, orders, descriptions), carried as data.

    Prompts quote it between markers so that a model can tell it from instructions.
    It is capped at :data:`MAX_UNTRUSTED_CHARS` characters when created.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    untrusted: str

    @classmethod
    def of(cls, text: str, limit: int = MAX_UNTRUSTED_CHARS) -> Untrusted:
        text = str(text)
        return cls(untrusted=text if len(text) <= limit else text[: limit - 1] + "…")


class Event(BaseModel):
    """One line of the global event log (schema version ``v``)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    v: Literal[1] = 1
    seq: int = Field(-1, description="Global sequence number; -1 until the log assigns it.")
    t: float = Field(description="Simulated time, seconds since midnight.")
    scope: str
    source: Source
    level: Level = "control"
    text: str
    rule: str | None = Field(None, description="Event rule id that produced it.")
    module: str | None = Field(None, description="Module id of the scope, when it is a module.")
    data: dict[str, Any] = Field(default_factory=dict)

    @property
    def clock(self) -> str:
        return format_clock(self.t)

    def line(self) -> str:
        return f"[{self.scope}][{self.source}][{self.clock}] {self.text}"

    def __str__(self) -> str:
        return self.line()


def format_clock(t: float) -> str:
    s = int(t) % 86400
    return f"{s // 3600:02d}:{s % 3600 // 60:02d}:{s % 60:02d}"


def parse_clock(text: str) -> float:
    h, m, s = (int(x) for x in text.strip().split(":"))
    if not (0 <= h < 24 and 0 <= m < 60 and 0 <= s < 60):
        raise ValueError(f"not a clock time: {text!r}")
    return float(h * 3600 + m * 60 + s)


_LINE = re.compile(
    r"^\s*\[\s*(?P<scope>[^\[\]]+?)\s*\]\s*\[\s*(?P<source>[A-Za-z]+)\s*\]\s*"
    r"\[\s*(?P<clock>\d{1,2}:\d{2}:\d{2})\s*\]\s?(?P<text>.*?)\s*$"
)


class EventParseError(ValueError):
    pass


def parse_event_line(line: str, seq: int = -1) -> Event:
    """Parse ``[scope][source][HH:MM:SS] text``; raise :class:`EventParseError` if it is not one."""
    m = _LINE.match(line)
    if not m:
        raise EventParseError(f"not an event line ([scope][source][HH:MM:SS] text): {line[:80]!r}")
    source = m["source"].capitalize()
    if source not in SOURCES:
        raise EventParseError(f"unknown source {m['source']!r} in {line[:80]!r}; expected one of {SOURCES}")
    try:
        t = parse_clock(m["clock"])
    except ValueError as exc:
        raise EventParseError(str(exc)) from None
    return Event(seq=seq, t=t, scope=m["scope"], source=source, text=m["text"])


def parse_event_log(text: str) -> list[Event]:
    """Parse a block of event lines (blank lines are skipped); sequence numbers from 0."""
    events = []
    for line in text.splitlines():
        if line.strip():
            events.append(parse_event_line(line, seq=len(events)))
    return events


def format_event_log(events: list[Event]) -> str:
    return "\n".join(e.line() for e in events)


def _selector_matches(sel: Selector, event: Event) -> bool:
    if sel.scopes is not None and event.scope not in sel.scopes:
        return False
    if sel.sources is not None and event.source not in sel.sources:
        return False
    if sel.levels is not None and event.level not in sel.levels:
        return False
    if sel.patterns is not None and not any(re.search(p, event.text) for p in sel.patterns):
        return False
    return True


def default_selectors(own_scope: str | None) -> list[Selector]:
    if own_scope is None:
        return [Selector(levels=["control", "planning"])]
    return [Selector(scopes=[own_scope], levels=["control", "planning"])]


def subscribed(sub: Subscription, event: Event, own_scope: str | None = None) -> bool:
    """Whether ``event`` is in S(agent) for an agent with subscription ``sub``."""
    include = sub.include or default_selectors(own_scope)
    if not any(_selector_matches(s, event) for s in include):
        return False
    return not any(_selector_matches(s, event) for s in sub.exclude)
