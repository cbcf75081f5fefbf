"""Grammars for constrained decoding, generated from a module's function schema.

:func:`call_grammar` builds a small grammar (an AST of literals, character sets,
sequences, alternatives and bounded repeats) whose language is exactly the answers::

    {"reason":"<1..reason_max chars>", "command":"<call>"}

where ``<call>`` is the canonical text (see :meth:`shopfloor.calls.BoundCall.canonical`)
of a call of one of the given functions with valid arguments: enum values as
alternatives, numbers in the declared range (or only typical / observed values, see
:class:`GrammarOptions`), strings single-quoted, bounded and free of quotes and
backslashes (so no escaping is ever needed, in JSON or in Python), keyword arguments for
``call_style: keyword``.

The same AST renders to GBNF for llama.cpp (:meth:`Grammar.gbnf`), to a Python regex
(:meth:`Grammar.matches`, for tests and for checking remote answers) and samples random
members (:meth:`Grammar.sample`), so tests can check that everything the grammar allows
passes :func:`shopfloor.calls.parse_and_bind`.
"""

from __future__ import annotations

import functools
import itertools
import json
import math
import random
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

from shopfloor.calls import CallError, as_python, parse_and_bind
from shopfloor.plant.models import Function, Param

# --- the grammar AST -------------------------------------------------------------------


@dataclass(frozen=True)
class Lit:
    text: str


@dataclass(frozen=True)
class CharSet:
    """A character class: ``ranges`` of inclusive (first, last) characters, or all but them."""

    ranges: tuple[tuple[str, str], ...]
    negated: bool = False

    def contains(self, ch: str) -> bool:
        inside = any(a <= ch <= b for a, b in self.ranges)
        return inside != self.negated


@dataclass(frozen=True)
class Seq:
    items: tuple[Node, ...]


@dataclass(frozen=True)
class Alt:
    options: tuple[Node, ...]


@dataclass(frozen=True)
class Repeat:
    item: Node
    lo: int
    hi: int


@dataclass(frozen=True)
class Ref:
    name: str


Node = Lit | CharSet | Seq | Alt | Repeat | Ref


def seq(*items: Node) -> Node:
    flat: list[Node] = []
    for it in items:
        if isinstance(it, Seq):
            flat.extend(it.items)
        elif isinstance(it, Lit) and flat and isinstance(flat[-1], Lit):
            flat[-1] = Lit(flat[-1].text + it.text)
        elif not (isinstance(it, Lit) and it.text == ""):
            flat.append(it)
    if len(flat) == 1:
        return flat[0]
    return Seq(tuple(flat))


def alt(options: Iterable[Node]) -> Node:
    out: list[Node] = []
    for o in options:
        if o not in out:
            out.append(o)
    if not out:
        raise ValueError("an alternative needs at least one option")
    return out[0] if len(out) == 1 else Alt(tuple(out))


class GrammarError(ValueError):
    """A grammar that llama.cpp (or this module) cannot use."""


_RULE_NAME = re.compile(r"^[a-z][a-z0-9-]*$")


def _gbnf_char(ch: str) -> str:
    code = ord(ch)
    if ch in '\\"]-^[' or code < 0x20 or code == 0x7F:
        return f"\\x{code:02X}" if code < 0x100 else f"\\u{code:04X}"
    return ch


