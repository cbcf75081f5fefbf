"""Reading a model's answer: ``{"reason": ..., "command": ...}`` into a validated call."""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any

from shopfloor.calls import BoundCall, CallError, parse_and_bind
from shopfloor.plant.models import Function

MAX_ANSWER_CHARS = 8000


class AnswerError(ValueError):
    def __init__(self, code: str, message: str):
        self.code = code
        super().__init__(message)


@dataclass
class Answer:
    reason: str
    command: str
    call: BoundCall


def _first_json_object(text: str) -> Any:
    """The first complete JSON object in ``text`` (models may wrap it in prose or fences)."""
    start = text.find("{")
    while start != -1:
        try:
            obj, _ = json.JSONDecoder().raw_decode(text[start:])
            return obj
        except json.JSONDecodeError:
            start = text.find("{", start + 1)
    raise AnswerError("json", "the answer holds no JSON object; expected "
                              '{"reason": "...", "command": "function(...)"}')


def parse_json_answer(text: str) -> dict:
    if not isinstance(text, str):
        raise AnswerError("json", f"the answer is not text but {type(text).__name__}")
    if len(text) > MAX_ANSWER_CHARS:
        raise AnswerError("json", f"the answer is {len(text)} characters long; at most {MAX_ANSWER_CHARS}")
    obj = _first_json_object(re.sub(r"```(?:json)?", "", text))
    if not isinstance(obj, dict):
        raise AnswerError("json", "the answer must be a JSON object")
    return obj


def parse_answer(text: str, functions: dict[str, Function]) -> Answer:
    """Parse and validate an operator answer; raise :class:`AnswerError` with a precise message."""
    obj = parse_json_answer(text)
    command = obj.get("command")
    if not isinstance(command, str) or not command.strip():
        raise AnswerError("json", 'the answer has no "command" string')
    reason = obj.get("reason", "")
    if not isinstance(reason, str):
        reason = json.dumps(reason)[:500]
    try:
        call = parse_and_bind(command, functions)
    except CallError as exc:
        raise AnswerError(exc.code, f"command {command[:200]!r} rejected: {exc}") from None
    return Answer(reason.strip()[:500], command, call)
