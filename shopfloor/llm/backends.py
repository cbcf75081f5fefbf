"""Model backends for the agents: every model string goes through :mod:`shopfloor.llm`.

``backend_for(model)`` gives a :class:`~shopfloor.llm.backend.ModelBackend` for a
litellm model string (``openai/gpt-4o``) or an embedded one (``local/gemma3-270m``).
Operator answers are constrained to the module's calls (GBNF locally, a JSON schema
remotely), manager plans to the plan shape with module ids from the plant, summaries are
free text.
"""
from __future__ import annotations

import dataclasses
import json
import os
import re
import threading
import time

from shopfloor.llm.backend import ModelBackend, ModelReply, ModelRequest
from shopfloor.plant.loader import LoadedPlant
from shopfloor.teacher import SopTeacher

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

PLAN_TASK_CHARS = 200
PLAN_MAX_TASKS = 8


def _gbnf_literal(text: str) -> str:
    return json.dumps(text)  # a JSON string literal is a valid GBNF literal


_SLOT = re.compile(r"<([^<>]+)>")


def _capability_rule(template: str) -> str:
    """A capability template as GBNF: literal text, <a|b> alternatives, <name> free text."""
    parts, pos = [], 0
    for m in _SLOT.finditer(template):
        if m.start() > pos:
            parts.append(_gbnf_literal(template[pos:m.start()]))
        options = m.group(1).split("|")
        parts.append("(" + " | ".join(_gbnf_literal(o) for o in options) + ")" if len(options) > 1 else "slot")
        pos = m.end()
    if pos < len(template):
        parts.append(_gbnf_literal(template[pos:]))
    return " ".join(parts) or '""'


def plan_gbnf(capabilities: dict[str, list[str]], max_tasks: int = PLAN_MAX_TASKS) -> str:
    """GBNF of ``{"reason": "...", "tasks": [{"module": "<id>", "task": "..."}, ...]}`` where each
    task is one of its module's capability templates (modules without any take free text)."""
    rules, tasks = [], []
    for i, (mid, caps) in enumerate(capabilities.items()):
        body = " | ".join(f"({_capability_rule(c)})" for c in caps) if caps else "text"
        rules.append(f"task{i} ::= " + r'"{\"module\": \"' + mid + r'\", \"task\": \"" (' + body + r') "\"}"')
        tasks.append(f"task{i}")
    return "\n".join([
        r'root ::= "{\"reason\": \"" text80 "\", \"tasks\": [" task (", " task)' + f"{{0,{max_tasks - 1}}}" + ' "]}"',
        "task ::= " + " | ".join(tasks),
        *rules,
        r'char ::= [^"\\\n]',
        r"slot ::= [^\"'<>\\\n]{1,60}",
        f"text ::= char{{1,{PLAN_TASK_CHARS}}}",
        "text80 ::= char{0,80}",
    ])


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


class LlmBackend:
    """Any model through :func:`shopfloor.llm.api.complete` (local or litellm)."""

    def __init__(self, model: str) -> None:
        self.model = model

    def complete(self, request: ModelRequest) -> ModelReply:
        from shopfloor.llm.api import complete

        # The backend's model answers, whatever model the agent's plant names (an override
        # such as `shopfloor demo --model M` gives every agent the backend of M).
        request = dataclasses.replace(request, model=self.model)
        if request.response == "plan":
            return self._plan(request)
        functions = request.functions if request.response == "call" else None
        c = complete(request.model, request.prefix, request.rest, functions, request.decoding)
        return ModelReply(c.text, c.prompt_tokens, c.completion_tokens, c.latency_s)

    def _plan(self, request: ModelRequest) -> ModelReply:
        capabilities = request.extra.get("capabilities") or {}
        d = request.decoding
        if request.model.startswith("local/"):
            # The embedded model: the plan grammar, or free-form up to the first whole JSON object
            # (a local model is never a litellm provider).
            from shopfloor.llm.local import local_model

            constrained = d.grammar and bool(capabilities)
            grammar = plan_gbnf(capabilities) if constrained else None
            max_tokens = max(d.max_tokens, 120 + PLAN_MAX_TASKS * (PLAN_TASK_CHARS + 40))
            r = local_model(request.model.split("/", 1)[1]).complete(
                request.prefix, request.rest, grammar=grammar, temperature=d.temperature,
                max_tokens=max_tokens, seed=d.seed, stop_on_json=not constrained)
            return ModelReply(r.text, r.prompt_tokens, r.completion_tokens, r.latency_s)
        import litellm

        kwargs = dict(model=request.model, messages=[{"role": "user", "content": request.prompt}],
                      temperature=d.temperature, max_tokens=max(d.max_tokens, 1500), timeout=d.timeout_s)
        try:
            if d.grammar and litellm.supports_response_schema(model=request.model):
                kwargs["response_format"] = {"type": "json_schema", "json_schema": {
                    "name": "plan", "schema": PLAN_SCHEMA, "strict": True}}
        except Exception:
            pass
        t0 = time.monotonic()
        resp = litellm.completion(**kwargs)
        usage = getattr(resp, "usage", None)
        return ModelReply(resp.choices[0].message.content or "", getattr(usage, "prompt_tokens", None),
                          getattr(usage, "completion_tokens", None), time.monotonic() - t0)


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
        return SopTeacher(loaded, plans={ex.order: [t.model_dump() for t in ex.tasks]
                                         for ex in loaded.plant.planning_examples})
    with _lock:
        if model not in _cache:
            _cache[model] = LlmBackend(model)
        return _cache[model]
