"""Create test cases at scale by operating the twin with the SOP teacher.

A generator spec (``plants/generators/<plant>.yaml``) holds recipes: Jinja templates of a
scenario, its order and its plan, with variables to draw, plus fault templates. For each
scenario the generator draws a recipe and its variables from the seed, injects one fault
in a ``fault_rate`` share of the scenarios, runs the episode in lockstep with every agent
answered by the SOP teacher, and records every decision point as a test case: the events
the agent's prompt showed, split into history and the new events since its last call,
and the teacher's call. Answers to faults the SOP does not cover are ``unexpected``;
"nothing to do" answers are kept at ``idle_rate``. One suite per scenario.
"""

from __future__ import annotations

import dataclasses
import os
import random
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import Field

from shopfloor.calls import calls_equal, calls_match_lenient, canonical_text
from shopfloor.dataset.model import POINT_HISTORY, Manifest, TestCase, TestPoint, split_new_events, write_dataset
from shopfloor.dataset.spec import StrictModel, load_yaml_model, render_spec
from shopfloor.llm.answer import AnswerError, parse_decision
from shopfloor.plant.loader import LoadedPlant


class Recipe(StrictModel):
    name: str
    weight: float = Field(1.0, gt=0)
    order: str
    plan: list[dict[str, str]] = Field(min_length=1)
    scenario: str = Field(description="Jinja template of a scenario file.")
    situation: str | None = Field(
        None,
        description="Tag of the unexpected situation the recipe itself makes "
        "(e.g. a requested workpiece that is not in storage).",
    )


class GeneratorSpec(StrictModel):
    plant: str
    variables: dict[str, list[Any]] = Field(default_factory=dict)
    recipes: list[Recipe] = Field(min_length=1)
    fault_rate: float = Field(0.5, ge=0, le=1)
    unexpected_ratio: float = Field(0.3, gt=0, lt=1, description="Share of unexpected cases after balancing.")
    idle_turns: int = Field(
        1,
        ge=1,
        description="Picks per balancing round for a module's 'nothing to do' "
        "stratum (1: the same share as each SOP step).",
    )
    idle_by_trigger: bool = Field(
        False, description="Take each module's 'nothing to do' cases round robin over the event that triggered them."
    )
    faults: list[dict[str, Any]] = Field(default_factory=list)
    fault_variables: dict[str, list[Any]] = Field(default_factory=dict)


def load_spec(path: Path) -> GeneratorSpec:
    return load_yaml_model(path, GeneratorSpec)


def _coerce(value: Any) -> Any:
    """Rendered templates are strings; numbers in fault fields should be numbers again."""
    if isinstance(value, dict):
        return {k: _coerce(v) for k, v in value.items()}
    if isinstance(value, str):
        try:
            return yaml.safe_load(value) if value.strip() and value.strip()[0].isdigit() else value
        except yaml.YAMLError:
            return value
    return value


@dataclass
class Draw:
    index: int
    recipe: Recipe
    variables: dict
    order: str
    plan: list[dict]
    scenario_text: str
    fault: dict | None

    @property
    def name(self) -> str:
        tag = self.fault["fault"] if self.fault else "normal"
        return f"{self.index:04d}-{self.recipe.name}-{tag}"


def draw(spec: GeneratorSpec, rng: random.Random, index: int, fault_kind: str | None = None) -> Draw:
    recipe = rng.choices(spec.recipes, weights=[r.weight for r in spec.recipes])[0]
    variables = {k: rng.choice(v) for k, v in spec.variables.items()}
    fault = None
    if fault_kind is not None or (spec.faults and rng.random() < spec.fault_rate):
        fv = {**variables, **{k: rng.choice(v) for k, v in spec.fault_variables.items()}}
        candidates = [f for f in spec.faults if fault_kind is None or f["fault"] == fault_kind]
        fault = _coerce(render_spec(rng.choice(candidates), fv))
    order = " ".join(render_spec(recipe.order, variables).split())
    plan = render_spec(recipe.plan, variables)
    scenario_text = render_spec(recipe.scenario, variables)
    return Draw(index, recipe, variables, order, plan, scenario_text, fault)


@dataclass
class GenerateStats:
    scenarios: int = 0
    completed: int = 0
    stopped: int = 0
    other: int = 0
    decisions: int = 0
    kept: int = 0
    failures: list[str] = field(default_factory=list)


