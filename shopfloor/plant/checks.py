"""Stage 2 and 3 of plant validation: cross references, then files.

Each check yields ``(loc, message)``; the loader turns locs into ``file:line:col``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator

import jinja2
from jinja2 import meta, nodes

from shopfloor.calls import CallError, bind_call, parse_call
from shopfloor.plant.components import COMPONENT_KINDS
from shopfloor.plant.effects import EFFECTS
from shopfloor.plant.models import EventRule, Module, Plant
from shopfloor.plant.triggers import MAIN_STATES, TRIGGERS
from shopfloor.registry import Registry, did_you_mean
from shopfloor.yamlpos import Loc

Finding = tuple[Loc, str]
#: A cross-reference check: the plant → ``(loc, message)`` for every problem.
PlantCheck = Callable[[Plant], Iterator[Finding]]

#: Every stage-2 check, run in order by :func:`check_references`. Extend with
#: ``@REFERENCE_CHECKS.register("name")`` (a check of new plant fields lives next to them).
REFERENCE_CHECKS: Registry[PlantCheck] = Registry("plant check")

_ENV = jinja2.Environment()


#: Variables every event rule text may use, whatever its trigger (the observer's context).
_RULE_CONTEXT = {
    "module",
    "module_id",
    "component",
    "t",
    "clock",
    "data",
    "field",
    "old",
    "new",
    "object",
    "outcome",
    "function",
    "call",
    "caller",
    "agent",
    "task",
    "fault",
}
#: Variables of SOP templates (``do``, ``reason``, expected reactions) besides the rule's own.
_SOP_CONTEXT = {"task", "memory", "data"}
_DICT_METHODS = {"get", "items", "keys", "values"}
_PAIR = re.compile(r"['\"]?([A-Za-z_][A-Za-z0-9_]*)['\"]?\s*[:=]\s*('[^']*'|\"[^\"]*\"|[-+0-9.]+|[A-Za-z_<]+)")


#: Trigger kinds the command gateway can match on the twin's observations (its interlocks
#: engage and release on them): shopfloor.gateway.checks.OBSERVABLE_TRIGGERS.
GATEWAY_OBSERVABLE = frozenset({"outcome", "rising", "falling", "call", "fault"})


def _unknown(what: str, name: str, known: list[str]) -> str:
    hint = did_you_mean(name, known)
    listed = ", ".join(known) if len(known) <= 12 else ", ".join(known[:12]) + ", ..."
    return f"unknown {what} {name!r}.{hint} Declared: {listed or '(none)'}"


def _duplicates(items: list, key: str, loc: Loc, what: str) -> Iterator[Finding]:
    seen: set[str] = set()
    for i, item in enumerate(items):
        k = getattr(item, key)
        if k in seen:
            yield loc + (i, key), f"{what} {k!r} is declared twice in this module"
        seen.add(k)


def _check_module(plant: Plant, mid: str, m: Module) -> Iterator[Finding]:
    base: Loc = ("modules", mid)
    comps = m.component_map
    comp_ids = list(comps)
    fn_names = list(m.function_map)
    rule_ids = list(m.event_map)
    scopes = plant.scopes()
    yield from _duplicates(m.components, "id", base + ("components",), "component")
    yield from _duplicates(m.functions, "name", base + ("functions",), "function")
    yield from _duplicates(m.events, "id", base + ("events",), "event rule")

    for i, c in enumerate(m.components):
        for fld, ref in c.references.items():
            if "." in ref:  # another module's component: "module_id.C1"
                other_id, other_comp = ref.split(".", 1)
                other = plant.modules.get(other_id)
                if other is None:
                    yield base + ("components", i, fld), _unknown("module", other_id, list(plant.modules))
                elif other_comp not in other.component_map:
                    yield (
                        base + ("components", i, fld),
                        _unknown(f"component of {other_id}", other_comp, list(other.component_map)),
                    )
            elif ref not in comps:
                yield base + ("components", i, fld), _unknown("component", ref, comp_ids)

    for i, fn in enumerate(m.functions):
        floc = base + ("functions", i)
        eff = fn.effect
        if eff.type not in EFFECTS:
            yield floc + ("effect", "type"), _unknown("function effect", eff.type, EFFECTS.names())
            continue
        spec = EFFECTS.get(eff.type)
        if spec.component_kind:
            if eff.component is None:
                yield floc + ("effect",), f"effect {eff.type!r} needs `component:` naming a {spec.component_kind}"
            elif eff.component not in comps:
                yield floc + ("effect", "component"), _unknown("component", eff.component, comp_ids)
            elif comps[eff.component].kind != spec.component_kind:
                yield (
                    floc + ("effect", "component"),
                    (
                        f"effect {eff.type!r} acts on a {spec.component_kind}, but {eff.component!r} "
                        f"is a {comps[eff.component].kind}"
                    ),
                )
        elif eff.component is not None:
            yield floc + ("effect", "component"), f"effect {eff.type!r} takes no component"
        if spec.target_module:
            if eff.module is None:
                yield floc + ("effect",), f"effect {eff.type!r} needs `module:` naming the module it addresses"
            elif eff.module not in plant.modules:
                yield floc + ("effect", "module"), _unknown("module", eff.module, list(plant.modules))
        param_names = [p.name for p in fn.params]
        for arg in spec.args:
            if arg not in param_names and arg not in eff.args:
                yield (
                    floc + ("params",),
                    (
                        f"effect {eff.type!r} needs argument {arg!r}: declare a "
                        f"parameter {arg!r} or set effect.args.{arg}"
                    ),
                )
        if not spec.extra_args:
            allowed = set(spec.args) | set(spec.optional_args)
            for name in list(param_names) + list(eff.args):
                if name not in allowed:
                    yield (
                        floc + ("params",),
                        (
                            f"effect {eff.type!r} has no argument {name!r}; it takes "
                            f"{', '.join(sorted(allowed)) or 'none'}"
                        ),
                    )
        for j, rid in enumerate(fn.emits):
            if rid not in m.event_map:
                yield floc + ("emits", j), _unknown("event rule", rid, rule_ids)
        for j, ex in enumerate(fn.examples):
            yield from _check_call_text(ex, m, floc + ("examples", j))

    for i, rule in enumerate(m.events):
        rloc = base + ("events", i)
        t = rule.trigger
        if t.kind not in TRIGGERS:
            yield rloc + ("trigger", "kind"), _unknown("trigger kind", t.kind, TRIGGERS.names())
            continue
        spec = TRIGGERS.get(t.kind)
        for need in spec.needs:
            if getattr(t, need) is None:
                yield rloc + ("trigger",), f"trigger {t.kind!r} needs `{need}:`"
        if t.component is not None and t.component not in comps:
            yield rloc + ("trigger", "component"), _unknown("component", t.component, comp_ids)
        if t.function is not None and t.function not in m.function_map:
            yield rloc + ("trigger", "function"), _unknown("function", t.function, fn_names)
        if t.outcome is not None:
            possible = _possible_outcomes(m, t.component, t.function)
            if possible is not None and t.outcome not in possible:
                yield rloc + ("trigger", "outcome"), _unknown("outcome", t.outcome, sorted(possible))
        for j, scope in enumerate(rule.scopes or []):
            if "{{" not in scope and scope not in scopes:
                yield rloc + ("scopes", j), _unknown("scope", scope, scopes)
            elif "{{" in scope:
                yield from _check_template(
                    scope, rloc + ("scopes", j), _RULE_CONTEXT, data=rule_data_keys(plant, mid, rule)
                )
        try:
            _ENV.parse(rule.text)
        except jinja2.TemplateSyntaxError as exc:
            yield rloc + ("text",), f"template syntax error: {exc.message}"
        else:
            yield from _check_template(
                rule.text, rloc + ("text",), _RULE_CONTEXT, data=rule_data_keys(plant, mid, rule)
            )
        if t.kind in ("rising", "falling") and t.component in comps:
            kind = comps[t.component].kind
            if kind not in MAIN_STATES:
                with_state = [c for c in comp_ids if comps[c].kind in MAIN_STATES]
                yield (
                    rloc + ("trigger", "kind"),
                    (
                        f"trigger {t.kind!r} answers a change of a component's main state, but {t.component!r} is a "
                        f"{kind}, which has none (main states: "
                        f"{', '.join(f'{k} {v}' for k, v in MAIN_STATES.items())}); for what it reports use "
                        f"`kind: outcome` with its function's outcome. Components with a main state here: "
                        f"{', '.join(with_state) or '(none)'}"
                    ),
                )
        if t.where:
            if t.kind != "outcome":
                yield (
                    rloc + ("trigger", "where"),
                    (f"`where:` filters an outcome's data; a {t.kind!r} trigger has none to filter"),
                )
            else:
                keys = rule_data_keys(plant, mid, rule)
                for key in t.where:
                    if keys is not None and key not in keys:
                        yield (
                            rloc + ("trigger", "where", key),
                            _unknown("data field", key, sorted(keys)).replace("Declared:", "The outcome's data has:"),
                        )

    for p, proc in enumerate(m.sop):
        for j, ref in enumerate(proc.done):
            yield from _check_rule_ref(plant, m, ref, base + ("sop", p, "done", j))
        for s, step in enumerate(proc.steps):
            sloc = base + ("sop", p, "steps", s)
            if step.when is not None:
                yield from _check_rule_ref(plant, m, step.when, sloc + ("when",))
            if step.do is not None:
                yield from _check_call_text(step.do, m, sloc + ("do",))
            when = _rule_of(plant, mid, step.when) if step.when else None
            for fld in ("do", "reason"):
                text = getattr(step, fld)
                if text and "{" in text:
                    yield from _check_template(
                        text,
                        sloc + (fld,),
                        _sop_context(when),
                        plant=plant,
                        module_id=mid,
                        data=rule_data_keys(plant, *when) if when else None,
                        module=m,
                    )

    yield from _duplicates(m.interlocks, "id", base + ("interlocks",), "interlock")
    for i, lock in enumerate(m.interlocks):
        lloc = base + ("interlocks", i)
        for fld in ("blocks", "on_calls"):
            for j, name in enumerate(getattr(lock, fld)):
                if name not in m.function_map:
                    yield lloc + (fld, j), _unknown("function", name, fn_names)
        for fld in ("on_events", "until"):
            for j, rid in enumerate(getattr(lock, fld)):
                if rid not in m.event_map:
                    yield lloc + (fld, j), _unknown("event rule", rid, rule_ids)
                elif m.event_map[rid].trigger.kind not in GATEWAY_OBSERVABLE:
                    yield (
                        lloc + (fld, j),
                        (
                            f"event rule {rid!r} has trigger kind {m.event_map[rid].trigger.kind!r}: the command "
                            f"gateway sees only the twin's observations ({', '.join(sorted(GATEWAY_OBSERVABLE))})"
                        ),
                    )

    for rule_ref, call in m.expected_reactions.items():
        yield from _check_rule_ref(plant, m, rule_ref, base + ("expected_reactions", rule_ref))
        yield from _check_call_text(call, m, base + ("expected_reactions", rule_ref))
        when = _rule_of(plant, mid, rule_ref)
        if "{" in call:
            yield from _check_template(
                call,
                base + ("expected_reactions", rule_ref),
                _sop_context(when),
                plant=plant,
                module_id=mid,
                module=m,
                data=rule_data_keys(plant, *when) if when else None,
            )

    if m.transport:
        spec = m.transfer
        if spec.capability >= len(m.capabilities):
            yield (
                base + ("transfer", "capability"),
                (
                    f"a transport module's transfer task is capability {spec.capability}, but the module declares "
                    f"{len(m.capabilities)} capabilit{'y' if len(m.capabilities) == 1 else 'ies'}: add the "
                    "transfer task template (e.g. 'carry it from <A|B> to <B|C>') to `capabilities:`"
                ),
            )
        else:
            n = len(re.findall(r"<[^<>]+>", m.capabilities[spec.capability]))
            for fld in ("origin_slot", "destination_slot"):
                if getattr(spec, fld) >= n:
                    yield (
                        base + ("transfer", fld),
                        (
                            f"the transfer task {m.capabilities[spec.capability]!r} has {n} <...> slot"
                            f"{'' if n == 1 else 's'}; {fld} {getattr(spec, fld)} is not one of them (slots count from 0)"
                        ),
                    )


def _check_rule_ref(plant: Plant, m: Module, ref: str, loc: Loc) -> Iterator[Finding]:
    """``rule_id`` of this module, or ``module_id.rule_id`` of another."""
    if "." in ref:
        other_id, rid = ref.split(".", 1)
        other = plant.modules.get(other_id)
        if other is None:
            yield loc, _unknown("module", other_id, list(plant.modules))
        elif rid not in other.event_map:
            yield loc, _unknown(f"event rule of {other_id}", rid, list(other.event_map))
    elif ref not in m.event_map:
        yield loc, _unknown("event rule", ref, list(m.event_map))


def _possible_outcomes(m: Module, component: str | None, function: str | None) -> set[str] | None:
    fns = [
        f
        for f in m.functions
        if (function is None or f.name == function) and (component is None or f.effect.component == component)
    ]
    if not fns:
        return None
    out: set[str] = set()
    for f in fns:
        if f.effect.type in EFFECTS:
            out |= set(EFFECTS.get(f.effect.type).outcomes)
    return out


_TEMPLATED = re.compile(r"\{\{.*?\}\}|<[^<>]+>")


def _check_call_text(text: str, m: Module, loc: Loc) -> Iterator[Finding]:
    if _TEMPLATED.search(text):
        # Placeholders are filled from the task at run time: check the function name only.
        name = text.split("(", 1)[0].strip()
        if name not in m.function_map:
            yield loc, _unknown("function", name, list(m.function_map))
        return
    try:
        bind_call(parse_call(text), m.function_map)
    except CallError as exc:
        yield loc, f"invalid call {text!r}: {exc}"


def _rule_of(plant: Plant, module_id: str, ref: str) -> tuple[str, EventRule] | None:
    owner, _, rid = ref.rpartition(".")
    owner = owner or module_id
    module = plant.modules.get(owner)
    rule = module.event_map.get(rid) if module is not None else None
    return (owner, rule) if rule is not None else None


def rule_data_keys(plant: Plant, module_id: str, rule: EventRule) -> set[str] | None:
    """The keys of ``data`` that events of ``rule`` carry (the call's arguments and the
    effect's results, ``EffectSpec.results``), or None where it is not known statically."""
    m = plant.modules[module_id]
    t = rule.trigger
    if t.kind == "request":
        keys = {
            k
            for other in plant.modules.values()
            for f in other.functions
            if f.effect.module == module_id and f.effect.type in EFFECTS
            for k in EFFECTS.get(f.effect.type).request_data
        }
        return keys or None
    if t.kind != "outcome":
        return None
    fns = [
        f
        for f in m.functions
        if (t.function is None or f.name == t.function)
        and (t.component is None or f.effect.component == t.component)
        and f.effect.type in EFFECTS
        and t.outcome in EFFECTS.get(f.effect.type).outcomes
    ]
    if not fns:
        return None
    keys: set[str] = set()
    for f in fns:
        keys |= {p.name for p in f.params} | set(f.effect.args)
        keys |= set(EFFECTS.get(f.effect.type).results.get(t.outcome or "", ()))
    return keys


def task_keys(module: Module) -> set[str]:
    """The task variables SOP templates may use: ``text``, the named groups of the module's
    task patterns and the ``key: value`` pairs of its capability templates."""
    keys = {"text"}
    for pattern in module.task_patterns or ():
        keys |= {g for g in re.compile(pattern).groupindex if not g.startswith("_")}
    for cap in module.capabilities:
        keys |= {k for k, _ in _PAIR.findall(cap)}
    return keys


def _sop_context(when: tuple[str, EventRule] | None) -> set[str]:
    names = set(_SOP_CONTEXT) | {"module", "component"}
    if when is not None:
        spec = TRIGGERS.get(when[1].trigger.kind) if when[1].trigger.kind in TRIGGERS else None
        names |= set(spec.variables if spec else ())
    return names


def _attributes(tree: nodes.Template, name: str) -> Iterator[tuple[str, nodes.Node]]:
    """``x`` of every ``name.x`` / ``name['x']`` in a template."""
    for node in tree.find_all((nodes.Getattr, nodes.Getitem)):
        if isinstance(node.node, nodes.Name) and node.node.name == name:
            if isinstance(node, nodes.Getattr):
                yield node.attr, node
            elif isinstance(node.arg, nodes.Const) and isinstance(node.arg.value, str):
                yield node.arg.value, node


def _check_template(
    text: str,
    loc: Loc,
    names: set[str],
    *,
    data: set[str] | None = None,
    plant: Plant | None = None,
    module_id: str | None = None,
    module: Module | None = None,
) -> Iterator[Finding]:
    """Every variable of a template is one its context has: top-level names, ``data.<key>``
    of the rule's data, ``task.<key>`` of the module's task variables, ``memory.<rule>.<key>``."""
    try:
        tree = _ENV.parse(text)
    except jinja2.TemplateSyntaxError as exc:
        yield loc, f"template syntax error: {exc.message}"
        return
    for name in sorted(meta.find_undeclared_variables(tree)):
        if name not in names:
            yield loc, _unknown("template variable", name, sorted(names)).replace("Declared:", "Known here:")
    if data is not None:
        for key, _ in _attributes(tree, "data"):
            if key not in data and key not in _DICT_METHODS:
                yield (
                    loc,
                    (
                        _unknown("data field", "data." + key, sorted("data." + k for k in data)).replace(
                            "Declared:", "The event's data has:"
                        )
                    ),
                )
    if module is not None and "task" in names:
        keys = task_keys(module)
        for key, _ in _attributes(tree, "task"):
            if key not in keys and key not in _DICT_METHODS:
                yield (
                    loc,
                    (
                        _unknown("task variable", "task." + key, sorted("task." + k for k in keys)).replace(
                            "Declared:", "The task gives:"
                        )
                        + " (declare a task pattern with a group of that name in `task_patterns:`, or a "
                        "'key': value pair in the module's capability)"
                    ),
                )
    if module is not None and plant is not None and "memory" in names:
        for node in tree.find_all(nodes.Getattr):
            inner = node.node
            if isinstance(inner, nodes.Getattr) and isinstance(inner.node, nodes.Name) and inner.node.name == "memory":
                rid, key = inner.attr, node.attr
                if rid not in module.event_map:
                    yield loc, _unknown("event rule in memory", rid, list(module.event_map))
                    continue
                keys = rule_data_keys(plant, module_id or "", module.event_map[rid])
                if keys is not None and key not in keys:
                    yield (
                        loc,
                        (_unknown(f"data field of {rid}", key, sorted(keys)).replace("Declared:", "Its data has:")),
                    )


def check_references(plant: Plant) -> list[Finding]:
    """Every registered cross-reference check (:data:`REFERENCE_CHECKS`), in order."""
    findings: list[Finding] = []
    for _, check in REFERENCE_CHECKS.items():
        findings.extend(check(plant))
    return findings


@REFERENCE_CHECKS.register("modules")
def _check_modules(plant: Plant) -> Iterator[Finding]:
    for mid, m in plant.modules.items():
        yield from _check_module(plant, mid, m)


@REFERENCE_CHECKS.register("gateway")
def _check_gateway(plant: Plant) -> Iterator[Finding]:
    for name, ident in plant.gateway.identities.items():
        loc: Loc = ("gateway", "identities", name)
        if name in plant.agents:
            yield loc, f"identity {name!r} is also an agent's id: name it otherwise (an agent's scope is its module)"
        for j, mid in enumerate(ident.modules):
            if mid != "*" and mid not in plant.modules:
                yield loc + ("modules", j), _unknown("module", mid, list(plant.modules))


@REFERENCE_CHECKS.register("plant")
def _check_plant_parts(plant: Plant) -> Iterator[Finding]:
    findings: list[Finding] = []
    scopes = plant.scopes()
    for i, ex in enumerate(plant.planning_examples):
        for j, t in enumerate(ex.tasks):
            if t.module not in plant.modules:
                findings.append(
                    (("planning_examples", i, "tasks", j, "module"), _unknown("module", t.module, list(plant.modules)))
                )
    for aid, agent in plant.agents.items():
        aloc: Loc = ("agents", aid)
        if agent.module is not None and agent.module not in plant.modules:
            findings.append((aloc + ("module",), _unknown("module", agent.module, list(plant.modules))))
        if agent.role == "operator" and agent.module is None:
            findings.append((aloc, "an operator agent needs `module:`"))
        if agent.model not in plant.models and "/" not in agent.model:
            findings.append(
                (
                    aloc + ("model",),
                    _unknown("model alias", agent.model, list(plant.models))
                    + " (or give a litellm model string such as 'openai/gpt-4o')",
                )
            )
        for part in ("include", "exclude"):
            for k, sel in enumerate(getattr(agent.subscription, part)):
                for j, scope in enumerate(sel.scopes or []):
                    if scope not in scopes:
                        findings.append(
                            (aloc + ("subscription", part, k, "scopes", j), _unknown("scope", scope, scopes))
                        )
    yield from findings


def check_files(loaded) -> list[Finding]:
    findings: list[Finding] = []
    pdir = loaded.prompts_dir
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(pdir)))
    for aid, agent in loaded.plant.agents.items():
        path = pdir / agent.template_name
        if not path.is_file():
            findings.append(
                (("agents", aid, "template"), f"prompt template {agent.template_name!r} not found in {pdir}")
            )
            continue
        try:
            env.parse(path.read_text(encoding="utf-8"))
        except jinja2.TemplateSyntaxError as exc:
            findings.append((("agents", aid, "template"), f"{path}:{exc.lineno}: {exc.message}"))
    return findings


__all__ = [
    "check_references",
    "check_files",
    "COMPONENT_KINDS",
    "REFERENCE_CHECKS",
    "rule_data_keys",
    "task_keys",
]
