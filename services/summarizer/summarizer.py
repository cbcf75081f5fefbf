"""The summarization agent: reports to the user what the plant did.

Every summary has two parts: facts computed from the event log (the tasks assigned, the
machines' process runs with their parameters, calls made, alerts and failures, time
taken), which are always right, and the model's narrative,
which reads the same log through ``prompts/summarizer.j2``.
"""

from __future__ import annotations

import logging
import re
import time
from dataclasses import dataclass, field

from shopfloor.bus.payloads import Summary
from shopfloor.eventlog import first_quoted
from shopfloor.events import Event, format_clock, subscribed
from shopfloor.llm.backend import ModelBackend, ModelRequest
from shopfloor.plant.effects import is_failure_outcome
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Decoding
from shopfloor.prompts import PromptRenderer

log = logging.getLogger("shopfloor.summarizer")

MAX_SENTENCES = 5  # the prompt's own limit


def _shingles(words: list[str], n: int = 3) -> set[tuple[str, ...]]:
    return {tuple(words[i : i + n]) for i in range(len(words) - n + 1)}


#: Words too common to show that a sentence is about the log (see :func:`clean_narrative`).
_FILLER = frozenset(
    "that this with from were have been into then than they them their there which what when will "
    "would also only some each after before while other system".split()
)


def narrative_grounding(events: list[Event], order: str | None = None) -> str:
    """What a narrative must name a word of (:func:`clean_narrative`): each event's module and
    text, and the order; not the log lines' source labels (``[Operator]``, ``[Manager]``) or
    clock times, which every run's log has."""
    return "\n".join([*(f"{e.scope} {e.text}" for e in events), order or ""])


def clean_narrative(text: str, prompt: str, max_sentences: int = MAX_SENTENCES, grounding: str | None = None) -> str:
    """The model's narrative without what is not a summary: sentences (or log lines) that
    mostly repeat the prompt (half their 3-word runs appear in it), repeated sentences (also one
    that only starts over an earlier one, as a completion cut off mid-repeat does), and anything
    past ``max_sentences``. Where ``grounding`` (the log's text) is given, a narrative none of
    whose sentences names a word of it (four letters or more, not a filler word) is left out
    whole: it says nothing about this run. A small model often echoes its prompt or writes
    generic text; the facts part of the summary does not depend on it."""
    norm = lambda t: re.findall(r"[a-z0-9_']+", t.lower())  # noqa: E731
    seen_prompt = _shingles(norm(prompt))
    pieces = [p.strip() for line in text.splitlines() for p in re.split(r"(?<=[.!?])\s+", line) if p.strip()]
    kept: list[str] = []
    kept_words: list[list[str]] = []
    for piece in pieces:
        words = norm(piece)
        if not words or any(k[: len(words)] == words or words[: len(k)] == k for k in kept_words):
            continue
        sh = _shingles(words)
        if sh and sum(x in seen_prompt for x in sh) * 2 >= len(sh):
            continue
        if not sh and " ".join(words) in " ".join(norm(prompt)):
            continue
        kept.append(piece)
        kept_words.append(words)
        if len(kept) >= max_sentences:
            break
    if grounding is not None:
        named = {w for w in norm(grounding) if len(w) >= 4 and w not in _FILLER}
        if not any(named.intersection(words) for words in kept_words):
            return ""
    return " ".join(kept)


@dataclass
class Facts:
    start: float | None
    end: float | None
    calls: int
    tasks: list[str]
    alerts: list[str]
    failures: list[str]
    runs: list[str] = field(default_factory=list)  # the machines' process calls (effect machine_run)

    def text(self) -> str:
        took = (
            f"{self.end - self.start:.0f} s of plant time ({format_clock(self.start)} to {format_clock(self.end)})"
            if self.start is not None and self.end is not None
            else "no time"
        )
        lines = [f"Tasks assigned: {len(self.tasks)}; operator calls: {self.calls}; took {took}."]
        lines += [f"Task {i}, {t}" for i, t in enumerate(self.tasks, 1)]
        lines += [f"Machine run, {r}" for r in self.runs]
        lines += [f"Failure: {f}" for f in self.failures]
        lines += [f"Alert: {a}" for a in self.alerts]
        if not self.failures and not self.alerts:
            lines.append("No failures or alerts.")
        return "\n".join(lines)


