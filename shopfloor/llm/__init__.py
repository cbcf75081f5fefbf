"""The model layer agents call: providers, the embedded model, grammars, answer parsing.

- :func:`complete` ``(model, prompt_prefix, prompt_rest, grammar_functions, decoding) -> Completion``
- :func:`decide` — the same, parsed and validated into a :class:`BoundAnswer`
- :func:`parse_answer` / :func:`parse_decision` — ``{"reason", "command"}`` with precise errors
- :func:`call_grammar` — the grammar of valid answers for a module's functions
- :data:`PROVIDERS` (``local``, ``litellm``) and :data:`LOCAL_MODELS` (``gemma3-270m``)
- answer shapes (:mod:`shopfloor.llm.shapes`): a call, a plan, free text; :func:`plan_gbnf`
- :func:`set_verbose` — show llama.cpp's own log (``SHOPFLOOR_VERBOSE=1``); :func:`load_litellm`
"""

from shopfloor.llm.answer import Answer, AnswerError, BoundAnswer, parse_answer, parse_decision, parse_json_object
from shopfloor.llm.api import complete, decide
from shopfloor.llm.grammar import Grammar, GrammarError, GrammarOptions, call_grammar
from shopfloor.llm.litellm_env import load_litellm
from shopfloor.llm.local import LOCAL_MODELS, LocalModel, LocalModelError, local_model, set_verbose
from shopfloor.llm.providers import PROVIDERS, Completion, Provider, provider_for, register_litellm_local
from shopfloor.llm.shapes import AnswerShape, CallAnswer, FreeText, PlanAnswer, plan_gbnf

__all__ = [
    "Answer",
    "AnswerError",
    "BoundAnswer",
    "parse_answer",
    "parse_decision",
    "parse_json_object",
    "complete",
    "decide",
    "Grammar",
    "GrammarError",
    "GrammarOptions",
    "call_grammar",
    "LOCAL_MODELS",
    "LocalModel",
    "LocalModelError",
    "local_model",
    "PROVIDERS",
    "Completion",
    "Provider",
    "provider_for",
    "register_litellm_local",
    "load_litellm",
    "set_verbose",
    "AnswerShape",
    "CallAnswer",
    "FreeText",
    "PlanAnswer",
    "plan_gbnf",
]