def gbnf_literal(text: str) -> str:
    """``text`` as a GBNF string literal (quote, backslash and control characters escaped)."""
    out = []
    for ch in text:
        if ch == "\\":
            out.append("\\\\")
        elif ch == '"':
            out.append('\\"')
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\x{ord(ch):02X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _re_char(ch: str) -> str:
    code = ord(ch)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


# Characters random samples draw from for negated sets (printable ASCII and a few others).
_SAMPLE_POOL = [chr(c) for c in range(0x20, 0x7F)] + list("éü«»°–€ß")


@dataclass
class Grammar:
    """Named rules; ``root`` is the start rule."""

    rules: dict[str, Node]

    def __post_init__(self) -> None:
        for name in self.rules:
            if not _RULE_NAME.match(name):
                raise GrammarError(f"rule name {name!r} must match {_RULE_NAME.pattern}")
        if "root" not in self.rules:
            raise GrammarError("a grammar needs a 'root' rule")
        for name, node in self.rules.items():
            for ref in _refs(node):
                if ref not in self.rules:
                    raise GrammarError(f"rule {name!r} refers to undefined rule {ref!r}")

    # --- GBNF ---------------------------------------------------------------------
    def gbnf(self) -> str:
        return "\n".join(f"{name} ::= {self._gbnf(node, top=True)}" for name, node in self.rules.items()) + "\n"

    def _gbnf(self, node: Node, top: bool = False) -> str:
        if isinstance(node, Lit):
            return gbnf_literal(node.text)
        if isinstance(node, CharSet):
            body = "".join(_gbnf_char(a) if a == b else f"{_gbnf_char(a)}-{_gbnf_char(b)}" for a, b in node.ranges)
            return f"[{'^' if node.negated else ''}{body}]"
        if isinstance(node, Ref):
            return node.name
        if isinstance(node, Seq):
            text = " ".join(self._gbnf(i) for i in node.items)
            return text if top else f"({text})"
        if isinstance(node, Alt):
            text = " | ".join(self._gbnf(o, top=True) for o in node.options)
            return text if top else f"({text})"
        if isinstance(node, Repeat):
            inner = self._gbnf(node.item)
            if node.lo == node.hi:
                return f"{inner}{{{node.lo}}}"
            return f"{inner}{{{node.lo},{node.hi}}}"
        raise TypeError(node)

    # --- regex ----------------------------------------------------------------------
    @cached_property
    def regex(self) -> re.Pattern:
        return re.compile(self._re(Ref("root"), set()), re.S)

    def _re(self, node: Node, active: set[str]) -> str:
        if isinstance(node, Lit):
            return re.escape(node.text)
        if isinstance(node, CharSet):
            body = "".join(_re_char(a) if a == b else f"{_re_char(a)}-{_re_char(b)}" for a, b in node.ranges)
            return f"[{'^' if node.negated else ''}{body}]"
        if isinstance(node, Ref):
            if node.name in active:
                raise GrammarError(f"rule {node.name!r} is recursive; no regex form")
            return f"(?:{self._re(self.rules[node.name], active | {node.name})})"
        if isinstance(node, Seq):
            return "".join(self._re(i, active) for i in node.items)
        if isinstance(node, Alt):
            return "(?:" + "|".join(self._re(o, active) for o in node.options) + ")"
        if isinstance(node, Repeat):
            return f"(?:{self._re(node.item, active)}){{{node.lo},{node.hi}}}"
        raise TypeError(node)

    def matches(self, text: str) -> bool:
        """Whether ``text`` is in the grammar's language."""
        return self.regex.fullmatch(text) is not None

    def max_length(self) -> int:
        """The most characters an answer can have (so also the most tokens it can take)."""
        return self._max_len(Ref("root"), set())

    def _max_len(self, node: Node, active: set[str]) -> int:
        if isinstance(node, Lit):
            return len(node.text)
        if isinstance(node, CharSet):
            return 1
        if isinstance(node, Ref):
            if node.name in active:
                raise GrammarError(f"rule {node.name!r} is recursive; its length is unbounded")
            return self._max_len(self.rules[node.name], active | {node.name})
        if isinstance(node, Seq):
            return sum(self._max_len(i, active) for i in node.items)
        if isinstance(node, Alt):
            return max(self._max_len(o, active) for o in node.options)
        if isinstance(node, Repeat):
            return node.hi * self._max_len(node.item, active)
        raise TypeError(node)

    # --- random members ---------------------------------------------------------------
    def sample(self, rng: random.Random) -> str:
        return self._sample(Ref("root"), rng)

    def _sample(self, node: Node, rng: random.Random) -> str:
        if isinstance(node, Lit):
            return node.text
        if isinstance(node, CharSet):
            if node.negated:
                return rng.choice(_pool(node))
            a, b = rng.choice(node.ranges)
            return chr(rng.randint(ord(a), ord(b)))
        if isinstance(node, Ref):
            return self._sample(self.rules[node.name], rng)
        if isinstance(node, Seq):
            return "".join(self._sample(i, rng) for i in node.items)
        if isinstance(node, Alt):
            return self._sample(rng.choice(node.options), rng)
        if isinstance(node, Repeat):
            n = rng.choice([node.lo, node.hi, rng.randint(node.lo, node.hi)])
            return "".join(self._sample(node.item, rng) for _ in range(n))
        raise TypeError(node)


@functools.lru_cache(maxsize=64)
def _pool(node: CharSet) -> list[str]:
    return [c for c in _SAMPLE_POOL if node.contains(c)]


def _refs(node: Node) -> Iterable[str]:
    if isinstance(node, Ref):
        yield node.name
    elif isinstance(node, Seq):
        for i in node.items:
            yield from _refs(i)
    elif isinstance(node, Alt):
        for o in node.options:
            yield from _refs(o)
    elif isinstance(node, Repeat):
        yield from _refs(node.item)


# --- numbers -----------------------------------------------------------------------------

DIGIT = CharSet((("0", "9"),))
_UNBOUNDED = 10**6 - 1  # numbers without a declared bound get at most six integer digits


def _split_range(lo: int, hi: int) -> list[tuple[int, int]]:
    """Split [lo, hi] (0 <= lo <= hi) into ranges that each are one digit pattern."""
    stops = {hi}
    nines = 1
    stop = int(str(lo)[:-nines] + "9" * nines) if len(str(lo)) > nines else int("9" * nines)
    while lo <= stop < hi:
        stops.add(stop)
        nines += 1
        stop = int(str(lo)[:-nines] + "9" * nines) if len(str(lo)) > nines else int("9" * nines)
    zeros = 1
    stop = (hi + 1) - (hi + 1) % 10**zeros - 1
    while lo < stop <= hi:
        stops.add(stop)
        zeros += 1
        stop = (hi + 1) - (hi + 1) % 10**zeros - 1
    out, start = [], lo
    for s in sorted(stops):
        out.append((start, s))
        start = s + 1
    return out


def _digits_pattern(start: int, stop: int) -> Node:
    a, b = str(start), str(stop)
    assert len(a) == len(b), (start, stop)
    items: list[Node] = []
    for x, y in zip(a, b):
        items.append(Lit(x) if x == y else CharSet(((x, y),)))
    return seq(*items)


def _nonneg_int_range(lo: int, hi: int) -> Node:
    parts: list[Node] = []
    # Split by digit count first so each piece has equal-length bounds.
    length = len(str(lo))
    while lo <= hi:
        top = min(hi, 10**length - 1)
        for a, b in _split_range(lo, top):
            parts.append(_digits_pattern(a, b))
        lo = top + 1
        length += 1
    return alt(parts)


def int_range(lo: int, hi: int) -> Node:
    """Decimal integers in [lo, hi], without leading zeros or '+'."""
    if lo > hi:
        raise GrammarError(f"empty integer range [{lo}, {hi}]")
    if lo >= 0:
        return _nonneg_int_range(lo, hi)
    if hi < 0:
        return seq(Lit("-"), _nonneg_int_range(-hi, -lo))
    return alt([seq(Lit("-"), _nonneg_int_range(1, -lo)), _nonneg_int_range(0, hi)])


def number_range(lo: float | None, hi: float | None, integer: bool, fraction_digits: int = 2) -> Node:
    """Numbers in [lo, hi]: whole numbers, and for floats decimals with 1..fraction_digits digits.

    The language is a subset of the valid values: a decimal ``k.f`` is allowed only where
    every fraction keeps it in range (so ``0.5`` is not in ``[0.5, 60]`` unless listed
    separately; see :func:`number_grammar`)."""
    lo_i = -_UNBOUNDED if lo is None else math.ceil(lo)
    hi_i = _UNBOUNDED if hi is None else math.floor(hi)
    options: list[Node] = []
    if lo_i <= hi_i:
        options.append(int_range(lo_i, hi_i))
    if not integer:
        frac = seq(Lit("."), Repeat(DIGIT, 1, fraction_digits))
        # k.f (k >= 0) lies in [k, k+1): needs k >= lo and k + 1 <= hi.
        a = max(0, lo_i)
        b = _UNBOUNDED if hi is None else math.floor(hi) - 1
        if a <= b:
            options.append(seq(_nonneg_int_range(a, b), frac))
        # Just above a fractional lower bound (0.5 in [0.5, 60]): k0.d... with d past lo's
        # first decimal (exactly lo's first decimal too when lo has only one).
        if (
            lo is not None
            and lo >= 0
            and not float(lo).is_integer()
            and math.floor(lo) + 1 <= (hi if hi is not None else math.inf)
        ):
            k0, tenths = math.floor(lo), (lo - math.floor(lo)) * 10
            first = math.floor(tenths + 1e-9)
            digits = [d for d in range(10) if d > first or (d == first and abs(tenths - first) < 1e-9)]
            if digits:
                options.append(
                    seq(Lit(f"{k0}."), CharSet(((str(digits[0]), "9"),)), Repeat(DIGIT, 0, fraction_digits - 1))
                )
        # -m.f (m >= 0) lies in (-(m+1), -m]: needs -m <= hi and -(m+1) >= lo.
        a = 0 if hi is None else max(0, math.ceil(-hi))
        b = _UNBOUNDED if lo is None else math.floor(-lo) - 1
        if a <= b:
            options.append(seq(Lit("-"), _nonneg_int_range(a, b), frac))
    if not options:
        raise GrammarError(f"no number fits the range [{lo}, {hi}]")
    return alt(options)


# --- options -----------------------------------------------------------------------------

# Longest reason an answer may hold: 160 characters hold a whole SOP step (the longest step texts
# of the lab and its variants run 122-154 characters: a conveyor step whose run time comes last).
# At 120, one in fifteen training reasons lost its end, often the run time the command must carry,
# and a model trained on such cuts closed its reason before the number (session 36).
REASON_MAX = 160

NumberPolicy = Literal["range", "typical", "observed"]
StringPolicy = Literal["any", "observed"]


@dataclass(frozen=True)
class GrammarOptions:
    """How tightly the grammar constrains an answer.

    numbers: ``range`` any number in the declared range (typical values included);
      ``typical`` only the declared typical values (range where a parameter has none);
      ``observed`` the typical values and the in-range numbers that occur in the
      ``observed`` text (e.g. the event log: a task's ``spindle_rpm: 1500``).
    strings: ``any`` (bounded) for non-enum strings; ``observed`` restricts non-free-text,
      non-enum strings to the quoted phrases of the observed text when there are any, and
      enums of more than :data:`OBSERVED_ENUM_MIN` values to those the text names.
    functions: only these function names (e.g. a chosen first stage), in schema order.
    start: ``object`` the whole answer; ``command`` only what follows an answer start
      ``{"reason":"...", "command":"`` that the prompt already holds (prefilled reason).
    """

    reason_max: int = REASON_MAX
    string_max: int = 60
    numbers: NumberPolicy = "range"
    strings: StringPolicy = "any"
    functions: tuple[str, ...] | None = None
    start: Literal["object", "command"] = "object"
    fraction_digits: int = 2
    observed: str = field(default="", repr=False)


# Enums longer than this are narrowed to the values the observed text names (strings="observed").
OBSERVED_ENUM_MIN = 4

# Numbers in running text: not part of identifiers (C1, PE3, A_13) or clock times.
_CLOCK = re.compile(r"\[\d{1,2}:\d{2}:\d{2}\]")
_NUMBER = re.compile(r"(?<![\w.:])-?\d+(?:\.\d+)?(?![\w:]|\.\d)")
_QUOTED = re.compile(r"'([^'\n]{1,200})'")


def observed_numbers(text: str) -> list[float]:
    text = _CLOCK.sub(" ", text)
    out: list[float] = []
    for m in _NUMBER.finditer(text):
        v = float(m.group(0))
        if v not in out:
            out.append(v)
    return out


def observed_strings(text: str) -> list[str]:
    out: list[str] = []
    for m in _QUOTED.finditer(text):
        v = m.group(1).strip()
        if any(c.isalnum() for c in v) and v not in out:  # not a placeholder such as '...'
            out.append(v)
    return out


# --- building a call grammar ----------------------------------------------------------------

# Inside the JSON string of "command": no double quote, backslash or control character;
# inside the single-quoted Python string: no single quote either. Nothing needs escaping.
STRING_CHAR = CharSet((('"', '"'), ("'", "'"), ("\\", "\\"), ("\x00", "\x1f"), ("\x7f", "\x7f")), negated=True)
REASON_CHAR = CharSet((('"', '"'), ("\\", "\\"), ("\x00", "\x1f"), ("\x7f", "\x7f")), negated=True)


def _json_inner(text: str) -> str:
    """``text`` as it appears inside a JSON string."""
    return json.dumps(text, ensure_ascii=False)[1:-1]


def _value_literal(v) -> Lit:
    return Lit(_json_inner(as_python(v)))


def _string_ok(v: str, limit: int) -> bool:
    return 0 < len(v) <= limit and all(STRING_CHAR.contains(c) for c in v)


def _in_range(p: Param, v: float) -> bool:
    if p.type == "int" and not float(v).is_integer():
        return False
    return (p.min is None or v >= p.min) and (p.max is None or v <= p.max)


def _example_lengths(fn: Function) -> dict[str, int]:
    """The longest string each parameter has in the function's declared examples."""
    out: dict[str, int] = {}
    for example in fn.examples:
        try:
            bound = parse_and_bind(example, {fn.name: fn})
        except CallError:
            continue
        for k, v in bound.arguments:
            if isinstance(v, str):
                out[k] = max(out.get(k, 0), len(v))
    return out


def param_node(p: Param, options: GrammarOptions, example_length: int = 0) -> Node:
    """The values of one parameter, as they appear in the command's JSON string.

    Strings are bounded by ``options.string_max`` (or the longest declared example, if
    longer) and the parameter's ``max_length``."""
    if p.enum is not None:
        values = list(p.enum)
        if options.strings == "observed" and len(values) > OBSERVED_ENUM_MIN:
            # A long list of entities (shelves, destinations): the ones the log names.
            seen = [e for e in values if re.search(rf"(?<!\w){re.escape(str(e))}(?!\w)", options.observed)]
            values = seen or values
        return alt(_value_literal(e) for e in values)
    if p.type == "bool":
        return alt([Lit("True"), Lit("False")])
    if p.type in ("int", "float"):
        numeric = lambda v: int(v) if p.type == "int" else float(v)  # noqa: E731
        typical = [numeric(v) for v in p.typical if isinstance(v, (int, float)) and _in_range(p, v)]
        if options.numbers == "observed":
            chosen = typical + [
                numeric(v) for v in observed_numbers(options.observed) if _in_range(p, v) and numeric(v) not in typical
            ]
        elif options.numbers == "typical":
            chosen = typical
        else:
            chosen = []
        if chosen:
            return alt(_value_literal(v) for v in chosen)
        extremes = [numeric(v) for v in (p.min, p.max) if v is not None and _in_range(p, v)]
        literals = [_value_literal(v) for v in typical + extremes]
        try:
            return alt([number_range(p.min, p.max, p.type == "int", options.fraction_digits), *literals])
        except GrammarError:
            if literals:  # a narrow range without whole numbers: its bounds only
                return alt(literals)
            raise GrammarError(f"parameter {p.name!r}: no {p.type} value fits [{p.min}, {p.max}]") from None
    # string
    limit = min(p.max_length, max(options.string_max, example_length))
    if options.strings == "observed" and not p.free_text:
        seen = [v for v in observed_strings(options.observed) if _string_ok(v, limit)]
        typical = [str(v) for v in p.typical if isinstance(v, str) and _string_ok(str(v), limit)]
        if seen or typical:
            return alt(_value_literal(v) for v in typical + seen)
    return seq(Lit("'"), Repeat(STRING_CHAR, 1, limit), Lit("'"))


def _arg_lists(fn: Function, values: dict[str, Node]) -> list[Node]:
    """The argument lists a call may have: required params always, optional ones per style."""
    params = fn.params
    keyword = fn.call_style == "keyword"

    def render(chosen: Sequence[Param]) -> Node:
        items: list[Node] = []
        for i, p in enumerate(chosen):
            if i:
                items.append(Lit(", "))
            if keyword:
                items.append(Lit(f"{p.name}="))
            items.append(values[p.name])
        return seq(*items) if items else Lit("")

    if keyword:
        optional = [p for p in params if not p.required]
        subsets = []
        for k in range(len(optional) + 1):
            subsets.extend(itertools.combinations(optional, k))
        if len(subsets) > 16:  # too many combinations: all optional ones or none
            subsets = [(), tuple(optional)]
        return [render([p for p in params if p.required or p in s]) for s in subsets]
    # Positional: an optional parameter can only be left out together with all after it.
    cut = len(params)
    while cut > 0 and not params[cut - 1].required:
        cut -= 1
    return [render(params[:n]) for n in range(cut, len(params) + 1)]


def _rule_name(prefix: str, index: int, name: str) -> str:
    return f"{prefix}{index}-" + re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")


def call_grammar(functions: Sequence[Function], options: GrammarOptions | None = None) -> Grammar:
    """The grammar of answers ``{"reason":"...", "command":"<call>"}`` for ``functions``."""
    options = options or GrammarOptions()
    fns = list(functions)
    if options.functions is not None:
        wanted = set(options.functions)
        unknown = wanted - {f.name for f in fns}
        if unknown:
            raise GrammarError(f"unknown function(s) {sorted(unknown)}; known: {[f.name for f in fns]}")
        fns = [f for f in fns if f.name in wanted]
    if not fns:
        raise GrammarError("a call grammar needs at least one function")
    if options.reason_max < 1 or options.string_max < 1:
        raise GrammarError("reason_max and string_max must be at least 1")
    if options.start == "command":
        rules: dict[str, Node] = {"root": seq(Ref("call"), Lit('"}'))}
    else:
        rules = {
            "root": seq(Lit('{"reason":"'), Ref("reason"), Lit('", "command":"'), Ref("call"), Lit('"}')),
            "reason": Repeat(REASON_CHAR, 1, options.reason_max),
        }
    call_refs: list[Node] = []
    for i, fn in enumerate(fns):
        values: dict[str, Node] = {}
        lengths = _example_lengths(fn)
        for p in fn.params:
            name = _rule_name("v", i, f"{fn.name}-{p.name}")
            rules[name] = param_node(p, options, lengths.get(p.name, 0))
            values[p.name] = Ref(name)
        name = _rule_name("f", i, fn.name)
        rules[name] = seq(Lit(f"{fn.name}("), alt(_arg_lists(fn, values)), Lit(")"))
        call_refs.append(Ref(name))
    rules["call"] = alt(call_refs)
    return Grammar(rules)


def function_name_grammar(functions: Sequence[Function], reason_max: int = REASON_MAX) -> Grammar:
    """Answers that stop right after the function name: ``{"reason":"...", "command":"name(``.

    The first stage of two-stage decoding: choose the function, then its arguments."""
    if not functions:
        raise GrammarError("a grammar needs at least one function")
    return Grammar(
        {
            "root": seq(
                Lit('{"reason":"'),
                Repeat(REASON_CHAR, 1, reason_max),
                Lit('", "command":"'),
                alt(Lit(f"{f.name}(") for f in functions),
            ),
        }
    )
