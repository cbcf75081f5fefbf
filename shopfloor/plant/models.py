"""The plant as data: pydantic models of the plant YAML (``extra="forbid"`` throughout).

Load plants with :func:`shopfloor.plant.load_plant`; these models only describe the
shape. Cross-references between parts are checked by :mod:`shopfloor.plant.checks`.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from functools import cached_property
from typing import Any, Literal, Protocol, TypeVar

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from shopfloor.plant.components import Component, ComponentBase, ShapeName
from shopfloor.plant.faults import trigger_fault_problem

Source = Literal["System", "Operator", "Manager"]
Level = Literal["field", "control", "planning"]
ParamType = Literal["string", "float", "int", "bool"]
Risk = Literal["low", "medium", "high"]
Policy = Literal["auto", "approve", "deny"]

IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Param(_Strict):
    name: str
    type: ParamType
    description: str = ""
    enum: list[str | int | float] | None = Field(None, description="Acceptable values.")
    min: float | None = None
    max: float | None = None
    typical: list[str | int | float] = Field(default_factory=list, description="Typical values.")
    free_text: bool = Field(False, description="Human text: compared leniently in evaluation.")
    max_length: int = Field(200, gt=0, description="Longest accepted string.")
    required: bool = True

    @field_validator("name")
    @classmethod
    def _ident(cls, v: str) -> str:
        if not IDENT.match(v):
            raise ValueError(f"parameter name {v!r} must be a Python identifier")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> Param:
        if self.enum is not None and self.free_text:
            raise ValueError("a parameter cannot be both free_text and an enum")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"min {self.min} is above max {self.max}")
        if (self.min is not None or self.max is not None) and self.type not in ("float", "int"):
            raise ValueError("min/max apply to float and int parameters only")
        return self


class Effect(_Strict):
    type: str = Field(description="Effect kind from the effect registry, e.g. conveyor_run.")
    component: str | None = Field(None, description="Component of this module it acts on.")
    module: str | None = Field(None, description="Other module it addresses (robot_request).")
    args: dict[str, Any] = Field(default_factory=dict, description="Fixed arguments.")


class Stamp(_Strict):
    """What a machine's run leaves on the workpiece, recorded in its data under ``result``:
    the call's ``params`` as a mapping (``paint: {color: red, mode: triangle}``), or, with no
    params, ``value`` (``inspected: true``); only when the call's arguments equal ``when``."""

    result: str = Field(description="Key of the workpiece's data it writes, e.g. 'paint'.")
    params: list[str] = Field(default_factory=list, description="Call parameters recorded under `result`.")
    value: Any = Field(True, description="What is written when `params` is empty.")
    when: dict[str, Any] = Field(default_factory=dict, description="Only when the call's arguments have these values.")
    colour: str | None = Field(None, description="Parameter whose value the workpiece is coloured with.")


class Function(_Strict):
    name: str
    description: str
    params: list[Param] = Field(default_factory=list)
    examples: list[str] = Field(default_factory=list, description="Typical example calls.")
    effect: Effect
    emits: list[str] = Field(default_factory=list, description="Event rule ids its effect may cause.")
    call_style: Literal["positional", "keyword"] = Field(
        "positional", description="How the canonical form writes its arguments."
    )
    stamps: list[Stamp] = Field(
        default_factory=list,
        description="What a successful run leaves on the workpiece (machine_run effects only).",
    )
    risk: Risk | None = Field(
        None,
        description="low | medium | high: what the gateway's policy (`gateway: policy:`) applies to "
        "a call. Default: from the effect type (alerts, checks and queries low, actuators medium).",
    )
    cooldown_s: float | None = Field(
        None,
        ge=0,
        description="The gateway refuses a call of this function less than this much plant time "
        "after the module's last executed one (a rate limit, like a cooldownMs).",
    )

    @field_validator("name")
    @classmethod
    def _ident(cls, v: str) -> str:
        if not IDENT.match(v):
            raise ValueError(f"function name {v!r} must be a Python identifier")
        return v

    def signature(self) -> str:
        return f"{self.name}({', '.join(p.name for p in self.params)})"

    def param(self, name: str) -> Param | None:
        return next((p for p in self.params if p.name == name), None)


