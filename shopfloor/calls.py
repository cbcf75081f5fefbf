"""Function calls as text: parse (with ``ast``, never ``eval``), validate, canonicalise.

``parse_call("belt_run('forward', 13)")`` gives a :class:`Call`;
``bind_call(call, functions)`` checks it against a module's declared functions and gives
a :class:`BoundCall` whose :meth:`~BoundCall.canonical` text is the one form used for
logging and for equality (quote style, spacing, ``13`` vs ``13.0`` and positional vs
keyword arguments do not matter).
"""

from __future__ import annotations

import ast
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from shopfloor.plant.models import Function, Param
from shopfloor.registry import did_you_mean

MAX_CALL_CHARS = 2000
Value = str | int | float | bool | None


class CallError(ValueError):
    """A call that must not be executed. ``code`` names the kind of problem."""

    def __init__(self, code: str, message: str):
        self.code = code
        super().__init__(message)


@dataclass(frozen=True)
class Call:
    name: str
    args: tuple[Value, ...] = ()
    kwargs: tuple[tuple[str, Value], ...] = ()

    def text(self) -> str:
        parts = [format_value(v) for v in self.args] + [f"{k}={format_value(v)}" for k, v in self.kwargs]
        return f"{self.name}({', '.join(parts)})"


@dataclass(frozen=True)
class BoundCall:
    """A call checked against its function: arguments by parameter name, typed."""

    function: Function
    arguments: tuple[tuple[str, Value], ...]

    @property
    def name(self) -> str:
        return self.function.name

    def as_dict(self) -> dict[str, Value]:
        return dict(self.arguments)

    def canonical(self) -> str:
        if self.function.call_style == "keyword":
            parts = [f"{k}={format_value(v)}" for k, v in self.arguments]
        else:
            parts = [format_value(v) for _, v in self.arguments]
        return f"{self.name}({', '.join(parts)})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, BoundCall) and self.canonical() == other.canonical()

    def __hash__(self) -> int:
        return hash(self.canonical())


def format_value(v: Value) -> str:
    """A value as a call argument writes it (integral floats as integers, strings quoted)."""
    if isinstance(v, float) and math.isfinite(v) and v.is_integer():
        return str(int(v))
    if isinstance(v, str):
        return "'" + v.replace("\\", "\\\\").replace("'", "\\'") + "'"
    return repr(v)


def _literal(node: ast.AST) -> Value:
    if isinstance(node, ast.Constant) and (node.value is None or isinstance(node.value, (str, int, float, bool))):
        if isinstance(node.value, float) and not math.isfinite(node.value):
            raise CallError("syntax", "arguments must be finite numbers")
        return node.value
    if (
        isinstance(node, ast.UnaryOp)
        and isinstance(node.op, (ast.USub, ast.UAdd))
        and isinstance(node.operand, ast.Constant)
        and type(node.operand.value) in (int, float)
    ):
        v = node.operand.value
        return -v if isinstance(node.op, ast.USub) else v
    raise CallError(
        "syntax", f"arguments must be literal strings, numbers or booleans, not {type(node).__name__} expressions"
    )


