"""Implementations of the function effects (``shopfloor.plant.effects.EFFECTS``).

``EFFECT_IMPLS`` maps every effect type to a function of an :class:`EffectContext`. An
implementation acts on the simulation and reports the effect's named outcomes, whose
``data`` holds the call's arguments plus results (see docs/ARCHITECTURE.md). Outcomes
that take time are scheduled in simulated time.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from services.twin_mujoco.behaviours import (
    GATE_HALF,
    ROBOT_HALF,
    ArmBehaviour,
    ConveyorBehaviour,
    HolderBehaviour,
    MachineBehaviour,
    MobileRobotBehaviour,
    RfidBehaviour,
    ShelfBehaviour,
    SwitchBehaviour,
)
from shopfloor.plant.effects import EFFECTS, FAILURE_OUTCOMES
from shopfloor.registry import Registry

if TYPE_CHECKING:
    from services.twin_mujoco.core import Twin
    from services.twin_mujoco.objects import SimObject
    from shopfloor.plant.models import Function

EFFECT_IMPLS: Registry[Callable[[EffectContext], None]] = Registry("twin effect implementation")


def effect(name: str):
    def deco(fn):
        if name not in EFFECTS:
            raise ValueError(f"{name!r} is not an effect type of shopfloor.plant.effects.EFFECTS")
        EFFECT_IMPLS.add(name, fn)
        return fn

    return deco


@dataclass
class EffectContext:
    twin: Twin
    module: str
    function: Function
    args: dict[str, Any]
    request_id: str

    @property
    def component(self):
        cid = self.function.effect.component
        return None if cid is None else self.twin.behaviours[(self.module, cid)]

    def outcome(self, name: str, module: str | None = None, **data) -> None:
        self.twin.outcome(
            module or self.module,
            self.function.effect.component,
            self.function.name,
            name,
            {**self.args, **data},
            self.request_id,
        )

    def later(self, delay: float, fn: Callable[[], None]):
        return self.twin.schedule(delay, fn, module=self.module)

    def fault(self, kind: str, component: str | None = None) -> bool:
        return self.twin.faults.active(kind, self.module, component) is not None

    def powered(self) -> bool:
        return self.module not in self.twin.unpowered

    def fail(self, **data) -> None:
        """Report the effect's failure outcome (the first of failed / not_verified / ...)."""
        outcomes = EFFECTS.get(self.function.effect.type).outcomes
        for name in FAILURE_OUTCOMES:
            if name in outcomes:
                self.outcome(name, **data)
                return


# --- words ----------------------------------------------------------------------------------


def _words(text: str) -> list[str]:
    return re.findall(r"[a-z0-9]+", str(text).lower())


def matches(query: str, description: str) -> bool:
    """Lenient description match: every word of ``query`` appears in ``description``."""
    q, d = _words(query), set(_words(description))
    return bool(q) and all(w in d for w in q)


def mentioned(description: str, text: str) -> bool:
    """Whether ``description`` (all its words) appears in a task ``text``."""
    d, t = _words(description), set(_words(text))
    return bool(d) and all(w in t for w in d)


# --- transfer line ----------------------------------------------------------------------------


@effect("conveyor_run")
def _conveyor_run(ctx: EffectContext) -> None:
    c: ConveyorBehaviour = ctx.component
    direction = ctx.args["direction"]
    duration = float(ctx.args["time"])
    if ctx.fault("conveyor_stuck", c.id):
        ctx.outcome("failed")
        return
    ctx.outcome("started")
    c.run(direction, duration, on_stop=lambda: ctx.outcome("stopped"))


@effect("holder_release")
def _holder_release(ctx: EffectContext) -> None:
    h: HolderBehaviour = ctx.component
    if ctx.fault("holder_stuck", h.id):
        ctx.outcome("failed")
        return
    ctx.outcome("released")
    if not h.open:
        h.move_gate(True)
        h.set_main("open", True)
    if getattr(h, "close_timer", None) is not None:
        ctx.twin.cancel(h.close_timer)
    h.close_timer = ctx.later(h.comp.release_time, lambda: _holder_close(ctx, h))