class Trigger(_Strict):
    kind: str = Field(description="Trigger kind from the trigger registry.")
    component: str | None = None
    function: str | None = None
    outcome: str | None = None
    fault: str | None = None
    after: float | None = Field(None, gt=0)
    where: dict[str, Any] = Field(default_factory=dict, description="Data fields that must match.")

    @field_validator("fault")
    @classmethod
    def _known_fault(cls, v: str | None) -> str | None:
        problem = None if v is None else trigger_fault_problem(v)
        if problem is not None:
            raise ValueError(problem)
        return v


class EventRule(_Strict):
    id: str
    trigger: Trigger
    text: str = Field(description="Jinja template of the event sentence.")
    source: Source = "System"
    level: Level = "control"
    scopes: list[str] | None = Field(
        None, description="Scopes it is logged under (module display names or MES); default: own."
    )


#: The sentence of an accepted call where a module declares no rule of trigger ``call``.
BUILTIN_CALL_TEXT = "{{ module }} calls function: {{ call }}."


class SopStep(_Strict):
    text: str
    when: str | None = Field(None, description="Event rule id this step answers.")
    do: str | None = Field(None, description="The call this step makes (may hold {{ task.* }}).")
    reason: str | None = Field(
        None,
        description="The reason the SOP program gives when it takes this step "
        "(may hold {{ task.* }}, e.g. the task's value the call's argument comes from); "
        "default: the step's text.",
    )


class Procedure(_Strict):
    name: str
    title: str | None = None
    steps: list[SopStep] = Field(min_length=1)
    done: list[str] = Field(
        default_factory=list,
        description="Event rule refs (rule_id or module_id.rule_id) that complete a task of this procedure.",
    )


class Interlock(_Strict):
    """A safety interlock of the runner's shield: while engaged, calls to ``blocks`` never
    reach the plant (the decision is recorded as blocked and the agent waits for its next
    event). It is engaged when the module logs a call to one of ``on_calls`` or one of the
    ``on_events`` rules, and released by one of the ``until`` rules (or, as a watchdog, after
    ``timeout_s`` of plant time, for an outcome the plant reports with no event)."""

    id: str
    text: str = Field(description="What the interlock guards against, for people: 'the robot arm is moving'.")
    blocks: list[str] = Field(min_length=1, description="Functions it refuses while engaged.")
    on_calls: list[str] = Field(default_factory=list, description="Functions whose logged call engages it.")
    on_events: list[str] = Field(default_factory=list, description="Event rule ids that engage it.")
    until: list[str] = Field(min_length=1, description="Event rule ids that release it.")
    timeout_s: float = Field(120.0, gt=0, description="Release after this much plant time without an `until` event.")

    @model_validator(mode="after")
    def _engaged_somehow(self) -> Interlock:
        if not self.on_calls and not self.on_events:
            raise ValueError(f"interlock {self.id!r} needs `on_calls:` or `on_events:` (what engages it)")
        return self


class Fragment(_Strict):
    """Structure shared by several modules (e.g. the transfer line); see ``Module.use``."""

    description: str = ""
    placement: Literal["before", "after"] = Field(
        "before", description="Whether its parts come before or after the module's own parts."
    )
    components: list[Component] = Field(default_factory=list)
    functions: list[Function] = Field(default_factory=list)
    events: list[EventRule] = Field(default_factory=list)
    expected_reactions: dict[str, str] = Field(
        default_factory=dict, description="Event rule id → expected call (see Module)."
    )


def _task_patterns(v: list[str] | None) -> list[str] | None:
    for p in v or []:
        try:
            rx = re.compile(p)
        except re.error as exc:
            raise ValueError(f"bad task pattern {p!r}: {exc}") from None
        if not [g for g in rx.groupindex if not g.startswith("_")]:
            raise ValueError(f"task pattern {p!r} names no variable: use a named group such as (?P<destination>...)")
    return v


TASK_PATTERNS_DOC = (
    "Regexes with named groups that read variables out of a task's text for SOP "
    "templates (``{{ task.<group> }}``), searched in order, later ones winning; groups "
    "whose name starts with _ are not variables. Whatever the patterns say, a task also "
    "has ``text``, its ``key: value`` pairs and the task's declared params."
)


