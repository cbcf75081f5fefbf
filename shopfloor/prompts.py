"""Render the agents' prompts from the plant and the Jinja templates in ``prompts/``.

Templates use ``StrictUndefined``: a missing variable is an error, never an empty string.
:meth:`PromptRenderer.operator_parts` splits a prompt into its static prefix (everything
before the event log, cacheable) and the dynamic rest.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jinja2

from shopfloor.calls import BoundCall
from shopfloor.eventlog import first_quoted
from shopfloor.events import Event, EventParseError, format_event_log, parse_event_line
from shopfloor.plant.components import DEFAULT_GROUPS
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import TASK_TRIGGER_KINDS, Function, Module, Param, Procedure, SopStep
from shopfloor.registry import UnknownName, did_you_mean
from shopfloor.sop import RuleMatcher

_SPLIT = "\x00EVENTS\x00"

_NUMBER_WORDS = ["no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"]

_GROUP_INTROS = {
    "conveyors": ("There {are} {n} conveyor{s} in this automation module. They are used to transport the workpiece:"),
    "sensors": "There are several sensors along the conveyors:",
    "actuators": "There are several actuators along the conveyors:",
    "machines": "There are further machines in this automation module:",
}
_GROUP_ORDER = ["conveyors", "sensors", "actuators", "machines"]


def _number(n: int) -> str:
    return _NUMBER_WORDS[n] if n < len(_NUMBER_WORDS) else str(n)


def _quote(v) -> str:
    return f'"{v}"' if isinstance(v, str) else (str(int(v)) if isinstance(v, float) and v.is_integer() else str(v))


def _and_list(items: list[str], word: str) -> str:
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + f"{',' if len(items) > 2 else ''} {word} " + items[-1]


def reason_form(template: str) -> str:
    """A step's ``reason:`` template as a reader sees it: each value the SOP program fills in
    shown as ``<name>`` (``{{ task.criterion }}`` -> ``<criterion>``) and each choice as its
    alternatives (``{{ 'a' if c else 'b' }}`` -> ``a / b``). The prompt shows it under its step,
    so the reason a step asks for is in the prompt, not only in the plant's SOP program."""
    from jinja2 import nodes

    def value(node) -> str:
        if isinstance(node, nodes.Const):
            return str(node.value)
        if isinstance(node, nodes.CondExpr):
            alts = [value(node.expr1)] + ([value(node.expr2)] if node.expr2 is not None else [])
            return " / ".join(a for a in alts if a)
        if isinstance(node, nodes.Getattr):
            return f"<{node.attr}>"
        if isinstance(node, nodes.Getitem) and isinstance(node.arg, nodes.Const):
            return f"<{node.arg.value}>"
        if isinstance(node, nodes.Name):
            return f"<{node.name}>"
        if isinstance(node, nodes.Filter) and node.node is not None:
            return value(node.node)
        if isinstance(node, nodes.Concat):
            return "".join(value(n) for n in node.nodes)
        return "<value>"

    try:
        tree = jinja2.Environment().parse(template)
    except jinja2.TemplateSyntaxError:
        return template
    out: list[str] = []
    for node in tree.body:
        if not isinstance(node, nodes.Output):
            return template  # statements ({% if %} ...): shown as written
        for part in node.nodes:
            out.append(part.data if isinstance(part, nodes.TemplateData) else value(part))
    return "".join(out)


def param_hint(p: Param) -> str:
    """The 'Acceptable values ...' / 'Typical values ...' tail of a parameter line."""
    out = ""
    sep = "" if p.description.endswith((".", "!", "?")) or not p.description else "."
    if p.enum:
        out += f"{sep} Acceptable values are {_and_list([_quote(e) for e in p.enum], 'or')}."
        sep = ""
    if p.min is not None or p.max is not None:
        lo = "" if p.min is None else f"at least {_quote(p.min)}"
        hi = "" if p.max is None else f"at most {_quote(p.max)}"
        out += f"{sep} Values are {' and '.join(x for x in (lo, hi) if x)}."
        sep = ""
    if p.typical:
        out += f"{sep} Typical values are {_and_list([_quote(t) for t in p.typical], 'and')}."
    return out


def step_call(do: str) -> str:
    """A step's ``do:`` as the prompt shows it: what the SOP program fills in from the events
    (``{{ ... }}``) as ``...``."""
    return _TEMPLATE_VAR.sub("...", do)


def call_of(fn: Function, *values) -> str:
    """A call of ``fn`` with ``values`` for its parameters in order, written in the function's
    call style: ``call_of(alert, '<what>')`` gives ``alert_to_supervisor('<what>')``."""
    return BoundCall(fn, tuple(zip((p.name for p in fn.params), values))).canonical()


