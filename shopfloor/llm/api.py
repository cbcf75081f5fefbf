"""What agents call: :func:`complete` (text) and :func:`decide` (a validated call)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from shopfloor.llm.answer import AnswerError, BoundAnswer, parse_decision
from shopfloor.llm.grammar import GrammarOptions
from shopfloor.llm.providers import Completion, provider_for
from shopfloor.llm.shapes import AnswerShape, CallAnswer, FreeText
from shopfloor.plant.models import Decoding, Function


def call_shape(
    functions: Sequence[Function] | None, grammar: GrammarOptions | None = None, observed: str = ""
) -> AnswerShape:
    """The shape of an operator's answer: a call of ``functions`` (free text without any).
    Observed values (``GrammarOptions.numbers/strings == "observed"``) are looked up in ``observed``."""
    if not functions:
        return FreeText()
    options = grammar or GrammarOptions()
    if options.numbers == "observed" or options.strings == "observed":
        options = replace(options, observed=observed)
    return CallAnswer(tuple(functions), options)


def complete(
    model: str,
    prompt_prefix: str,
    prompt_rest: str,
    grammar_functions: Sequence[Function] | None = None,
    decoding: Decoding | None = None,
    *,
    grammar: GrammarOptions | None = None,
) -> Completion:
    """Answer ``prompt_prefix + prompt_rest`` with ``model`` (a litellm model string).

    ``prompt_prefix`` is the static part (kept in the local model's KV cache, sent as the
    system message to remote ones). With ``decoding.grammar`` and ``grammar_functions``
    the answer is constrained to ``{"reason", "command"}`` with a valid call of one of
    them (GBNF locally, JSON schema remotely where supported); ``grammar`` tunes the local
    constraint (observed values are looked up in ``prompt_rest``)."""
    _, provider = provider_for(model)
    return provider.complete(
        model, prompt_prefix, prompt_rest, call_shape(grammar_functions, grammar, prompt_rest), decoding or Decoding()
    )


def decide(
    model: str,
    prompt_prefix: str,
    prompt_rest: str,
    functions: Sequence[Function],
    decoding: Decoding | None = None,
    *,
    grammar: GrammarOptions | None = None,
) -> tuple[BoundAnswer | None, Completion, AnswerError | None]:
    """One decision: (the validated call or None, the completion, the error if it is invalid)."""
    completion = complete(model, prompt_prefix, prompt_rest, functions, decoding, grammar=grammar)
    try:
        return parse_decision(completion.text, {f.name: f for f in functions}), completion, None
    except AnswerError as exc:
        return None, completion, exc
