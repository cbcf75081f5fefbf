"""What a function does to the plant: the registry of effect kinds.

The plant YAML binds each function to one effect (``effect: {type: conveyor_run,
component: C1}``). This registry says, for every effect type, which component kind it
acts on, which arguments it takes and which named outcomes it reports. The twin
registers an implementation under the same name; the observer's event rules match on
the outcomes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from shopfloor.registry import Registry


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


EFFECTS: Registry[EffectSpec] = Registry("function effect")


def _effect(name: str, description: str, **kw) -> None:
    EFFECTS.add(name, EffectSpec(name=name, description=description, **kw))


_effect("conveyor_run", "Run a conveyor for `time` seconds in `direction`.", component_kind="conveyor",
        args=("direction", "time"), outcomes=("started", "stopped", "failed"))
_effect("holder_release", "Open a holder for its release time.", component_kind="holder",
        outcomes=("released", "raised", "failed"))
_effect("switch_set", "Set a switch to `action` (divert / continue).", component_kind="switch",
        args=("action",), outcomes=("set", "failed"))
_effect("rfid_read", "Read the RFID tag of the workpiece at the reader.", component_kind="rfid_reader",
        outcomes=("read", "failed"))
_effect("rfid_verify", "Read the tag and check it against the task (or `description`).",
        component_kind="rfid_reader", optional_args=("description",), outcomes=("verified", "failed"))
_effect("export_verify", "Check that the workpiece at the reader may leave the station.",
        component_kind="rfid_reader", outcomes=("verified", "not_verified"))
_effect("query_inventory", "Find the shelf holding a workpiece matching `description`.",
        component_kind="shelf_storage", args=("description",), outcomes=("found", "not_found"))
_effect("query_free_shelf", "Find a free shelf.", component_kind="shelf_storage",
        outcomes=("found", "none"))
_effect("arm_pick", "Pick the workpiece at `position` (a shelf id or 'carrier').",
        component_kind="robot_arm", args=("position",), outcomes=("started", "finished", "failed"))
_effect("arm_place", "Place the held workpiece at `position`.", component_kind="robot_arm",
        args=("position",), outcomes=("started", "finished", "failed"))
_effect("arm_reset", "Move the arm back to its home pose.", component_kind="robot_arm",
        outcomes=("finished", "failed"))
_effect("machine_check", "Check that the workpiece fits the machine's task.",
        component_kind="process_machine", outcomes=("verified", "not_verified"))
_effect("machine_status", "Check that the machine is ready.", component_kind="process_machine",
        outcomes=("ready", "not_ready"))
_effect("machine_load", "Load the workpiece at the holder into the machine.",
        component_kind="process_machine", outcomes=("loaded", "failed"))
_effect("machine_unload", "Unload the workpiece back onto the holder.",
        component_kind="process_machine", outcomes=("unloaded", "failed"))
_effect("machine_run", "Run the machine's process with the call's parameters.",
        component_kind="process_machine", extra_args=True, outcomes=("started", "finished", "failed"))
_effect("robot_request", "Ask the transport robot module to come and fetch the workpiece.",
        target_module=True, outcomes=("sent", "failed"))
_effect("navigate", "Drive the mobile robot to `destination`.", component_kind="mobile_robot",
        args=("destination",), outcomes=("started", "docked", "failed"))
_effect("robot_load", "Take the workpiece from the docked station's exit conveyor.",
        component_kind="mobile_robot", outcomes=("loaded", "failed"))
_effect("robot_unload", "Put the workpiece onto the docked station's entrance conveyor.",
        component_kind="mobile_robot", outcomes=("unloaded", "failed"))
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
