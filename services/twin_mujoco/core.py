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

:class:`Twin` composes one part per concern and offers their public API:

- :class:`~services.twin_mujoco.clock.SimClock`: simulated time and timers;
- :class:`~services.twin_mujoco.ownership.Ownership`: the objects, who holds each, hand-over;
- :class:`~services.twin_mujoco.sensing.Sensing`: the proximity sensors;
- :class:`~services.twin_mujoco.injection.FaultInjector`: faults starting and ending;
- :class:`~services.twin_mujoco.commands.Commands`: calls, once per request id;
- :class:`~services.twin_mujoco.reporting.Reporter`: observations, states, snapshots.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from services.twin_mujoco.behaviours import (
    BEHAVIOURS,
    Behaviour,
    ConveyorBehaviour,
    HolderBehaviour,
    SensorBehaviour,
    ShelfBehaviour,
)
from services.twin_mujoco.clock import SimClock, Timer
from services.twin_mujoco.commands import MAX_REPLIES, POWERLESS_OK, Commands
from services.twin_mujoco.faults import FaultBook
from services.twin_mujoco.injection import FaultInjector
from services.twin_mujoco.model import Frame, Mjcf
from services.twin_mujoco.objects import SimObject
from services.twin_mujoco.ownership import Ownership
from services.twin_mujoco.reporting import Reporter
from services.twin_mujoco.scenario import Scenario, ScenarioError, check_against_plant, parse_time
from services.twin_mujoco.sensing import Sensing
from services.twin_mujoco.whereabouts import Place, whereabouts
from shopfloor.bus.payloads import (
    CommandReply,
    ComponentState,
    FaultInjection,
    GatewayNotice,
    Snapshot,
    WorkpieceState,
)
from shopfloor.events import parse_clock
from shopfloor.gateway import LOCAL, Approval, AuditLog, Gateway
from shopfloor.plant.effects import FAILURE_OUTCOMES

__all__ = ["FAILURE_OUTCOMES", "MAX_REPLIES", "POWERLESS_OK", "Twin"]


