"""Model providers: how a model string is answered, chosen through the :data:`PROVIDERS` registry.

Every model call takes one path: :func:`provider_for` gives the provider of a model
string, and its ``complete(model, prefix, rest, shape, decoding)`` answers the prompt in
the :mod:`~shopfloor.llm.shapes` shape asked for (a call, a plan, free text).
``local/<name>`` runs the embedded model (:class:`LocalProvider`: the
:class:`~shopfloor.llm.local.LocalModel` directly, GBNF-constrained); any other string goes
to :class:`LiteLLMProvider` (remote providers), which asks for a JSON schema through
``response_format`` where litellm says the model supports it.

:func:`register_litellm_local` also makes plain ``litellm.completion(model="local/gemma3-270m",
...)`` reach the embedded model (a GBNF grammar travels as the ``grammar`` parameter), for
code that speaks litellm; the agents do not go that way.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Protocol

from shopfloor.llm.litellm_env import load_litellm
from shopfloor.llm.local import local_model
from shopfloor.llm.shapes import AnswerShape
from shopfloor.plant.models import Decoding
from shopfloor.registry import Registry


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
    def complete(
        self, model: str, prompt_prefix: str, prompt_rest: str, shape: AnswerShape, decoding: Decoding
    ) -> Completion:
        """Answer the prompt ``prompt_prefix + prompt_rest`` in ``shape``; raise on model errors."""
        ...


PROVIDERS: Registry[Provider] = Registry("model provider")
DEFAULT_PROVIDER = "litellm"


def provider_for(model: str) -> tuple[str, Provider]:
    """(provider name, provider) for a model string: its ``prefix/`` if registered, else litellm."""
    head = model.split("/", 1)[0] if "/" in model else ""
    name = head if head in PROVIDERS else DEFAULT_PROVIDER
    return name, PROVIDERS.get(name)


def _messages(prefix: str, rest: str) -> list[dict]:
    # The static prefix as the system message: providers cache it.
    msgs = [{"role": "system", "content": prefix}] if prefix else []
    return msgs + [{"role": "user", "content": rest}]


def _usage(resp) -> tuple[int, int, int]:
    usage = getattr(resp, "usage", None)
    details = getattr(usage, "prompt_tokens_details", None)
    return (
        getattr(usage, "prompt_tokens", 0) or 0,
        getattr(usage, "completion_tokens", 0) or 0,
        getattr(details, "cached_tokens", 0) or 0,
    )


class LocalProvider:
    """``local/<name>``: the embedded llama.cpp model, GBNF-constrained when the shape says so."""

    def complete(self, model, prompt_prefix, prompt_rest, shape, decoding):
        ask = shape.local(decoding)
        name = model.split("/", 1)[1] if model.startswith("local/") else model
        t0 = time.perf_counter()
        result = local_model(name).complete(
            prompt_prefix,
            prompt_rest,
            grammar=ask.grammar,
            temperature=float(decoding.temperature),
            max_tokens=int(ask.max_tokens),
            seed=int(decoding.seed),
            stop=list(ask.stop),
            stop_on_json=ask.stop_on_json,
            timeout_s=decoding.timeout_s if ask.timeout else None,
            command_branches=decoding.command_branches,
        )
        latency = time.perf_counter() - t0
        return Completion(
            result.text,
            result.prompt_tokens,
            result.completion_tokens,
            latency,
            result.cached_tokens,
            model,
            ask.constrained,
            result.finish_reason or "stop",
        )


class LiteLLMProvider:
    """Any litellm model string (``openai/...``, ``anthropic/...``, ``ollama/...``)."""

    def complete(self, model, prompt_prefix, prompt_rest, shape, decoding):
        litellm = load_litellm()
        ask = shape.remote(decoding)
        messages = (
            [{"role": "user", "content": prompt_prefix + prompt_rest}]
            if ask.one_message
            else _messages(prompt_prefix, prompt_rest)
        )
        kwargs = dict(
            model=model,
            messages=messages,
            temperature=decoding.temperature,
            max_tokens=ask.max_tokens,
            timeout=decoding.timeout_s,
        )
        constrained = False
        if ask.schema is not None:
            try:
                supported = litellm.supports_response_schema(model=model)
            except Exception:  # unknown model: litellm cannot tell
                supported = False
            if supported:
                name, schema = ask.schema
                kwargs["response_format"] = {
                    "type": "json_schema",
                    "json_schema": {"name": name, "schema": schema, "strict": True},
                }
                constrained = True
        t0 = time.perf_counter()
        resp = litellm.completion(**kwargs)
        latency = time.perf_counter() - t0
        prompt, completion, cached = _usage(resp)
        return Completion(
            resp.choices[0].message.content or "",
            prompt,
            completion,
            latency,
            cached,
            model,
            constrained,
            resp.choices[0].finish_reason or "stop",
        )


# --- the embedded model through litellm's custom provider hook ------------------------------

_register_lock = threading.Lock()


def register_litellm_local() -> None:
    """Make ``litellm.completion(model="local/<name>")`` reach the embedded model (idempotent)."""
    litellm = load_litellm()

    with _register_lock:
        entries = list(litellm.custom_provider_map or [])
        if not any(e.get("provider") == "local" for e in entries):
            entries.append({"provider": "local", "custom_handler": _local_llm()})
            litellm.custom_provider_map = entries


_LOCAL_LLM = None


def _local_llm():
    global _LOCAL_LLM
    if _LOCAL_LLM is None:
        litellm = load_litellm()

        class LocalLLM(litellm.CustomLLM):
            """litellm custom provider ``local``: the system messages are the cached prefix."""

            def completion(
                self,
                model,
                messages,
                api_base=None,
                custom_prompt_dict=None,
                model_response=None,
                print_verbose=None,
                encoding=None,
                api_key=None,
                logging_obj=None,
                optional_params=None,
                acompletion=None,
                litellm_params=None,
                logger_fn=None,
                headers=None,
                timeout=None,
                client=None,
            ):
                from litellm.types.utils import ModelResponse, PromptTokensDetailsWrapper

                p = dict(optional_params or {})
                name = model.split("/", 1)[1] if model.startswith("local/") else model
                prefix = "".join(_content(m) for m in messages if m.get("role") == "system")
                rest = "".join(_content(m) for m in messages if m.get("role") != "system")
                stop = p.get("stop") or []
                limit = timeout if isinstance(timeout, (int, float)) else None
                result = local_model(name).complete(
                    prefix,
                    rest,
                    grammar=p.get("grammar"),
                    temperature=float(p.get("temperature") or 0.0),
                    max_tokens=int(p.get("max_tokens") or p.get("max_completion_tokens") or 160),
                    seed=int(p.get("seed") or 0),
                    stop=[stop] if isinstance(stop, str) else list(stop),
                    stop_on_json=bool(p.get("stop_on_json", False)),
                    timeout_s=limit,
                )
                resp = model_response if model_response is not None else ModelResponse()
                resp.model = f"local/{name}"
                resp.choices[0].message.content = result.text
                resp.choices[0].finish_reason = result.finish_reason
                usage = litellm.Usage(
                    prompt_tokens=result.prompt_tokens,
                    completion_tokens=result.completion_tokens,
                    total_tokens=result.prompt_tokens + result.completion_tokens,
                    prompt_tokens_details=PromptTokensDetailsWrapper(cached_tokens=result.cached_tokens),
                )
                resp.usage = usage
                return resp

        _LOCAL_LLM = LocalLLM()
    return _LOCAL_LLM


def _content(message: dict) -> str:
    c = message.get("content") or ""
    if isinstance(c, list):  # content parts
        return "".join(part.get("text", "") for part in c if isinstance(part, dict))
    return str(c)


PROVIDERS.add("local", LocalProvider())
PROVIDERS.add(DEFAULT_PROVIDER, LiteLLMProvider())