class Transfer(_Strict):
    """How the manager writes a transfer task of a ``transport: true`` module: which of its
    capabilities is the transfer and which of that template's <...> slots name where the
    workpiece is taken from and where it is taken to."""

    capability: int = Field(0, ge=0, description="Index in `capabilities` of the transfer task template.")
    origin_slot: int = Field(0, ge=0, description="Index of the <...> slot that names the origin.")
    destination_slot: int = Field(1, ge=0, description="Index of the <...> slot that names the destination.")
    destination_variable: str = Field(
        "destination",
        description="The task variable (see `task_patterns`) that holds a transfer "
        "task's destination, for a plan's final transfer.",
    )

    @model_validator(mode="after")
    def _distinct(self) -> Transfer:
        if self.origin_slot == self.destination_slot:
            raise ValueError("origin_slot and destination_slot must be different slots")
        return self


#: Trigger kinds of a module's task events (the manager's assignment, its receipt).
TASK_TRIGGER_KINDS = ("task_assigned", "task_received")


class Module(_Strict):
    name: str = Field(description="Display name as used in events, e.g. 'Sorting Cell'.")
    role: str = Field(description="Role text of the operator prompt.")
    capabilities: list[str] = Field(
        default_factory=list,
        description="Task templates the manager may assign: <name> is free text, <a|b|c> one of the "
        "alternatives (the manager's constrained decoding follows them).",
    )
    use: list[str] = Field(default_factory=list, description="Fragments whose parts it includes.")
    origin: tuple[float, float] = (0.0, 0.0)
    yaw_deg: float = 0.0
    components: list[Component] = Field(default_factory=list)
    functions: list[Function] = Field(default_factory=list)
    events: list[EventRule] = Field(default_factory=list)
    sop: list[Procedure] = Field(default_factory=list)
    component_intro: str | None = Field(None, description="Opening line of the component section.")
    inactivity_timeout: float | None = Field(None, gt=0)
    transport: bool = Field(
        False,
        description="Its tasks carry workpieces between modules: the manager routes them from the "
        "plant's conveyor links (its first capability has <from> and <to> slots).",
    )
    task_start: Literal["after_previous", "with_previous"] = Field(
        "after_previous",
        description="with_previous: its tasks are assigned together with the plan's preceding task "
        "(e.g. a transport that must be on its way while the station works).",
    )
    transfer: Transfer = Field(
        default_factory=Transfer,
        description="With `transport: true`: where the "
        "transfer task's template and its origin and destination slots are.",
    )
    task_patterns: list[str] | None = Field(None, description=TASK_PATTERNS_DOC + " Default: the plant's.")
    interlocks: list[Interlock] = Field(
        default_factory=list,
        description="The runner's safety shield for this module: calls refused while an interlock is engaged.",
    )
    expected_reactions: dict[str, str] = Field(
        default_factory=dict,
        description="Event rule id (or module_id.rule_id) of a fault the SOP does not cover → the "
        "expected call, e.g. h2_failed: \"alert_to_supervisor('Holder H2 failure')\". "
        "The SOP program and the dataset teacher answer with it.",
    )

    @field_validator("task_patterns")
    @classmethod
    def _check_task_patterns(cls, v: list[str] | None) -> list[str] | None:
        return _task_patterns(v)

    # Resolved views (fragment parts first, own parts replacing same ids) are set by
    # Plant after validation; see Plant._resolve.
    @cached_property
    def component_map(self) -> dict[str, ComponentBase]:
        return {c.id: c for c in self.components}

    @cached_property
    def function_map(self) -> dict[str, Function]:
        return {f.name: f for f in self.functions}

    @cached_property
    def event_map(self) -> dict[str, EventRule]:
        return {e.id: e for e in self.events}

    @cached_property
    def task_rules(self) -> frozenset[str]:
        """The ids of the module's task events (:data:`TASK_TRIGGER_KINDS`)."""
        return frozenset(e.id for e in self.events if e.trigger.kind in TASK_TRIGGER_KINDS)

    def call_rules(self) -> list[EventRule]:
        """The rules that log this module's accepted calls (trigger ``call``), or the built-in
        one (:data:`BUILTIN_CALL_TEXT`) if it declares none."""
        return [r for r in self.events if r.trigger.kind == "call"] or [
            EventRule(id="builtin_call", trigger=Trigger(kind="call"), source="Operator", text=BUILTIN_CALL_TEXT)
        ]

    def function_of_effect(self, effect_type: str) -> Function | None:
        """The module's first function whose effect is ``effect_type`` (``alert``,
        ``no_action``, ``emergency_stop``...), or None: how generic code finds the alert,
        idle and stop functions whatever the plant calls them."""
        return next((f for f in self.functions if f.effect.type == effect_type), None)

    def idle_call(self) -> str:
        """The call that does nothing (the function of effect ``no_action``, e.g. ``no_action()``);
        a :class:`ValueError` saying what to declare if the module has none."""
        fn = self.function_of_effect("no_action")
        if fn is None:
            raise ValueError(
                f"module {self.name!r} has no function of effect 'no_action' (the answer when "
                "nothing is to be done): declare one, e.g. {name: wait, description: Nothing "
                "to do now., effect: {type: no_action}}"
            )
        return f"{fn.name}()"