class OnPolicy:
    """A backend for on-policy data (DAgger): the learner model acts (the SOP teacher, with
    probability ``beta``), and the teacher labels every decision point the learner's actions
    lead to, so the dataset holds the states a fine-tuned model really visits, its own
    mistakes' consequences included, with the SOP program's answer for each.

    ``intervene``: where the learner's answer does not match the teacher's (leniently: an
    alert in other words is a match), the teacher's command is executed instead (expert
    intervention, as in HG-DAgger). The episode then stays on a history the SOP program
    reads reliably, so every later mistake of the learner is labelled too, deep into the
    scenario, instead of only its first one."""

    def __init__(
        self, teacher, learner, learner_model: str, beta: float, rng: random.Random, intervene: bool = False
    ) -> None:
        self.teacher, self.learner, self.learner_model = teacher, learner, learner_model
        self.beta, self.rng, self.intervene = beta, rng, intervene
        #: Per module, how the learner did on its last decision: None where the teacher
        #: acted, True where its answer was wrong (strictly), False where it was right.
        self.wrong: dict[str, bool | None] = {}

    def complete(self, request):
        taught = self.teacher.complete(request)  # also sets teacher.last (the label)
        if request.response != "call":
            return taught
        if self.rng.random() < self.beta:
            self.wrong[request.module_id] = None
            return taught
        reply = self.learner.complete(dataclasses.replace(request, model=self.learner_model))
        module = self.teacher.loaded.plant.modules[request.module_id]
        fns = module.function_map
        label = canonical_text(self.teacher.last[request.module_id].call or module.idle_call(), fns)
        try:
            said = parse_decision(reply.text, fns).call.canonical()
        except AnswerError:
            said = None
        self.wrong[request.module_id] = said is None or not calls_equal(said, label, fns)
        if self.intervene and (said is None or not calls_match_lenient(said, label, fns)):
            return taught
        return reply


def run_draw(
    loaded: LoadedPlant,
    d: Draw,
    seed: int,
    idle_rate: float,
    rng: random.Random,
    max_sim_s: float = 1500.0,
    learner: str | None = None,
    beta: float = 0.0,
    learner_backend=None,
    intervene: bool = False,
) -> tuple[list[TestCase], str]:
    """Run one drawn scenario with the SOP teacher (or, with ``learner``, on policy: see
    :class:`OnPolicy`); return its cases and the episode state."""
    from services.twin_mujoco import parse_scenario
    from shopfloor.orchestration.episode import Episode
    from shopfloor.teacher import SopTeacher

    data = yaml.safe_load(d.scenario_text)
    data["order"] = d.order
    data["seed"] = seed
    if d.fault:
        data.setdefault("faults", []).append(d.fault)
    scenario = parse_scenario(yaml.safe_dump(data, sort_keys=False), f"<{d.name}>", plant=loaded.plant)
    teacher = SopTeacher(loaded, default_plan=d.plan)
    policy = None
    if learner is not None:
        from shopfloor.llm.backends import backend_for

        policy = OnPolicy(
            teacher,
            learner_backend or backend_for(learner),
            learner,
            beta,
            random.Random(rng.random()),
            intervene=intervene,
        )
    cases: list[TestCase] = []
    derailed: set[str] = set()

    def on_decision(agent, events, outcome) -> None:
        answer = teacher.last.get(agent.module_id)
        if answer is None or not outcome.decision.valid or agent.module_id in derailed:
            return
        label, disagreed = outcome.decision.call, None
        if policy is not None:  # the teacher's answer is the label, whoever acted
            module = loaded.plant.modules[agent.module_id]
            label = canonical_text(answer.call or module.idle_call(), module.function_map)
            disagreed = policy.wrong.get(agent.module_id)
        # On policy, every point where the learner went wrong is kept. Without intervention,
        # after a module's first wrong action its history is no longer one the SOP program
        # reads reliably (it tracks progress by the calls made), so that module's later
        # points are not labelled; with it, the teacher's command was executed instead.
        if disagreed and not policy.intervene:
            derailed.add(agent.module_id)
        if answer.kind == "idle" and not disagreed and rng.random() >= idle_rate:
            return
        # The point keeps more history than one prompt shows, so that agents with a longer
        # window (another template, another model) can be evaluated on the same cases.
        seen = [e for e in agent.history if e.seq <= events[-1].seq][-POINT_HISTORY:] if events else []
        history, new = split_new_events(seen, agent.module)
        if not new:
            return
        tags = {"station": agent.module.name, "scenario": d.name, "recipe": d.recipe.name}
        if answer.kind == "idle":
            tags["idle"] = "true"
        if policy is not None:
            tags["on_policy"] = "true"
            tags["learner"] = "teacher" if disagreed is None else ("wrong" if disagreed else "right")
        situation = d.fault["fault"] if d.fault else d.recipe.situation
        if situation:
            tags["scenario_fault"] = situation
            if answer.kind == "unexpected":
                tags["fault"] = situation
        cases.append(
            TestCase(
                id=f"{d.name}-{len(cases):03d}",
                point=TestPoint(module=agent.module_id, agent=agent.agent_id, history=history, new=new),
                expected=label,
                reason=answer.reason[:300],
                type="unexpected" if answer.kind == "unexpected" else "sop",
                tags=tags,
            )
        )

    with Episode(
        loaded, lambda m: policy or teacher, scenario=scenario, seed=seed, record=False, on_decision=on_decision
    ) as ep:
        result = ep.run(d.order, max_sim_s=max_sim_s)
    return cases, result.state


