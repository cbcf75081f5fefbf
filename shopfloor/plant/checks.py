"""Stage 2 and 3 of plant validation: cross references, then files.

Each check yields ``(loc, message)``; the loader turns locs into ``file:line:col``.
"""
from __future__ import annotations

import re
from collections.abc import Iterator

import jinja2

from shopfloor.plant.components import COMPONENT_KINDS
from shopfloor.plant.effects import EFFECTS
from shopfloor.plant.models import Module, Plant
from shopfloor.plant.triggers import TRIGGERS
from shopfloor.registry import did_you_mean
from shopfloor.yamlpos import Loc

Finding = tuple[Loc, str]

_ENV = jinja2.Environment()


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
                    yield base + ("components", i, fld), _unknown(
                        f"component of {other_id}", other_comp, list(other.component_map))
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
                yield floc + ("effect", "component"), (
                    f"effect {eff.type!r} acts on a {spec.component_kind}, but {eff.component!r} "
                    f"is a {comps[eff.component].kind}")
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
                yield floc + ("params",), (f"effect {eff.type!r} needs argument {arg!r}: declare a "
                                           f"parameter {arg!r} or set effect.args.{arg}")
        if not spec.extra_args:
            allowed = set(spec.args) | set(spec.optional_args)
            for name in list(param_names) + list(eff.args):
                if name not in allowed:
                    yield floc + ("params",), (f"effect {eff.type!r} has no argument {name!r}; it takes "
                                               f"{', '.join(sorted(allowed)) or 'none'}")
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
        try:
            _ENV.parse(rule.text)
        except jinja2.TemplateSyntaxError as exc:
            yield rloc + ("text",), f"template syntax error: {exc.message}"

    for p, proc in enumerate(m.sop):
        for j, ref in enumerate(proc.done):
            yield from _check_rule_ref(plant, m, ref, base + ("sop", p, "done", j))
        for s, step in enumerate(proc.steps):
            sloc = base + ("sop", p, "steps", s)
            if step.when is not None:
                yield from _check_rule_ref(plant, m, step.when, sloc + ("when",))
            if step.do is not None:
                yield from _check_call_text(step.do, m, sloc + ("do",))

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

    for rule_ref, call in m.expected_reactions.items():
        yield from _check_rule_ref(plant, m, rule_ref, base + ("expected_reactions", rule_ref))
        yield from _check_call_text(call, m, base + ("expected_reactions", rule_ref))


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
    fns = [f for f in m.functions
           if (function is None or f.name == function)
           and (component is None or f.effect.component == component)]
    if not fns:
        return None
    out: set[str] = set()
    for f in fns:
        if f.effect.type in EFFECTS:
            out |= set(EFFECTS.get(f.effect.type).outcomes)
    return out


_TEMPLATED = re.compile(r"\{\{.*?\}\}|<[^<>]+>")


def _check_call_text(text: str, m: Module, loc: Loc) -> Iterator[Finding]:
    from shopfloor.calls import CallError, bind_call, parse_call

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


def check_references(plant: Plant) -> list[Finding]:
    findings: list[Finding] = []
    for mid, m in plant.modules.items():
        findings.extend(_check_module(plant, mid, m))
    scopes = plant.scopes()
    for i, ex in enumerate(plant.planning_examples):
        for j, t in enumerate(ex.tasks):
            if t.module not in plant.modules:
                findings.append((("planning_examples", i, "tasks", j, "module"),
                                 _unknown("module", t.module, list(plant.modules))))
    for aid, agent in plant.agents.items():
        aloc: Loc = ("agents", aid)
        if agent.module is not None and agent.module not in plant.modules:
            findings.append((aloc + ("module",), _unknown("module", agent.module, list(plant.modules))))
        if agent.role == "operator" and agent.module is None:
            findings.append((aloc, "an operator agent needs `module:`"))
        if agent.model not in plant.models and "/" not in agent.model:
            findings.append((aloc + ("model",), _unknown("model alias", agent.model, list(plant.models))
                             + " (or give a litellm model string such as 'openai/gpt-4o')"))
        for part in ("include", "exclude"):
            for k, sel in enumerate(getattr(agent.subscription, part)):
                for j, scope in enumerate(sel.scopes or []):
                    if scope not in scopes:
                        findings.append((aloc + ("subscription", part, k, "scopes", j),
                                         _unknown("scope", scope, scopes)))
    return findings


def check_files(loaded) -> list[Finding]:
    findings: list[Finding] = []
    pdir = loaded.prompts_dir
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(pdir)))
    for aid, agent in loaded.plant.agents.items():
        path = pdir / agent.template_name
        if not path.is_file():
            findings.append((("agents", aid, "template"),
                             f"prompt template {agent.template_name!r} not found in {pdir}"))
            continue
        try:
            env.parse(path.read_text(encoding="utf-8"))
        except jinja2.TemplateSyntaxError as exc:
            findings.append((("agents", aid, "template"), f"{path}:{exc.lineno}: {exc.message}"))
    return findings


__all__ = ["check_references", "check_files", "COMPONENT_KINDS"]