def _holder_close(ctx: EffectContext, h: HolderBehaviour) -> None:
    """Raise the stop plate; wait while an object is still over it."""
    tw = ctx.twin
    near = tw.on_line(h.conveyor, h.gate_s - 0.1, h.gate_s + 0.1)
    over = [o for s, o in near if abs(s - h.gate_s) < o.shape.half_xy + GATE_HALF - 0.002]
    if over:
        h.close_timer = ctx.later(tw.control_dt, lambda: _holder_close(ctx, h))
        return
    h.close_timer = None
    h.move_gate(False)
    h.set_main("open", False)
    ctx.outcome("raised")


@effect("switch_set")
def _switch_set(ctx: EffectContext) -> None:
    sw: SwitchBehaviour = ctx.component
    if ctx.fault("switch_stuck", sw.id):
        ctx.outcome("failed")
        return
    # The plant declares which settings divert (checked at load: every value is known).
    sw.set_main("diverted", ctx.args["action"] in sw.comp.diverting)
    ctx.outcome("set")


# --- RFID ---------------------------------------------------------------------------------------


def _tag_at(ctx: EffectContext, reader: RfidBehaviour) -> SimObject | None:
    tw = ctx.twin
    found = tw.on_line(reader.conveyor, reader.comp.at - reader.ZONE - 0.03, reader.comp.at + reader.ZONE + 0.03)
    objs = [o for _, o in found]
    loads = [o for o in objs if not o.carries]
    return (loads or objs or [None])[0]


def _after_read(ctx: EffectContext, done: Callable[[SimObject | None], None]) -> None:
    reader: RfidBehaviour = ctx.component

    def finish() -> None:
        if ctx.fault("rfid_fail", reader.id) or not ctx.powered():
            done(None)
            return
        obj = _tag_at(ctx, reader)
        reader.last_read = obj.data.get("rfid") if obj is not None else None
        reader.changed()
        done(obj)

    ctx.later(reader.comp.read_time, finish)


@effect("rfid_read")
def _rfid_read(ctx: EffectContext) -> None:
    def done(obj):
        if obj is None:
            ctx.outcome("failed")
        else:
            ctx.outcome("read", info=str(obj.data.get("rfid", "")))

    _after_read(ctx, done)


@effect("rfid_verify")
def _rfid_verify(ctx: EffectContext) -> None:
    def done(obj):
        if obj is None or obj.carries:
            ctx.outcome("failed")
            return
        expected = ctx.args.get("description")
        if expected:
            ok = matches(expected, obj.description)
        else:
            task = ctx.twin.tasks.get(ctx.module)
            ok = True if not task else mentioned(obj.description, task)
        if ok and obj.data.get("rfid_valid", True):
            ctx.outcome("verified", info=str(obj.data.get("rfid", "")), description=obj.description)
        else:
            ctx.outcome("failed", info=str(obj.data.get("rfid", "")))

    _after_read(ctx, done)


@effect("export_verify")
def _export_verify(ctx: EffectContext) -> None:
    reader: RfidBehaviour = ctx.component
    if ctx.fault("rfid_fail", reader.id):
        ctx.outcome("not_verified")
        return
    wps = _module_workpieces(ctx.twin, ctx.module)
    if wps and all(o.data.get("export_ok", True) for o in wps):
        ctx.outcome("verified", description=wps[0].description)
    else:
        ctx.outcome("not_verified")


def _module_workpieces(tw: Twin, module: str) -> list[SimObject]:
    """Objects that carry nothing (workpieces) on the module's belts (by position), upstream first."""
    out = []
    for c in tw.conveyors:
        if c.module != module:
            continue
        out += [o for _, o in tw.on_line(c, -0.05, c.line.length + 0.05, height=0.2) if not o.carries]
    return out


# --- storage -------------------------------------------------------------------------------------


@effect("query_inventory")
def _query_inventory(ctx: EffectContext) -> None:
    shelf: ShelfBehaviour = ctx.component
    for slot, obj in shelf.slots.items():
        if obj is not None and matches(ctx.args["description"], obj.description):
            ctx.outcome("found", position=slot)
            return
    ctx.outcome("not_found")


@effect("query_free_shelf")
def _query_free_shelf(ctx: EffectContext) -> None:
    free = ctx.component.free_slots()
    if free:
        ctx.outcome("found", position=free[0])
    else:
        ctx.outcome("none")


