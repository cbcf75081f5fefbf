"""Event rules compiled once and indexed, and the rendering of one rule into events.

The plant's ``module.events`` are compiled at start (Jinja with ``StrictUndefined``) and
indexed by (trigger kind, module id, component / outcome / fault), so matching an
observation is a dictionary lookup plus a short filter over the few rules that share a
key; within a key, rules keep their declaration order.

Template variables (besides those of the trigger kind, see ``shopfloor.plant.triggers``):
``module`` (display name of the rule's module), ``module_id``, ``component``, ``t`` and
``clock`` (``HH:MM:SS``). Numbers that are whole floats render without ``.0``
(``13.0`` → ``13``), as the datasheet writes them.

Untrusted variables: ``task``; in ``data``, the keys of :data:`UNTRUSTED_DATA_KEYS`
(``info``: tag contents, ``description``: workpiece descriptions), every parameter a
plant declares ``free_text`` (e.g. an alert's reason) and any value the twin sends
already wrapped as ``{"untrusted": ...}``. In the sentence they appear quoted as
``«« text »»`` (capped, one line, markers inside defused); in ``Event.data`` they are
carried as ``Untrusted`` objects. Scopes and ``where`` filters see the raw values.
Call text (``call``) is not quoted: it is the canonical form of a call the twin parsed
and bound to a declared function, so its strings are already Python-quoted literals.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import jinja2

from shopfloor.eventlog import quote_untrusted, single_line, untrusted_value
from shopfloor.events import Event, Untrusted, format_clock
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import EventRule, Module, Plant
from shopfloor.plant.triggers import MAIN_STATES
from shopfloor.registry import Registry

#: Data keys whose values come from outside the plant (quoted as untrusted).
UNTRUSTED_DATA_KEYS: frozenset[str] = frozenset({"info", "description"})

#: The field that ``rising``/``falling`` triggers read, per component kind: the core's table,
#: which plant validation reads too (docs/ARCHITECTURE.md, "Component main state").
MAIN_STATE = MAIN_STATES

#: Trigger kind → the part of the index key taken from the trigger (after kind and module).
INDEX_KEY: Registry[Any] = Registry("observer trigger kind")
INDEX_KEY.add("rising", lambda t: t.component)
INDEX_KEY.add("falling", lambda t: t.component)
INDEX_KEY.add("outcome", lambda t: t.outcome)
INDEX_KEY.add("call", lambda t: None)
INDEX_KEY.add("request", lambda t: None)
INDEX_KEY.add("task_assigned", lambda t: None)
INDEX_KEY.add("task_received", lambda t: None)
INDEX_KEY.add("timeout", lambda t: None)
INDEX_KEY.add("fault", lambda t: t.fault)
INDEX_KEY.add("gateway", lambda t: None)


def _finalize(value: Any) -> Any:
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return int(value)
    return value


def make_environment() -> jinja2.Environment:
    return jinja2.Environment(
        undefined=jinja2.StrictUndefined, autoescape=False, finalize=_finalize, keep_trailing_newline=False
    )


class SubstitutionTemplate:
    """A template that only substitutes ``{{ name }}`` and ``{{ name.attr }}``: rendered
    without Jinja's per-render context set-up (most event sentences are like this), with
    the same results and the same ``UndefinedError`` for a missing name."""

    def __init__(self, parts: list[tuple[str, str | None] | str]) -> None:
        self.parts = parts

    def render(self, ctx: dict[str, Any]) -> str:
        out = []
        for part in self.parts:
            if isinstance(part, str):
                out.append(part)
                continue
            name, attr = part
            try:
                value = ctx[name]
            except KeyError:
                raise jinja2.UndefinedError(f"{name!r} is undefined") from None
            if attr is not None:
                if isinstance(value, dict):
                    if attr not in value:
                        raise jinja2.UndefinedError(f"'dict object' has no attribute {attr!r}")
                    value = value[attr]
                else:
                    try:
                        value = getattr(value, attr)
                    except AttributeError:
                        raise jinja2.UndefinedError(
                            f"{type(value).__name__!r} object has no attribute {attr!r}"
                        ) from None
            value = _finalize(value)
            out.append(value if isinstance(value, str) else str(value))
        return "".join(out)


def compile_template(env: jinja2.Environment, source: str) -> jinja2.Template | SubstitutionTemplate:
    """Compile once; plain substitutions get the fast path, anything else is Jinja."""
    from jinja2 import nodes

    tree = env.parse(source)  # raises TemplateSyntaxError like from_string
    parts: list[tuple[str, str | None] | str] = []
    simple = all(isinstance(n, nodes.Output) for n in tree.body)
    for out in tree.body if simple else ():
        for node in out.nodes:
            if isinstance(node, nodes.TemplateData):
                parts.append(node.data)
            elif isinstance(node, nodes.Name) and node.ctx == "load":
                parts.append((node.name, None))
            elif isinstance(node, nodes.Getattr) and isinstance(node.node, nodes.Name) and node.ctx == "load":
                parts.append((node.node.name, node.attr))
            else:
                simple = False
                break
    if not simple:
        return env.from_string(source)
    return SubstitutionTemplate(parts)


@dataclass(frozen=True)
class Resolved:
    """A scope name resolved against the plant."""

    scope: str
    module_id: str | None


@dataclass
class CompiledRule:
    module_id: str
    rule: EventRule
    order: int
    text: jinja2.Template | SubstitutionTemplate
    scopes: tuple[str | jinja2.Template | SubstitutionTemplate, ...]  # literal names or templates
    static_scopes: tuple[Resolved | None, ...]  # resolved literals (None: a template)

    @property
    def id(self) -> str:
        return self.rule.id

    def accepts_outcome(self, component: str | None, function: str | None, data: dict[str, Any]) -> bool:
        t = self.rule.trigger
        if t.component is not None and t.component != component:
            return False
        if t.function is not None and t.function != function:
            return False
        for k, want in t.where.items():
            if k not in data or data[k] != want:
                return False
        return True


@dataclass
class Rendering:
    events: list[Event] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


class RuleBook:
    """Every event rule of a plant, compiled and indexed."""

    def __init__(
        self,
        loaded: LoadedPlant | Plant,
        *,
        mark_untrusted: bool = True,
        untrusted_keys: Iterable[str] = UNTRUSTED_DATA_KEYS,
    ) -> None:
        self.plant: Plant = loaded.plant if isinstance(loaded, LoadedPlant) else loaded
        self.env = make_environment()
        self.mark_untrusted = mark_untrusted
        self.untrusted_keys = frozenset(untrusted_keys)
        self.problems: list[str] = []  # found while compiling
        self._index: dict[tuple[str, str, Any], list[CompiledRule]] = {}
        self.timeouts: dict[str, list[CompiledRule]] = {}
        self._free_text: dict[tuple[str, str], frozenset[str]] = {}
        self._scope_cache: dict[str, Resolved | None] = {}
        manager = self.plant.plant.manager_scope
        self._manager_scope = manager
        for mid, module in self.plant.modules.items():
            for fn in module.functions:
                free = frozenset(p.name for p in fn.params if p.free_text)
                if free:
                    self._free_text[(mid, fn.name)] = free
            for order, rule in enumerate(module.events):
                self._add(mid, module, order, rule)
        for rules in self.timeouts.values():
            rules.sort(key=lambda r: (r.rule.trigger.after or 0.0, r.order))

    # --- compiling ------------------------------------------------------------------
    def _add(self, mid: str, module: Module, order: int, rule: EventRule) -> None:
        kind = rule.trigger.kind
        if kind not in INDEX_KEY:
            self.problems.append(
                f"{mid}.{rule.id}: trigger kind {kind!r} is not implemented by the observer; the rule never fires"
            )
            return
        try:
            text = compile_template(self.env, rule.text)
            scopes: list[str | jinja2.Template] = []
            static: list[Resolved | None] = []
            for s in rule.scopes or [module.name]:
                if "{{" in s or "{%" in s:
                    scopes.append(compile_template(self.env, s))
                    static.append(None)
                else:
                    res = self.resolve_scope(s)
                    if res is None:
                        self.problems.append(
                            f"{mid}.{rule.id}: unknown scope {s!r}; known: {', '.join(self.plant.scopes())}"
                        )
                        return
                    scopes.append(s)
                    static.append(res)
        except jinja2.TemplateSyntaxError as exc:
            self.problems.append(f"{mid}.{rule.id}: template syntax error: {exc.message}")
            return
        compiled = CompiledRule(mid, rule, order, text, tuple(scopes), tuple(static))
        if kind == "timeout":
            self.timeouts.setdefault(mid, []).append(compiled)
            return
        key = (kind, mid, INDEX_KEY.get(kind)(rule.trigger))
        self._index.setdefault(key, []).append(compiled)

    def resolve_scope(self, name: str) -> Resolved | None:
        """The canonical scope for ``name`` (a module display name or id, or the manager scope)."""
        try:
            return self._scope_cache[name]
        except KeyError:
            pass
        key = name.strip()
        res: Resolved | None = None
        if key.lower() == self._manager_scope.lower():
            res = Resolved(self._manager_scope, None)
        else:
            found = self.plant.module_by_name(key)
            if found is not None:
                res = Resolved(found[1].name, found[0])
        if len(self._scope_cache) < 10_000:
            self._scope_cache[name] = res
        return res

    # --- matching -------------------------------------------------------------------
    def lookup(self, kind: str, module_id: str, key: Any = None) -> list[CompiledRule]:
        return self._index.get((kind, module_id, key), [])

    def outcome_rules(
        self, module_id: str, outcome: str, component: str | None, function: str | None, data: dict[str, Any]
    ) -> list[CompiledRule]:
        return [
            r
            for r in self._index.get(("outcome", module_id, outcome), ())
            if r.accepts_outcome(component, function, data)
        ]

    def has_rules(self, kind: str, module_id: str) -> bool:
        return any(k[0] == kind and k[1] == module_id for k in self._index)

    def rules(self) -> Iterator[CompiledRule]:
        """Every compiled rule: the indexed ones (in index order), then the timeouts."""
        for rules in self._index.values():
            yield from rules
        for rules in self.timeouts.values():
            yield from rules

    # --- untrusted data -------------------------------------------------------------
    def prepare_data(
        self, module_id: str, function: str | None, data: dict[str, Any]
    ) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
        """(raw data for filters and scopes, data for the text, data for ``Event.data``)."""
        if not data:
            return data, data, data
        untrusted = self.untrusted_keys
        if function is not None:
            untrusted = untrusted | self._free_text.get((module_id, function), frozenset())
        raw = data
        shown = data
        carried = data
        for k, v in data.items():
            wrapped = isinstance(v, dict) and set(v) == {"untrusted"}
            if not wrapped and (k not in untrusted or v is None):
                continue
            if raw is data:
                raw, shown, carried = dict(data), dict(data), dict(data)
            u = untrusted_value(v)
            raw[k] = v["untrusted"] if wrapped else v
            shown[k] = quote_untrusted(u) if self.mark_untrusted else u.untrusted
            carried[k] = u.model_dump()
        return raw, shown, carried

    def untrusted_text(self, value: Any) -> tuple[str, dict[str, Any]]:
        """(text for templates, value for ``Event.data``) of an untrusted variable."""
        u = untrusted_value(value)
        return (quote_untrusted(u) if self.mark_untrusted else u.untrusted), u.model_dump()

    # --- rendering ------------------------------------------------------------------
    def render(
        self,
        rule: CompiledRule,
        t: float,
        text_vars: dict[str, Any],
        scope_vars: dict[str, Any],
        data: dict[str, Any],
        out: Rendering,
    ) -> None:
        """Append the events of ``rule`` (one per scope) to ``out``; problems are reported there."""
        module = self.plant.modules[rule.module_id]
        ctx = {"module": module.name, "module_id": rule.module_id, "t": t, "clock": format_clock(t)}
        ctx.update(text_vars)
        try:
            text = single_line(rule.text.render(ctx)).strip()
        except jinja2.TemplateError as exc:
            out.problems.append(f"{rule.module_id}.{rule.id}: cannot render the text: {exc}")
            return
        for scope, static in zip(rule.scopes, rule.static_scopes):
            res = static
            if res is None:
                sctx = dict(ctx)
                sctx.update(scope_vars)
                try:
                    name = single_line(scope.render(sctx)).strip()  # type: ignore[union-attr]
                except jinja2.TemplateError as exc:
                    out.problems.append(f"{rule.module_id}.{rule.id}: cannot render a scope: {exc}")
                    continue
                if not name:  # a scope template may render empty: no event for it
                    continue
                res = self.resolve_scope(name)
                if res is None:
                    out.problems.append(
                        f"{rule.module_id}.{rule.id}: rendered scope {name!r} is not a known scope "
                        f"({', '.join(self.plant.scopes())}); event not logged: {text}"
                    )
                    continue
            rid = rule.id if res.module_id == rule.module_id else f"{rule.module_id}.{rule.id}"
            out.events.append(
                Event(
                    t=t,
                    scope=res.scope,
                    source=rule.rule.source,
                    level=rule.rule.level,
                    text=text,
                    rule=rid,
                    module=res.module_id,
                    data=data,
                )
            )


def iter_rules(book: RuleBook) -> Iterator[CompiledRule]:
    """Every compiled rule of ``book`` (see :meth:`RuleBook.rules`)."""
    return book.rules()


__all__ = [
    "CompiledRule",
    "INDEX_KEY",
    "MAIN_STATE",
    "Rendering",
    "Resolved",
    "RuleBook",
    "SubstitutionTemplate",
    "UNTRUSTED_DATA_KEYS",
    "Untrusted",
    "compile_template",
    "make_environment",
]
