"""How serious an event is, for the recording's text log (INFO / WARN / ERROR).

Generic: it reads the event rule's trigger (a fault, a timeout, a failure outcome) when
the plant is known, and otherwise the words of the text. No plant names here.
"""

from __future__ import annotations

import re
from typing import Any

from shopfloor.events import Event
from shopfloor.plant.effects import is_failure_outcome

INFO, WARN, ERROR = "INFO", "WARN", "ERROR"
_RANK = {"TRACE": 0, "DEBUG": 1, INFO: 2, WARN: 3, ERROR: 4, "CRITICAL": 5}

_ERROR_TEXT = re.compile(
    r"\b(exception|error|errors|emergency|fault|faults|crash(?:ed)?|abort(?:ed)?|"
    r"power loss|lost power)\b",
    re.I,
)
_WARN_TEXT = re.compile(
    r"(\bfail|\bfailure|\btime[ -]?out|\btimed out|\bnot\b|n't\b|\bcannot\b|\bunable\b|"
    r"\binvalid\b|\bmissing\b|\breject|\bunexpected|\balert|\bwarning|\bno free\b|"
    r"\bnone (?:found|free)\b|\bmismatch)",
    re.I,
)


def rule_levels(plant: Any) -> dict[tuple[str | None, str], str]:
    """``{(module id, rule id): level}`` for the rules whose trigger is a fault or a failure.

    A fault trigger, and an outcome named ``failed``, give ERROR; a timeout or another
    negative outcome (``not_*``, ``none``) give WARN. ``(None, rule id)`` is kept too, for
    events that carry no module.
    """
    from shopfloor.plant.loader import LoadedPlant

    plant = plant.plant if isinstance(plant, LoadedPlant) else plant
    out: dict[tuple[str | None, str], str] = {}
    for mid, module in plant.modules.items():
        for rule in module.events:
            trig = rule.trigger
            level = None
            if trig.kind == "fault":
                level = ERROR
            elif trig.kind == "timeout":
                level = WARN
            elif trig.kind == "outcome" and is_failure_outcome(trig.outcome):
                level = ERROR if (trig.outcome or "").lower() in ("failed", "failure", "error") else WARN
            if level is not None:
                out[(mid, rule.id)] = level
                prev = out.get((None, rule.id))
                out[(None, rule.id)] = level if prev is None else max(prev, level, key=_RANK.__getitem__)
    return out


def text_level(text: str) -> str:
    if _ERROR_TEXT.search(text):
        return ERROR
    if _WARN_TEXT.search(text):
        return WARN
    return INFO


def event_level(event: Event, rules: dict[tuple[str | None, str], str] | None = None) -> str:
    """The text-log level of ``event``: the worse of what its rule and its words say."""
    level = text_level(event.text)
    if rules and event.rule:
        by_rule = rules.get((event.module, event.rule)) or rules.get((None, event.rule))
        if by_rule and _RANK[by_rule] > _RANK[level]:
            level = by_rule
    return level
