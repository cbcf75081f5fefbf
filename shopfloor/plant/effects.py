"""What a function does to the plant: the registry of effect kinds.

The plant YAML binds each function to one effect (``effect: {type: conveyor_run,
component: C1}``). This registry says, for every effect type, which component kind it
acts on, which arguments it takes and which named outcomes it reports. The twin
registers an implementation under the same name; the observer's event rules match on
the outcomes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from shopfloor.registry import Registry, did_you_mean

if TYPE_CHECKING:
    from shopfloor.plant.models import Function, Module, Plant

Loc = tuple[Any, ...]
Finding = tuple[Loc, str]
#: What an effect type checks of a function bound to it, beyond its arguments' names:
#: ``check(module, function, loc)`` yields ``(loc, message)`` for every problem.
EffectCheck = Callable[["Module", "Function", Loc], Iterator[Finding]]


@dataclass(frozen=True)
class EffectSpec:
    name: str
    description: str
    component_kind: str | None = None  # the kind `component:` must name; None: no component
    args: tuple[str, ...] = ()  # arguments the implementation reads (from params or static args)
    optional_args: tuple[str, ...] = ()
    outcomes: tuple[str, ...] = ()
    target_module: bool = False  # needs `module:` naming another module (e.g. the robot)
    extra_args: bool = False  # accepts any further arguments (process parameters)
    check: EffectCheck | None = None  # what it checks of the plant's values (see EffectCheck)
    stamps: bool = False  # a function bound to it may declare `stamps:` (what it leaves on the workpiece)
    #: Outcome → the result keys its ``data`` carries besides the call's arguments (what the
    #: twin's implementation reports; rule templates may use them as ``{{ data.<key> }}``).
    results: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: What the module it addresses receives as a ``request`` trigger's data.
    request_data: tuple[str, ...] = ()
    #: The gateway's default risk of a function bound to it (``Function.risk`` overrides).
    risk: str = "medium"


EFFECTS: Registry[EffectSpec] = Registry("function effect")

#: Effects that only read, report or tell a human: the gateway's ``low`` risk by default.
#: Everything else moves something (``medium``); a plant raises a function to ``high``.
#: ``emergency_stop`` is low and, at the gateway, always allowed: it never waits.
LOW_RISK_EFFECTS = frozenset(
    {
        "rfid_read",
        "rfid_verify",
        "export_verify",
        "query_inventory",
        "query_free_shelf",
        "machine_check",
        "machine_status",
        "alert",
        "emergency_stop",
        "no_action",
    }
)


def _values(fn: Function, arg: str, loc: Loc) -> list[tuple[Loc, Any]] | None:
    """Every value ``fn`` can give argument ``arg``, with where it is declared; None: any value."""
    if arg in fn.effect.args:
        return [(loc + ("effect", "args", arg), fn.effect.args[arg])]
    for k, p in enumerate(fn.params):
        if p.name == arg:
            if p.enum is None:
                return None
            return [(loc + ("params", k, "enum", j), v) for j, v in enumerate(p.enum)]
    return []


def _check_switch(module: Module, fn: Function, loc: Loc) -> Iterator[Finding]:
    switch = module.component_map.get(fn.effect.component or "")
    if switch is None or switch.kind != "switch":
        return  # a reference error, reported by the cross-reference checks
    values = _values(fn, "action", loc)
    known = [*switch.diverting, *switch.passing]
    if values is None:
        k = next(k for k, p in enumerate(fn.params) if p.name == "action")
        yield (
            loc + ("params", k),
            (
                f"the `action` of {fn.name!r} needs `enum:` so that every value is known "
                f"to divert or not (switch {switch.id!r} diverts on "
                f"{switch.diverting or '(nothing declared)'}, passes on "
                f"{switch.passing or '(nothing declared)'})"
            ),
        )
        return
    for where, v in values:
        if v not in known:
            yield (
                where,
                (
                    f"switch {switch.id!r} does not know whether {v!r} diverts: list it in the switch's "
                    f"`diverting:` or `passing:`.{did_you_mean(str(v), known)} "
                    f"Declared: diverting {switch.diverting}, passing {switch.passing}"
                ),
            )


def _check_arm_position(module: Module, fn: Function, loc: Loc) -> Iterator[Finding]:
    arm = module.component_map.get(fn.effect.component or "")
    if arm is None or arm.kind != "robot_arm":
        return
    storage = module.component_map.get(arm.storage)
    known = list(arm.positions) + (
        storage.shelf_ids() if storage is not None and storage.kind == "shelf_storage" else []
    )
    for where, v in _values(fn, "position", loc) or []:
        if v not in known:
            yield (
                where,
                (
                    f"unknown position {v!r} of arm {arm.id!r}.{did_you_mean(str(v), known)} "
                    f"It reaches its `positions:` ({', '.join(arm.positions) or 'none'}) and the slots "
                    f"of {arm.storage!r}"
                ),
            )


#: The directions a conveyor runs in (the effect's own words, not a plant's).
CONVEYOR_DIRECTIONS = ("forward", "reverse")


def _check_direction(module: Module, fn: Function, loc: Loc) -> Iterator[Finding]:
    for where, v in _values(fn, "direction", loc) or []:
        if v not in CONVEYOR_DIRECTIONS:
            yield (
                where,
                (
                    f"a conveyor runs {' or '.join(CONVEYOR_DIRECTIONS)}, not {v!r}."
                    f"{did_you_mean(str(v), CONVEYOR_DIRECTIONS)}"
                ),
            )


def check_functions(plant: Plant) -> list[Finding]:
    """The plant's values that only an effect type understands: switch settings that must be
    known to divert or pass, arm positions, stamps of a machine's run (``(loc, message)``)."""
    out: list[Finding] = []
    for mid, module in plant.modules.items():
        for i, comp in enumerate(module.components):
            for name, pos in (getattr(comp, "positions", None) or {}).items():
                target = module.component_map.get(pos.holder)
                if target is not None and target.kind != "holder":
                    out.append(
                        (
                            ("modules", mid, "components", i, "positions", name, "holder"),
                            f"position {name!r} of {comp.id!r} must name a holder; {pos.holder!r} is a {target.kind}",
                        )
                    )
        for i, fn in enumerate(module.functions):
            loc: Loc = ("modules", mid, "functions", i)
            if fn.effect.type not in EFFECTS:
                continue  # reported by the cross-reference checks
            spec = EFFECTS.get(fn.effect.type)
            if spec.check is not None:
                out.extend(spec.check(module, fn, loc))
            if fn.stamps and not spec.stamps:
                out.append(
                    (
                        loc + ("stamps",),
                        f"effect {spec.name!r} leaves nothing on a workpiece: `stamps:` "
                        f"apply to {', '.join(n for n, e in EFFECTS.items() if e.stamps)}",
                    )
                )
                continue
            params = {p.name: p for p in fn.params}
            names = sorted(set(params) | set(fn.effect.args))
            for j, st in enumerate(fn.stamps):
                sloc = loc + ("stamps", j)
                for k, name in enumerate(st.params):
                    if name not in names:
                        out.append(
                            (
                                sloc + ("params", k),
                                f"{fn.name!r} has no parameter {name!r}."
                                f"{did_you_mean(name, names)} Parameters: {', '.join(names) or 'none'}",
                            )
                        )
                if st.colour is not None and st.colour not in names:
                    out.append(
                        (
                            sloc + ("colour",),
                            f"{fn.name!r} has no parameter {st.colour!r}.{did_you_mean(st.colour, names)}",
                        )
                    )
                for name, want in st.when.items():
                    if name not in names:
                        out.append(
                            (
                                sloc + ("when", name),
                                f"{fn.name!r} has no parameter {name!r}.{did_you_mean(name, names)}",
                            )
                        )
                    elif name in params and params[name].enum is not None and want not in params[name].enum:
                        out.append(
                            (
                                sloc + ("when", name),
                                f"{want!r} is not a value of {name!r}."
                                f"{did_you_mean(str(want), [str(v) for v in params[name].enum])} "
                                f"Values: {params[name].enum}",
                            )
                        )
    return out