#: Effect type → template variable of the module's function with that effect (None if none).
EFFECT_FUNCTIONS = {"alert": "alert_function", "no_action": "idle_function", "emergency_stop": "stop_function"}


def effect_functions(module: Module) -> dict[str, Function | None]:
    """The template variables that name the module's alert, idle and stop functions
    (:data:`EFFECT_FUNCTIONS`), so that templates write no function name of their own."""
    return {var: module.function_of_effect(effect) for effect, var in EFFECT_FUNCTIONS.items()}


@dataclass(frozen=True)
class LatestEventHint:
    """What a small model needs next to the log: the task, the newest event, its SOP step(s).

    Derived only from the plant (event rule templates and SOP ``when`` rules), never from
    expected answers. ``steps`` is empty when no SOP step answers the event."""

    task: str | None
    event: str | None
    steps: tuple[str, ...] = ()
    calls: tuple[str, ...] = ()  # the steps' calls; template variables shown as "..."


_TEMPLATE_VAR = re.compile(r"\{\{.*?\}\}")
HINTS = ("none", "step", "call")


def _events_of(events: list[Event] | str) -> list[Event]:
    if not isinstance(events, str):
        return list(events)
    out = []
    for line in events.splitlines():
        if line.strip():
            try:
                out.append(parse_event_line(line, seq=len(out)))
            except EventParseError:
                continue
    return out


def _choose_procedure(procs: list[Procedure], task_text: str) -> Procedure | None:
    """The procedure whose name/title shares the most word stems with the task."""
    if not procs:
        return None
    if len(procs) == 1 or not task_text:
        return procs[0] if len(procs) == 1 else None
    words = {w[:5] for w in re.findall(r"[a-z]+", task_text.lower()) if len(w) > 3}

    def score(p: Procedure) -> int:
        return len(words & {w[:5] for w in re.findall(r"[a-z]+", f"{p.name} {p.title or ''}".lower()) if len(w) > 3})

    best = max(procs, key=score)
    return best if score(best) > 0 else None


def current_task(loaded: LoadedPlant, module_id: str, events: list[Event] | str) -> str | None:
    """The module's current task: the text of its newest task event in ``events`` (an agent's
    whole log, not only its prompt window), without the «« »» data marks (templates put them
    back); None before the first task.

    Events that name their rule are recognised by it; parsed log lines by the module's rules
    (whose variables come without the marks)."""
    module = loaded.plant.modules[module_id]
    task_rules = module.task_rules
    matcher: RuleMatcher | None = None
    for e in reversed(_events_of(events)):
        if e.scope != module.name or (e.rule is not None and e.rule not in task_rules):
            continue
        quoted = first_quoted(e.text) if e.rule is not None else None
        if quoted is not None:
            return quoted
        matcher = matcher or RuleMatcher(loaded, module_id)
        got = matcher.match(e.text)
        if got is not None and got[0].rule.trigger.kind in TASK_TRIGGER_KINDS:
            return str(got[1].get("task") or e.text)
        if e.rule is not None:
            return e.text  # a task event whose text its rule no longer reads: the whole line
    return None


def _matched(loaded: LoadedPlant, module_id: str, events: list[Event] | str) -> list[tuple[Event, Any, dict]]:
    """Each event with the module's rule that reads it (None where none does) and its variables."""
    matcher = RuleMatcher(loaded, module_id)
    seen = []
    for e in _events_of(events):
        got = matcher.match(e.text)
        seen.append((e, got[0] if got else None, got[1] if got else {}))
    return seen


def _newest_not_call(seen: list[tuple[Event, Any, dict]]) -> tuple[Event, Any] | None:
    """The newest of :func:`_matched`'s events that is not the log line of a call, with its rule."""
    return next(((e, r) for e, r, _ in reversed(seen) if r is None or r.rule.trigger.kind != "call"), None)


def latest_event(loaded: LoadedPlant, module_id: str, events: list[Event] | str) -> str | None:
    """The text of the newest event that is not the log line of a call (None if there is none):
    what operator option ``latest_event`` names again after the log."""
    newest = _newest_not_call(_matched(loaded, module_id, events))
    return newest[0].text if newest else None


NO_PLANT_EVENT = "none"


