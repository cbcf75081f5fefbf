"""One behaviour class per component kind: what it adds to the MuJoCo model and how it acts.

``BEHAVIOURS`` maps every name of :data:`shopfloor.plant.components.COMPONENT_KINDS` to
its class. A behaviour builds its bodies, geoms and sites from the component's declared
parameters in the module's frame, binds to the compiled model, keeps its runtime state
and reports it (``state()``; ``main_field`` is the field ``rising``/``falling`` read).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from services.twin_mujoco.model import BELT_THICKNESS, STRUCT, VISUAL, BeltLine, Frame, Mjcf, quat_z
from shopfloor.registry import Registry

if TYPE_CHECKING:
    from services.twin_mujoco.core import Twin
    from services.twin_mujoco.objects import SimObject

BEHAVIOURS: Registry[type[Behaviour]] = Registry("twin component behaviour")

GATE_HALF = 0.005  # half thickness of a holder's stop plate
HELD_OFFSET = 0.03 + GATE_HALF  # a held carrier's centre sits at the holder's `at`
ROBOT_HALF = 0.06
ROBOT_HEIGHT = 0.14
EFFECTOR_HOME_Z = 0.35


def behaviour(kind: str):
    def deco(cls):
        cls.kind = kind
        BEHAVIOURS.add(kind, cls)
        return cls

    return deco


class Behaviour:
    kind: str = ""
    main_field: str | None = None

    def __init__(self, twin: Twin, module: str, comp, frame: Frame) -> None:
        self.twin = twin
        self.module = module
        self.comp = comp
        self.frame = frame
        self.id = comp.id

    @property
    def name(self) -> str:
        return f"{self.module}/{self.id}"

    def setup(self) -> None:
        """Resolve references to other behaviours (all exist by now)."""

    def build(self, mj: Mjcf) -> None:
        """Add bodies, geoms and sites."""

    def bind(self, m) -> None:
        """Look up ids in the compiled model."""

    def state(self) -> dict[str, Any]:
        return {}

    def changed(self) -> None:
        self.twin.mark_dirty(self)

    def set_main(self, field: str, new, data: dict | None = None) -> None:
        """Change a state field and report the change (``StateChange``)."""
        old = getattr(self, field)
        if old == new:
            return
        setattr(self, field, new)
        self.twin.state_change(self, field, old, new, data or {})


@behaviour("conveyor")
class ConveyorBehaviour(Behaviour):
    main_field = "running"

    def __init__(self, twin, module, comp, frame) -> None:
        super().__init__(twin, module, comp, frame)
        self.line = BeltLine(frame, comp.start, comp.end, comp.height, comp.width)
        self.running = False
        self.direction = "forward"
        self.until: float | None = None
        self.timer = None
        self.always_on = False
        self.feeds: ConveyorBehaviour | None = None
        self.feeds_at = 0.0
        self.feeds_adjacent = True
        self.switches: list[SwitchBehaviour] = []
        self.fed_by: list[ConveyorBehaviour] = []

    def setup(self) -> None:
        if self.comp.feeds:
            self.feeds = self.twin.component(self.module, self.comp.feeds)
            self.feeds_at = self.comp.feeds_at or 0.0
            target = self.feeds.line.at(self.feeds_at)
            self.feeds_adjacent = float(np.hypot(*(target - self.line.end))) <= 0.15
            self.feeds.fed_by.append(self)
        # A conveyor no function drives runs all the time (an outlet belt, a chute).
        driven = any(
            f.effect.type == "conveyor_run" and f.effect.component == self.id
            for f in self.twin.plant.modules[self.module].functions
        )
        self.always_on = not driven
        if self.always_on:
            self.running = True

    def build(self, mj: Mjcf) -> None:
        ln = self.line
        mid = (ln.start + ln.end) / 2
        z = ln.top - BELT_THICKNESS / 2
        mj.geom(
            None,
            STRUCT,
            name=f"{self.name}/belt",
            type="box",
            pos=(mid[0], mid[1], z),
            size=(ln.length / 2, ln.width / 2, BELT_THICKNESS / 2),
            quat=quat_z(ln.yaw),
            condim="1",
            priority="1",
            rgba="0.2 0.2 0.22 1",
        )
        mj.geom(
            None,
            VISUAL,
            name=f"{self.name}/frame",
            type="box",
            pos=(mid[0], mid[1], (ln.top - BELT_THICKNESS) / 2),
            size=(ln.length / 2, ln.width / 2 * 0.8, (ln.top - BELT_THICKNESS) / 2),
            quat=quat_z(ln.yaw),
            rgba="0.55 0.55 0.6 1",
        )
        if self.feeds is not None and self.feeds_adjacent:
            _bridge(
                mj,
                f"{self.name}/to_{self.feeds.id}",
                ln.end,
                self.feeds.line.at(self.feeds_at),
                min(ln.top, self.feeds.line.top),
                min(ln.width, self.feeds.line.width),
            )

    def velocity(self) -> np.ndarray:
        if not self.running or self.twin.stuck(self):
            return np.zeros(2)
        sign = 1.0 if self.direction == "forward" else -1.0
        return self.line.dir * (self.comp.speed * sign)

    def state(self) -> dict[str, Any]:
        return {"running": self.running, "direction": self.direction, "until": self.until, "speed": self.comp.speed}

    def run(self, direction: str, duration: float, on_stop) -> None:
        if self.timer is not None:
            self.twin.cancel(self.timer)
        self.direction = direction
        self.until = self.twin.now + duration
        self.set_main("running", True, {"direction": direction})
        self.changed()
        self.timer = self.twin.schedule(duration, lambda: self._expire(on_stop), module=self.module)

    def _expire(self, on_stop) -> None:
        self.timer = None
        self.stop()
        if on_stop is not None:
            on_stop()

    def stop(self) -> None:
        if self.always_on:
            return
        if self.timer is not None:
            self.twin.cancel(self.timer)
            self.timer = None
        self.until = None
        self.set_main("running", False, {"direction": self.direction})
        self.changed()


def _bridge(mj: Mjcf, name: str, a, b, top: float, width: float) -> None:
    """A static transfer plate between two belts, so that small objects do not drop in the gap."""
    d = np.asarray(b, float) - np.asarray(a, float)
    n = float(np.hypot(*d))
    if n < 1e-4:
        return
    mid = (np.asarray(a) + np.asarray(b)) / 2
    mj.geom(
        None,
        STRUCT,
        name=name,
        type="box",
        pos=(mid[0], mid[1], top - BELT_THICKNESS / 2),
        size=(n / 2, width / 2, BELT_THICKNESS / 2),
        quat=quat_z(math.atan2(d[1], d[0])),
        condim="1",
        priority="1",
        rgba="0.3 0.3 0.32 1",
    )


class _OnConveyor(Behaviour):
    def setup(self) -> None:
        self.conveyor: ConveyorBehaviour = self.twin.component(self.module, self.comp.conveyor)

    @property
    def point(self) -> np.ndarray:
        return self.conveyor.line.at(self.comp.at)


@behaviour("proximity_sensor")
class SensorBehaviour(_OnConveyor):
    main_field = "occupied"

    def __init__(self, twin, module, comp, frame) -> None:
        super().__init__(twin, module, comp, frame)
        self.occupied = False
        self.object: str | None = None
        self.raw = False
        self.chatter_next: float | None = None

    def build(self, mj: Mjcf) -> None:
        ln = self.conveyor.line
        p = self.point + ln.normal * (ln.width / 2 + 0.01)
        mj.site(f"{self.name}/eye", (p[0], p[1], ln.top + 0.02), size="0.008", rgba="0.1 0.8 0.2 1", type="sphere")

    def state(self) -> dict[str, Any]:
        return {"occupied": self.occupied, "object": self.object}


@behaviour("holder")
class HolderBehaviour(_OnConveyor):
    main_field = "open"

    def __init__(self, twin, module, comp, frame) -> None:
        super().__init__(twin, module, comp, frame)
        self.open = False
        self.closing_due = False
        self.mocap = -1

    @property
    def gate_s(self) -> float:
        return self.comp.at + HELD_OFFSET

    def _closed_pos(self):
        ln = self.conveyor.line
        p = ln.at(self.gate_s)
        return (p[0], p[1], ln.top + 0.03)

    def build(self, mj: Mjcf) -> None:
        ln = self.conveyor.line
        b = mj.body(f"{self.name}/gate", self._closed_pos(), mocap="true", quat=quat_z(ln.yaw))
        mj.geom(
            b,
            STRUCT,
            name=f"{self.name}/plate",
            type="box",
            size=(GATE_HALF, ln.width / 2 + 0.005, 0.03),
            rgba="0.9 0.55 0.1 1",
        )

    def bind(self, m) -> None:
        self.mocap = int(m.body_mocapid[m.body(f"{self.name}/gate").id])

    def move_gate(self, opened: bool) -> None:
        x, y, z = self._closed_pos()
        self.twin.d.mocap_pos[self.mocap] = (x, y, z - 0.08 if opened else z)

    def state(self) -> dict[str, Any]:
        return {"open": self.open}


@behaviour("switch")
class SwitchBehaviour(_OnConveyor):
    main_field = "diverted"

    def __init__(self, twin, module, comp, frame) -> None:
        super().__init__(twin, module, comp, frame)
        self.diverted = False
        self.target: ConveyorBehaviour | None = None
        self.adjacent = True

    def setup(self) -> None:
        super().setup()
        self.target = self.twin.component(self.module, self.comp.divert_to)
        self.conveyor.switches.append(self)
        entry = self.target.line.at(self.comp.divert_at)
        self.adjacent = float(np.hypot(*(entry - self.point))) <= 0.15

    def build(self, mj: Mjcf) -> None:
        ln = self.conveyor.line
        p = self.point - ln.normal * (ln.width / 2 + 0.012)
        mj.geom(
            None,
            VISUAL,
            name=f"{self.name}/flap",
            type="box",
            pos=(p[0], p[1], ln.top + 0.02),
            size=(0.02, 0.004, 0.015),
            quat=quat_z(ln.yaw),
            rgba="0.2 0.5 0.9 1",
        )
        if self.adjacent:
            entry = self.target.line.at(self.comp.divert_at)
            _bridge(
                mj,
                f"{self.name}/to_{self.target.id}",
                self.point,
                entry,
                min(ln.top, self.target.line.top),
                min(ln.width, self.target.line.width),
            )

    def state(self) -> dict[str, Any]:
        return {"diverted": self.diverted}


@behaviour("rfid_reader")
class RfidBehaviour(_OnConveyor):
    ZONE = 0.04

    def build(self, mj: Mjcf) -> None:
        ln = self.conveyor.line
        p = self.point - ln.normal * (ln.width / 2 + 0.015)
        mj.geom(
            None,
            VISUAL,
            name=f"{self.name}/antenna",
            type="box",
            pos=(p[0], p[1], ln.top + 0.015),
            size=(0.015, 0.004, 0.015),
            quat=quat_z(ln.yaw),
            rgba="0.6 0.2 0.7 1",
        )

    def state(self) -> dict[str, Any]:
        return {"last_read": getattr(self, "last_read", None)}


class _Motion:
    """A straight kinematic move from a to b between two times."""

    def __init__(self, a, b, t0: float, t1: float) -> None:
        self.a, self.b, self.t0, self.t1 = np.asarray(a, float), np.asarray(b, float), t0, max(t1, t0 + 1e-9)

    def at(self, t: float) -> np.ndarray:
        u = min(max((t - self.t0) / (self.t1 - self.t0), 0.0), 1.0)
        return self.a + (self.b - self.a) * u

    def done(self, t: float) -> bool:
        return t >= self.t1 - 1e-9


@behaviour("shelf_storage")
class ShelfBehaviour(Behaviour):
    SHELF_TOP = 0.1

    def __init__(self, twin, module, comp, frame) -> None:
        super().__init__(twin, module, comp, frame)
        self.slots: dict[str, SimObject | None] = {s: None for s in comp.shelf_ids()}

    def slot_point(self, slot: str) -> np.ndarray:
        row, col = slot.split("_", 1)
        i = self.comp.rows.index(row)
        j = self.comp.columns.index(int(col))
        p = self.frame.point((self.comp.origin[0] + j * self.comp.pitch, self.comp.origin[1] + i * self.comp.pitch))
        return np.array([p[0], p[1], self.SHELF_TOP])

    def build(self, mj: Mjcf) -> None:
        c = self.comp
        w = (len(c.columns) - 1) * c.pitch + c.pitch
        h = (len(c.rows) - 1) * c.pitch + c.pitch
        local = (c.origin[0] + (len(c.columns) - 1) * c.pitch / 2, c.origin[1] + (len(c.rows) - 1) * c.pitch / 2)
        p = self.frame.point(local)
        mj.geom(
            None,
            STRUCT,
            name=f"{self.name}/plate",
            type="box",
            pos=(p[0], p[1], self.SHELF_TOP - 0.005),
            size=(w / 2, h / 2, 0.005),
            quat=quat_z(self.frame.yaw),
            rgba="0.6 0.45 0.3 1",
        )
        mj.geom(
            None,
            VISUAL,
            name=f"{self.name}/legs",
            type="box",
            pos=(p[0], p[1], (self.SHELF_TOP - 0.01) / 2),
            size=(w / 2 * 0.9, h / 2 * 0.9, (self.SHELF_TOP - 0.01) / 2),
            quat=quat_z(self.frame.yaw),
            rgba="0.5 0.38 0.25 1",
        )

    def free_slots(self) -> list[str]:
        return [s for s, o in self.slots.items() if o is None]

    def state(self) -> dict[str, Any]:
        return {"contents": {s: o.description for s, o in self.slots.items() if o is not None}}


@behaviour("robot_arm")
class ArmBehaviour(Behaviour):
    def __init__(self, twin, module, comp, frame) -> None:
        super().__init__(twin, module, comp, frame)
        self.base = frame.point(comp.base)
        self.home = np.array([self.base[0], self.base[1], EFFECTOR_HOME_Z])
        self.effector = self.home.copy()
        self.motion: _Motion | None = None
        self.holding: SimObject | None = None
        self.busy = False
        self.pose = "home"
        self.mocap = -1

    def setup(self) -> None:
        self.storage: ShelfBehaviour = self.twin.component(self.module, self.comp.storage)
        #: The arm's named positions (besides the storage's slots): name → the holder it works at.
        self.positions: dict[str, HolderBehaviour] = {
            name: self.twin.component(self.module, p.holder) for name, p in self.comp.positions.items()
        }

    def build(self, mj: Mjcf) -> None:
        mj.geom(
            None,
            VISUAL,
            name=f"{self.name}/base",
            type="cylinder",
            pos=(self.base[0], self.base[1], 0.1),
            size=(0.04, 0.1),
            rgba="0.9 0.5 0.1 1",
        )
        b = mj.body(f"{self.name}/effector", self.home, mocap="true")
        mj.geom(b, VISUAL, name=f"{self.name}/gripper", type="box", size=(0.015, 0.015, 0.02), rgba="0.3 0.3 0.3 1")

    def bind(self, m) -> None:
        self.mocap = int(m.body_mocapid[m.body(f"{self.name}/effector").id])

    def move(self, target, duration: float) -> None:
        self.motion = _Motion(self.effector, target, self.twin.now, self.twin.now + duration)
        self.twin.kinematic[self.name] = self

    def kinematic_tick(self, t: float) -> bool:
        if self.motion is None:
            return False
        self.effector = self.motion.at(t)
        self.twin.d.mocap_pos[self.mocap] = self.effector
        if self.motion.done(t):
            self.motion = None
        self.changed()
        return self.motion is not None

    def anchor(self) -> np.ndarray:
        return self.effector - np.array([0.0, 0.0, 0.04])

    def reachable(self, p) -> bool:
        return float(np.hypot(p[0] - self.base[0], p[1] - self.base[1])) <= self.comp.reach + 1e-9

    def state(self) -> dict[str, Any]:
        return {"busy": self.busy, "pose": self.pose, "holding": self.holding.id if self.holding is not None else None}


@behaviour("process_machine")
class MachineBehaviour(Behaviour):
    def __init__(self, twin, module, comp, frame) -> None:
        super().__init__(twin, module, comp, frame)
        p = frame.point(comp.position)
        self.table = np.array([p[0], p[1], 0.16])
        self.loaded: SimObject | None = None
        self.busy = False
        self.timer = None

    def setup(self) -> None:
        self.holder: HolderBehaviour = self.twin.component(self.module, self.comp.holder)

    def build(self, mj: Mjcf) -> None:
        mj.geom(
            None,
            VISUAL,
            name=f"{self.name}/housing",
            type="box",
            pos=(self.table[0], self.table[1], 0.08),
            size=(0.06, 0.05, 0.08),
            quat=quat_z(self.frame.yaw),
            rgba="0.3 0.55 0.6 1",
        )

    def anchor(self) -> np.ndarray:
        return self.table

    def state(self) -> dict[str, Any]:
        return {
            "busy": self.busy,
            "process": self.comp.process,
            "loaded": self.loaded.id if self.loaded is not None else None,
        }


@behaviour("mobile_robot")
class MobileRobotBehaviour(Behaviour):
    def __init__(self, twin, module, comp, frame) -> None:
        super().__init__(twin, module, comp, frame)
        h = frame.point(comp.home)
        self.position = np.array([h[0], h[1], ROBOT_HEIGHT / 2])
        self.yaw = 0.0
        self.motion: _Motion | None = None
        self.destination: str | None = None
        self.docked_at: str | None = None
        self.dock: tuple[str, str, ConveyorBehaviour | None] | None = None  # (kind, module, conveyor)
        self.carrying: list[SimObject] = []
        self.busy = False
        self.mocap = -1
        self.geoms: list[int] = []
        self.requests: list[str] = []

    def build(self, mj: Mjcf) -> None:
        b = mj.body(f"{self.name}/chassis", self.position, mocap="true")
        mj.geom(
            b,
            STRUCT,
            name=f"{self.name}/hull",
            type="box",
            size=(ROBOT_HALF, ROBOT_HALF, ROBOT_HEIGHT / 2),
            rgba="0.85 0.85 0.9 1",
        )
        mj.geom(
            b,
            VISUAL,
            name=f"{self.name}/lamp",
            type="cylinder",
            pos=(0, 0, ROBOT_HEIGHT / 2 + 0.005),
            size=(0.015, 0.005),
            rgba="0.1 0.6 0.9 1",
        )

    def bind(self, m) -> None:
        body = m.body(f"{self.name}/chassis").id
        self.mocap = int(m.body_mocapid[body])
        self.geoms = [m.geom(f"{self.name}/hull").id]
        self.set_bumper(False)

    def set_bumper(self, on: bool) -> None:
        """The hull only touches objects while docked (it is the stop at a belt's end)."""
        for g in self.geoms:
            self.twin.m.geom_contype[g] = int(STRUCT["contype"]) if on else 0
            self.twin.m.geom_conaffinity[g] = int(STRUCT["conaffinity"]) if on else 0

    def anchor(self) -> np.ndarray:
        return self.position + np.array([0.0, 0.0, ROBOT_HEIGHT / 2])

    def move(self, target_xy, duration: float) -> None:
        target = np.array([target_xy[0], target_xy[1], ROBOT_HEIGHT / 2])
        self.motion = _Motion(self.position, target, self.twin.now, self.twin.now + duration)
        self.twin.kinematic[self.name] = self

    def kinematic_tick(self, t: float) -> bool:
        if self.motion is None:
            return False
        self.position = self.motion.at(t)
        self.twin.d.mocap_pos[self.mocap] = self.position
        if self.motion.done(t):
            self.motion = None
        self.changed()
        return self.motion is not None

    def state(self) -> dict[str, Any]:
        return {
            "position": [round(float(v), 4) for v in self.position[:2]],
            "moving": self.motion is not None,
            "destination": self.destination,
            "docked_at": self.docked_at,
            "dock": self.dock[0] if self.dock else None,
            "loaded": bool(self.carrying),
        }
