"""Where each object of the plant is, in the plant's own words: on a belt (at a stop), in a
storage position, held by an arm, a machine or a robot, set down at a robot's named place
(the user), off the end of a belt it left (a bin), or not arrived yet.

This is the physical state an episode is judged by (``shopfloor bench``): read from the
twin's bodies and behaviours, never from the event log.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from services.twin_mujoco.behaviours import HolderBehaviour
from services.twin_mujoco.objects import SimObject

if TYPE_CHECKING:
    from services.twin_mujoco.core import Twin

#: How far from a stop's point an object on a belt still counts as "at" it (m).
AT_STOP_M = 0.06


@dataclass(frozen=True)
class Place:
    """Where an object is: ``kind`` one of on_belt, in_storage, held, set_down, off_belt,
    not_arrived, loose (free, on no belt, left none); the module and component (a belt, a
    storage, an arm / machine / robot); ``detail`` a storage position, a stop the object waits
    at, a robot's named place."""

    kind: str
    module: str | None = None
    component: str | None = None
    detail: str | None = None

    def names(self) -> set[str]:
        """Every name an expectation's ``at:`` may use for this place."""
        out = {self.kind}
        for x in (self.module, self.component, self.detail):
            if x:
                out.add(x)
        if self.module and self.component:
            out.add(f"{self.module}/{self.component}")
        if self.module and self.detail:
            out.add(f"{self.module}/{self.detail}")
        return out

    def matches(self, at: str) -> bool:
        return at in self.names()

    def as_dict(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if v is not None}

    def __str__(self) -> str:
        where = "/".join(x for x in (self.module, self.component, self.detail) if x)
        return f"{self.kind} {where}".strip()


def place_of(tw: Twin, obj: SimObject) -> Place:
    """Where ``obj`` is now (see :class:`Place`)."""
    if not obj.active:
        return Place("not_arrived")
    for (module, cid), b in tw.behaviours.items():
        slots = getattr(b, "slots", None)
        if isinstance(slots, dict):
            for slot, o in slots.items():
                if o is obj:
                    return Place("in_storage", module, cid, slot)
        if getattr(b, "holding", None) is obj or getattr(b, "loaded", None) is obj or obj in getattr(b, "carrying", ()):
            return Place("held", module, cid)
    base = obj.riding if obj.riding is not None else obj
    if base is not obj and base.attached is not None and base.riding is None:
        held = place_of(tw, base)  # a workpiece on a carrier a robot carries
        if held.kind == "held":
            return held
    if base.owner is not None:
        conv = base.owner
        return Place("on_belt", conv.module, conv.comp.id, _stop_at(tw, conv, base))
    if base.set_down is not None:
        return Place("set_down", base.set_down[0], None, base.set_down[1])
    if base.left is not None:
        return Place("off_belt", base.left.module, base.left.comp.id)
    return Place("loose")


def _stop_at(tw: Twin, conv, obj: SimObject) -> str | None:
    """The holder of ``conv`` whose stop ``obj`` is at, if any."""
    x, y, _ = obj.pos(tw.d)
    s, _ = conv.line.project(x, y)
    for b in tw.behaviours.values():
        if isinstance(b, HolderBehaviour) and b.conveyor is conv and abs(s - b.comp.at) <= AT_STOP_M:
            return b.comp.id
    return None


def whereabouts(tw: Twin) -> dict[str, Place]:
    """Every object's place, by object id."""
    return {o.id: place_of(tw, o) for o in tw.objects}