def latest_plant_event(loaded: LoadedPlant, module_id: str, events: list[Event] | str) -> str:
    """The text of the newest plant event since the module's last call (:data:`NO_PLANT_EVENT`
    if there is none): what operator option ``latest_plant_event`` names after the log. Task
    events (level planning, or read by a task rule) are skipped; the log line of a call ends
    the search."""
    for e, r, _ in reversed(_matched(loaded, module_id, events)):
        kind = r.rule.trigger.kind if r is not None else None
        if kind == "call":
            break
        if e.level == "planning" or kind in TASK_TRIGGER_KINDS:
            continue
        return e.text
    return NO_PLANT_EVENT


def latest_event_hint(loaded: LoadedPlant, module_id: str, events: list[Event] | str) -> LatestEventHint:
    """The task, the newest event that is not the log line of a call, and the SOP steps for it."""
    module = loaded.plant.modules[module_id]
    seen = _matched(loaded, module_id, events)
    task = current_task(loaded, module_id, events)
    calls = [
        str(v.get("call", "")).split("(", 1)[0].strip()
        for _, r, v in seen
        if r is not None and r.rule.trigger.kind == "call"
    ]
    latest = _newest_not_call(seen)
    if latest is None:
        return LatestEventHint(task, None)
    event, rule = latest
    if rule is None:
        return LatestEventHint(task, event.text)
    proc = _choose_procedure(module.sop, task or "")
    ordered = ([proc] if proc else []) + [p for p in module.sop if p is not proc]
    for p in ordered:
        matching = [(i, st) for i, st in enumerate(p.steps) if st.when == rule.ref]
        if not matching:
            continue
        # Progress through the procedure: the step after the last one whose call was made.
        done = -1
        for name in calls:
            for i, st in enumerate(p.steps):
                if i > done and st.do and st.do.split("(", 1)[0].strip() == name:
                    done = i
                    break
        later = [st for i, st in matching if i > done]
        steps: list[SopStep] = later[:1] or [st for _, st in matching][:2]
        steps = [st for st in steps if st.do] or steps
        calls = tuple(step_call(st.do) for st in steps if st.do)
        return LatestEventHint(task, event.text, tuple(st.text for st in steps), calls)
    return LatestEventHint(task, event.text)


@dataclass
class ComponentGroup:
    name: str
    intro: str
    components: list