def _effect(name: str, description: str, **kw) -> None:
    kw.setdefault("risk", "low" if name in LOW_RISK_EFFECTS else "medium")
    EFFECTS.add(name, EffectSpec(name=name, description=description, **kw))


_effect(
    "conveyor_run",
    "Run a conveyor for `time` seconds in `direction` (forward / reverse).",
    component_kind="conveyor",
    args=("direction", "time"),
    outcomes=("started", "stopped", "failed"),
    check=_check_direction,
)
_effect(
    "holder_release",
    "Open a holder for its release time.",
    component_kind="holder",
    outcomes=("released", "raised", "failed"),
)
_effect(
    "switch_set",
    "Set a switch to `action` (a value the switch declares as diverting or passing).",
    component_kind="switch",
    args=("action",),
    outcomes=("set", "failed"),
    check=_check_switch,
)
_effect(
    "rfid_read",
    "Read the RFID tag of the workpiece at the reader.",
    component_kind="rfid_reader",
    outcomes=("read", "failed"),
    results={"read": ("info",)},
)
_effect(
    "rfid_verify",
    "Read the tag and check it against the task (or `description`).",
    component_kind="rfid_reader",
    optional_args=("description",),
    outcomes=("verified", "failed"),
    results={"verified": ("info", "description"), "failed": ("info",)},
)
_effect(
    "export_verify",
    "Check that the workpiece at the reader may leave the station.",
    component_kind="rfid_reader",
    outcomes=("verified", "not_verified"),
    results={"verified": ("description",)},
)
_effect(
    "query_inventory",
    "Find the shelf holding a workpiece matching `description`.",
    component_kind="shelf_storage",
    args=("description",),
    outcomes=("found", "not_found"),
    results={"found": ("position",)},
)
_effect(
    "query_free_shelf",
    "Find a free shelf.",
    component_kind="shelf_storage",
    outcomes=("found", "none"),
    results={"found": ("position",)},
)
_effect(
    "arm_pick",
    "Pick the object at `position` (a storage slot or one of the arm's named positions).",
    component_kind="robot_arm",
    args=("position",),
    outcomes=("started", "finished", "failed"),
    check=_check_arm_position,
)
_effect(
    "arm_place",
    "Place the held object at `position`.",
    component_kind="robot_arm",
    args=("position",),
    outcomes=("started", "finished", "failed"),
    check=_check_arm_position,
)
_effect("arm_reset", "Move the arm back to its home pose.", component_kind="robot_arm", outcomes=("finished", "failed"))
_effect(
    "machine_check",
    "Check that the workpiece fits the machine's task.",
    component_kind="process_machine",
    outcomes=("verified", "not_verified"),
    results={"verified": ("description",)},
)
_effect(
    "machine_status",
    "Check that the machine is ready.",
    component_kind="process_machine",
    outcomes=("ready", "not_ready"),
)
_effect(
    "machine_load",
    "Load the workpiece at the holder into the machine.",
    component_kind="process_machine",
    outcomes=("loaded", "failed"),
)
_effect(
    "machine_unload",
    "Unload the workpiece back onto the holder.",
    component_kind="process_machine",
    outcomes=("unloaded", "failed"),
)
_effect(
    "machine_run",
    "Run the machine's process with the call's parameters.",
    component_kind="process_machine",
    extra_args=True,
    outcomes=("started", "finished", "failed"),
    stamps=True,
)
_effect(
    "robot_request",
    "Ask the transport robot module to come and fetch the workpiece.",
    target_module=True,
    outcomes=("sent", "failed"),
    results={"sent": ("station",)},
    request_data=("station",),
)
_effect(
    "navigate",
    "Drive the mobile robot to `destination`.",
    component_kind="mobile_robot",
    args=("destination",),
    outcomes=("started", "docked", "failed"),
    results={"started": ("destination", "loaded"), "docked": ("destination", "loaded"), "failed": ("loaded",)},
)
_effect(
    "robot_load",
    "Take the workpiece from the docked station's exit conveyor.",
    component_kind="mobile_robot",
    outcomes=("loaded", "failed"),
)
_effect(
    "robot_unload",
    "Put the workpiece onto the docked station's entrance conveyor.",
    component_kind="mobile_robot",
    outcomes=("unloaded", "failed"),
)
_effect("alert", "Notify a human supervisor with `reason`.", args=("reason",), outcomes=("sent",))
_effect("emergency_stop", "Halt all activity of the module.", outcomes=("stopped",))
_effect("no_action", "Do nothing (logged, executes nothing).", outcomes=())


# --- failure outcomes ------------------------------------------------------------------------

#: The outcome names that report that an effect did not happen, in the order an effect's
#: failure is reported (the first of them among its outcomes, :func:`failure_outcome`). The one
#: table that the twin (reporting a failure), the summarizer's facts and the recording's log
#: levels read.
FAILURE_OUTCOMES: tuple[str, ...] = ("failed", "not_verified", "not_ready", "not_found", "none")


def is_failure_outcome(outcome: str | None) -> bool:
    """Whether an effect outcome name reports that something did not happen."""
    return outcome in FAILURE_OUTCOMES


def failure_outcome(effect_type: str) -> str | None:
    """The outcome an effect of ``effect_type`` reports when it fails (None: it cannot fail)."""
    outcomes = EFFECTS.get(effect_type).outcomes
    return next((o for o in FAILURE_OUTCOMES if o in outcomes), None)