def _arm_point(arm: ArmBehaviour, position: str) -> np.ndarray | None:
    """Where the effector goes for ``position``: a named position (a holder) or a storage slot."""
    h = arm.positions.get(position)
    if h is not None:
        p = h.conveyor.line.at(h.comp.at)
        return np.array([p[0], p[1], h.conveyor.line.top + 0.06])
    if position in arm.storage.slots:
        return arm.storage.slot_point(position) + np.array([0.0, 0.0, 0.05])
    return None


def _at_holder(ctx: EffectContext, holder: HolderBehaviour):
    """The carrier at a holder and the topmost object that carries nothing there (each or None)."""
    objs = ctx.twin.at_holder(holder)
    carriers = [o for o in objs if o.carries]
    loads = [o for o in objs if not o.carries]
    return (carriers[0] if carriers else None), (loads[-1] if loads else None)


@effect("arm_pick")
def _arm_pick(ctx: EffectContext) -> None:
    arm: ArmBehaviour = ctx.component
    pos = ctx.args["position"]
    target = _arm_point(arm, pos)
    if arm.busy or arm.holding is not None or target is None or not arm.reachable(target):
        ctx.outcome("failed")
        return
    arm.busy = True
    arm.changed()
    arm.move(target, arm.comp.pick_time)

    def at_position() -> None:
        ctx.outcome("started")
        ctx.later(arm.comp.grip_time, grip)

    def grip() -> None:
        arm.busy = False
        arm.pose = pos
        tw = ctx.twin
        holder = arm.positions.get(pos)
        if holder is not None:
            _, obj = _at_holder(ctx, holder)
        else:
            obj = arm.storage.slots.get(pos)
        if obj is None or ctx.fault("arm_pick_fail", arm.id) or not ctx.powered():
            arm.changed()
            ctx.outcome("failed")
            return
        if holder is None:
            arm.storage.slots[pos] = None
            arm.storage.changed()
        arm.holding = obj
        tw.attach(obj, arm.anchor, (0.0, 0.0, -obj.shape.half_z))
        arm.changed()
        ctx.outcome("finished")

    ctx.later(arm.comp.pick_time, at_position)


@effect("arm_place")
def _arm_place(ctx: EffectContext) -> None:
    arm: ArmBehaviour = ctx.component
    pos = ctx.args["position"]
    target = _arm_point(arm, pos)
    if arm.busy or arm.holding is None or target is None or not arm.reachable(target):
        ctx.outcome("failed")
        return
    arm.busy = True
    arm.changed()
    ctx.outcome("started")
    arm.move(target, arm.comp.place_time)

    def release() -> None:
        arm.busy = False
        arm.pose = pos
        tw = ctx.twin
        obj = arm.holding
        holder = arm.positions.get(pos)
        if holder is not None:
            carrier, on_top = _at_holder(ctx, holder)
            if carrier is None or on_top is not None:
                arm.changed()
                ctx.outcome("failed")
                return
            c = carrier.pos(tw.d)
            xyz = (c[0], c[1], c[2] + carrier.top_offset + obj.shape.half_z + 0.001)
            yaw = carrier.yaw(tw.d)
        else:
            if arm.storage.slots.get(pos) is not None:
                arm.changed()
                ctx.outcome("failed")
                return
            xyz = arm.storage.slot_point(pos) + np.array([0.0, 0.0, obj.shape.half_z + 0.001])
            yaw = 0.0
            arm.storage.slots[pos] = obj
            arm.storage.changed()
        arm.holding = None
        tw.place(obj, xyz, yaw)
        arm.changed()
        ctx.outcome("finished")

    ctx.later(arm.comp.place_time, release)


@effect("arm_reset")
def _arm_reset(ctx: EffectContext) -> None:
    arm: ArmBehaviour = ctx.component
    if arm.busy:
        ctx.outcome("failed")
        return
    arm.busy = True
    arm.changed()
    arm.move(arm.home, arm.comp.reset_time)

    def done() -> None:
        arm.busy = False
        arm.pose = "home"
        arm.changed()
        ctx.outcome("finished")

    ctx.later(arm.comp.reset_time, done)


# --- machines ---------------------------------------------------------------------------------------


