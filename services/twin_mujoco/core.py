"""The twin core: a MuJoCo simulation of a plant, driven by function calls, with no bus.

Usage::

    twin = Twin(load_plant("plants/lab.yaml"), load_scenario("plants/scenarios/lab_default.yaml"), seed=0)
    reply = twin.execute("some_function('forward', 13)", module="some_module", request_id="r1")
    observations = twin.step(1.0)          # everything observed since the last drain
    twin.run_until(twin.time + 60)

Time is simulated seconds since midnight (``twin.time``), starting at the plant's
``clock_start``. The simulation advances in control ticks (``control_dt``), each made of
MuJoCo steps (``timestep``); timers, sensors and belt drives are evaluated per tick.
Everything random draws from one ``random.Random(seed)``, so one seed gives one episode.
"""
from __future__ import annotations

import heapq
import math
import random
from collections import Counter
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from shopfloor.bus.payloads import (
    CallAccepted, CommandReply, ComponentState, Fault, FaultInjection, Outcome, Request, Snapshot,
    StateChange, WorkpieceState,
)
from shopfloor.calls import CallError, bind_call, parse_call
from shopfloor.events import parse_clock
from services.twin_mujoco.behaviours import (
    BEHAVIOURS, Behaviour, ConveyorBehaviour, HolderBehaviour,
    SensorBehaviour, ShelfBehaviour,
)
from services.twin_mujoco.faults import FAULTS, FaultBook, PendingFault
from services.twin_mujoco.model import Frame, Mjcf
from services.twin_mujoco.objects import SHAPES, SimObject, default_object_kind, default_tag
from services.twin_mujoco.scenario import ObjectSpec, Scenario, ScenarioError, check_against_plant, parse_time

#: Effects that work without power (a human is told; nothing is actuated).
POWERLESS_OK = {"alert", "no_action", "emergency_stop"}
#: Outcome reported when an effect cannot act (first present in the effect's outcomes).
FAILURE_OUTCOMES = ("failed", "not_verified", "not_ready", "not_found", "none")
MAX_REPLIES = 10_000


def _clean(v: Any) -> Any:
    """Outcome data as the event texts want it: 13.0 → 13."""
    if isinstance(v, float) and math.isfinite(v) and v.is_integer():
        return int(v)
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    return v


class _Timer:
    __slots__ = ("due", "seq", "fn", "module", "cancelled")

    def __init__(self, due: float, seq: int, fn: Callable[[], None], module: str | None) -> None:
        self.due, self.seq, self.fn, self.module, self.cancelled = due, seq, fn, module, False

    def __lt__(self, other: "_Timer") -> bool:
        return (self.due, self.seq) < (other.due, other.seq)


