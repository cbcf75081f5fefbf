"""Scenario files: what is in the plant when an episode starts and what happens to it.

A scenario names its plant, the initial shelf inventory, the objects (carriers and
workpieces) that arrive on conveyors, the user's order and the faults to inject. It is
read with :func:`shopfloor.yamlpos.load_yaml_file` and validated by pydantic models with
``extra="forbid"``; errors read ``plants/scenarios/x.yaml:12:5: faults[0].fault: ...``.
Times are seconds after the plant's ``clock_start`` or absolute ``"HH:MM:SS"`` strings.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from services.twin_mujoco.objects import default_object_kind
from shopfloor.events import parse_clock
from shopfloor.plant.components import ShapeName
from shopfloor.plant.faults import FAULTS, unknown_fault
from shopfloor.registry import did_you_mean
from shopfloor.yamlpos import YamlSyntaxError, load_yaml, load_yaml_file


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


TimeSpec = float | str


def parse_time(value: TimeSpec, clock_start: float) -> float:
    """Seconds since midnight of a scenario time: a number is an offset from clock_start."""
    if isinstance(value, str):
        return parse_clock(value)
    return clock_start + float(value)


def _check_time(v: TimeSpec) -> TimeSpec:
    if isinstance(v, str):
        try:
            parse_clock(v)
        except ValueError:
            raise ValueError(f"time {v!r} is neither seconds after the clock start nor 'HH:MM:SS'") from None
    elif v < 0:
        raise ValueError("a time offset cannot be negative")
    return v


class ObjectSpec(_Strict):
    """An object (one of the plant's `objects:` kinds: a workpiece, a carrier...) and its data."""

    id: str | None = Field(None, description="Object id; default: generated (the kind's id prefix and a number).")
    kind: str | None = Field(
        None, description="One of the plant's object kinds; default: its first that carries nothing."
    )
    description: str | None = Field(None, description="e.g. 'white plastic cylinder'.")
    colour: str | None = None
    material: str | None = None
    shape: ShapeName = Field("cylinder", description="Its shape (a kind with a shape of its own ignores it).")
    rfid: str | None = Field(None, description="Text of its RFID tag (default: built from the data).")
    params: dict[str, Any] = Field(default_factory=dict, description="Processing parameters.")
    data: dict[str, Any] = Field(default_factory=dict, description="Any further data kept on the object.")
    carrying: ObjectSpec | None = Field(None, description="An object sitting on this one (a kind that carries).")

    @model_validator(mode="after")
    def _carrying(self) -> ObjectSpec:
        if self.carrying is not None and self.carrying.carrying is not None:
            raise ValueError("a carried object carries nothing")
        return self

    def default_description(self, kind: str, carries: bool) -> str:
        if self.description:
            return self.description
        if carries:
            return kind
        parts = [p for p in (self.colour, self.material, self.shape) if p]
        return " ".join(parts) or kind


class InventoryItem(_Strict):
    module: str
    storage: str | None = Field(None, description="Shelf storage id; default: the module's only one.")
    position: str = Field(description="Shelf id such as 'A_13'.")
    workpiece: ObjectSpec


class Arrival(_Strict):
    t: TimeSpec = Field(0.0, description="When it appears (s after clock start, or 'HH:MM:SS').")
    module: str
    conveyor: str
    at: float | str = Field(0.05, description="Distance along the conveyor (m), or a component on it.")
    object: ObjectSpec

    _t = field_validator("t")(classmethod(lambda cls, v: _check_time(v)))


class CallTrigger(_Strict):
    function: str
    n: int = Field(1, ge=1, description="The n-th call of the function activates the fault.")
    module: str | None = Field(None, description="Module of the function; default: the fault's module.")


class FaultSpec(_Strict):
    fault: str = Field(description="Fault kind (see shopfloor.plant.faults.FAULTS).")
    module: str
    component: str | None = None
    t: TimeSpec | None = Field(None, description="Activation time; default: at start unless a trigger is set.")
    on_call: CallTrigger | None = Field(None, description="Activate at the n-th call of a function.")
    on_sensor: str | None = Field(None, description="Activate the next time this sensor should fire.")
    duration: float | None = Field(None, gt=0, description="How long it lasts (s); default: for good.")
    params: dict[str, Any] = Field(default_factory=dict)

    @field_validator("t")
    @classmethod
    def _t(cls, v):
        return None if v is None else _check_time(v)

    @field_validator("fault")
    @classmethod
    def _known_fault(cls, v: str) -> str:
        problem = unknown_fault(v)
        if problem is not None:
            raise ValueError(problem)
        return v

    @model_validator(mode="after")
    def _one_trigger(self) -> FaultSpec:
        if sum(x is not None for x in (self.t, self.on_call, self.on_sensor)) > 1:
            raise ValueError("give at most one of t, on_call and on_sensor")
        return self


class ObjectExpect(_Strict):
    """Where one object must end and what must have been done to it (judged from the twin's
    state at the end of the episode, not from the log)."""

    id: str | None = Field(None, description="The object's id (one of `id` and `description`).")
    description: str | None = Field(None, description="Or: the object whose description this is.")
    at: str | None = Field(
        None,
        description="Where it ends: a module, a component (a belt, a storage, a robot), a storage "
        "position such as 'A_13', a robot destination such as 'user', or 'module/component'. "
        "None: anywhere.",
    )
    processes: list[str | dict[str, Any]] | None = Field(
        None,
        description="Exactly the processes done to it, in any order: a process name, or a mapping "
        "{process: cnc, tool: drill, ...} whose keys must all match the twin's record. "
        "[] : nothing done to it. None: not judged.",
    )
    results: dict[str, Any] = Field(
        default_factory=dict,
        description="Data the object must carry at the end (what the machines stamp: "
        "paint: {color: red, mode: triangle}, drilled: true); a mapping matches if its keys match.",
    )

    @model_validator(mode="after")
    def _which(self) -> ObjectExpect:
        if (self.id is None) == (self.description is None):
            raise ValueError("name the object by exactly one of id and description")
        return self


class Expectation(_Strict):
    """The end state an episode is judged by (``shopfloor bench``): where each named object
    ends, what was done to it, and whether the right answer is an alert."""

    objects: list[ObjectExpect] = Field(default_factory=list)
    alert: bool = Field(
        False,
        description="The right end is an alert (an unexpected situation the order itself makes, "
        "e.g. a workpiece that is not in storage); a fault the scenario injects makes an alert "
        "right whatever this says, once the fault shows.",
    )
    alert_within_s: float = Field(60.0, gt=0, description="Plant seconds from the first sign of trouble to the alert.")


class Scenario(_Strict):
    plant: str = Field(description="Name of the plant (its `plant.name`).")
    description: str = ""
    seed: int | None = Field(None, description="Default seed for random choices.")
    order: str | None = Field(None, description="The user's order text.")
    inventory: list[InventoryItem] = Field(default_factory=list)
    arrivals: list[Arrival] = Field(default_factory=list)
    faults: list[FaultSpec] = Field(default_factory=list)
    expect: Expectation | None = Field(None, description="The end state the episode is judged by.")
    plan: list[dict[str, str]] | None = Field(
        None,
        description="The order's reference plan ({module, task} per task): what the SOP program "
        "and `shopfloor bench --planner recipe` use; a manager model plans by itself.",
    )


class ScenarioError(ValueError):
    """A scenario file is broken; ``problems`` are ``file:line:col: path: message`` lines."""

    def __init__(self, problems: list[str]):
        self.problems = problems
        super().__init__("\n".join(problems))


def _fmt_loc(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else ("." if out else "") + str(part)
    return out


def parse_scenario(text: str, file: str = "<string>", plant=None) -> Scenario:
    """Validate scenario text (and, given ``plant``, its references to the plant)."""
    try:
        data, positions = load_yaml(text, file)
    except YamlSyntaxError as exc:
        raise ScenarioError([str(exc)]) from None
    return _validate(data, positions, file, plant)


def load_scenario(path: str | Path, plant=None) -> Scenario:
    """Load and validate a scenario file; raise :class:`ScenarioError` naming file:line:col.

    With ``plant`` (a :class:`~shopfloor.plant.models.Plant`), the modules, conveyors,
    shelves and faults it names are checked against that plant as well.
    """
    try:
        data, positions = load_yaml_file(path)
    except YamlSyntaxError as exc:
        raise ScenarioError([str(exc)]) from None
    return _validate(data, positions, str(path), plant)


def _validate(data, positions, file: str, plant=None) -> Scenario:
    scenario = _validate_schema(data, positions, file)
    if plant is not None:
        problems = check_against_plant(scenario, plant)
        if problems:
            raise ScenarioError([f"{positions.find(loc)}: {_fmt_loc(loc)}: {msg}" for loc, msg in problems])
    return scenario


def _validate_schema(data, positions, file: str) -> Scenario:
    if not isinstance(data, dict):
        raise ScenarioError([f"{file}:1:1: a scenario is a mapping with `plant:` at the top"])
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        problems = []
        for err in exc.errors():
            loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and ("[" in p or p.startswith("function-"))))
            msg = err["msg"]
            if err["type"] == "extra_forbidden":
                msg = f"unknown field {loc[-1]!r}.{did_you_mean(str(loc[-1]), _fields_at(loc[:-1]))}"
            problems.append(f"{positions.find(loc)}: {_fmt_loc(loc)}: {msg}")
        raise ScenarioError(problems) from None