def _workpiece_for(ctx: EffectContext, machine: MachineBehaviour) -> SimObject | None:
    if machine.loaded is not None:
        return machine.loaded
    wps = [o for o in ctx.twin.at_holder(machine.holder) if not o.carries]
    return wps[-1] if wps else None


@effect("machine_check")
def _machine_check(ctx: EffectContext) -> None:
    machine: MachineBehaviour = ctx.component
    # The workpiece in (or at) the machine, else the first one on the module's belts.
    here = _workpiece_for(ctx, machine)
    wps = ([here] if here is not None else []) + _module_workpieces(ctx.twin, ctx.module)
    process = machine.comp.process
    if wps and process not in wps[0].data.get("reject", []):
        ctx.outcome("verified", description=wps[0].description)
    else:
        ctx.outcome("not_verified")


@effect("machine_status")
def _machine_status(ctx: EffectContext) -> None:
    machine: MachineBehaviour = ctx.component
    if machine.busy or ctx.fault("machine_fail", machine.id):
        ctx.outcome("not_ready")
    else:
        ctx.outcome("ready")


@effect("machine_load")
def _machine_load(ctx: EffectContext) -> None:
    machine: MachineBehaviour = ctx.component
    if machine.busy or machine.loaded is not None:
        ctx.outcome("failed")
        return
    machine.busy = True
    machine.changed()

    def done() -> None:
        machine.busy = False
        wps = [o for o in ctx.twin.at_holder(machine.holder) if not o.carries]
        if not wps:
            machine.changed()
            ctx.outcome("failed")
            return
        obj = wps[-1]
        machine.loaded = obj
        ctx.twin.attach(obj, machine.anchor, (0.0, 0.0, obj.shape.half_z))
        machine.changed()
        ctx.outcome("loaded")

    ctx.later(machine.comp.load_time, done)


@effect("machine_unload")
def _machine_unload(ctx: EffectContext) -> None:
    machine: MachineBehaviour = ctx.component
    if machine.busy or machine.loaded is None:
        ctx.outcome("failed")
        return
    machine.busy = True
    machine.changed()

    def done() -> None:
        tw = ctx.twin
        machine.busy = False
        obj = machine.loaded
        h = machine.holder
        objs = tw.at_holder(h)
        carriers = [o for o in objs if o.carries and not tw.stack_on(o)]
        if carriers:
            c = carriers[0].pos(tw.d)
            xyz = (c[0], c[1], c[2] + carriers[0].top_offset + obj.shape.half_z + 0.001)
        elif not objs:
            p = h.conveyor.line.at(h.comp.at)
            xyz = (p[0], p[1], h.conveyor.line.top + obj.shape.half_z + 0.001)
        else:
            machine.changed()
            ctx.outcome("failed")
            return
        machine.loaded = None
        tw.place(obj, xyz, h.conveyor.line.yaw)
        machine.changed()
        ctx.outcome("unloaded")

    ctx.later(machine.comp.load_time, done)


def _stamp(tw: Twin, obj: SimObject, fn: Function, args: dict) -> None:
    """Record on the workpiece what the run's function declares it leaves (``stamps:``)."""
    for st in fn.stamps:
        if any(args.get(k) != v for k, v in st.when.items()):
            continue
        obj.data[st.result] = {p: args.get(p) for p in st.params} if st.params else st.value
        if st.colour is not None and args.get(st.colour):
            obj.set_colour(tw.m, str(args[st.colour]))


@effect("machine_run")
def _machine_run(ctx: EffectContext) -> None:
    machine: MachineBehaviour = ctx.component
    obj = _workpiece_for(ctx, machine)
    if machine.busy or obj is None:
        ctx.outcome("failed")
        return
    machine.busy = True
    machine.changed()
    ctx.outcome("started")
    duration = machine.comp.duration

    def fail() -> None:
        machine.busy = False
        machine.changed()
        ctx.outcome("failed")

    def finish() -> None:
        machine.busy = False
        process = machine.comp.process
        record = {"process": process, **{k: v for k, v in ctx.args.items()}}
        obj.data.setdefault("processes", []).append(record)
        _stamp(ctx.twin, obj, ctx.function, ctx.args)
        machine.changed()
        ctx.outcome("finished")

    if ctx.fault("machine_fail", machine.id):
        machine.timer = ctx.later(duration / 2, fail)
    else:
        machine.timer = ctx.later(duration, finish)


