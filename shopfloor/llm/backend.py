"""How an agent reaches a model: one small interface, whatever the model is.

``ModelRequest`` carries the rendered prompt (static prefix + dynamic rest, so local models
can keep the prefix in their cache), the functions the answer may call (for constrained
decoding) and the decoding settings. ``context`` holds the structured view of what the
prompt says (module id, events); only scripted stand-ins in :mod:`shopfloor.testing` read it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from shopfloor.events import Event
from shopfloor.plant.models import Decoding, Function


@dataclass
class ModelRequest:
    model: str
    prefix: str
    rest: str
    functions: list[Function] | None
    decoding: Decoding
    role: str = "operator"
    response: str = "call"  # call: {"reason", "command"}; plan: {"reason", "tasks"}; text
    module_id: str | None = None
    events: list[Event] = field(default_factory=list)
    #: Everything the agent has seen (the prompt shows only ``events``, its window); plain
    #: automation answering in a model's place (the SOP teacher) reads the whole history.
    history: list[Event] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def prompt(self) -> str:
        return self.prefix + self.rest


@dataclass
class ModelReply:
    text: str
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    latency_s: float = 0.0
    #: The model that answered, where the backend knows it (an override answers with its own
    #: model, whatever the request names); decision records name it.
    model: str | None = None


class ModelBackend(Protocol):
    def complete(self, request: ModelRequest) -> ModelReply:
        """Answer ``request``; raise on model errors (the runner retries and reports)."""
        ...
