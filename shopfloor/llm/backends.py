"""Model backends for the agents: every model string goes through :mod:`shopfloor.llm`.

``backend_for(model)`` gives a :class:`~shopfloor.llm.backend.ModelBackend` for a
litellm model string (``openai/gpt-4o``) or an embedded one (``local/gemma3-270m``).
Every request takes the same path, whatever it asks for: its shape (operator answers
constrained to the module's calls, manager plans to the plan shape with the plant's
capability wordings, free-text summaries; :mod:`shopfloor.llm.shapes`) goes to the model
string's provider (:func:`shopfloor.llm.providers.provider_for`).
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable

from shopfloor.llm.api import call_shape
from shopfloor.llm.backend import ModelBackend, ModelReply, ModelRequest
from shopfloor.llm.providers import provider_for
from shopfloor.llm.shapes import AnswerShape, FreeText, PlanAnswer
from shopfloor.plant.loader import LoadedPlant
from shopfloor.registry import Registry
from shopfloor.teacher import SopTeacher

#: ``ModelRequest.response`` → the shape its answer must have.
RESPONSE_SHAPES: Registry[Callable[[ModelRequest], AnswerShape]] = Registry("response kind")
RESPONSE_SHAPES.add("call", lambda request: call_shape(request.functions))
RESPONSE_SHAPES.add("plan", lambda request: PlanAnswer(request.extra.get("capabilities") or {}))
RESPONSE_SHAPES.add("text", lambda request: FreeText())


class LlmBackend:
    """Any model through its provider (local or litellm)."""

    def __init__(self, model: str) -> None:
        self.model = model

    def complete(self, request: ModelRequest) -> ModelReply:
        # The backend's model answers, whatever model the agent's plant names (an override
        # such as `shopfloor demo --model M` gives every agent the backend of M).
        request = dataclasses.replace(request, model=self.model)
        shape = RESPONSE_SHAPES.get(request.response)(request)
        _, provider = provider_for(request.model)
        c = provider.complete(request.model, request.prefix, request.rest, shape, request.decoding)
        return ModelReply(c.text, c.prompt_tokens, c.completion_tokens, c.latency_s, model=self.model)


_cache: dict[str, ModelBackend] = {}
_lock = threading.Lock()


def backend_for(model: str, loaded: LoadedPlant | None = None) -> ModelBackend:
    """The backend for a model string such as ``local/gemma3-270m`` or ``openai/gpt-4o``, or,
    for ``sop-program``, the plant's SOP program (:class:`SopTeacher`; it plans the orders of
    the plant's ``planning_examples``), which needs ``loaded``. The backend answers with its
    own model, whatever the request names."""
    if model == SopTeacher.name:
        if loaded is None:
            raise ValueError("the sop-program backend answers from a plant's SOP: backend_for('sop-program', loaded)")
        return SopTeacher(
            loaded, plans={ex.order: [t.model_dump() for t in ex.tasks] for ex in loaded.plant.planning_examples}
        )
    with _lock:
        if model not in _cache:
            _cache[model] = LlmBackend(model)
        return _cache[model]