# --- transport robot -----------------------------------------------------------------------------------


def _robot_of(tw: Twin, module: str) -> MobileRobotBehaviour | None:
    return next((b for b in tw.behaviours.values() if isinstance(b, MobileRobotBehaviour) and b.module == module), None)


@effect("robot_request")
def _robot_request(ctx: EffectContext) -> None:
    tw = ctx.twin
    target = ctx.function.effect.module
    if ctx.fault("communication") or tw.faults.active("communication", target) is not None or target in tw.unpowered:
        ctx.outcome("failed")
        return
    station = tw.module_name(ctx.module)
    ctx.outcome("sent", station=station)
    robot = _robot_of(tw, target)
    if robot is not None:
        robot.requests.append(station)
        robot.changed()
    tw.request(target, {"station": station})


def _dock_conveyor(tw: Twin, robot: MobileRobotBehaviour, station: str, kind: str) -> ConveyorBehaviour | None:
    """The conveyor of ``station`` the robot docks at to load (its outlet end) or unload (its infeed)."""
    convs = [c for c in tw.conveyors if c.module == station]
    wanted = robot.comp.load_from if kind == "load" else robot.comp.unload_to
    if wanted is not None:
        return next((c for c in convs if c.id == wanted), None)
    fed = {c.feeds.id for c in tw.conveyors if c.feeds is not None and c.feeds.module == station}
    diverted = {b.target.id for b in tw.behaviours.values() if isinstance(b, SwitchBehaviour) and b.module == station}
    if kind == "load":
        cands = [c for c in convs if c.id in diverted and c.feeds is None] or [c for c in convs if c.feeds is None]
        return cands[-1] if cands else None
    cands = [c for c in convs if c.id not in fed and c.id not in diverted and c.comp.feeds_at]
    cands = cands or [c for c in convs if c.id not in fed and c.id not in diverted]
    return cands[0] if cands else None


def _dock_point(robot: MobileRobotBehaviour, conv: ConveyorBehaviour, kind: str) -> np.ndarray:
    ln = conv.line
    if kind == "load":
        return ln.end + ln.dir * (ROBOT_HALF + 0.005)
    return ln.start - ln.dir * (ROBOT_HALF + 0.005)


@effect("navigate")
def _navigate(ctx: EffectContext) -> None:
    tw = ctx.twin
    robot: MobileRobotBehaviour = ctx.component
    dest = ctx.args["destination"]
    loaded = bool(robot.carrying)
    if ctx.fault("communication") or robot.busy:
        ctx.outcome("failed", loaded=loaded)
        return
    found = tw.plant.module_by_name(dest)
    dock = None
    if found is not None and found[0] != ctx.module:
        station = found[0]
        kind = "unload" if loaded else "load"
        conv = _dock_conveyor(tw, robot, station, kind)
        if conv is None:
            ctx.outcome("failed", loaded=loaded)
            return
        point = _dock_point(robot, conv, kind)
        dock = (kind, station, conv)
        name = tw.module_name(station)
    elif dest in robot.comp.destinations:
        point = robot.frame.point(robot.comp.destinations[dest])
        dock = ("place", dest, None)
        name = dest
    else:
        ctx.outcome("failed", loaded=loaded)
        return
    robot.set_bumper(False)
    robot.docked_at = None
    robot.dock = None
    robot.destination = name
    robot.busy = True
    distance = float(np.hypot(*(point - robot.position[:2])))
    travel = distance / robot.comp.speed
    robot.move(point, travel)
    robot.changed()
    ctx.outcome("started", destination=name, loaded=loaded)

    def arrived() -> None:
        robot.busy = False
        robot.docked_at = name
        robot.dock = dock
        if dock[0] == "load":
            robot.set_bumper(True)
        robot.changed()
        ctx.outcome("docked", destination=name, loaded=bool(robot.carrying))

    ctx.later(travel, arrived)


#: How long a load waits for a workpiece still travelling down the exit conveyor (s).
LOAD_WAIT_S = 15.0
LOAD_POLL_S = 0.5


