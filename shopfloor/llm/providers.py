"""Model providers: how a model string is answered, chosen through the :data:`PROVIDERS` registry.

``local/<name>`` runs the embedded model (:mod:`shopfloor.llm.local`) through litellm's
custom-provider hook (:class:`LocalLLM`, registered as provider ``local``), so plain
``litellm.completion(model="local/gemma3-270m", ...)`` works too; a GBNF grammar travels
as the ``grammar`` parameter. Any other string goes to :class:`LiteLLMProvider` (remote
providers), which asks for a JSON schema through ``response_format`` where litellm says the
model supports it.
"""
from __future__ import annotations

import os
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from shopfloor.llm.grammar import GrammarOptions, call_grammar
from shopfloor.plant.models import Decoding, Function
from shopfloor.registry import Registry

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")


@dataclass(frozen=True)
class Completion:
    """One model answer and what it cost."""

    text: str
    prompt_tokens: int
    completion_tokens: int
    latency_s: float
    cached_tokens: int = 0  # prompt tokens not evaluated again (KV cache / provider cache)
    model: str = ""
    constrained: bool = False  # decoded under a grammar / JSON schema
    finish_reason: str = "stop"


class Provider(Protocol):
    def complete(self, model: str, prompt_prefix: str, prompt_rest: str,
                 grammar_functions: Sequence[Function] | None, decoding: Decoding,
                 options: GrammarOptions) -> Completion:
        """Answer the prompt ``prompt_prefix + prompt_rest``; raise on model errors."""
        ...


PROVIDERS: Registry[Provider] = Registry("model provider")
DEFAULT_PROVIDER = "litellm"
FREE_FORM_STOPS = ["\nInput:", "\n\n\n"]


def provider_for(model: str) -> tuple[str, Provider]:
    """(provider name, provider) for a model string: its ``prefix/`` if registered, else litellm."""
    head = model.split("/", 1)[0] if "/" in model else ""
    name = head if head in PROVIDERS else DEFAULT_PROVIDER
    return name, PROVIDERS.get(name)


def _messages(prefix: str, rest: str) -> list[dict]:
    # The static prefix as the system message: providers (and the local model) cache it.
    msgs = [{"role": "system", "content": prefix}] if prefix else []
    return msgs + [{"role": "user", "content": rest}]


def _usage(resp) -> tuple[int, int, int]:
    usage = getattr(resp, "usage", None)
    details = getattr(usage, "prompt_tokens_details", None)
    return (getattr(usage, "prompt_tokens", 0) or 0, getattr(usage, "completion_tokens", 0) or 0,
            getattr(details, "cached_tokens", 0) or 0)


# --- the embedded model through litellm's custom provider hook ------------------------------

_register_lock = threading.Lock()


def register_litellm_local() -> None:
    """Make ``litellm.completion(model="local/<name>")`` reach the embedded model (idempotent)."""
    import litellm

    with _register_lock:
        entries = list(litellm.custom_provider_map or [])
        if not any(e.get("provider") == "local" for e in entries):
            entries.append({"provider": "local", "custom_handler": _local_llm()})
            litellm.custom_provider_map = entries


_LOCAL_LLM = None


def _local_llm():
    global _LOCAL_LLM
    if _LOCAL_LLM is None:
        from litellm import CustomLLM

        class LocalLLM(CustomLLM):
            """litellm custom provider ``local``: the system messages are the cached prefix."""

            def completion(self, model, messages, api_base=None, custom_prompt_dict=None, model_response=None,
                           print_verbose=None, encoding=None, api_key=None, logging_obj=None,
                           optional_params=None, acompletion=None, litellm_params=None, logger_fn=None,
                           headers=None, timeout=None, client=None):
                import litellm
                from litellm.types.utils import ModelResponse, PromptTokensDetailsWrapper

                from shopfloor.llm.local import local_model

                p = dict(optional_params or {})
                name = model.split("/", 1)[1] if model.startswith("local/") else model
                prefix = "".join(_content(m) for m in messages if m.get("role") == "system")
                rest = "".join(_content(m) for m in messages if m.get("role") != "system")
                stop = p.get("stop") or []
                limit = timeout if isinstance(timeout, (int, float)) else None
                result = local_model(name).complete(
                    prefix, rest, grammar=p.get("grammar"), temperature=float(p.get("temperature") or 0.0),
                    max_tokens=int(p.get("max_tokens") or p.get("max_completion_tokens") or 160),
                    seed=int(p.get("seed") or 0), stop=[stop] if isinstance(stop, str) else list(stop),
                    stop_on_json=bool(p.get("stop_on_json", False)), timeout_s=limit,
                )
                resp = model_response if model_response is not None else ModelResponse()
                resp.model = f"local/{name}"
                resp.choices[0].message.content = result.text
                resp.choices[0].finish_reason = result.finish_reason
                usage = litellm.Usage(prompt_tokens=result.prompt_tokens,
                                      completion_tokens=result.completion_tokens,
                                      total_tokens=result.prompt_tokens + result.completion_tokens,
                                      prompt_tokens_details=PromptTokensDetailsWrapper(
                                          cached_tokens=result.cached_tokens))
                setattr(resp, "usage", usage)
                return resp

        _LOCAL_LLM = LocalLLM()
    return _LOCAL_LLM


