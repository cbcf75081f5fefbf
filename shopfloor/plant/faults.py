"""Fault kinds a plant can suffer: the registry scenario files and event triggers name.

The twin injects them (``services/twin_mujoco``); plant and scenario files are checked
against this registry when they load, so a misspelt fault is a load error naming the
file and line ("Did you mean ...?"), not a rule that never fires.
"""

from __future__ import annotations

from dataclasses import dataclass

from shopfloor.registry import Registry, did_you_mean


@dataclass(frozen=True)
class FaultKind:
    name: str
    description: str
    component_kind: str | None = None  # None: the fault hits a whole module
    announce: bool = False  # reported as a fault observation (a `trigger: {kind: fault}` can answer it)


FAULTS: Registry[FaultKind] = Registry("fault kind")


def _fault(name: str, description: str, **kw) -> None:
    FAULTS.add(name, FaultKind(name, description, **kw))


_fault("conveyor_stuck", "The conveyor does not move; a run call reports failed.", component_kind="conveyor")
_fault("holder_stuck", "The holder stays closed; a release reports failed.", component_kind="holder")
_fault("switch_stuck", "The switch keeps its position; setting it reports failed.", component_kind="switch")
_fault("sensor_dead", "The proximity sensor sees nothing.", component_kind="proximity_sensor")
_fault(
    "sensor_chatter", "The proximity sensor toggles on and off at random (seeded).", component_kind="proximity_sensor"
)
_fault("rfid_fail", "The RFID reader cannot read tags.", component_kind="rfid_reader")
_fault("arm_pick_fail", "The robot arm drops the workpiece while picking.", component_kind="robot_arm")
_fault("machine_fail", "The machine's process stops part-way.", component_kind="process_machine")
_fault("communication", "Messages to and from the module's transport robot are lost.", announce=True)
_fault("electrical", "The module loses power: belts stop, sensors freeze, actions fail.", announce=True)
_fault("robot_load_fail", "The mobile robot cannot take the workpiece on board.", component_kind="mobile_robot")


def unknown_fault(name: str) -> str | None:
    """Why ``name`` is not a fault kind ("Did you mean ...?" and the known ones), or None."""
    if name in FAULTS:
        return None
    return f"unknown fault {name!r}.{did_you_mean(name, FAULTS.names())} Known: {', '.join(FAULTS.names())}"


def trigger_fault_problem(name: str) -> str | None:
    """Why an event rule cannot answer fault ``name`` (unknown, or never announced), or None."""
    unknown = unknown_fault(name)
    if unknown is not None:
        return unknown
    if not FAULTS.get(name).announce:
        announced = [n for n, f in FAULTS.items() if f.announce]
        return (
            f"fault {name!r} is not announced (it shows as the failure outcome of a function, "
            f"answer that with `kind: outcome`); a fault trigger can name: {', '.join(announced)}"
        )
    return None
