"""A small dataset walked from the plant's own SOP, for smoke runs before twin data exists.

:func:`sop_walk` follows one procedure of a module step by step: the event each step
answers (rendered from the module's event rule), the case "history so far + that event →
the step's call" (answered by :class:`shopfloor.sop.SopProgram`, so labels agree with the
SOP baseline), then the call's log line; and it puts the module's declared faults in at
random points ("unexpected" cases, answered with the declared reaction). It is no
substitute for the twin's data (no timing, no real outcomes), only a dataset of the same
shape for testing the fine-tuning pipeline end to end.
"""

from __future__ import annotations

import random
from pathlib import Path

import jinja2

from shopfloor.calls import CallError, parse_and_bind
from shopfloor.dataset.model import Manifest, TestCase, TestPoint, write_dataset
from shopfloor.events import Event, parse_clock
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import EventRule
from shopfloor.sop import SopProgram

_ENV = jinja2.Environment()  # lenient: a rule variable the walk does not know renders empty
_WORKPIECES = [
    "white plastic cylinder",
    "red plastic cylinder",
    "black metal cube",
    "blue plastic cube",
    "silver metal cylinder",
    "green plastic disc",
]


def _rule(loaded: LoadedPlant, module_id: str, ref: str) -> tuple[str, EventRule] | None:
    mid, _, rid = ref.rpartition(".")
    mid = mid or module_id
    module = loaded.plant.modules.get(mid)
    if module is None:
        return None
    rule = next((r for r in module.events if r.id == rid), None)
    return (mid, rule) if rule else None


def _operator_agent(loaded: LoadedPlant, module_id: str) -> str | None:
    return next((a for a, ag in loaded.plant.agents.items() if ag.module == module_id and ag.role == "operator"), None)


def sop_walk(
    loaded: LoadedPlant, module_id: str, *, seed: int = 0, procedure: int = 0, faults: int = 2, prefix: str = "walk"
) -> list[TestCase]:
    """The cases of one walk through procedure ``procedure`` of ``module_id`` (see the module doc)."""
    plant = loaded.plant
    module = plant.modules[module_id]
    if not module.sop:
        return []
    proc = module.sop[procedure % len(module.sop)]
    rng = random.Random(f"{seed}:{module_id}:{procedure}")
    workpiece = rng.choice(_WORKPIECES)
    others = [m.name for mid, m in plant.modules.items() if mid != module_id] or [module.name]
    pickup, destination = rng.sample(others, 2) if len(others) > 1 else (others[0], others[0])
    task = f"{proc.title or proc.name} of the '{workpiece}'"
    if any("task.destination" in (st.do or "") for st in proc.steps):
        task += f" from {pickup} to {destination}"
    program = SopProgram(loaded, module_id)
    agent = _operator_agent(loaded, module_id)
    t = parse_clock(plant.plant.clock_start) + rng.randint(0, 3600)
    name = module.name

    def event(rule: EventRule, scope_module: str, data: dict) -> Event:
        other = plant.modules[scope_module].name
        text = _ENV.from_string(rule.text).render(object="workpiece", module=other, task=task, data=data)
        return Event(
            t=t, scope=name, source=rule.source, level=rule.level, text=text.strip(), rule=rule.id, module=module_id
        )

    assigned = next(r for r in module.events if r.trigger.kind == "task_assigned" and r.scopes is None)
    events = [event(assigned, module_id, {})]
    cases: list[TestCase] = []
    args: dict = {}
    for step in proc.steps:
        found = _rule(loaded, module_id, step.when) if step.when else None
        if found is None:
            continue
        t += rng.randint(1, 6)
        data = {
            "info": workpiece,
            "description": workpiece,
            "station": pickup,
            "destination": pickup,
            "position": "A_13",
            "direction": "forward",
            **args,
        }
        ev = event(found[1], found[0], data)
        answer = program.decide(events + [ev])
        if answer.call is None or answer.step is not step:  # the walk went off the procedure
            continue
        try:
            bound = parse_and_bind(answer.call, module.function_map)
        except CallError:
            continue
        cases.append(
            TestCase(
                id=f"{prefix}-{module_id}-{seed}-{len(cases):02d}",
                point=TestPoint(module=module_id, agent=agent, history=list(events), new=[ev]),
                expected=bound.canonical(),
                reason=step.text,
                type="sop",
                tags={"generator": "sop_walk", "station": name},
            )
        )
        events.append(ev)
        call_rule = module.call_rules()[0]  # the module's own call sentence
        call_text = _ENV.from_string(call_rule.text).render(module=name, call=bound.canonical())
        events.append(
            Event(
                t=t,
                scope=name,
                source=call_rule.source,
                text=call_text.strip(),
                rule=call_rule.id,
                module=module_id,
            )
        )
        args = {k: int(v) if isinstance(v, float) and v.is_integer() else v for k, v in bound.as_dict().items()}
    reactions = sorted(module.expected_reactions.items())
    for ref, reaction in rng.sample(reactions, min(faults, len(reactions))):
        found = _rule(loaded, module_id, ref)
        if found is None or len(events) < 2:
            continue
        cut = rng.randint(1, len(events) - 1)
        history = events[:cut]
        ev = event(found[1], found[0], {"direction": "forward", "reason": "fault"}).model_copy(
            update={"t": history[-1].t + 2}
        )
        try:
            expected = parse_and_bind(reaction, module.function_map).canonical()
        except CallError:
            continue
        cases.append(
            TestCase(
                id=f"{prefix}-{module_id}-{seed}-f{len(cases):02d}",
                point=TestPoint(module=module_id, agent=agent, history=history, new=[ev]),
                expected=expected,
                reason=f"{ev.text} This is a failure the procedure does not cover.",
                type="unexpected",
                tags={"generator": "sop_walk", "station": name, "fault": ref},
            )
        )
    return cases


def sample_dataset(
    loaded: LoadedPlant, out: Path, *, modules: list[str] | None = None, walks: int = 3, seed: int = 0, faults: int = 2
) -> Manifest:
    """Write a dataset of SOP walks to ``out``: one suite per walk, ``walks`` per module."""
    plant = loaded.plant
    chosen = modules or [m for m, mod in plant.modules.items() if mod.sop]
    suites: dict[str, list[TestCase]] = {}
    for mid in chosen:
        n_proc = max(1, len(plant.modules[mid].sop))
        for w in range(walks):
            cases = sop_walk(loaded, mid, seed=seed * 1000 + w, procedure=w % n_proc, faults=faults)
            if cases:
                suites[f"walk-{mid}-{w:02d}"] = cases
    manifest = Manifest(
        plant=plant.name,
        plant_digest=loaded.digest,
        generator="shopfloor.finetune.sample.sop_walk",
        seed=seed,
        params={"walks": walks, "faults": faults, "modules": chosen},
    )
    return write_dataset(Path(out), suites, manifest)
