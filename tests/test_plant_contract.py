"""Contract over every plant file: each agent's prompts render with strict undefined
variables and name nothing of another plant (its functions, component ids or module names).

Shared templates and generic code must take every name from the plant they render; a new
file in plants/ is picked up automatically."""

from __future__ import annotations

import re
from pathlib import Path

import jinja2
import pytest

from shopfloor.events import Event, parse_clock
from shopfloor.plant.loader import LoadedPlant, load_plant
from shopfloor.prompts import HINTS, PromptRenderer

ROOT = Path(__file__).resolve().parent.parent
PLANT_FILES = sorted((ROOT / "plants").glob("*.yaml"))
_LENIENT = jinja2.Environment()
_PLAIN_WORD = re.compile(r"^[a-z]+$")


def _names(loaded: LoadedPlant) -> dict[str, set[str]]:
    plant = loaded.plant
    return {
        "function": {f.name for m in plant.modules.values() for f in m.functions},
        # Component ids that are identifiers (H2, BG56, C1, fill_stop); a plain word such as
        # 'gate' or 'arm' may name a part of any plant in its own prose.
        "component": {c.id for m in plant.modules.values() for c in m.components if not _PLAIN_WORD.match(c.id)},
        "module": {m.name for m in plant.modules.values()},
    }


def _pattern(kind: str, name: str) -> re.Pattern:
    if kind == "function":  # as a call or a signature: name(
        return re.compile(rf"(?<![A-Za-z0-9_]){re.escape(name)}\(")
    return re.compile(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])")


def _small_log(loaded: LoadedPlant, module_id: str) -> list[Event]:
    """A task and the first few events of the module, rendered from its own rules."""
    plant = loaded.plant
    module = plant.modules[module_id]
    t = parse_clock(plant.plant.clock_start)
    out = []
    for rule in module.events:
        if rule.scopes is not None or rule.trigger.kind in ("call", "timeout"):
            continue
        text = (
            _LENIENT.from_string(rule.text)
            .render(module=module.name, task="the task", object="object", data={})
            .strip()
        )
        out.append(
            Event(
                t=t + len(out),
                scope=module.name,
                source=rule.source,
                level=rule.level,
                text=text,
                rule=rule.id,
                module=module_id,
            )
        )
        if len(out) == 4:
            break
    return out


def _prompts(loaded: LoadedPlant) -> list[tuple[str, str]]:
    r = PromptRenderer(loaded)
    out = []
    for mid in loaded.plant.modules:
        log = _small_log(loaded, mid)
        for events in ([], log):
            for hint in HINTS:
                out.append(
                    (
                        f"operator.j2 of {mid} ({len(events)} events, hint {hint})",
                        r.operator(mid, events, hint=hint, retry_error="the call was refused"),
                    )
                )
    for aid, agent in loaded.plant.agents.items():
        if agent.role == "operator":
            log = _small_log(loaded, agent.module)
            for events in ([], log):
                out.append((f"agent {aid} ({len(events)} events)", r.operator(aid, events)))
        else:
            out.append((f"agent {aid}", r.for_agent(aid, "", order="an order")))
    out.append(("summarizer", r.summarizer("", "an order")))
    return out


@pytest.mark.parametrize("path", PLANT_FILES, ids=lambda p: p.name)
def test_prompts_name_nothing_of_another_plant(path):
    loaded = load_plant(path)
    own = _names(loaded)
    own_all = set().union(*own.values())
    foreign: list[tuple[str, str, str]] = []  # (kind, name, other plant)
    for other_path in PLANT_FILES:
        if other_path == path:
            continue
        for kind, names in _names(load_plant(other_path)).items():
            foreign += [(kind, n, other_path.name) for n in sorted(names - own_all)]
    assert foreign, "no other plant to compare with"
    problems = []
    for what, text in _prompts(loaded):
        for kind, name, other in foreign:
            m = _pattern(kind, name).search(text)
            if m:
                line = text[text.rfind("\n", 0, m.start()) + 1 : text.find("\n", m.end())]
                problems.append(f"{path.name}: {what} names {kind} {name!r} of {other}: {line.strip()!r}")
    assert not problems, (
        "a shared template or generic code writes another plant's names; take them from "
        "the rendered plant instead:\n" + "\n".join(sorted(set(problems))[:40])
    )


@pytest.mark.parametrize("path", PLANT_FILES, ids=lambda p: p.name)
def test_every_agent_prompt_renders_with_strict_variables(path):
    loaded = load_plant(path)
    prompts = _prompts(loaded)
    assert prompts and all(text.strip() for _, text in prompts)
    assert PromptRenderer(loaded).env.undefined is jinja2.StrictUndefined  # an undefined variable is an error
