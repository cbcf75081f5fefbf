"""Model backends for the agents: every model string goes through :mod:`shopfloor.llm`.

``backend_for(model)`` gives a :class:`~shopfloor.llm.backend.ModelBackend` for a
litellm model string (``openai/gpt-4o``) or an embedded one (``local/gemma3-270m``).
Every request takes the same path, whatever it asks for: its shape (operator answers
constrained to the module's calls, manager plans to the plan shape with the plant's
capability wordings, free-text summaries; :mod:`shopfloor.llm.shapes`) goes to the model
string's provider (:func:`shopfloor.llm.providers.provider_for`).
"""
from __future__ import annotations

import threading
from collections.abc import Callable

from shopfloor.llm.api import call_shape
from shopfloor.llm.backend import ModelBackend, ModelReply, ModelRequest
from shopfloor.llm.providers import provider_for
from shopfloor.llm.shapes import AnswerShape, FreeText, PlanAnswer
from shopfloor.registry import Registry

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
        shape = RESPONSE_SHAPES.get(request.response)(request)
        _, provider = provider_for(request.model)
        c = provider.complete(request.model, request.prefix, request.rest, shape, request.decoding)
        return ModelReply(c.text, c.prompt_tokens, c.completion_tokens, c.latency_s)


_cache: dict[str, ModelBackend] = {}
_lock = threading.Lock()


def backend_for(model: str) -> ModelBackend:
    """The backend for a model string such as ``local/gemma3-270m`` or ``openai/gpt-4o``."""
    with _lock:
        if model not in _cache:
            _cache[model] = LlmBackend(model)
        return _cache[model]