def _fields_at(loc) -> list[str]:
    model: type[BaseModel] = Scenario
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            return []
        ann = field.annotation
        import typing

        nxt = None
        for a in (ann, *typing.get_args(ann)):
            for b in (a, *typing.get_args(a)):
                if isinstance(b, type) and issubclass(b, BaseModel):
                    nxt = b
        if nxt is None:
            return []
        model = nxt
    return sorted(model.model_fields)


def check_against_plant(scenario: Scenario, plant) -> list[tuple[tuple, str]]:
    """Cross references of a scenario against its plant: ``(loc, message)`` for each problem."""
    out: list[tuple[tuple, str]] = []
    if scenario.plant != plant.name:
        out.append((("plant",), f"the scenario is for plant {scenario.plant!r}, not {plant.name!r}"))

    def module(where: tuple, mid: str):
        m = plant.modules.get(mid)
        if m is None:
            out.append((where + ("module",), f"unknown module {mid!r}.{did_you_mean(mid, list(plant.modules))}"))
        return m

    kinds = list(plant.objects)

    def objects(where: tuple, spec: ObjectSpec, carried_by: str | None = None) -> None:
        kind = spec.kind or default_object_kind(plant)
        if kind not in plant.objects:
            out.append(
                (
                    where + ("kind",),
                    f"unknown object kind {kind!r}.{did_you_mean(kind, kinds)} "
                    f"The plant's `objects:` are {', '.join(kinds)}",
                )
            )
            return
        if carried_by is not None and plant.objects[kind].carries:
            out.append((where + ("kind",), f"a {carried_by} carries an object that carries nothing, not a {kind}"))
        if spec.carrying is not None:
            if not plant.objects[kind].carries:
                carriers = [n for n, k in plant.objects.items() if k.carries]
                out.append(
                    (
                        where + ("carrying",),
                        f"a {kind} carries nothing; objects that do: {', '.join(carriers) or '(none in this plant)'}",
                    )
                )
            else:
                objects(where + ("carrying",), spec.carrying, kind)

    for i, item in enumerate(scenario.inventory):
        objects(("inventory", i, "workpiece"), item.workpiece)
    for i, a in enumerate(scenario.arrivals):
        objects(("arrivals", i, "object"), a.object)
    for i, item in enumerate(scenario.inventory):
        m = module(("inventory", i), item.module)
        if m is None:
            continue
        shelves = [
            c for c in m.components if c.kind == "shelf_storage" and (item.storage is None or c.id == item.storage)
        ]
        if not shelves:
            out.append(
                (
                    (
                        "inventory",
                        i,
                    ),
                    f"module {item.module!r} has no shelf storage {item.storage or ''}".rstrip(),
                )
            )
        elif item.position not in shelves[0].shelf_ids():
            out.append(
                (
                    (
                        "inventory",
                        i,
                        "position",
                    ),
                    f"unknown shelf {item.position!r}.{did_you_mean(item.position, shelves[0].shelf_ids())}",
                )
            )
    for i, a in enumerate(scenario.arrivals):
        m = module(("arrivals", i), a.module)
        if m is None:
            continue
        c = m.component_map.get(a.conveyor)
        if c is None or c.kind != "conveyor":
            conveyors = [x.id for x in m.components if x.kind == "conveyor"]
            out.append(
                (
                    (
                        "arrivals",
                        i,
                        "conveyor",
                    ),
                    f"unknown conveyor {a.conveyor!r}.{did_you_mean(a.conveyor, conveyors)}",
                )
            )
        elif isinstance(a.at, str):
            on = m.component_map.get(a.at)
            if on is None or getattr(on, "conveyor", None) != a.conveyor:
                out.append(
                    (
                        (
                            "arrivals",
                            i,
                            "at",
                        ),
                        f"{a.at!r} is not a component on conveyor {a.conveyor!r}",
                    )
                )
    for i, f in enumerate(scenario.faults):
        if f.fault not in FAULTS:  # a scenario built in code, not parsed
            out.append(
                (
                    (
                        "faults",
                        i,
                        "fault",
                    ),
                    unknown_fault(f.fault),
                )
            )
            continue
        m = module(("faults", i), f.module)
        if m is None:
            continue
        spec = FAULTS.get(f.fault)
        if spec.component_kind is not None:
            c = m.component_map.get(f.component or "")
            if c is None or c.kind != spec.component_kind:
                ok = [x.id for x in m.components if x.kind == spec.component_kind]
                out.append(
                    (
                        (
                            "faults",
                            i,
                            "component",
                        ),
                        f"fault {f.fault!r} needs a {spec.component_kind} of "
                        f"{f.module!r}; one of {', '.join(ok) or '(none)'}",
                    )
                )
        if f.on_call is not None:
            fm = plant.modules.get(f.on_call.module or f.module)
            if fm is not None and f.on_call.function not in fm.function_map:
                out.append(
                    (
                        (
                            "faults",
                            i,
                            "on_call",
                            "function",
                        ),
                        f"unknown function {f.on_call.function!r}."
                        f"{did_you_mean(f.on_call.function, list(fm.function_map))}",
                    )
                )
        if f.on_sensor is not None:
            c = m.component_map.get(f.on_sensor)
            if c is None or c.kind != "proximity_sensor":
                out.append(
                    (
                        (
                            "faults",
                            i,
                            "on_sensor",
                        ),
                        f"{f.on_sensor!r} is not a proximity sensor of {f.module!r}",
                    )
                )
    if scenario.expect is not None:
        known = {o.id for o in _specs(scenario) if o.id} | {o.description for o in _specs(scenario) if o.description}
        for i, ox in enumerate(scenario.expect.objects):
            name = ox.id or ox.description
            if name not in known:
                out.append(
                    (
                        ("expect", "objects", i, "id" if ox.id else "description"),
                        f"no object of the scenario is {name!r}.{did_you_mean(str(name), sorted(known))}",
                    )
                )
    return out


def _specs(scenario: Scenario) -> list[ObjectSpec]:
    """Every object spec of a scenario (inventory, arrivals and what they carry)."""
    out: list[ObjectSpec] = []
    for spec in [i.workpiece for i in scenario.inventory] + [a.object for a in scenario.arrivals]:
        out.append(spec)
        if spec.carrying is not None:
            out.append(spec.carrying)
    return out
