"""Provider resolution and the plumbing of complete()/decide() (no model weights needed)."""

from __future__ import annotations

import pytest

from shopfloor.llm import PROVIDERS, Completion, complete, decide, provider_for
from shopfloor.llm.grammar import GrammarOptions
from shopfloor.llm.litellm_env import load_litellm
from shopfloor.llm.local import LOCAL_MODELS
from shopfloor.llm.providers import LiteLLMProvider, LocalProvider, register_litellm_local
from shopfloor.llm.shapes import CallAnswer, FreeText, answer_schema
from shopfloor.plant.models import Decoding
from shopfloor.registry import UnknownName


@pytest.mark.parametrize(
    "model,name,kind",
    [
        ("local/gemma3-270m", "local", LocalProvider),
        ("openai/gpt-4o-mini", "litellm", LiteLLMProvider),
        ("anthropic/claude-3-5-haiku-latest", "litellm", LiteLLMProvider),
        ("gpt-4o", "litellm", LiteLLMProvider),
        ("ollama/llama3", "litellm", LiteLLMProvider),
    ],
)
def test_model_strings_resolve_to_providers(model, name, kind):
    got_name, provider = provider_for(model)
    assert got_name == name and isinstance(provider, kind)


def test_unknown_names_get_did_you_mean():
    with pytest.raises(UnknownName, match="Did you mean 'local'"):
        PROVIDERS.get("locl")
    with pytest.raises(UnknownName, match="Did you mean 'gemma3-270m'"):
        LOCAL_MODELS.get("gemma3-27m")


def test_lab_default_model_is_the_local_one(lab):
    assert provider_for(lab.plant.resolve_model("default"))[0] == "local"


class Scripted:
    """Answers from a list; records what it was asked."""

    def __init__(self, answers):
        self.answers = list(answers)
        self.calls = []

    def complete(self, model, prompt_prefix, prompt_rest, shape, decoding):
        self.calls.append((model, prompt_prefix, prompt_rest, shape, decoding))
        return Completion(self.answers.pop(0), 10, 5, 0.01, model=model)


@pytest.fixture
def scripted(monkeypatch):
    provider = Scripted(['{"reason": "ok", "command": "load()"}', '{"reason": "x", "command": "fly()"}'])
    monkeypatch.setitem(PROVIDERS._items, "scripted", provider)
    return provider


def test_complete_and_decide_go_through_the_registry(lab, scripted):
    fns = lab.plant.modules["robot"].functions
    d, c, err = decide(
        "scripted/any", "PREFIX", "REST [12:00:00] 42 s", fns, Decoding(), grammar=GrammarOptions(numbers="observed")
    )
    assert err is None and d.command == "load()" and c.model == "scripted/any"
    model, prefix, rest, shape, decoding = scripted.calls[0]
    assert (prefix, rest) == ("PREFIX", "REST [12:00:00] 42 s")
    assert isinstance(shape, CallAnswer) and shape.functions == tuple(fns)
    assert shape.options.observed == rest  # observed values are looked up in the dynamic part
    d, c, err = decide("scripted/any", "P", "R", fns)
    assert d is None and err.code == "unknown_function"


def test_free_form_passes_no_functions(scripted, lab):
    complete("scripted/m", "P", "R", None, Decoding(grammar=False))
    assert isinstance(scripted.calls[0][3], FreeText)


def test_answer_schema_names_every_function(lab):
    fns = lab.plant.modules["robot"].functions
    schema = answer_schema(fns)
    assert schema["required"] == ["reason", "command"]
    assert all(f.signature() in schema["properties"]["command"]["description"] for f in fns)


def test_litellm_knows_the_local_provider():
    litellm = load_litellm()
    register_litellm_local()
    register_litellm_local()
    assert [e["provider"] for e in litellm.custom_provider_map].count("local") == 1


def test_an_agents_command_branches_reach_the_local_model(monkeypatch, lab):
    """``decoding.command_branches`` (plant YAML) is passed to the embedded model per call; unset,
    the model's own setting (SHOPFLOOR_LOCAL_COMMAND_BRANCHES) applies."""
    import shopfloor.llm.providers as providers
    from shopfloor.llm.local import LocalResult

    seen: list = []

    class Fake:
        def complete(self, prefix, rest, **kw):
            seen.append(kw.get("command_branches", "missing"))
            return LocalResult('{"reason":"r", "command":"no_action()"}', 1, 1, 0, 0.0, "stop")

    monkeypatch.setattr(providers, "local_model", lambda name: Fake())
    fns = lab.plant.modules["robot"].functions
    for decoding in (Decoding(command_branches=3), Decoding()):
        LocalProvider().complete("local/gemma3-270m", "P", "R", CallAnswer(fns), decoding)
    assert seen == [3, None]
    with pytest.raises(ValueError):
        Decoding(command_branches=-1)