@effect("robot_load")
def _robot_load(ctx: EffectContext) -> None:
    tw = ctx.twin
    robot: MobileRobotBehaviour = ctx.component
    if robot.busy or robot.carrying:
        ctx.outcome("failed")
        return
    robot.busy = True
    deadline = tw.now + robot.comp.load_time + LOAD_WAIT_S

    def done() -> None:
        conv = robot.dock[2] if robot.dock and robot.dock[0] == "load" else None
        found = tw.on_line(conv, conv.line.length - 0.25, conv.line.length + 0.06) if conv is not None else []
        if not found and conv is not None and tw.now < deadline and not ctx.fault("robot_load_fail", robot.id):
            # The robot's transfer takes a workpiece that is still on its way down the exit
            # conveyor (as in the reference logs, where the load follows the exit sensor).
            ctx.later(LOAD_POLL_S, done)
            return
        robot.busy = False
        if not found or ctx.fault("robot_load_fail", robot.id):
            robot.changed()
            ctx.outcome("failed")
            return
        riders = {r.id for _, o in found for r in tw.stack_on(o)}
        base = [o for _, o in found if o.id not in riders][-1]
        stack = [base] + tw.stack_on(base)
        bz = base.pos(tw.d)[2]
        robot.carrying = stack
        for o in stack:
            dz = float(o.pos(tw.d)[2] - bz)
            tw.attach(o, robot.anchor, (0.0, 0.0, base.shape.half_z + 0.001 + dz))
        robot.set_bumper(False)
        robot.dock = ("loaded", robot.dock[1], None)
        robot.changed()
        ctx.outcome("loaded")

    ctx.later(robot.comp.load_time, done)


@effect("robot_unload")
def _robot_unload(ctx: EffectContext) -> None:
    tw = ctx.twin
    robot: MobileRobotBehaviour = ctx.component
    if robot.busy or not robot.carrying or robot.docked_at is None:
        ctx.outcome("failed")
        return
    robot.busy = True

    def done() -> None:
        robot.busy = False
        stack = robot.carrying
        base = stack[0]
        if robot.dock and robot.dock[0] == "unload" and robot.dock[2] is not None:
            ln = robot.dock[2].line
            p = ln.at(base.shape.half_xy + 0.01)
            xyz = np.array([p[0], p[1], ln.top + base.shape.half_z + 0.001])
            yaw = ln.yaw
        else:  # a place with no belt (the user, the base): set it down beside the robot
            p = robot.position[:2] + np.array([0.0, -(0.06 + base.shape.half_xy + 0.02)])
            xyz = np.array([p[0], p[1], base.shape.half_z + 0.001])
            yaw = 0.0
        offsets = [o.attached[1][2] - base.attached[1][2] for o in stack]
        for o, dz in zip(stack, offsets):
            tw.place(o, xyz + np.array([0.0, 0.0, dz + (0.001 if o is not base else 0.0)]), yaw)
        if robot.dock and robot.dock[0] == "unload":
            base.owner = robot.dock[2]
        elif robot.dock and robot.dock[0] == "place":
            base.set_down = (ctx.module, str(robot.dock[1]))
        robot.carrying = []
        robot.changed()
        ctx.outcome("unloaded")

    ctx.later(robot.comp.unload_time, done)


# --- module-wide ---------------------------------------------------------------------------------


@effect("alert")
def _alert(ctx: EffectContext) -> None:
    ctx.outcome("sent")


@effect("emergency_stop")
def _emergency_stop(ctx: EffectContext) -> None:
    tw = ctx.twin
    tw.cancel_timers(ctx.module)
    for c in tw.conveyors:
        if c.module == ctx.module:
            c.stop()
    for b in list(tw.kinematic.values()):
        if b.module == ctx.module:
            b.motion = None
            tw.kinematic.pop(b.name, None)
    for b in tw.behaviours.values():
        if b.module == ctx.module and hasattr(b, "busy"):
            b.busy = False
            b.changed()
        if b.module == ctx.module and isinstance(b, HolderBehaviour) and b.open:
            b.close_timer = ctx.later(0.0, lambda h=b: _holder_close(ctx, h))  # holders fail safe: closed
    ctx.outcome("stopped")


@effect("no_action")
def _no_action(ctx: EffectContext) -> None:
    """Accepted and logged; changes nothing."""