def parse_call(text: object) -> Call:
    """Parse one call such as ``name('a', 2, k=3)``. Raises :class:`CallError`, nothing else."""
    if not isinstance(text, str):
        raise CallError("syntax", f"a call must be a string, got {type(text).__name__}")
    src = text.strip()
    while src.endswith((".", ";")):  # log lines end calls with a full stop
        src = src[:-1].rstrip()
    if not src:
        raise CallError("syntax", "empty command; expected a call such as name(...)")
    if len(src) > MAX_CALL_CHARS:
        raise CallError("syntax", f"command is {len(src)} characters long; at most {MAX_CALL_CHARS}")
    try:
        tree = ast.parse(src, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        raise CallError("syntax", f"not a function call: {getattr(exc, 'msg', None) or exc}") from None
    node = tree.body
    if not isinstance(node, ast.Call) or not isinstance(node.func, ast.Name):
        raise CallError("syntax", "expected exactly one call of a plain function name, such as name(...)")
    if any(isinstance(a, ast.Starred) for a in node.args) or any(k.arg is None for k in node.keywords):
        raise CallError("syntax", "*args and **kwargs are not allowed")
    args = tuple(_literal(a) for a in node.args)
    kwargs = tuple((k.arg, _literal(k.value)) for k in node.keywords)
    return Call(node.func.id, args, kwargs)


def _coerce(fn: Function, p: Param, v: Value) -> Value:
    where = f"{fn.name}(): parameter {p.name!r}"
    if p.type == "string":
        if not isinstance(v, str):
            raise CallError("type", f"{where} must be a string, got {format_value(v)}")
        if len(v) > p.max_length:
            raise CallError("range", f"{where} is {len(v)} characters; at most {p.max_length}")
    elif p.type in ("float", "int"):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise CallError("type", f"{where} must be a number, got {format_value(v)}")
        if p.type == "int":
            if isinstance(v, float) and not v.is_integer():
                raise CallError("type", f"{where} must be a whole number, got {format_value(v)}")
            v = int(v)
        else:
            v = float(v)
        if p.min is not None and v < p.min:
            raise CallError("range", f"{where} is {format_value(v)}, below the minimum {format_value(p.min)}")
        if p.max is not None and v > p.max:
            raise CallError("range", f"{where} is {format_value(v)}, above the maximum {format_value(p.max)}")
    elif p.type == "bool":
        if not isinstance(v, bool):
            raise CallError("type", f"{where} must be True or False, got {format_value(v)}")
    if p.enum is not None and v not in p.enum:
        choices = ", ".join(format_value(e) for e in p.enum)
        raise CallError(
            "enum",
            f"{where} is {format_value(v)}; acceptable values: {choices}."
            f"{did_you_mean(str(v), [str(e) for e in p.enum])}",
        )
    return v


def bind_call(call: Call, functions: Mapping[str, Function]) -> BoundCall:
    """Check ``call`` against the declared ``functions``; raise :class:`CallError` if invalid."""
    fn = functions.get(call.name)
    if fn is None:
        raise CallError(
            "unknown_function",
            f"unknown function {call.name!r}."
            f"{did_you_mean(call.name, list(functions))} "
            f"This module's functions: {', '.join(functions)}",
        )
    params = fn.params
    if len(call.args) > len(params):
        raise CallError("arity", f"{fn.signature()} takes {len(params)} argument(s), {len(call.args)} given")
    values: dict[str, Value] = {}
    for p, v in zip(params, call.args):
        values[p.name] = v
    for k, v in call.kwargs:
        if fn.param(k) is None:
            raise CallError(
                "arity", f"{fn.signature()} has no parameter {k!r}.{did_you_mean(k, [p.name for p in params])}"
            )
        if k in values:
            raise CallError("arity", f"{fn.signature()}: parameter {k!r} given twice")
        values[k] = v
    missing = [p.name for p in params if p.required and p.name not in values]
    if missing:
        raise CallError("arity", f"{fn.signature()}: missing argument(s) {', '.join(missing)}")
    bound = tuple((p.name, _coerce(fn, p, values[p.name])) for p in params if p.name in values)
    return BoundCall(fn, bound)


def parse_and_bind(text: object, functions: Mapping[str, Function]) -> BoundCall:
    return bind_call(parse_call(text), functions)


def canonical_text(text: str, functions: Mapping[str, Function] | None = None) -> str:
    """Canonical text of a call; without (or outside) ``functions``, a normalised spelling."""
    call = parse_call(text)
    if functions is not None and call.name in functions:
        try:
            return bind_call(call, functions).canonical()
        except CallError:
            pass
    return call.text()


def calls_equal(a: str, b: str, functions: Mapping[str, Function] | None = None) -> bool:
    """Strict equality of two call texts on their canonical form (False if either is invalid)."""
    try:
        return canonical_text(a, functions) == canonical_text(b, functions)
    except CallError:
        return False


def free_text_params(fn: Function) -> set[str]:
    return {p.name for p in fn.params if p.free_text}


def calls_match_lenient(a: str, b: str, functions: Mapping[str, Function]) -> bool:
    """Same function and the same value for every parameter except free-text ones."""
    try:
        ca, cb = parse_and_bind(a, functions), parse_and_bind(b, functions)
    except CallError:
        return False
    if ca.name != cb.name:
        return False
    free = free_text_params(ca.function)
    da, db = ca.as_dict(), cb.as_dict()
    return all(da.get(k) == db.get(k) for k in set(da) | set(db) if k not in free)


def as_python(v: Any) -> str:
    return format_value(v)