class PromptRenderer:
    def __init__(self, loaded: LoadedPlant, prompts_dir: str | Path | None = None) -> None:
        self.loaded = loaded
        self.plant = loaded.plant
        self.env = jinja2.Environment(
            loader=jinja2.FileSystemLoader(str(prompts_dir or loaded.prompts_dir)),
            undefined=jinja2.StrictUndefined,
            trim_blocks=True,
            lstrip_blocks=True,
            keep_trailing_newline=False,
            autoescape=False,
        )
        self.env.globals["param_hint"] = param_hint
        self.env.globals["call_of"] = call_of
        self.env.filters["json_string"] = lambda v: json.dumps(str(v), ensure_ascii=False)
        self.env.filters["reason_form"] = reason_form
        self.env.filters["step_call"] = step_call

    # --- context ------------------------------------------------------------------
    def component_groups(self, module: Module) -> list[ComponentGroup]:
        groups: dict[str, list] = {}
        for c in module.components:
            groups.setdefault(c.group or DEFAULT_GROUPS.get(c.kind, "machines"), []).append(c)
        ordered = [g for g in _GROUP_ORDER if g in groups] + [g for g in groups if g not in _GROUP_ORDER]
        out = []
        for g in ordered:
            items = groups[g]
            n = len(items)
            intro = _GROUP_INTROS.get(g, f"{g.capitalize()}:").format(
                are="is" if n == 1 else "are", n=_number(n), s="" if n == 1 else "s"
            )
            if g == "conveyors" and module.component_intro:
                intro = module.component_intro
            out.append(ComponentGroup(g, intro, items))
        return out

    def _agent_module(self, agent_or_module: str) -> tuple[str, Module]:
        plant = self.plant
        if agent_or_module in plant.modules:
            return agent_or_module, plant.modules[agent_or_module]
        agent = plant.agents.get(agent_or_module)
        if agent is not None and agent.module:
            return agent.module, plant.modules[agent.module]

        choices = list(plant.modules) + [a for a, ag in plant.agents.items() if ag.module]
        raise UnknownName(
            f"unknown module or operator agent {agent_or_module!r}."
            f"{did_you_mean(agent_or_module, choices)} Known: {', '.join(choices)}"
        )

    def _template_for(self, agent_or_module: str, default: str) -> str:
        """An agent id renders with that agent's template; a module id with the full
        reference layout (``operator.j2``)."""
        agent = self.plant.agents.get(agent_or_module)
        if agent is not None and agent.role == "operator":
            return agent.template_name
        return default

    # --- rendering ----------------------------------------------------------------
    def operator_parts(
        self,
        agent_or_module: str,
        events: list[Event] | str,
        retry_error: str | None = None,
        *,
        hint: bool | str = False,
        history: list[Event] | str | None = None,
    ) -> tuple[str, str]:
        """(static prefix, dynamic rest) of an operator prompt; their concatenation is the prompt.

        ``events`` is what the log part shows (the agent's window); ``history`` the agent's
        whole log (default: ``events``), where the template's ``task`` (:func:`current_task`)
        is looked up, so a task that has scrolled out of the window is still named.

        ``hint`` (one of :data:`HINTS`; True means ``step``): after the event log, name the
        current task, the latest event and the SOP step for it (:func:`latest_event_hint`),
        where a small model attends most; ``call`` adds the step's call as the SOP writes it."""
        level = {True: "step", False: "none", None: "none"}.get(hint, hint)  # type: ignore[arg-type]
        if level not in HINTS:
            raise ValueError(f"hint must be one of {HINTS}, got {hint!r}")
        module_id, module = self._agent_module(agent_or_module)
        template = self.env.get_template(self._template_for(agent_or_module, "operator.j2"))
        agent = self.plant.agents.get(agent_or_module)
        operator = agent if agent is not None and agent.role == "operator" else None
        hint_value = latest_event_hint(self.loaded, module_id, events) if level != "none" else None
        # The hint names its own event; without one, the layout option names the newest event.
        latest: str | None = None
        if hint_value is not None:
            latest = hint_value.event
        elif operator is not None and operator.latest_event:
            latest = latest_event(self.loaded, module_id, events)
        text = template.render(
            plant=self.plant,
            module=module,
            module_id=module_id,
            component_groups=self.component_groups(module),
            functions=module.functions,
            events_text=_SPLIT,
            retry_error=retry_error,
            hint=hint_value,
            hint_calls=level == "call",
            sop_calls=operator is not None and operator.sop_calls,
            latest_event=latest,
            latest_plant_event=(
                latest_plant_event(self.loaded, module_id, events)
                if operator is not None and operator.latest_plant_event
                else None
            ),
            task=current_task(self.loaded, module_id, events if history is None else history),
            **effect_functions(module),
        )
        events_text = events if isinstance(events, str) else format_event_log(events)
        if _SPLIT not in text:
            raise ValueError("the operator template must render {{ events_text }}")
        prefix, rest = text.split(_SPLIT, 1)
        return prefix, events_text + rest

    def operator(
        self,
        agent_or_module: str,
        events: list[Event] | str,
        retry_error: str | None = None,
        *,
        hint: bool | str = False,
        history: list[Event] | str | None = None,
    ) -> str:
        prefix, rest = self.operator_parts(agent_or_module, events, retry_error, hint=hint, history=history)
        return prefix + rest

    def manager(self, order: str, events: list[Event] | str = "") -> str:
        agent = next((a for a in self.plant.agents.values() if a.role == "manager"), None)
        template = self.env.get_template(agent.template_name if agent else "manager.j2")
        modules = [{"id": mid, "module": m} for mid, m in self.plant.modules.items()]
        events_text = events if isinstance(events, str) else format_event_log(events)
        return template.render(plant=self.plant, modules=modules, order=order, events_text=events_text)

    def manager_parts(self, order: str, events: list[Event] | str = "") -> tuple[str, str]:
        """The manager prompt as (static prefix, order part): split before the last
        ``Order: ««`` line, so the plant's part is the same for every order (the local
        runtime caches it; fine-tuning tokenizes the two parts the same way). A template
        without that line is all prefix."""
        prompt = self.manager(order, events)
        cut = prompt.rfind("Order: «« " + order)
        if cut <= 0:
            return prompt, ""
        return prompt[:cut], prompt[cut:]

    def summarizer(self, events: list[Event] | str, order: str | None = None) -> str:
        agent = next((a for a in self.plant.agents.values() if a.role == "summarizer"), None)
        template = self.env.get_template(agent.template_name if agent else "summarizer.j2")
        events_text = events if isinstance(events, str) else format_event_log(events)
        return template.render(plant=self.plant, order=order, events_text=events_text)

    def for_agent(self, agent_id: str, events: list[Event] | str = "", order: str = "") -> str:
        agent = self.plant.agents[agent_id]
        if agent.role == "operator":
            return self.operator(agent_id, events)
        if agent.role == "manager":
            return self.manager(order or "(no order yet)", events)
        return self.summarizer(events, order or None)