def _content(message: dict) -> str:
    c = message.get("content") or ""
    if isinstance(c, list):  # content parts
        return "".join(part.get("text", "") for part in c if isinstance(part, dict))
    return str(c)


class LocalProvider:
    """``local/<name>``: the embedded llama.cpp model, GBNF-constrained when asked."""

    def complete(self, model, prompt_prefix, prompt_rest, grammar_functions, decoding, options):
        import litellm

        register_litellm_local()
        kwargs = dict(temperature=decoding.temperature, max_tokens=decoding.max_tokens, seed=decoding.seed,
                      timeout=decoding.timeout_s)
        constrained = bool(decoding.grammar and grammar_functions)
        if constrained:
            grammar = call_grammar(grammar_functions, options)
            kwargs["grammar"] = grammar.gbnf()
            # Every token is at least one character: room for the longest answer means a
            # constrained answer is never cut off (short answers stop long before).
            kwargs["max_tokens"] = max(decoding.max_tokens, grammar.max_length() + 1)
        else:
            kwargs.update(stop=FREE_FORM_STOPS, stop_on_json=True)
        t0 = time.perf_counter()
        resp = litellm.completion(model=model, messages=_messages(prompt_prefix, prompt_rest), **kwargs)
        latency = time.perf_counter() - t0
        prompt, completion, cached = _usage(resp)
        return Completion(resp.choices[0].message.content or "", prompt, completion, latency, cached,
                          model, constrained, resp.choices[0].finish_reason or "stop")


class LiteLLMProvider:
    """Any litellm model string (``openai/...``, ``anthropic/...``, ``ollama/...``)."""

    def complete(self, model, prompt_prefix, prompt_rest, grammar_functions, decoding, options):
        import litellm

        kwargs = dict(model=model, messages=_messages(prompt_prefix, prompt_rest),
                      temperature=decoding.temperature, max_tokens=decoding.max_tokens,
                      timeout=decoding.timeout_s)
        constrained = False
        if decoding.grammar and grammar_functions:
            try:
                supported = litellm.supports_response_schema(model=model)
            except Exception:  # unknown model: litellm cannot tell
                supported = False
            if supported:
                kwargs["response_format"] = {"type": "json_schema", "json_schema": {
                    "name": "operator_decision", "schema": answer_schema(grammar_functions, options),
                    "strict": True}}
                constrained = True
        t0 = time.perf_counter()
        resp = litellm.completion(**kwargs)
        latency = time.perf_counter() - t0
        prompt, completion, cached = _usage(resp)
        return Completion(resp.choices[0].message.content or "", prompt, completion, latency, cached,
                          model, constrained, resp.choices[0].finish_reason or "stop")


def answer_schema(functions: Sequence[Function], options: GrammarOptions | None = None) -> dict:
    """JSON schema of an answer for providers with structured output (no regex: not portable)."""
    names = ", ".join(f.signature() for f in functions)
    return {
        "type": "object",
        "properties": {
            "reason": {"type": "string", "description": "A short reason."},
            "command": {"type": "string", "description": f"Exactly one call of: {names}"},
        },
        "required": ["reason", "command"],
        "additionalProperties": False,
    }


PROVIDERS.add("local", LocalProvider())
PROVIDERS.add(DEFAULT_PROVIDER, LiteLLMProvider())
