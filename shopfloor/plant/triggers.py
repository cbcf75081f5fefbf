"""Kinds of event-rule triggers: what change of the plant a rule answers.

Each kind says which trigger fields it needs and which variables its text template may
use (besides the always-present ``module`` and ``component``).
"""

from __future__ import annotations

from dataclasses import dataclass

from shopfloor.registry import Registry


@dataclass(frozen=True)
class TriggerSpec:
    name: str
    description: str
    needs: tuple[str, ...] = ()  # trigger fields that must be set
    variables: tuple[str, ...] = ()  # template variables it provides


TRIGGERS: Registry[TriggerSpec] = Registry("trigger kind")


def _trigger(name: str, description: str, **kw) -> None:
    TRIGGERS.add(name, TriggerSpec(name=name, description=description, **kw))


_trigger(
    "rising",
    "A component's main state turns on (a sensor starts seeing an object, a holder opens, a conveyor starts).",
    needs=("component",),
    variables=("object",),
)
_trigger("falling", "A component's main state turns off.", needs=("component",), variables=("object",))
_trigger("outcome", "A function effect reports a named outcome.", needs=("outcome",), variables=("data",))
_trigger("call", "An operator's call was accepted (the log line of the call itself).", variables=("call", "caller"))
_trigger("request", "Another module's function addressed this module (e.g. a transport request).", variables=("data",))
_trigger("task_assigned", "The manager assigns a task to the module.", variables=("task",))
_trigger("task_received", "The module acknowledges a task.", variables=("task",))
_trigger("timeout", "A module with an open task saw no event for `after` seconds.", needs=("after",))
_trigger(
    "fault", "A fault with no function outcome (power loss, communication).", needs=("fault",), variables=("data",)
)
_trigger(
    "gateway",
    "The command gateway's notice: an interlock watchdog expired, an approval pending / approved / "
    "rejected / expired, an approved call refused when it came to run (`where: {kind: ...}` picks one).",
    variables=("message", "kind", "data"),
)


#: Component kind → the field that is its main state, what ``rising`` / ``falling`` rules
#: answer (the observer and the twin report changes of it); a kind not listed has none.
MAIN_STATES: Registry[str] = Registry("component main state")
for _kind, _field in (
    ("proximity_sensor", "occupied"),
    ("holder", "open"),
    ("conveyor", "running"),
    ("switch", "diverted"),
):
    MAIN_STATES.add(_kind, _field)