class Selector(_Strict):
    """One clause of a subscription; unset fields match anything."""

    scopes: list[str] | None = Field(None, description="Event scopes (module display names, MES).")
    sources: list[Source] | None = None
    levels: list[Level] | None = None
    patterns: list[str] | None = Field(None, description="Regexes on the text; any may match.")

    @field_validator("patterns")
    @classmethod
    def _regex(cls, v: list[str] | None) -> list[str] | None:
        for p in v or []:
            try:
                re.compile(p)
            except re.error as exc:
                raise ValueError(f"bad regex {p!r}: {exc}") from None
        return v


class Subscription(_Strict):
    """The selective function S(agent): which events of the global log an agent sees.

    An event is seen when it matches any ``include`` selector and no ``exclude`` one.
    An empty ``include`` means: the control and planning events of the agent's own module.
    """

    include: list[Selector] = Field(default_factory=list)
    exclude: list[Selector] = Field(default_factory=list)


class Decoding(_Strict):
    temperature: float = Field(0.0, ge=0)
    max_tokens: int = Field(160, gt=0)
    grammar: bool = Field(True, description="Constrain output to the module's function schema.")
    seed: int = 0
    timeout_s: float = Field(
        300.0,
        gt=0,
        description="Longest a decision may take (an embedded model on a busy CPU evaluates a cold prompt slowly).",
    )
    retries: int = Field(1, ge=0)
    command_branches: int | None = Field(
        None,
        ge=0,
        description="Embedded model, greedy with the grammar: at the answer's command, follow this many of "
        "the likeliest first tokens each to the command's end and take the command the model scores "
        "highest (its summed log-probability) instead of the first token's greedy path; 0 or 1: off; "
        "unset: the process's SHOPFLOOR_LOCAL_COMMAND_BRANCHES (default off). Most command tokens are "
        "forced by the grammar, so it costs little (3 branches: p50 +9% on the held-out divert plants).",
    )


