"""Capability templates: a module's task wording, parsed once, compiled every way it is used.

A template (``Module.capabilities`` in the plant file) is literal text with slots:
``<a|b|c>`` is one of the alternatives, ``<name>`` free text (1 to :data:`SLOT_MAX`
characters without quotes, angle brackets, backslashes or line breaks, so a slot never
needs escaping in JSON, GBNF or a Python call). :func:`capability` parses a template into
:class:`Capability`, whose parts give

- :meth:`Capability.gbnf`: the template as a GBNF expression (the manager's plan grammar,
  :func:`shopfloor.llm.backends.plan_gbnf`, writes only these wordings),
- :meth:`Capability.matches` / :meth:`Capability.match`: whether a task text is one of the
  template's wordings, and what fills each slot (plan datasets check plans with it),
- :meth:`Capability.fill`: the wording with given slot values (the MES routes transport
  tasks with it).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

from shopfloor.llm.grammar import gbnf_literal

#: Most characters a free slot takes.
SLOT_MAX = 60
#: The characters a free slot may hold, as text that is the same character class in GBNF and
#: in a Python regex: anything but a double or single quote, angle brackets, a backslash, a
#: line break.
SLOT_CHARS = r"[^\"'<>\\\n]"
#: A free slot's pattern (GBNF and Python regex alike); the plan grammar's ``slot`` rule.
SLOT_PATTERN = SLOT_CHARS + "{1," + str(SLOT_MAX) + "}"
#: The name a GBNF expression of a template uses for a free slot (the plan grammar defines it).
SLOT_RULE = "slot"

_SLOT = re.compile(r"<([^<>]+)>")


@dataclass(frozen=True)
class Text:
    """Literal wording."""

    text: str


@dataclass(frozen=True)
class Choice:
    """``<a|b|c>``: exactly one of the options."""

    options: tuple[str, ...]

    @property
    def source(self) -> str:
        return "<" + "|".join(self.options) + ">"

    def accepts(self, value: str) -> bool:
        return value in self.options


@dataclass(frozen=True)
class Slot:
    """``<name>``: free text (see :data:`SLOT_PATTERN`)."""

    name: str

    @property
    def source(self) -> str:
        return "<" + self.name + ">"

    def accepts(self, value: str) -> bool:
        """Any value: what fills a free slot is the task's to say (the grammar bounds what a model writes)."""
        return True


Part = Text | Choice | Slot


@dataclass(frozen=True)
class Capability:
    """One parsed capability template (use :func:`capability`)."""

    template: str
    parts: tuple[Part, ...]

    @property
    def slots(self) -> tuple[Choice | Slot, ...]:
        """The parts a task fills, in template order."""
        return tuple(p for p in self.parts if not isinstance(p, Text))

    def gbnf(self) -> str:
        """The wordings as one GBNF sequence: literals, ``(a | b)`` for a choice, :data:`SLOT_RULE`
        for a free slot (``""`` for an empty template)."""
        out = []
        for p in self.parts:
            if isinstance(p, Text):
                out.append(gbnf_literal(p.text))
            elif isinstance(p, Choice):
                out.append("(" + " | ".join(gbnf_literal(o) for o in p.options) + ")")
            else:
                out.append(SLOT_RULE)
        return " ".join(out) or '""'

    @cached_property
    def regex(self) -> re.Pattern:
        """The wordings as a regex, one group per slot (use ``fullmatch``)."""
        out = []
        for p in self.parts:
            if isinstance(p, Text):
                out.append(re.escape(p.text))
            elif isinstance(p, Choice):
                out.append("(" + "|".join(re.escape(o) for o in p.options) + ")")
            else:
                out.append("(" + SLOT_PATTERN + ")")
        return re.compile("".join(out))

    def matches(self, text: str) -> bool:
        """Whether ``text`` is one of the template's wordings (what the plan grammar can write)."""
        return self.regex.fullmatch(text) is not None

    def match(self, text: str) -> tuple[str, ...] | None:
        """The value of each slot of ``text`` in template order, or None if it is not a wording."""
        m = self.regex.fullmatch(text)
        return m.groups() if m else None

    def fill(self, values: Sequence[str] | Mapping[int, str]) -> str:
        """The template with its slots replaced: ``values`` gives one value per slot in order, or
        (a mapping) values for some slots by index, the others keeping their ``<...>`` text.
        Values are not checked against a choice's options (see :meth:`Choice.accepts`)."""
        if isinstance(values, Mapping):
            bad = [i for i in values if not 0 <= i < len(self.slots)]
            if bad:
                raise ValueError(f"capability {self.template!r} has {len(self.slots)} slot(s); no slot {bad[0]}")
            chosen = dict(values)
        else:
            if len(values) != len(self.slots):
                raise ValueError(
                    f"capability {self.template!r} has {len(self.slots)} slot(s); got {len(values)} values"
                )
            chosen = dict(enumerate(values))
        out, k = [], 0
        for p in self.parts:
            if isinstance(p, Text):
                out.append(p.text)
            else:
                out.append(chosen.get(k, p.source))
                k += 1
        return "".join(out)


@functools.lru_cache(maxsize=256)
def capability(template: str) -> Capability:
    """Parse a capability template (cached: templates come from the plant, a handful each)."""
    parts: list[Part] = []
    pos = 0
    for m in _SLOT.finditer(template):
        if m.start() > pos:
            parts.append(Text(template[pos : m.start()]))
        options = m.group(1).split("|")
        parts.append(Choice(tuple(options)) if len(options) > 1 else Slot(m.group(1)))
        pos = m.end()
    if pos < len(template):
        parts.append(Text(template[pos:]))
    return Capability(template, tuple(parts))


def matching(templates: list[str] | tuple[str, ...], text: str) -> Capability | None:
    """The first of ``templates`` that ``text`` is a wording of, or None."""
    for t in templates:
        cap = capability(t)
        if cap.matches(text):
            return cap
    return None
