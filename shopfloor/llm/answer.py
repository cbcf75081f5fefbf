"""Reading a model's answer ``{"reason": "...", "command": "name(...)"}``.

:func:`parse_json_object` gives the answer's first JSON object (plans are read with it too),
:func:`parse_answer` its two strings, each raising :class:`AnswerError` saying what was
expected, what was found and where (line and column for malformed JSON);
:func:`parse_decision` also binds the command to the module's functions. This is the one
reader of model answers: the agents, evaluation and dataset generation all use it.
Models may wrap the object in a code fence or add text after it: the first JSON object
of the answer is read and the rest ignored.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass

from shopfloor.calls import BoundCall, CallError, parse_and_bind
from shopfloor.plant.models import Function

MAX_ANSWER_CHARS = 8000
EXPECTED = '{"reason": "...", "command": "function(...)"}'


class AnswerError(ValueError):
    """An answer that yields no valid call. ``code``: empty, not_json, missing_key,
    wrong_type, too_long, or a :class:`~shopfloor.calls.CallError` code (syntax,
    unknown_function, arity, type, enum, range)."""

    def __init__(self, code: str, message: str):
        self.code = code
        super().__init__(message)


@dataclass(frozen=True)
class Answer:
    reason: str
    command: str


@dataclass(frozen=True)
class BoundAnswer:
    """An answer whose command is bound to a module's functions (a valid call)."""

    reason: str
    call: BoundCall

    @property
    def command(self) -> str:
        return self.call.canonical()


def _snippet(text: str, at: int, width: int = 30) -> str:
    lo, hi = max(0, at - width), min(len(text), at + width)
    return ("…" if lo else "") + text[lo:hi] + ("…" if hi < len(text) else "")


_FENCE = re.compile(r"```[a-zA-Z]*\n?")


def parse_json_object(text: object, expected: str = EXPECTED) -> dict:
    """The first JSON object of an answer (code fences and surrounding prose ignored);
    raise :class:`AnswerError` naming ``expected`` (the layout the caller wants)."""
    if not isinstance(text, str):
        raise AnswerError("wrong_type", f"the answer must be text, got {type(text).__name__}")
    if len(text) > MAX_ANSWER_CHARS:
        raise AnswerError("too_long", f"the answer is {len(text)} characters long; at most {MAX_ANSWER_CHARS}")
    body = _FENCE.sub("", text)
    if not body.strip():
        raise AnswerError("empty", f"the answer is empty; expected a JSON object {expected}")
    start = body.find("{")
    if start < 0:
        raise AnswerError(
            "not_json", f"expected a JSON object {expected}; the answer has no '{{': {_snippet(body.strip(), 0)!r}"
        )
    try:
        obj, _ = json.JSONDecoder().raw_decode(body, start)
    except json.JSONDecodeError as exc:
        line = body.count("\n", 0, exc.pos) + 1
        col = exc.pos - (body.rfind("\n", 0, exc.pos) + 1) + 1
        raise AnswerError(
            "not_json",
            f"invalid JSON at line {line} column {col}: {exc.msg}; near "
            f"{_snippet(body, exc.pos)!r}; expected {expected}",
        ) from None
    if not isinstance(obj, dict):  # pragma: no cover - raw_decode at '{' gives a dict
        raise AnswerError("not_json", f"expected a JSON object {expected}")
    return obj


def parse_answer(text: object) -> Answer:
    """The reason and command of an answer; raise :class:`AnswerError` if there are none."""
    obj = parse_json_object(text)
    if "command" not in obj:
        keys = ", ".join(repr(k) for k in obj) or "none"
        raise AnswerError("missing_key", f'the JSON object has no "command" key (keys: {keys}); expected {EXPECTED}')
    command = obj["command"]
    if not isinstance(command, str):
        raise AnswerError(
            "wrong_type",
            f'"command" must be a string such as "name(...)", got {type(command).__name__} {json.dumps(command)[:80]}',
        )
    if not command.strip():
        raise AnswerError("empty", '"command" is empty; expected a call such as "name(...)"')
    reason = obj.get("reason", "")
    if not isinstance(reason, str):
        raise AnswerError("wrong_type", f'"reason" must be a string, got {type(reason).__name__}')
    return Answer(reason.strip(), command.strip())


def parse_decision(text: object, functions: Mapping[str, Function]) -> BoundAnswer:
    """The answer's reason and its command bound to ``functions`` (a module's function_map)."""
    answer = parse_answer(text)
    try:
        call = parse_and_bind(answer.command, functions)
    except CallError as exc:
        raise AnswerError(exc.code, f"command {answer.command[:200]!r} rejected: {exc}") from None
    return BoundAnswer(answer.reason, call)


def answer_fields(text: object) -> tuple[str | None, str | None]:
    """What evaluation reads from an answer without binding it: ``(reason, command)`` of its
    first JSON object (``command`` None when missing or not a string), ``(None, None)`` when
    there is no JSON object."""
    try:
        obj = parse_json_object(text)
    except AnswerError:
        return None, None
    command = obj.get("command")
    return str(obj.get("reason", "")), command if isinstance(command, str) else None