def balance(
    suites: dict[str, list[TestCase]],
    ratio: float,
    rng: random.Random,
    max_cases: int | None = None,
    idle_by_trigger: bool = False,
    idle_turns: int = 1,
    min_sop: int = 0,
    by_branch: bool = False,
) -> dict[str, list[TestCase]]:
    """Keep every unexpected case and a stratified sample of the sop ones (by module and
    function, so rare steps stay) so that unexpected cases make up about ``ratio``.

    ``idle_by_trigger``: take a module's "nothing to do" cases round robin over the event that
    triggered them. In a closed loop most decisions are no_action, after many different events
    (a task received before the carrier, the module's own conveyor starting, a holder
    rising...), and a plain shuffle keeps a handful of arbitrary ones. The module's idle
    stratum keeps its one share of the round robin over functions, so idle cases do not
    crowd out the SOP steps; ``idle_turns`` gives it that many picks per round instead (in
    a closed loop waiting is the commonest right answer).

    ``min_sop``: keep at least this many sop cases (where there are so many) however few the
    unexpected ones are: a plant whose faults seldom reach an alert would otherwise keep only
    a couple of sop cases per alert and lose most of what the teacher labelled.

    ``by_branch``: a stratum per branch of a step, not per function: ``set_diverter('divert')``
    and ``set_diverter('continue')`` are two (calls that differ in their text arguments; numbers
    do not make branches). A step that chooses by what it reads (divert a damaged parcel, else
    continue) otherwise keeps its branches in the ratio the scenarios drew them, and a model
    trained on it learns the commoner branch instead of the choice."""
    cases = [c for cs in suites.values() for c in cs]
    unexpected = [c for c in cases if c.type == "unexpected"]
    sop = [c for c in cases if c.type == "sop"]
    target = int(len(unexpected) * (1 - ratio) / ratio) if unexpected else len(sop)
    target = max(target, min(min_sop, len(sop)))
    if max_cases is not None:
        target = min(target, max(0, max_cases - len(unexpected)))
    strata: dict[tuple[str, str], list[TestCase]] = {}
    for c in sop:
        kind = branch_of(c.expected) if by_branch else c.expected.split("(", 1)[0]
        strata.setdefault((c.point.module, kind), []).append(c)
    turns = {}
    for key, group in strata.items():
        rng.shuffle(group)
        idle = any(c.tags.get("idle") == "true" for c in group)
        if idle_by_trigger and idle:
            strata[key] = _interleave_by_trigger(group)
        turns[key] = max(1, idle_turns) if idle else 1
    kept: list[TestCase] = []
    keys = sorted(strata)
    while len(kept) < target and any(strata[k] for k in keys):
        for k in keys:  # round robin over strata
            for _ in range(turns[k]):
                if strata[k] and len(kept) < target:
                    kept.append(strata[k].pop())
    keep_ids = {c.id for c in kept} | {c.id for c in unexpected}
    out = {name: [c for c in cs if c.id in keep_ids] for name, cs in suites.items()}
    return {name: cs for name, cs in out.items() if cs}


_NUMBER = re.compile(r"(?<![\w'\"])-?\d+(\.\d+)?")


def branch_of(call: str) -> str:
    """The branch a call takes: its text without numeric arguments (``run_belts('forward', 6)`` and
    ``run_belts('forward', 7)`` are one branch; ``set_diverter('divert')`` and
    ``set_diverter('continue')`` two)."""
    return _NUMBER.sub("#", call.strip())


def _interleave_by_trigger(group: list[TestCase]) -> list[TestCase]:
    """Reorder (for popping from the end) so that consecutive picks cycle through the
    triggering events, most common first; order within a trigger is kept."""
    by: dict[str, list[TestCase]] = {}
    for c in group:
        by.setdefault(c.point.new[-1].rule or "" if c.point.new else "", []).append(c)
    queues = sorted(by.values(), key=lambda q: (-len(q), q[0].id))
    picks: list[TestCase] = []
    while any(queues):
        for q in queues:
            if q:
                picks.append(q.pop())
    return picks[::-1]


