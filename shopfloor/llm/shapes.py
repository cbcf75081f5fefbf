"""What an answer must be (its shape), and how each kind of provider is asked for it.

Every model call, an operator's decision, a manager's plan or a summary, goes through one
:class:`~shopfloor.llm.providers.Provider` with one of these shapes:

- :class:`CallAnswer` ``{"reason", "command"}`` with a valid call of the given functions
  (GBNF locally, a JSON schema remotely where supported),
- :class:`PlanAnswer` ``{"reason", "tasks": [{"module", "task"}, ...]}`` where each task is
  one of its module's capability wordings (:func:`plan_gbnf`),
- :class:`FreeText` (summaries, or any answer with decoding's ``grammar`` off).

A shape gives an :class:`Ask` per provider kind: the embedded model's constraint and limits
(:meth:`local`), and a remote model's JSON schema and message layout (:meth:`remote`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

from shopfloor.llm.capabilities import SLOT_PATTERN, SLOT_RULE, capability
from shopfloor.llm.grammar import GrammarOptions, call_grammar
from shopfloor.plant.models import Decoding, Function

#: Free-form answers stop at these (the next case of a few-shot prompt, a run of blank lines).
FREE_FORM_STOPS = ("\nInput:", "\n\n\n")
PLAN_TASK_CHARS = 200
PLAN_MAX_TASKS = 8
#: Tokens a plan may take on the embedded model: its longest grammatical answer fits.
PLAN_LOCAL_TOKENS = 120 + PLAN_MAX_TASKS * (PLAN_TASK_CHARS + 40)
#: Tokens a plan may take on a remote model.
PLAN_REMOTE_TOKENS = 1500


@dataclass(frozen=True)
class Ask:
    """How a provider asks its model for one answer."""

    max_tokens: int
    grammar: str | None = None  # local: GBNF the answer must follow
    schema: tuple[str, dict] | None = None  # remote: (name, JSON schema), where the model supports it
    stop: tuple[str, ...] = ()
    stop_on_json: bool = False  # local: end once the text holds a whole JSON object
    timeout: bool = True  # local: ``decoding.timeout_s`` ends generation
    one_message: bool = False  # remote: the whole prompt as one user message (else system + user)

    @property
    def constrained(self) -> bool:
        return self.grammar is not None


class AnswerShape(Protocol):
    def local(self, decoding: Decoding) -> Ask:
        """How the embedded model is asked."""
        ...

    def remote(self, decoding: Decoding) -> Ask:
        """How a litellm model is asked."""
        ...


@dataclass(frozen=True)
class FreeText:
    """Any text: stops at :data:`FREE_FORM_STOPS` or once it holds a JSON object (locally)."""

    def local(self, decoding: Decoding) -> Ask:
        return Ask(decoding.max_tokens, stop=FREE_FORM_STOPS, stop_on_json=True)

    def remote(self, decoding: Decoding) -> Ask:
        return Ask(decoding.max_tokens)


@dataclass(frozen=True)
class CallAnswer:
    """``{"reason", "command"}`` with a call of ``functions`` (free text when ``decoding.grammar`` is off)."""

    functions: tuple[Function, ...]
    options: GrammarOptions = field(default_factory=GrammarOptions)

    def local(self, decoding: Decoding) -> Ask:
        if not decoding.grammar:
            return FreeText().local(decoding)
        grammar = call_grammar(self.functions, self.options)
        # Every token is at least one character: room for the longest answer means a
        # constrained answer is never cut off (short answers stop long before).
        return Ask(max(decoding.max_tokens, grammar.max_length() + 1), grammar=grammar.gbnf())

    def remote(self, decoding: Decoding) -> Ask:
        if not decoding.grammar:
            return FreeText().remote(decoding)
        return Ask(decoding.max_tokens, schema=("operator_decision", answer_schema(self.functions, self.options)))


@dataclass(frozen=True)
class PlanAnswer:
    """A plan for the modules of ``capabilities`` (module id → its capability templates)."""

    capabilities: dict[str, list[str]]

    def local(self, decoding: Decoding) -> Ask:
        # The plan grammar, or free-form up to the first whole JSON object; no time limit.
        constrained = decoding.grammar and bool(self.capabilities)
        return Ask(
            max(decoding.max_tokens, PLAN_LOCAL_TOKENS),
            grammar=plan_gbnf(self.capabilities) if constrained else None,
            stop_on_json=not constrained,
            timeout=False,
        )

    def remote(self, decoding: Decoding) -> Ask:
        return Ask(
            max(decoding.max_tokens, PLAN_REMOTE_TOKENS),
            schema=("plan", PLAN_SCHEMA) if decoding.grammar else None,
            one_message=True,
        )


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


def plan_gbnf(capabilities: dict[str, list[str]], max_tasks: int = PLAN_MAX_TASKS) -> str:
    """GBNF of ``{"reason": "...", "tasks": [{"module": "<id>", "task": "..."}, ...]}`` where each
    task is one of its module's capability templates (modules without any take free text)."""
    rules, tasks = [], []
    for i, (mid, caps) in enumerate(capabilities.items()):
        body = " | ".join(f"({capability(c).gbnf()})" for c in caps) if caps else "text"
        rules.append(f"task{i} ::= " + r'"{\"module\": \"' + mid + r'\", \"task\": \"" (' + body + r') "\"}"')
        tasks.append(f"task{i}")
    return "\n".join(
        [
            r'root ::= "{\"reason\": \"" text80 "\", \"tasks\": [" task (", " task)'
            + f"{{0,{max_tasks - 1}}}"
            + ' "]}"',
            "task ::= " + " | ".join(tasks),
            *rules,
            r'char ::= [^"\\\n]',
            f"{SLOT_RULE} ::= {SLOT_PATTERN}",
            f"text ::= char{{1,{PLAN_TASK_CHARS}}}",
            "text80 ::= char{0,80}",
        ]
    )


PLAN_SCHEMA = {
    "type": "object",
    "properties": {
        "reason": {"type": "string"},
        "tasks": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {"module": {"type": "string"}, "task": {"type": "string"}},
                "required": ["module", "task"],
                "additionalProperties": False,
            },
        },
    },
    "required": ["reason", "tasks"],
    "additionalProperties": False,
}