class Twin:
    """The simulated plant. Not thread-safe: a caller serialises access (TwinService does)."""

    def __init__(self, loaded, scenario: Scenario | None = None, seed: int = 0, *,
                 timestep: float = 0.025, control_dt: float = 0.1, keep_history: bool = True) -> None:
        self.loaded = loaded
        self.plant = getattr(loaded, "plant", loaded)
        self.scenario = scenario or Scenario(plant=self.plant.name)
        problems = check_against_plant(self.scenario, self.plant)
        if problems:
            raise ScenarioError([f"scenario: {'.'.join(str(x) for x in loc)}: {msg}" for loc, msg in problems])
        self.seed = seed
        self.rng = random.Random(seed)
        self.timestep = timestep
        self.substeps = max(1, round(control_dt / timestep))
        self.control_dt = self.substeps * timestep
        self.t0 = parse_clock(self.plant.plant.clock_start)
        self.ticks = 0
        self.keep_history = keep_history
        self.history: list = []
        self._obs: list = []
        self._tseq = 0
        self._timers: list[_Timer] = []
        self._timer_seq = 0
        self._replies: dict[str, CommandReply] = {}
        self._calls = Counter()
        self._dirty: dict[str, Behaviour] = {}
        self.kinematic: dict[str, Behaviour] = {}
        self.faults = FaultBook()
        self.unpowered: set[str] = set()
        self.tasks: dict[str, str] = {}
        self.settle = 0
        self.physics_steps = 0
        self._chatter = 0
        # What a sensor reports when it cannot tell (an edge with no object seen): a carrier kind.
        self._carrier_kind = next((n for n, k in self.plant.objects.items() if k.carries), next(iter(self.plant.objects)))

        # Behaviours, one per component, in plant order.
        self.behaviours: dict[tuple[str, str], Behaviour] = {}
        for mid, module in self.plant.modules.items():
            frame = Frame(tuple(module.origin), module.yaw_deg)
            for comp in module.components:
                self.behaviours[(mid, comp.id)] = BEHAVIOURS.get(comp.kind)(self, mid, comp, frame)
        for b in self.behaviours.values():
            b.setup()
        self.conveyors = [b for b in self.behaviours.values() if isinstance(b, ConveyorBehaviour)]
        self.sensors = [b for b in self.behaviours.values() if isinstance(b, SensorBehaviour)]
        self.holders = [b for b in self.behaviours.values() if isinstance(b, HolderBehaviour)]

        # Objects of the scenario.
        self.objects: list[SimObject] = []
        self._object_ids: Counter = Counter()
        self._inventory: list[tuple[ShelfBehaviour, str, SimObject]] = []
        self._arrivals: list[tuple[float, Any, SimObject, SimObject | None]] = []
        for item in self.scenario.inventory:
            shelf = next(b for b in self.behaviours.values() if isinstance(b, ShelfBehaviour) and b.module == item.module
                         and (item.storage is None or b.id == item.storage))
            self._inventory.append((shelf, item.position, self._new_object(item.workpiece)))
        for a in self.scenario.arrivals:
            obj = self._new_object(a.object)
            top = self._new_object(a.object.carrying) if a.object.carrying is not None else None
            self._arrivals.append((parse_time(a.t, self.t0), a, obj, top))

        # Model.
        mj = Mjcf(self.plant.name, timestep)
        for b in self.behaviours.values():
            b.build(mj)
        for o in self.objects:
            o.build(mj)
        self.xml = mj.xml()
        self.m = mujoco.MjModel.from_xml_string(self.xml)
        self.d = mujoco.MjData(self.m)
        for b in self.behaviours.values():
            b.bind(self.m)
        for o in self.objects:
            o.bind(self.m)
            self.m.body_gravcomp[o.body] = 0.0
        self._bind_sensor_arrays()
        mujoco.mj_forward(self.m, self.d)

        for shelf, slot, obj in self._inventory:
            self.place(obj, shelf.slot_point(slot) + np.array([0.0, 0.0, obj.shape.half_z + 0.001]))
            shelf.slots[slot] = obj
        for t, a, obj, top in self._arrivals:
            self.schedule_at(t, lambda a=a, obj=obj, top=top: self._arrive(a, obj, top))
        for spec in self.scenario.faults:
            self._add_fault(spec.fault, spec.module, spec.component, spec.duration, dict(spec.params),
                            at=None if spec.t is None else parse_time(spec.t, self.t0),
                            call=None if spec.on_call is None else (spec.on_call.module or spec.module,
                                                                   spec.on_call.function, spec.on_call.n),
                            sensor=None if spec.on_sensor is None else (spec.module, spec.on_sensor))
        self._process_timers()

    # --- time -------------------------------------------------------------------------
    @property
    def now(self) -> float:
        return self.t0 + self.ticks * self.control_dt

    time = now

    @property
    def model(self) -> mujoco.MjModel:
        return self.m

    @property
    def data(self) -> mujoco.MjData:
        return self.d

    @property
    def elapsed(self) -> float:
        return self.ticks * self.control_dt

    def schedule(self, delay: float, fn: Callable[[], None], module: str | None = None) -> _Timer:
        return self.schedule_at(self.now + max(0.0, delay), fn, module)

    def schedule_at(self, due: float, fn: Callable[[], None], module: str | None = None) -> _Timer:
        self._timer_seq += 1
        t = _Timer(due, self._timer_seq, fn, module)
        heapq.heappush(self._timers, t)
        return t

    def cancel(self, timer: _Timer | None) -> None:
        if timer is not None:
            timer.cancelled = True

    def cancel_module_timers(self, module: str) -> None:
        """Cancel every pending timer of ``module`` (an emergency stop)."""
        for t in self._timers:
            if t.module == module:
                t.cancelled = True

    def _process_timers(self) -> None:
        now = self.now + 1e-9
        while self._timers and self._timers[0].due <= now:
            t = heapq.heappop(self._timers)
            if not t.cancelled:
                t.fn()
        for f in self.faults.expire(self.now):
            self._on_fault_cleared(f)

    # --- observations -----------------------------------------------------------------
    def _emit(self, cls, **fields):
        self._tseq += 1
        obs = cls(tseq=self._tseq, t=self.now, **fields)
        self._obs.append(obs)
        if self.keep_history:
            self.history.append(obs)
        return obs

    def drain(self) -> list:
        """The observations since the last drain, in causal order."""
        out, self._obs = self._obs, []
        return out

    @property
    def observations(self) -> list:
        """Observations not drained yet (read-only view)."""
        return list(self._obs)

    def state_change(self, b: Behaviour, field: str, old, new, data: dict) -> None:
        self._emit(StateChange, module=b.module, component=b.id, field=field, old=old, new=new, data=_clean(data))
        self.mark_dirty(b)

    def outcome(self, module: str, component: str | None, function: str | None, outcome: str,
                data: dict | None = None, request_id: str | None = None) -> None:
        self._emit(Outcome, module=module, component=component, function=function, outcome=outcome,
                   data=_clean(dict(data or {})), request_id=request_id)

    def request(self, target: str, data: dict) -> None:
        self._emit(Request, module=target, data=_clean(data))

    def fault_observation(self, module: str, fault: str, data: dict | None = None) -> None:
        self._emit(Fault, module=module, fault=fault, data=_clean(dict(data or {})))

    def mark_dirty(self, b: Behaviour) -> None:
        self._dirty[b.name] = b

    # --- lookups ----------------------------------------------------------------------
    def component(self, module: str, ref: str) -> Behaviour:
        """A behaviour by id in ``module``, or ``other_module.id``."""
        if "." in ref:
            module, ref = ref.split(".", 1)
        return self.behaviours[(module, ref)]

    def module_name(self, module: str) -> str:
        return self.plant.modules[module].name

    def stuck(self, conveyor: ConveyorBehaviour) -> bool:
        return (conveyor.module in self.unpowered
                or self.faults.active("conveyor_stuck", conveyor.module, conveyor.id) is not None)

    # --- objects ------------------------------------------------------------------------
    def _new_object(self, spec: ObjectSpec) -> SimObject:
        kind_name = spec.kind or default_object_kind(self.plant)
        kind = self.plant.objects[kind_name]
        prefix = kind.id_prefix or kind_name
        if spec.id:
            oid = spec.id
        else:
            self._object_ids[prefix] += 1
            oid = f"{prefix}{self._object_ids[prefix]}"
            while any(o.id == oid for o in self.objects):
                self._object_ids[prefix] += 1
                oid = f"{prefix}{self._object_ids[prefix]}"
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

    def _arrive(self, arrival, obj: SimObject, top: SimObject | None) -> None:
        conv: ConveyorBehaviour = self.behaviours[(arrival.module, arrival.conveyor)]
        s = arrival.at if isinstance(arrival.at, (int, float)) else self.behaviours[(arrival.module, arrival.at)].comp.at
        p = conv.line.at(float(s))
        self.place(obj, (p[0], p[1], conv.line.top + obj.shape.half_z + 0.001), yaw=conv.line.yaw)
        obj.owner = conv
        if top is not None:
            self.place(top, (p[0], p[1], conv.line.top + 2 * obj.shape.half_z + top.shape.half_z + 0.002),
                       yaw=conv.line.yaw)

    def place(self, obj: SimObject, xyz, yaw: float = 0.0) -> None:
        """Put an object down at ``xyz`` (at rest, under physics; on a carrier, riding it)."""
        self._detach(obj)
        obj.active = True
        obj.owner = None
        obj.set_pose(self.m, self.d, xyz, yaw)
        self.settle = max(self.settle, 20)
        base = self._carrier_below(obj, xyz)
        if base is not None:
            self.ride(obj, base)

    def _detach(self, obj: SimObject) -> None:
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

    def free_objects(self) -> list[SimObject]:
        """Objects in the plant that are not held by an arm, a machine or the robot."""
        return [o for o in self.objects if o.active and (o.attached is None or o.riding is not None)]

    def riders(self, base: SimObject) -> list[SimObject]:
        return [o for o in self.objects if o.riding is base]

    def on_line(self, conveyor: ConveyorBehaviour, s_lo: float, s_hi: float, lateral: float | None = None,
                height: float = 0.15) -> list[tuple[float, SimObject]]:
        """Free objects over a stretch of a belt (by their real positions), sorted along it."""
        ln = conveyor.line
        lat = ln.width / 2 + 0.02 if lateral is None else lateral
        out = []
        for o in self.free_objects():
            x, y, z = o.pos(self.d)
            s, l = ln.project(x, y)
            if s_lo <= s <= s_hi and abs(l) <= lat and 0.0 < z - ln.top < height:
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

    # --- faults -----------------------------------------------------------------------
    def _add_fault(self, kind: str, module: str, component: str | None, duration: float | None,
                   params: dict, at: float | None = None, call=None, sensor=None) -> None:
        FAULTS.get(kind)
        if call is None and sensor is None:
            self.schedule_at(self.now if at is None else at,
                             lambda: self.activate_fault(kind, module, component, duration, params))
        else:
            self.faults.pending.append(PendingFault(kind, module, component, duration, params, None, call, sensor))

    def inject(self, injection: FaultInjection) -> None:
        """A runtime fault (``FaultInjection``); params may hold duration, on_call, on_sensor."""
        spec = FAULTS.get(injection.fault)
        if injection.module not in self.plant.modules:
            from shopfloor.registry import UnknownName, did_you_mean

            raise UnknownName(f"unknown module {injection.module!r}."
                              f"{did_you_mean(injection.module, list(self.plant.modules))}")
        if spec.component_kind is not None:
            b = self.behaviours.get((injection.module, injection.component or ""))
            if b is None or b.kind != spec.component_kind:
                from shopfloor.registry import UnknownName

                ok = [c for (m, c), x in self.behaviours.items() if m == injection.module and x.kind == spec.component_kind]
                raise UnknownName(f"fault {injection.fault!r} needs a {spec.component_kind} of {injection.module!r} "
                                  f"as component, one of: {', '.join(ok) or '(none)'}")
        p = dict(injection.params)
        duration = p.pop("duration", None)
        call = p.pop("on_call", None)
        sensor = p.pop("on_sensor", None)
        if call is not None:
            call = (call.get("module") or injection.module, call["function"], int(call.get("n", 1)))
        if sensor is not None:
            sensor = (injection.module, sensor)
        if call is None and sensor is None:
            self.activate_fault(injection.fault, injection.module, injection.component, duration, p)
        else:
            self.faults.pending.append(PendingFault(injection.fault, injection.module, injection.component,
                                                    duration, p, None, call, sensor))

    def activate_fault(self, kind: str, module: str, component: str | None, duration: float | None,
                       params: dict | None = None) -> None:
        spec = FAULTS.get(kind)
        self.faults.activate(kind, module, component, self.now, duration, params)
        if spec.announce:
            self.fault_observation(module, kind, {"component": component} if component else {})
        if kind == "electrical":
            self.unpowered.add(module)
            for c in self.conveyors:
                if c.module == module and not c.always_on:
                    c.stop()
        elif kind == "conveyor_stuck":
            c = self.behaviours[(module, component)]
            c.stop()
        elif kind == "holder_stuck":
            h = self.behaviours[(module, component)]
            if h.open:
                h.closing_due = True
        elif kind == "sensor_chatter":
            s = self.behaviours[(module, component)]
            s.chatter_next = self.now
            self._chatter += 1
        if duration is not None:
            self.schedule(duration, lambda: None)  # wake the timer loop so expiry is seen on time

    def _on_fault_cleared(self, f) -> None:
        if f.kind == "electrical":
            self.unpowered.discard(f.module)
            for i, sn in enumerate(self.sensors):  # powered again: read every sensor afresh
                if sn.module == f.module:
                    self._raw[i] = not self._raw[i]
                    sn.raw = sn.occupied
        elif f.kind == "sensor_chatter":
            s = self.behaviours[(f.module, f.component)]
            s.chatter_next = None
            self._chatter -= 1

    # --- calls --------------------------------------------------------------------------
    def execute(self, call: str, module: str, request_id: str | None = None,
                agent: str | None = None) -> CommandReply:
        """Validate and execute one call on ``module``.

        Returns the reply (accepted or rejected with ``error_code``). A rejected call
        changes nothing. A request id seen before gets the same reply again and is not
        executed twice.
        """
        rid = request_id or f"local-{len(self._replies) + 1}"
        if rid in self._replies:
            return self._replies[rid]
        reply = self._execute(call, module, rid, agent)
        if len(self._replies) >= MAX_REPLIES:
            self._replies.pop(next(iter(self._replies)))
        self._replies[rid] = reply
        return reply

    def _execute(self, text: str, module: str, rid: str, agent: str | None) -> CommandReply:
        from services.twin_mujoco.effects import EFFECT_IMPLS, EffectContext

        mod = self.plant.modules.get(module)
        if mod is None:
            from shopfloor.registry import did_you_mean

            return CommandReply(request_id=rid, accepted=False, error_code="unknown_module", t=self.now,
                                message=f"unknown module {module!r}.{did_you_mean(module, list(self.plant.modules))}")
        try:
            bound = bind_call(parse_call(text), mod.function_map)
        except CallError as exc:
            return CommandReply(request_id=rid, accepted=False, error_code=exc.code, message=str(exc), t=self.now)
        fn = bound.function
        canonical = bound.canonical()
        self._emit(CallAccepted, module=module, call=canonical, agent=agent, request_id=rid)
        self._calls[(module, fn.name)] += 1
        for p in self.faults.due_by_call(module, fn.name, self._calls[(module, fn.name)]):
            self.activate_fault(p.kind, p.module, p.component, p.duration, p.params)
        args = {**fn.effect.args, **bound.as_dict()}
        ctx = EffectContext(self, module, fn, args, rid)
        etype = fn.effect.type
        if module in self.unpowered and etype not in POWERLESS_OK:
            ctx.fail()
        else:
            EFFECT_IMPLS.get(etype)(ctx)
        return CommandReply(request_id=rid, accepted=True, canonical=canonical, t=self.now,
                            message=f"{canonical} accepted")

    def set_task(self, module: str, task: str | None) -> None:
        """The module's current task text (verification effects check workpieces against it)."""
        if task is None:
            self.tasks.pop(module, None)
        else:
            self.tasks[module] = task

    # --- stepping -------------------------------------------------------------------------
    def step(self, dt: float | None = None) -> list:
        """Advance by ``dt`` seconds (whole control ticks; default one) and drain observations."""
        n = 1 if dt is None else int(round(dt / self.control_dt))
        for _ in range(n):
            self._tick()
        return self.drain()

    def run_until(self, t: float, until: Callable[[Any], bool] | None = None):
        """Advance to time ``t`` (seconds since midnight), or until an observation matches.

        Observations are kept (not drained). Returns the matching observation or None.
        """
        while self.now < t - 1e-9:
            start = len(self._obs)
            self._tick()
            if until is not None:
                for o in self._obs[start:]:
                    if until(o):
                        return o
        return None

    def run_for(self, seconds: float, until: Callable[[Any], bool] | None = None):
        return self.run_until(self.now + seconds, until)

    def _tick(self) -> None:
        self._process_timers()
        t_end = self.now + self.control_dt
        for key, k in list(self.kinematic.items()):
            if not k.kinematic_tick(t_end):
                del self.kinematic[key]
        for o in self.objects:
            if o.attached is not None:
                anchor, off = o.attached
                o.set_pose(self.m, self.d, anchor() + off)
        busy = self._drive() or bool(self.kinematic) or self.settle > 0
        if not busy:
            qv = self.d.qvel
            busy = bool(qv.size) and float(np.abs(qv).max()) > 1e-3
        if busy:
            mujoco.mj_step(self.m, self.d, nstep=self.substeps)
            self.physics_steps += self.substeps
            self.settle = max(0, self.settle - 1)
        self.ticks += 1
        self._ownership()
        self._sense()

    def _drive(self) -> bool:
        """Set every free object's belt drive; True if some object is driven by a moving belt."""
        moving = False
        d = self.d
        for o in self.objects:
            if not o.active or o.attached is not None:
                continue
            c = o.owner
            if c is None:
                o.set_drive(self.m, d, None)
                continue
            v = c.velocity()
            x, y, _ = o.pos(d)
            _, lat = c.line.project(x, y)
            steer = max(-0.05, min(0.05, -4.0 * lat))
            target = v + c.line.normal * steer
            o.set_drive(self.m, d, target)
            if v[0] or v[1] or abs(lat) > 0.002:
                moving = True
        return moving

    def _ownership(self) -> None:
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
                continue
            ln = c.line
            s, lat = ln.project(x, y)
            bottom = z - o.shape.half_z
            if abs(bottom - ln.top) > 0.015 or abs(lat) > ln.width / 2 + 0.04:
                o.owner = self._belt_under(o, x, y, z)
                if o.owner is None:  # it fell: what rode on it falls as well
                    for r in self.riders(o):
                        self._detach(r)
                continue
            forward = c.direction == "forward"
            if forward:
                for sw in c.switches:
                    if sw.diverted and sw.comp.at - 0.005 <= s <= sw.comp.at + 0.05:
                        self._hand_over(o, sw.target, sw.comp.divert_at, sw.adjacent, x, y, deflect=True)
                        break
                else:
                    if s > ln.length:
                        if c.feeds is not None:
                            self._hand_over(o, c.feeds, c.feeds_at, c.feeds_adjacent, x, y)
                        elif s > ln.length + o.shape.half_xy:
                            o.owner = None
            elif s < 0.0:
                up = next((u for u in c.fed_by if u.feeds_adjacent), None)
                if up is not None:
                    s2, l2 = up.line.project(x, y)
                    if s2 <= up.line.length and abs(l2) <= up.line.width / 2:
                        o.owner = up
                elif s < -o.shape.half_xy:
                    o.owner = None

    def _hand_over(self, o: SimObject, target: ConveyorBehaviour, entry: float, adjacent: bool, x, y,
                   deflect: bool = False) -> None:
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
            self.settle = max(self.settle, 20)

    def _belt_under(self, o: SimObject, x, y, z) -> ConveyorBehaviour | None:
        bottom = z - o.shape.half_z
        for c in self.conveyors:
            ln = c.line
            if abs(bottom - ln.top) > 0.01:
                continue
            s, lat = ln.project(x, y)
            if -0.01 <= s <= ln.length + 0.01 and abs(lat) <= ln.width / 2:
                return c
        return None

    # --- sensors ---------------------------------------------------------------------------
    def _bind_sensor_arrays(self) -> None:
        S = self.sensors
        self._s_start = np.array([s.conveyor.line.start for s in S]).reshape(-1, 2)
        self._s_dir = np.array([s.conveyor.line.dir for s in S]).reshape(-1, 2)
        self._s_nrm = np.array([s.conveyor.line.normal for s in S]).reshape(-1, 2)
        self._s_at = np.array([s.comp.at for s in S], float)
        self._s_rng = np.array([s.comp.range for s in S], float)
        self._s_lat = np.array([s.conveyor.line.width / 2 + 0.03 for s in S], float)
        self._s_top = np.array([s.conveyor.line.top for s in S], float)
        self._raw = np.zeros(len(S), bool)
        self._s_off = (self._s_start * self._s_dir).sum(axis=1)
        self._s_loff = (self._s_start * self._s_nrm).sum(axis=1)
        self._sense_key: tuple = ()
        self._sense_idx = None
        self._sense_half = np.zeros((0, 1))

    def _sense(self) -> None:
        if not self.sensors:
            return
        objs = self.free_objects()
        n = len(self.sensors)
        key = tuple(o.qadr for o in objs)
        if key != self._sense_key:
            self._sense_key = key
            self._sense_idx = (np.array(key, dtype=int)[:, None] + np.arange(3)) if key else None
            self._sense_half = np.array([o.shape.half_xy for o in objs])[:, None]
        if objs:
            P = self.d.qpos[self._sense_idx]
            xy = P[:, :2]
            s = xy @ self._s_dir.T - self._s_off  # (objects, sensors): distance along each belt
            lat = xy @ self._s_nrm.T - self._s_loff
            dz = P[:, 2:3] - self._s_top
            occ = ((np.abs(s - self._s_at) <= self._s_rng + self._sense_half)
                   & (np.abs(lat) <= self._s_lat) & (dz > 0.0) & (dz < 0.15))
            raw = occ.any(axis=0)
            occ = occ.T
        else:
            occ = None
            raw = np.zeros(n, bool)
        changed = np.nonzero(raw != self._raw)[0].tolist()
        occupied_now = np.nonzero(raw)[0].tolist()
        idx = set(changed)
        if self._chatter:
            idx.update(i for i, sn in enumerate(self.sensors) if sn.chatter_next is not None)
        kinds: dict[int, str] = {}
        if occupied_now and occ is not None:
            # What an occupied sensor sees: the kind of a load (an object that carries nothing, or
            # what rides on a carrier) in its zone, else the kind of the carrier there.
            rider = {id(o.riding): o.kind for o in objs if o.riding is not None and not o.carries}
            load = [rider.get(id(o)) if o.carries else o.kind for o in objs]
            is_load = np.array([k is not None for k in load])
            seen_load = occ & is_load[None, :]
            for i in occupied_now:
                j = int(np.argmax(seen_load[i])) if seen_load[i].any() else None
                kinds[i] = load[j] if j is not None else objs[int(np.argmax(occ[i]))].kind
                if self.sensors[i].object != kinds[i]:
                    idx.add(i)
        self._raw = raw
        for i in sorted(idx):
            self._sensor_update(self.sensors[i], bool(raw[i]), kinds.get(i, self._carrier_kind))

    def _sensor_update(self, sn: SensorBehaviour, raw: bool, kind: str) -> None:
        if sn.module in self.unpowered:
            return
        rising = raw and not sn.raw
        sn.raw = raw
        if rising:
            for p in self.faults.due_by_sensor(sn.module, sn.id):
                self.activate_fault(p.kind, p.module, p.component, p.duration, p.params)
            if sn.module in self.unpowered:  # the fault it triggered took the power
                return
        value, obj = raw, (kind if raw else None)
        if self.faults.active("sensor_dead", sn.module, sn.id):
            value = False
        elif self.faults.active("sensor_chatter", sn.module, sn.id) and sn.chatter_next is not None:
            if self.now + 1e-9 >= sn.chatter_next:
                value = not sn.occupied
                obj = sn.object or kind
                sn.chatter_next = self.now + self.rng.uniform(0.1, 0.5)
            else:
                return
        if value != sn.occupied:
            seen = obj if value else (sn.object or kind)
            sn.set_main("occupied", value, {"object": seen})
            sn.object = obj if value else None
        elif value and obj != sn.object:
            sn.object = obj
            sn.changed()

    # --- reporting ---------------------------------------------------------------------------
    def component_state(self, b: Behaviour) -> ComponentState:
        st = dict(b.state())
        if b.module in self.unpowered:
            st["powered"] = False
        return ComponentState(t=self.now, module=b.module, component=b.id, kind=b.kind, state=_clean(st))

    def changed_states(self) -> list[ComponentState]:
        """States of the components that changed since the last call."""
        out = [self.component_state(b) for b in self._dirty.values()]
        self._dirty.clear()
        return out

    def states(self) -> list[ComponentState]:
        return [self.component_state(b) for b in self.behaviours.values()]

    def workpieces(self) -> list[WorkpieceState]:
        out = []
        for o in self.objects:
            if not o.active:
                continue
            p = o.pos(self.d)
            out.append(WorkpieceState(id=o.id, kind=o.kind, position=(round(float(p[0]), 5), round(float(p[1]), 5),
                                                                      round(float(p[2]), 5)), data=dict(o.data)))
        return out

    def snapshot(self) -> Snapshot:
        return Snapshot(t=self.now, components=self.states(), workpieces=self.workpieces())

    def warnings(self) -> dict[str, int]:
        """MuJoCo warning counters that are not zero (name → count)."""
        out = {}
        for i in range(len(self.d.warning)):
            n = int(self.d.warning[i].number)
            if n:
                out[mujoco.mjtWarning(i).name] = n
        return out