class Agent(_Strict):
    role: Literal["operator", "manager", "summarizer"]
    module: str | None = Field(None, description="Module it operates (operators, manager).")
    model: str = Field("default", description="Alias from `models:` or a litellm model string.")
    template: str | None = Field(None, description="Prompt template; default <role>.j2.")
    history: int = Field(40, gt=0, description="Most recent subscribed events shown in the prompt.")
    history_from: Literal["all", "task"] = Field(
        "all",
        description="Where the prompt's events begin: all (the newest `history` of them) or task (of "
        "those, none before the module's newest task event: an operator whose tasks repeat, one "
        "parcel after another, decides each as the first, without the previous task's calls in "
        "view to pull its choice toward repeating them).",
    )
    sop_calls: bool = Field(
        False,
        description="Show each SOP step's call (its `do:`, a value the SOP program fills in as "
        "'...') after the step's text in the prompt: an operator that names the step in its reason "
        "then finds the call next to it, instead of matching the step's words to a function name.",
    )
    latest_event: bool = Field(
        False,
        description="Name the newest event again after the event log ('Latest event: ...'; the log "
        "lines of calls are skipped), where a small model attends most: the decision is about that "
        "event, not an earlier one whose step was already done. Plant-neutral: no SOP lookup.",
    )
    latest_plant_event: bool = Field(
        False,
        description="Name after the event log the newest plant event since the module's last call "
        "('Newest plant event since your last call: ...', or 'none'): task events and call lines "
        "skipped, so a sensor event that came just before the task is named, and a task with no "
        "event yet says none. Plant-neutral: no SOP lookup.",
    )
    subscription: Subscription = Field(default_factory=Subscription)
    trigger_sources: list[Source] = Field(
        default_factory=lambda: ["System", "Manager", "Operator"],
        description="Sources of events that start a decision. The log line of a call "
        "('<Module> calls function: ...') never does.",
    )
    decide_on: Literal["every_event", "sop_events"] = Field(
        "every_event",
        description="Which events start a decision: every event of a trigger source, or "
        "(sop_events) only those the module's SOP answers or reacts to (a step's `when`, an "
        "expected reaction, a fault, a timeout; a task only where a step answers it) and events no rule of the plant names; the "
        "others are still shown in the prompt, they only start no decision of their own (the SOP "
        "says nothing is to be done on them).",
    )
    repeat_s: float = Field(
        0.0,
        ge=0,
        description="An event just like one (same module, rule and text) that started a decision "
        "less than this many plant seconds before starts no decision of its own; it is still shown "
        "in the prompt. A chattering sensor's edges then cost one decision per window instead of "
        "one each, and the agent still sees them pile up in its log. 0: off (every event decides).",
    )
    after_alert: Literal["hold", "continue"] = Field(
        "hold",
        description="What an operator does after its own alert was sent: hold (decide nothing more "
        "until a new task comes for its module: the alert hands the module to a person) or continue "
        "(go on deciding; only where an alert is a notice, not a stop).",
    )
    decoding: Decoding = Field(default_factory=Decoding)

    @property
    def template_name(self) -> str:
        return self.template or f"{self.role}.j2"


class PlannedTask(_Strict):
    module: str
    task: str


class PlanningExample(_Strict):
    """A worked example for the manager prompt, written by the plant engineer."""

    order: str
    tasks: list[PlannedTask] = Field(min_length=1)


DEFAULT_PLANNING_RULES = [
    "Use the exact task wording of the capabilities above, filling in the order's details: <a|b> means "
    "one of a or b, <name> a value from the order.",
]


class Planning(_Strict):
    """What the manager's prompt says about planning in this plant."""

    plans_for: str = Field(
        "the automation modules",
        description="Who the plan's tasks are for, as the manager's role sentence ends: 'tasks for <plans_for>'.",
    )
    rules: list[str] = Field(
        default_factory=lambda: list(DEFAULT_PLANNING_RULES),
        description="The planning rules of the manager prompt, one a line.",
    )


class ObjectKind(_Strict):
    """A kind of object that moves through the plant (a workpiece, a carrier, a bottle...).

    Sensors report the kind's name (``{{ object }}`` of a rising/falling rule); an object a
    carrier carries is what they report when the carrier passes loaded."""

    carries: bool = Field(False, description="Other objects ride on it (a carrier); it is never processed itself.")
    shape: ShapeName | None = Field(
        None, description="Its shape whatever the scenario says; default: the scenario's `shape:`."
    )
    id_prefix: str | None = Field(None, description="Prefix of generated object ids; default: the kind's name.")


def _default_object_kinds() -> dict[str, ObjectKind]:
    return {"workpiece": ObjectKind(id_prefix="wp"), "carrier": ObjectKind(carries=True, shape="tray")}


class PlantInfo(_Strict):
    name: str
    description: str = ""
    clock_start: str = Field("12:00:00", pattern=r"^\d{2}:\d{2}:\d{2}$")
    prompts: str = Field("../prompts", description="Template folder, relative to the plant file.")
    manager_scope: str = Field("MES", description="Scope of the manager's events.")


class GatewayIdentity(_Strict):
    """Who besides the plant's operators may send commands (a console, an HMI, an MCP client),
    and what it may do. An operator agent may command its own module only."""

    modules: list[str] = Field(default_factory=list, description="Modules it may command; ['*']: all.")
    approve: bool = Field(False, description="It may approve or reject pending calls.")
    description: str = ""

    def may_command(self, module: str) -> bool:
        return "*" in self.modules or module in self.modules