def generate(
    loaded: LoadedPlant,
    spec: GeneratorSpec,
    out: Path,
    scenarios: int,
    seed: int = 0,
    idle_rate: float = 0.15,
    every_fault: bool = True,
    max_cases: int | None = None,
    progress=None,
    learner: str | None = None,
    beta: float = 0.0,
    intervene: bool = False,
    params: dict[str, Any] | None = None,
    visited: list[TestCase] | None = None,
    min_sop: int = 0,
    runs: dict[int, tuple[str, list[TestCase], str] | str] | None = None,
    by_branch: bool = False,
) -> tuple[Manifest, GenerateStats]:
    """Generate ``scenarios`` suites into ``out`` (a dataset directory) reproducibly from ``seed``.
    ``params``: more to record in the manifest (e.g. where the spec is); ``visited``: a list
    that gets every case before balancing (what the teacher reached, e.g. for SOP coverage).

    ``runs``: scenario runs kept between calls with the same plant, spec and arguments (draw
    index -> name, cases and end state, or the error of a broken draw). The i-th draw depends
    only on the seed and i, so a second call for more scenarios runs only the new ones and
    writes what a call from scratch would."""
    rng = random.Random(seed)
    stats = GenerateStats()
    suites: dict[str, list[TestCase]] = {}
    kinds = sorted({f["fault"] for f in spec.faults}) if every_fault else []
    for i in range(scenarios):
        forced = kinds[i] if i < len(kinds) else None  # the first scenarios cover every fault kind
        d = draw(spec, rng, i, fault_kind=forced)  # drawn even when kept: it advances rng
        kept_run = runs.get(i) if runs is not None else None
        if isinstance(kept_run, str):
            stats.failures.append(kept_run)
            continue
        if kept_run is not None:
            _, cases, state = kept_run
        else:
            try:
                cases, state = run_draw(
                    loaded,
                    d,
                    seed + i,
                    idle_rate,
                    random.Random(seed * 100_003 + i),
                    learner=learner,
                    beta=beta,
                    intervene=intervene,
                )
            except Exception as exc:  # a broken draw is reported, not fatal
                stats.failures.append(f"{d.name}: {exc}")
                if runs is not None:
                    runs[i] = f"{d.name}: {exc}"
                continue
            if runs is not None:
                runs[i] = (d.name, list(cases), state)
        stats.scenarios += 1
        stats.completed += state == "completed"
        stats.stopped += state == "stopped"
        stats.other += state not in ("completed", "stopped")
        stats.decisions += len(cases)
        if visited is not None:
            visited.extend(cases)
        if cases:
            suites[d.name] = cases
        if progress:
            progress(i + 1, scenarios, d.name, state, len(cases))
    if learner is None:  # on-policy points are kept as visited (idle ones sampled at idle_rate)
        suites = balance(
            suites,
            spec.unexpected_ratio,
            random.Random(seed + 7),
            max_cases,
            idle_by_trigger=spec.idle_by_trigger,
            idle_turns=spec.idle_turns,
            min_sop=min_sop,
            by_branch=by_branch,
        )
    stats.kept = sum(len(cs) for cs in suites.values())
    generator = "sop-teacher-on-twin" + (" (on policy)" if learner else "")
    manifest = Manifest(
        plant=loaded.plant.name,
        plant_digest=loaded.digest,
        plant_file=os.path.relpath(loaded.path.resolve(), Path(out).resolve()) if loaded.path else None,
        generator=generator,
        seed=seed,
        params={
            "scenarios": scenarios,
            "idle_rate": idle_rate,
            "fault_rate": spec.fault_rate,
            "unexpected_ratio": spec.unexpected_ratio,
            "max_cases": max_cases,
            **({"min_sop": min_sop} if min_sop else {}),
            **({"by_branch": True} if by_branch else {}),
            "recipes": [r.name for r in spec.recipes],
            **({"idle_by_trigger": True} if spec.idle_by_trigger else {}),
            **({"idle_turns": spec.idle_turns} if spec.idle_turns != 1 else {}),
            **({"learner": learner, "beta": beta} if learner else {}),
            **({"intervene": True} if learner and intervene else {}),
            "decision_points": stats.decisions,
            "completed": stats.completed,
            "stopped": stats.stopped,
            "other": stats.other,
            "failures": stats.failures[:20],
            **(params or {}),
        },
    )
    return write_dataset(out, suites, manifest), stats
