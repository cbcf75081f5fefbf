"""Model backends by provider: ``local/...`` runs in-process, anything else goes through litellm.

``backend_for(model)`` picks the backend from the model string's provider prefix through
the ``BACKENDS`` registry (a dict from prefix to factory), so a new provider is one entry.
"""
from __future__ import annotations

import json
import os
import threading
import time
from collections.abc import Callable

from shopfloor.registry import Registry
from services.agent_runner.backend import ModelBackend, ModelReply, ModelRequest

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

BACKENDS: Registry[Callable[[str], ModelBackend]] = Registry("model provider")

CALL_SCHEMA = {
    "type": "object",
    "properties": {"reason": {"type": "string"}, "command": {"type": "string"}},
    "required": ["reason", "command"],
    "additionalProperties": False,
}
PLAN_SCHEMA = {
    "type": "object",
    "properties": {
        "reason": {"type": "string"},
        "tasks": {"type": "array", "items": {
            "type": "object", "properties": {"module": {"type": "string"}, "task": {"type": "string"}},
            "required": ["module", "task"], "additionalProperties": False}},
    },
    "required": ["reason", "tasks"],
    "additionalProperties": False,
}


class LitellmBackend:
    """Any litellm model; JSON answers are requested through ``response_format`` where supported."""

    def __init__(self, model: str) -> None:
        self.model = model

    def complete(self, request: ModelRequest) -> ModelReply:
        import litellm

        kwargs = dict(model=request.model, messages=[{"role": "user", "content": request.prompt}],
                      temperature=request.decoding.temperature, max_tokens=request.decoding.max_tokens,
                      timeout=request.decoding.timeout_s)
        schema = {"call": CALL_SCHEMA, "plan": PLAN_SCHEMA}.get(request.response)
        if schema is not None and request.decoding.grammar:
            try:
                supported = litellm.supports_response_schema(model=request.model)
            except Exception:
                supported = False
            if supported:
                kwargs["response_format"] = {"type": "json_schema", "json_schema": {
                    "name": request.response, "schema": schema, "strict": True}}
        t0 = time.monotonic()
        resp = litellm.completion(**kwargs)
        usage = getattr(resp, "usage", None)
        return ModelReply(text=resp.choices[0].message.content or "",
                          prompt_tokens=getattr(usage, "prompt_tokens", None),
                          completion_tokens=getattr(usage, "completion_tokens", None),
                          latency_s=time.monotonic() - t0)


_cache: dict[str, ModelBackend] = {}
_lock = threading.Lock()


def backend_for(model: str) -> ModelBackend:
    """The backend for a model string such as ``local/gemma3-270m`` or ``openai/gpt-4o``."""
    provider = model.split("/", 1)[0] if "/" in model else ""
    with _lock:
        if model not in _cache:
            factory = BACKENDS.get(provider) if provider in BACKENDS else LitellmBackend
            _cache[model] = factory(model)
        return _cache[model]


def dumps(obj) -> str:
    return json.dumps(obj, ensure_ascii=False)
