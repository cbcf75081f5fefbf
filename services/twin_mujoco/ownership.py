"""The objects of the plant and who holds each: a belt, a carrier it rides on, an arm.

An object on a belt has that conveyor as ``owner``; the owner's belt drive moves it. Each
tick :meth:`Ownership.hand_over` passes objects from belt to belt where one feeds the
next or a switch diverts, and drops the owner of one that left its belt. An object that
``rides`` a carrier, or is ``attached`` to an arm, a machine or a robot, is moved
kinematically (no contacts) by :meth:`Ownership.move_attached`.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from services.twin_mujoco.behaviours import ConveyorBehaviour, HolderBehaviour
from services.twin_mujoco.objects import SHAPES, SimObject, default_object_kind, default_tag
from services.twin_mujoco.scenario import ObjectSpec

if TYPE_CHECKING:
    from services.twin_mujoco.core import Twin

#: Control ticks of physics after an object was put down, even if nothing seems to move.
SETTLE_TICKS = 20


class Ownership:
    """The plant's objects, their owners and hand-over (see the module docstring)."""

    def __init__(self, twin: Twin) -> None:
        self.twin = twin
        self.objects: list[SimObject] = []
        #: Ticks the physics must still run for objects to come to rest.
        self.settle = 0
        self._ids: Counter = Counter()
        self.m: mujoco.MjModel | None = None
        self.d: mujoco.MjData | None = None

    def bind(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """The compiled model the objects live in."""
        self.m, self.d = m, d

    # --- objects ------------------------------------------------------------------------
    def new_object(self, spec: ObjectSpec) -> SimObject:
        """A new object from a scenario's spec (parked off the plant until placed)."""
        plant = self.twin.plant
        kind_name = spec.kind or default_object_kind(plant)
        kind = plant.objects[kind_name]
        prefix = kind.id_prefix or kind_name
        if spec.id:
            oid = spec.id
        else:
            self._ids[prefix] += 1
            oid = f"{prefix}{self._ids[prefix]}"
            while any(o.id == oid for o in self.objects):
                self._ids[prefix] += 1
                oid = f"{prefix}{self._ids[prefix]}"
        if any(o.id == oid for o in self.objects):
            raise ValueError(f"object id {oid!r} is used twice in the scenario")
        data: dict[str, Any] = {"kind": kind_name, "description": spec.default_description(kind_name, kind.carries)}
        for k in ("colour", "material"):
            if getattr(spec, k):
                data[k] = getattr(spec, k)
        if not kind.carries:
            data["shape"] = kind.shape or spec.shape
        if spec.params:
            data["params"] = dict(spec.params)
        data.update(spec.data)
        data["rfid"] = spec.rfid if spec.rfid is not None else default_tag(data)
        shape = SHAPES[kind.shape or spec.shape]
        i = len(self.objects)
        park = (-5.0 - 0.2 * (i % 10), -5.0 - 0.2 * (i // 10), shape.half_z + 0.001)
        obj = SimObject(oid, kind_name, shape, data, park, carries=kind.carries)
        self.objects.append(obj)
        return obj

    def object(self, oid: str) -> SimObject:
        for o in self.objects:
            if o.id == oid:
                return o
        raise KeyError(f"no object {oid!r}")

    def arrive(self, arrival, obj: SimObject, top: SimObject | None) -> None:
        """A scenario's arrival: ``obj`` (with ``top`` on it) appears on a conveyor."""
        behaviours = self.twin.behaviours
        conv: ConveyorBehaviour = behaviours[(arrival.module, arrival.conveyor)]
        s = arrival.at if isinstance(arrival.at, (int, float)) else behaviours[(arrival.module, arrival.at)].comp.at
        p = conv.line.at(float(s))
        self.place(obj, (p[0], p[1], conv.line.top + obj.shape.half_z + 0.001), yaw=conv.line.yaw)
        obj.owner = conv
        if top is not None:
            self.place(
                top, (p[0], p[1], conv.line.top + 2 * obj.shape.half_z + top.shape.half_z + 0.002), yaw=conv.line.yaw
            )

    def place(self, obj: SimObject, xyz, yaw: float = 0.0) -> None:
        """Put an object down at ``xyz`` (at rest, under physics; on a carrier, riding it)."""
        self.detach(obj)
        obj.active = True
        obj.owner = None
        obj.left = obj.set_down = None
        obj.set_pose(self.m, self.d, xyz, yaw)
        self.settle = max(self.settle, SETTLE_TICKS)
        base = self._carrier_below(obj, xyz)
        if base is not None:
            self.ride(obj, base)

    def detach(self, obj: SimObject) -> None:
        """Let go of an attached or riding object (physics moves it again)."""
        if obj.attached is not None:
            obj.attached = None
            obj.riding = None
            obj.set_carried(self.m, self.d, False)

    def _carrier_below(self, obj: SimObject, xyz) -> SimObject | None:
        for c in self.objects:
            if c is obj or not c.carries or not c.active or c.attached is not None:
                continue
            cx, cy, cz = c.pos(self.d)
            gap = (xyz[2] - obj.shape.half_z) - (cz + c.shape.half_z)
            if math.hypot(xyz[0] - cx, xyz[1] - cy) <= c.shape.half_xy and -0.005 <= gap <= 0.01:
                return c
        return None

    def ride(self, obj: SimObject, base: SimObject) -> None:
        """Let ``obj`` sit on carrier ``base``: it moves with it (kinematically, no contacts).

        A workpiece on a carrier is carried along exactly; simulating it as a second free
        body would only add contacts (and cost) without changing what any sensor sees.
        """
        dz = base.shape.half_z + obj.shape.half_z + 0.0005
        self.attach(obj, lambda: base.pos(self.d), (0.0, 0.0, dz))
        obj.riding = base

    def attach(self, obj: SimObject, anchor: Callable[[], np.ndarray], offset=(0.0, 0.0, 0.0)) -> None:
        """Carry an object kinematically at ``anchor() + offset``."""
        obj.attached = (anchor, np.asarray(offset, float))
        obj.riding = None
        obj.owner = None
        obj.set_carried(self.m, self.d, True)
        obj.set_pose(self.m, self.d, anchor() + obj.attached[1])

    def move_attached(self) -> None:
        """Put every attached object where its anchor is now."""
        m, d = self.m, self.d
        for o in self.objects:
            if o.attached is not None:
                anchor, off = o.attached
                o.set_pose(m, d, anchor() + off)

    # --- queries --------------------------------------------------------------------------
    def free_objects(self) -> list[SimObject]:
        """Objects in the plant that are not held by an arm, a machine or the robot."""
        return [o for o in self.objects if o.active and (o.attached is None or o.riding is not None)]

    def riders(self, base: SimObject) -> list[SimObject]:
        return [o for o in self.objects if o.riding is base]

    def on_line(
        self, conveyor: ConveyorBehaviour, s_lo: float, s_hi: float, lateral: float | None = None, height: float = 0.15
    ) -> list[tuple[float, SimObject]]:
        """Free objects over a stretch of a belt (by their real positions), sorted along it."""
        ln = conveyor.line
        lat = ln.width / 2 + 0.02 if lateral is None else lateral
        out = []
        for o in self.free_objects():
            x, y, z = o.pos(self.d)
            s, off = ln.project(x, y)
            if s_lo <= s <= s_hi and abs(off) <= lat and 0.0 < z - ln.top < height:
                out.append((s, o))
        out.sort(key=lambda t: (t[0], t[1].id))
        return out

    def stack_on(self, base: SimObject) -> list[SimObject]:
        """Objects resting on ``base`` (by position)."""
        bx, by, bz = base.pos(self.d)
        top = bz + base.top_offset
        out = []
        for o in self.free_objects():
            if o is base:
                continue
            x, y, z = o.pos(self.d)
            if math.hypot(x - bx, y - by) <= base.shape.half_xy and -0.005 <= z - o.shape.half_z - top <= 0.02:
                out.append(o)
        return out

    def at_holder(self, holder: HolderBehaviour) -> list[SimObject]:
        """Objects at a holder's stop point (the bottom object first)."""
        found = self.on_line(holder.conveyor, holder.comp.at - 0.05, holder.gate_s + 0.01)
        found.sort(key=lambda t: (t[1].pos(self.d)[2], t[1].id))
        return [o for _, o in found]

    # --- belts ----------------------------------------------------------------------------
    def drive(self) -> bool:
        """Set every free object's belt drive; True if some object is driven by a moving belt."""
        moving = False
        m, d = self.m, self.d
        for o in self.objects:
            if not o.active or o.attached is not None:
                continue
            c = o.owner
            if c is None:
                o.set_drive(m, d, None)
                continue
            v = c.velocity()
            x, y, _ = o.pos(d)
            _, lat = c.line.project(x, y)
            steer = max(-0.05, min(0.05, -4.0 * lat))
            target = v + c.line.normal * steer
            o.set_drive(m, d, target)
            if v[0] or v[1] or abs(lat) > 0.002:
                moving = True
        return moving

    def hand_over(self) -> None:
        """Hand objects from belt to belt (feeds, switches), drop those that left a belt."""
        d = self.d
        for o in self.objects:
            if not o.active or o.attached is not None:
                continue
            x, y, z = o.pos(d)
            c = o.owner
            if c is None:
                if z > 0.05:
                    o.owner = self._belt_under(o, x, y, z)
                    if o.owner is not None:
                        o.left = None
                continue
            ln = c.line
            s, lat = ln.project(x, y)
            bottom = z - o.shape.half_z
            if abs(bottom - ln.top) > 0.015 or abs(lat) > ln.width / 2 + 0.04:
                o.owner = self._belt_under(o, x, y, z)
                if o.owner is None:  # it fell: what rode on it falls as well
                    o.left = c
                    for r in self.riders(o):
                        self.detach(r)
                continue
            forward = c.direction == "forward"
            if forward:
                for sw in c.switches:
                    if sw.diverted and sw.comp.at - 0.005 <= s <= sw.comp.at + 0.05:
                        self._pass_to(o, sw.target, sw.comp.divert_at, sw.adjacent, x, y, deflect=True)
                        break
                else:
                    if s > ln.length:
                        if c.feeds is not None:
                            self._pass_to(o, c.feeds, c.feeds_at, c.feeds_adjacent, x, y)
                        elif s > ln.length + o.shape.half_xy:
                            o.owner, o.left = None, c
            elif s < 0.0:
                up = next((u for u in c.fed_by if u.feeds_adjacent), None)
                if up is not None:
                    s2, l2 = up.line.project(x, y)
                    if s2 <= up.line.length and abs(l2) <= up.line.width / 2:
                        o.owner = up
                elif s < -o.shape.half_xy:
                    o.owner, o.left = None, c

    def _pass_to(
        self, o: SimObject, target: ConveyorBehaviour, entry: float, adjacent: bool, x, y, deflect: bool = False
    ) -> None:
        if adjacent:
            if deflect:  # a switch pushes it onto the other belt at once
                o.owner = target
                return
            # The feeding belt drives it until its centre is over the receiving belt.
            s2, l2 = target.line.project(x, y)
            if 0.0 <= s2 <= target.line.length and abs(l2) <= target.line.width / 2:
                o.owner = target
        else:  # a return path the model does not show: the object (and what rides on it) reappears
            riders = [(r, r.pos(self.d) - o.pos(self.d)) for r in self.stack_on(o)]
            p = target.line.at(max(entry, o.shape.half_xy))
            base = np.array([p[0], p[1], target.line.top + o.shape.half_z + 0.001])
            o.set_pose(self.m, self.d, base, target.line.yaw)
            for r, off in riders:
                r.set_pose(self.m, self.d, base + np.array([0.0, 0.0, off[2] + 0.001]), target.line.yaw)
            o.owner = target
            self.settle = max(self.settle, SETTLE_TICKS)

    def _belt_under(self, o: SimObject, x, y, z) -> ConveyorBehaviour | None:
        bottom = z - o.shape.half_z
        for c in self.twin.conveyors:
            ln = c.line
            if abs(bottom - ln.top) > 0.01:
                continue
            s, lat = ln.project(x, y)
            if -0.01 <= s <= ln.length + 0.01 and abs(lat) <= ln.width / 2:
                return c
        return None