class Twin:
    """The simulated plant. Not thread-safe: a caller serialises access (TwinService does)."""

    def __init__(
        self,
        loaded,
        scenario: Scenario | None = None,
        seed: int = 0,
        *,
        timestep: float = 0.025,
        control_dt: float = 0.1,
        keep_history: bool = True,
        audit: AuditLog | None = None,
        gateway_policy: dict[str, str] | None = None,
    ) -> None:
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
        self.sim_clock = SimClock(self.t0, self.control_dt)
        self.reporter = Reporter(self, keep_history)
        #: The one enforcement point every call passes (shopfloor.gateway): fed the twin's own
        #: observations, it decides before :class:`Commands` touches an actuator.
        self.gateway = Gateway(self.plant, audit, gateway_policy)
        self.reporter.listeners.append(self.gateway.observe)
        self.commands = Commands(self)
        self.injector = FaultInjector(self)
        self.ownership = Ownership(self)
        self.kinematic: dict[str, Behaviour] = {}
        self.faults = FaultBook()
        self.unpowered: set[str] = set()
        self.physics_steps = 0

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
        self.sensing = Sensing(self, self.sensors)

        # Objects of the scenario.
        own = self.ownership
        inventory: list[tuple[ShelfBehaviour, str, SimObject]] = []
        arrivals: list[tuple[float, Any, SimObject, SimObject | None]] = []
        for item in self.scenario.inventory:
            shelf = next(
                b
                for b in self.behaviours.values()
                if isinstance(b, ShelfBehaviour)
                and b.module == item.module
                and (item.storage is None or b.id == item.storage)
            )
            inventory.append((shelf, item.position, own.new_object(item.workpiece)))
        for a in self.scenario.arrivals:
            obj = own.new_object(a.object)
            top = own.new_object(a.object.carrying) if a.object.carrying is not None else None
            arrivals.append((parse_time(a.t, self.t0), a, obj, top))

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
        own.bind(self.m, self.d)
        self.sensing.bind()
        mujoco.mj_forward(self.m, self.d)

        for shelf, slot, obj in inventory:
            self.place(obj, shelf.slot_point(slot) + np.array([0.0, 0.0, obj.shape.half_z + 0.001]))
            shelf.slots[slot] = obj
        for t, a, obj, top in arrivals:
            self.schedule_at(t, lambda a=a, obj=obj, top=top: own.arrive(a, obj, top))
        for spec in self.scenario.faults:
            self.injector.add(
                spec.fault,
                spec.module,
                spec.component,
                spec.duration,
                dict(spec.params),
                at=None if spec.t is None else parse_time(spec.t, self.t0),
                call=None
                if spec.on_call is None
                else (spec.on_call.module or spec.module, spec.on_call.function, spec.on_call.n),
                sensor=None if spec.on_sensor is None else (spec.module, spec.on_sensor),
            )
        self._process_timers()

    # --- time -------------------------------------------------------------------------
    @property
    def now(self) -> float:
        """Simulated seconds since midnight."""
        return self.sim_clock.now

    time = now

    @property
    def ticks(self) -> int:
        return self.sim_clock.ticks

    @property
    def elapsed(self) -> float:
        return self.sim_clock.elapsed

    @property
    def model(self) -> mujoco.MjModel:
        return self.m

    @property
    def data(self) -> mujoco.MjData:
        return self.d

    def schedule(self, delay: float, fn: Callable[[], None], module: str | None = None) -> Timer:
        return self.sim_clock.schedule(delay, fn, module)

    def schedule_at(self, due: float, fn: Callable[[], None], module: str | None = None) -> Timer:
        return self.sim_clock.schedule_at(due, fn, module)

    def cancel(self, timer: Timer | None) -> None:
        self.sim_clock.cancel(timer)

    def cancel_timers(self, module: str) -> None:
        """Cancel every pending timer of ``module`` (what it was going to do next)."""
        self.sim_clock.cancel_module(module)

    def _process_timers(self) -> None:
        self.sim_clock.run_due()
        self.injector.expire()

    # --- observations -----------------------------------------------------------------
    @property
    def history(self) -> list:
        """Every observation so far (with ``keep_history``; else empty)."""
        return self.reporter.history

    def drain(self) -> list:
        """The observations since the last drain, in causal order."""
        return self.reporter.drain()

    @property
    def observations(self) -> list:
        """Observations not drained yet (read-only view)."""
        return list(self.reporter.undrained)

    def state_change(self, b: Behaviour, field: str, old, new, data: dict) -> None:
        self.reporter.state_change(b, field, old, new, data)

    def outcome(
        self,
        module: str,
        component: str | None,
        function: str | None,
        outcome: str,
        data: dict | None = None,
        request_id: str | None = None,
    ) -> None:
        self.reporter.outcome(module, component, function, outcome, data, request_id)

    def request(self, target: str, data: dict) -> None:
        self.reporter.request(target, data)

    def fault_observation(self, module: str, fault: str, data: dict | None = None) -> None:
        self.reporter.fault(module, fault, data)

    def mark_dirty(self, b: Behaviour) -> None:
        self.reporter.mark_dirty(b)

    def component_state(self, b: Behaviour) -> ComponentState:
        return self.reporter.component_state(b)

    def changed_states(self) -> list[ComponentState]:
        """States of the components that changed since the last call."""
        return self.reporter.changed_states()

    def states(self) -> list[ComponentState]:
        return self.reporter.states()

    def workpieces(self) -> list[WorkpieceState]:
        return self.reporter.workpieces()

    def snapshot(self) -> Snapshot:
        return self.reporter.snapshot()

    def warnings(self) -> dict[str, int]:
        """MuJoCo warning counters that are not zero (name → count)."""
        return self.reporter.warnings()

    # --- lookups ----------------------------------------------------------------------
    def component(self, module: str, ref: str) -> Behaviour:
        """A behaviour by id in ``module``, or ``other_module.id``."""
        if "." in ref:
            module, ref = ref.split(".", 1)
        return self.behaviours[(module, ref)]

    def module_name(self, module: str) -> str:
        return self.plant.modules[module].name

    def stuck(self, conveyor: ConveyorBehaviour) -> bool:
        return (
            conveyor.module in self.unpowered
            or self.faults.active("conveyor_stuck", conveyor.module, conveyor.id) is not None
        )

    # --- objects ------------------------------------------------------------------------
    @property
    def objects(self) -> list[SimObject]:
        """Every object of the scenario (``active`` ones are in the plant)."""
        return self.ownership.objects

    def whereabouts(self) -> dict[str, Place]:
        """Where every object is now, by id (:mod:`services.twin_mujoco.whereabouts`)."""
        return whereabouts(self)

    def object(self, oid: str) -> SimObject:
        return self.ownership.object(oid)

    def place(self, obj: SimObject, xyz, yaw: float = 0.0) -> None:
        """Put an object down at ``xyz`` (at rest, under physics; on a carrier, riding it)."""
        self.ownership.place(obj, xyz, yaw)

    def ride(self, obj: SimObject, base: SimObject) -> None:
        """Let ``obj`` sit on carrier ``base`` (it moves with it)."""
        self.ownership.ride(obj, base)

    def attach(self, obj: SimObject, anchor: Callable[[], np.ndarray], offset=(0.0, 0.0, 0.0)) -> None:
        """Carry an object kinematically at ``anchor() + offset``."""
        self.ownership.attach(obj, anchor, offset)

    def detach(self, obj: SimObject) -> None:
        """Let go of an attached or riding object."""
        self.ownership.detach(obj)

    def free_objects(self) -> list[SimObject]:
        """Objects in the plant that are not held by an arm, a machine or the robot."""
        return self.ownership.free_objects()

    def riders(self, base: SimObject) -> list[SimObject]:
        return self.ownership.riders(base)

    def on_line(
        self, conveyor: ConveyorBehaviour, s_lo: float, s_hi: float, lateral: float | None = None, height: float = 0.15
    ) -> list[tuple[float, SimObject]]:
        """Free objects over a stretch of a belt (by their real positions), sorted along it."""
        return self.ownership.on_line(conveyor, s_lo, s_hi, lateral, height)

    def stack_on(self, base: SimObject) -> list[SimObject]:
        """Objects resting on ``base`` (by position)."""
        return self.ownership.stack_on(base)

    def at_holder(self, holder: HolderBehaviour) -> list[SimObject]:
        """Objects at a holder's stop point (the bottom object first)."""
        return self.ownership.at_holder(holder)

    # --- faults -----------------------------------------------------------------------
    def inject(self, injection: FaultInjection) -> None:
        """A runtime fault (``FaultInjection``); params may hold duration, on_call, on_sensor."""
        self.injector.inject(injection)

    def activate_fault(
        self, kind: str, module: str, component: str | None, duration: float | None, params: dict | None = None
    ) -> None:
        self.injector.activate(kind, module, component, duration, params)

    # --- calls --------------------------------------------------------------------------
    def execute(
        self,
        call: str,
        module: str,
        request_id: str | None = None,
        agent: str | None = None,
        *,
        identity: str = LOCAL,
        reason: str | None = None,
        context: list[str] | tuple[str, ...] = (),
    ) -> CommandReply:
        """Validate, gate and execute one call on ``module``.

        Returns the reply (accepted, or rejected with ``error_code`` and the gateway's
        ``check``; a call that needs a human's approval: ``error_code='approval_pending'``
        and ``approval_id``). A rejected call changes nothing. A request id seen before gets
        the same reply again and is not executed twice. ``identity``: who sent it, as the
        gateway's scope check reads it (:data:`LOCAL`: an in-process caller; a bus request
        gets the sender's identity).
        """
        reply = self.commands.execute(
            call, module, request_id, agent, identity=identity, reason=reason, context=context
        )
        self._gateway_notices()
        return reply

    def approve(self, approval_id: str, call_hash: str, by: str = LOCAL) -> CommandReply:
        """A human approves a pending call (bound to its exact hash): every gate is checked again
        now and the call runs if they pass. Raises GatewayError if it cannot be approved."""
        a = self.gateway.approve(approval_id, call_hash, by, self.now)
        reply = self.commands.execute(
            a.call, a.module, f"approval-{a.id}", a.identity, identity=a.identity, reason=a.reason, approval_id=a.id
        )
        if not reply.accepted:
            a.state = "refused"
            self.gateway.notices.append(
                {"kind": "approval_refused", **a.public(), "message": f"approved {a.call} refused now: {reply.message}"}
            )
        self._gateway_notices()
        return reply

    def reject(self, approval_id: str, why: str, by: str = LOCAL) -> Approval:
        a = self.gateway.reject(approval_id, by, why, self.now)
        self._gateway_notices()
        return a

    def clear_interlock(self, module: str, interlock: str, by: str = LOCAL) -> None:
        """A human releases an engaged interlock (its watchdog expired, say); recorded."""
        self.gateway.clear(module, interlock, by, self.now)
        self.gateway.notices.append(
            {
                "kind": "interlock_cleared",
                "module": module,
                "interlock": interlock,
                "message": f"interlock {interlock!r} cleared by {by}.",
            }
        )
        self._gateway_notices()

    def _gateway_notices(self) -> None:
        """The gateway's notices as observations (the agents see them as events)."""
        for n in self.gateway.take_notices():
            self.reporter.emit(GatewayNotice, **n)

    @property
    def tasks(self) -> dict[str, str]:
        """The current task text per module."""
        return self.commands.tasks

    def set_task(self, module: str, task: str | None) -> None:
        """The module's current task text (verification effects check workpieces against it)."""
        self.commands.set_task(module, task)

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
        rep = self.reporter
        while self.now < t - 1e-9:
            start = len(rep.undrained)
            self._tick()
            if until is not None:
                for o in rep.undrained[start:]:
                    if until(o):
                        return o
        return None

    def run_for(self, seconds: float, until: Callable[[Any], bool] | None = None):
        return self.run_until(self.now + seconds, until)

    def _tick(self) -> None:
        """One control tick: timers, kinematic motion, belts, physics, hand-over, sensors."""
        self._process_timers()
        own = self.ownership
        t_end = self.now + self.control_dt
        for key, k in list(self.kinematic.items()):
            if not k.kinematic_tick(t_end):
                del self.kinematic[key]
        own.move_attached()
        busy = own.drive() or bool(self.kinematic) or own.settle > 0
        if not busy:
            qv = self.d.qvel
            busy = bool(qv.size) and float(np.abs(qv).max()) > 1e-3
        if busy:
            mujoco.mj_step(self.m, self.d, nstep=self.substeps)
            self.physics_steps += self.substeps
            own.settle = max(0, own.settle - 1)
        self.sim_clock.advance()
        own.hand_over()
        self.sensing.sense()
        self.gateway.tick(self.now)
        self._gateway_notices()