class GatewaySpec(_Strict):
    """The command gateway's rules (``shopfloor.gateway``): what each risk level needs, how long an
    approval stays open, and the identities besides the operators."""

    policy: dict[Risk, Policy] = Field(
        default_factory=lambda: {"low": "auto", "medium": "auto", "high": "approve"},
        description="Per risk level: auto (executed when every check passes), approve (a human "
        "must approve the exact call first) or deny. Levels left out are auto.",
    )
    approval_ttl_s: float = Field(120.0, gt=0, description="Plant seconds a pending approval stays open.")
    identities: dict[str, GatewayIdentity] = Field(default_factory=dict)

    def policy_for(self, risk: str) -> str:
        return self.policy.get(risk, "auto")  # type: ignore[call-overload]


class _Logged(Protocol):
    @property
    def rule(self) -> str | None: ...
    @property
    def module(self) -> str | None: ...


_E = TypeVar("_E", bound=_Logged)


class Plant(_Strict):
    plant: PlantInfo
    gateway: GatewaySpec = Field(default_factory=GatewaySpec)
    models: dict[str, str] = Field(default_factory=dict, description="Alias → litellm model.")
    fragments: dict[str, Fragment] = Field(default_factory=dict)
    modules: dict[str, Module] = Field(min_length=1)
    agents: dict[str, Agent] = Field(default_factory=dict)
    planning_examples: list[PlanningExample] = Field(default_factory=list)
    planning: Planning = Field(default_factory=Planning)
    task_patterns: list[str] = Field(default_factory=list, description=TASK_PATTERNS_DOC)

    @field_validator("task_patterns")
    @classmethod
    def _check_task_patterns(cls, v: list[str]) -> list[str]:
        return _task_patterns(v) or []

    objects: dict[str, ObjectKind] = Field(
        default_factory=_default_object_kinds,
        min_length=1,
        description="Kinds of objects in the plant (scenario objects name one; the first that carries "
        "nothing is the default). Default: workpiece, and carrier that carries one.",
    )

    @property
    def name(self) -> str:
        return self.plant.name

    def module_by_name(self, display_name: str) -> tuple[str, Module] | None:
        """The (id, module) whose display name is ``display_name`` (case-insensitive)."""
        key = display_name.strip().lower()
        for mid, m in self.modules.items():
            if m.name.lower() == key or mid.lower() == key:
                return mid, m
        return None

    def scopes(self) -> list[str]:
        return [m.name for m in self.modules.values()] + [self.plant.manager_scope]

    def resolve_model(self, model: str) -> str:
        return self.models.get(model, model)

    def set_operator_options(self, **options) -> None:
        """Set fields of every operator agent (``history_from``, ``sop_calls``, ...) whatever the
        plant file says: an evaluation's or a training run's prompt layout for all its plants."""
        unknown = sorted(set(options) - set(Agent.model_fields))
        if unknown:
            raise ValueError(f"unknown operator option(s) {', '.join(unknown)}; known: {', '.join(Agent.model_fields)}")
        for aid, agent in self.agents.items():
            if agent.role == "operator":
                self.agents[aid] = Agent.model_validate({**agent.model_dump(exclude_unset=True), **options})

    def agent_window(
        self, agent_id: str, events: Sequence[_E], history_from: Literal["all", "task"] | None = None
    ) -> list[_E]:
        """The events agent ``agent_id``'s prompt shows of its log ``events`` (oldest first): the
        newest ``history`` of them, from its module's newest task event on where
        ``history_from: task`` (the agent's own setting unless ``history_from`` is given). An
        unknown agent (a module id) is shown them all."""
        agent = self.agents.get(agent_id)
        if agent is None:
            return list(events)
        shown = list(events[-agent.history :])
        module = self.modules.get(agent.module or "")
        if (history_from or agent.history_from) == "task" and module is not None:
            rules = module.task_rules
            starts = [i for i, e in enumerate(shown) if e.rule in rules and e.module == agent.module]
            if starts:
                shown = shown[starts[-1] :]
        return shown