class Summarizer:
    def __init__(
        self,
        loaded: LoadedPlant,
        backend: ModelBackend | None,
        renderer: PromptRenderer | None = None,
        agent_id: str | None = None,
    ) -> None:
        self.loaded = loaded
        self.plant = loaded.plant
        self.backend = backend
        self.renderer = renderer or PromptRenderer(loaded)
        self.agent_id = agent_id or next((a for a, ag in self.plant.agents.items() if ag.role == "summarizer"), None)
        agent = self.plant.agents.get(self.agent_id) if self.agent_id else None
        self.agent = agent
        self.model = self.plant.resolve_model(agent.model if agent else "default")
        self.decoding = agent.decoding if agent else Decoding(max_tokens=200)
        self.events: list[Event] = []
        self._modules = {m.name: m for m in self.plant.modules.values()}
        self._kinds = {}
        for m in self.plant.modules.values():
            for r in m.events:
                effect = None
                if r.trigger.function and r.trigger.function in m.function_map:
                    effect = m.function_map[r.trigger.function].effect.type
                elif r.trigger.component:
                    effect = next(
                        (f.effect.type for f in m.functions if f.effect.component == r.trigger.component), None
                    )
                self._kinds[(m.name, r.id)] = (r.trigger.kind, r.trigger.outcome, effect)

    def observe(self, events: list[Event]) -> None:
        for e in events:
            if self.agent is None or subscribed(self.agent.subscription, e):
                self.events.append(e)

    def facts(self, events: list[Event] | None = None) -> Facts:
        events = self.events if events is None else events
        calls = 0
        task_list, alerts, failures, runs = [], [], [], []
        for e in events:
            if e.rule is None:
                continue
            found = self._kinds.get((e.scope, e.rule))
            if found is None:  # a rule of another module logged in this scope
                found = next((v for (_, rid), v in self._kinds.items() if rid == e.rule), (None, None, None))
            kind, outcome, effect = found
            if kind == "call":
                calls += 1
                call = str(e.data.get("call", ""))
                module = self._modules.get(e.scope)
                fn = module.function_map.get(call.split("(", 1)[0].strip()) if module else None
                if fn is not None and fn.effect.type == "machine_run":
                    runs.append(f"{e.scope}: {call}")
            elif kind == "task_assigned" and e.scope != self.plant.plant.manager_scope:
                task_list.append(f"{e.scope}: {first_quoted(e.text) or e.text}")
            elif effect == "alert":
                alerts.append(f"[{e.scope}] {e.text}")
            elif kind in ("fault", "timeout") or (kind == "outcome" and is_failure_outcome(outcome)):
                failures.append(f"[{e.scope}][{format_clock(e.t)}] {e.text}")
        start = events[0].t if events else None
        end = events[-1].t if events else None
        return Facts(start, end, calls, task_list, alerts, failures, runs)

    def summarize(
        self, order_id: str | None = None, order: str | None = None, events: list[Event] | None = None
    ) -> Summary:
        events = self.events if events is None else events
        facts = self.facts(events)
        narrative = ""
        if self.backend is not None and events:
            shown = events[-200:]
            prompt = self.renderer.summarizer(shown, order)
            request = ModelRequest(
                model=self.model,
                prefix=prompt,
                rest="",
                functions=None,
                decoding=self.decoding,
                role="summarizer",
                response="text",
                events=events,
            )
            try:
                t0 = time.monotonic()
                raw = self.backend.complete(request).text.strip()
                narrative = clean_narrative(raw, prompt, grounding=narrative_grounding(shown, order))
                log.info("summary in %.1fs", time.monotonic() - t0)
                if raw and not narrative:
                    log.warning("the summarizer's narrative repeated its prompt or named nothing in the log; left out")
            except Exception as exc:
                narrative = f"(the summarizer's model failed: {exc})"
        text = facts.text() + (f"\n\nSummary: {narrative}" if narrative else "")
        return Summary(order_id=order_id, text=text, t=facts.end)
