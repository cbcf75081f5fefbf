"""The twin on a real Zenoh bus (two in-process sessions on loopback)."""

from __future__ import annotations

import threading

from services.twin_mujoco import TwinService, build_twin_service
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import (
    Clock,
    CommandReply,
    CommandRequest,
    ComponentState,
    FaultInjection,
    LockstepFlag,
    LockstepTurn,
    ObservationBatch,
    Snapshot,
    TaskAssignment,
    decode,
    encode,
)
from shopfloor.testing import wait_until

from .conftest import ROOT
from .twin_helpers import carrier_at, twin_with

INSP = "inspection_station"


class Collector:
    def __init__(self, model):
        self.model = model
        self.items: list = []
        self.lock = threading.Lock()

    def __call__(self, sample) -> None:
        item = decode(self.model, sample.payload.to_bytes())
        with self.lock:
            self.items.append(item)

    def snapshot(self) -> list:
        with self.lock:
            return list(self.items)


def _operator(module: str) -> str:
    from shopfloor.plant.loader import load_plant

    plant = load_plant(ROOT / "plants" / "lab.yaml").plant
    return next(a for a, ag in plant.agents.items() if ag.role == "operator" and ag.module == module)


def observations(col: Collector) -> list:
    return [o for batch in col.snapshot() for o in batch.items]


def command(session, keys: Keys, module: str, call: str, request_id: str, agent: str | None = None) -> CommandReply:
    """A call as the module's operator sends it (the gateway's scope check reads the sender)."""
    req = CommandRequest(request_id=request_id, module=module, call=call, agent=agent or _operator(module))
    for reply in session.get(keys.command(module), payload=encode(req), timeout=10):
        if reply.ok is not None:
            return decode(CommandReply, reply.ok.payload.to_bytes())
    raise AssertionError(f"no reply from the twin to {call}")


def test_a_call_through_the_queryable_is_observed_on_the_bus(lab, zenoh_pair):
    twin_side, client = zenoh_pair
    keys = Keys(lab.plant.name)
    obs, states, snaps, clocks = (
        Collector(ObservationBatch),
        Collector(ComponentState),
        Collector(Snapshot),
        Collector(Clock),
    )
    subs = [
        client.declare_subscriber(keys.observations, obs),
        client.declare_subscriber(keys.state_all, states),
        client.declare_subscriber(keys.snapshot, snaps),
        client.declare_subscriber(keys.clock, clocks),
    ]
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP, t=0.5), keep_history=False)
    service = TwinService(twin_side, keys, twin, clock="lockstep", lockstep_grace=0.0)
    try:
        with service:

            def pause():  # repeat the put until the twin's subscription has reached the client
                client.put(keys.lockstep("tester"), encode(LockstepFlag(agent="tester", pending=True)))
                return service._paused

            wait_until(pause, timeout=10, interval=0.05, message="the lockstep clock to pause")
            paused_at = twin.now
            assert wait_until(lambda: any(c.paused for c in clocks.snapshot()), timeout=10)
            reply = command(client, keys, INSP, "conveyor_1_run('forward', 13)", "bus-1")
            assert reply.accepted and reply.canonical == "conveyor_1_run('forward', 13)"
            assert reply.t == paused_at and twin.now == paused_at, "time stands still while a decision is pending"
            again = command(client, keys, INSP, "conveyor_1_run('forward', 13)", "bus-1")
            assert again == reply
            bad = command(client, keys, INSP, "conveyor_1_run('sideways', 13)", "bus-2")
            assert not bad.accepted and bad.error_code == "enum"
            wrong = command(client, keys, "robot", "conveyor_1_run('forward', 13)", "bus-3")
            assert not wrong.accepted and wrong.error_code == "unknown_function"

            client.put(keys.lockstep("tester"), encode(LockstepFlag(agent="tester", pending=False)))

            def arrived():
                return any(o.type == "state" and o.component == "BG51" and o.new for o in observations(obs))

            wait_until(arrived, timeout=20, message="BG51 to see the carrier on the bus")
            items = observations(obs)
            calls = [o for o in items if o.type == "call"]
            assert [c.request_id for c in calls] == ["bus-1"] and calls[0].agent == "inspection_operator"
            started = next(o for o in items if o.type == "outcome" and o.outcome == "started")
            assert calls[0].tseq < started.tseq and started.data == {"direction": "forward", "time": 13}
            assert [o.tseq for o in items] == sorted(o.tseq for o in items), "observations arrive in tseq order"
            wait_until(
                lambda: any(s.component == "C1" and s.module == INSP and s.state["running"] for s in states.snapshot()),
                timeout=10,
                message="C1's state",
            )
            wait_until(lambda: snaps.snapshot(), timeout=10, message="a snapshot")
            assert {c.component for c in snaps.snapshot()[-1].components} >= {"C1", "BG51", "H2"}

            client.put(keys.faults, encode(FaultInjection(module=INSP, fault="electrical")))
            wait_until(
                lambda: any(o.type == "fault" and o.fault == "electrical" for o in observations(obs)),
                timeout=10,
                message="the electrical fault",
            )
            assert not service.errors
    finally:
        for s in subs:
            s.undeclare()


def test_build_twin_service_with_a_scenario(lab, zenoh_session):
    keys = Keys(lab.plant.name)
    service = build_twin_service(
        lab, zenoh_session, keys, scenario_path=ROOT / "plants" / "scenarios" / "lab_default.yaml", clock="fast"
    )
    assert isinstance(service, TwinService) and service.clock == "fast"
    assert service.twin.scenario.order.startswith("take a white plastic cylinder")
    with service:
        wait_until(lambda: service.twin.elapsed > 30, timeout=20, message="the fast clock to run")
    assert not service.running and not service.errors
    assert any(o.active and o.kind == "carrier" for o in service.twin.objects)


def test_realtime_clock_follows_the_wall_clock(lab, zenoh_session):
    import time

    keys = Keys(lab.plant.name)
    service = TwinService(
        zenoh_session, keys, twin_with(lab, keep_history=False), clock="realtime", realtime_factor=20.0
    )
    with service:
        t0 = time.monotonic()
        wait_until(lambda: service.twin.elapsed >= 4.0, timeout=10, message="4 simulated seconds")
        wall = time.monotonic() - t0
    assert wall >= 0.15, "20x real time: 4 simulated seconds take about 0.2 wall seconds"


def test_bad_bus_input_is_reported_not_fatal(lab, zenoh_pair):
    twin_side, client = zenoh_pair
    keys = Keys(lab.plant.name)
    service = TwinService(twin_side, keys, twin_with(lab, keep_history=False), clock="fast")
    with service:

        def rejected():
            client.put(keys.faults, encode(FaultInjection(module="nowhere", fault="electrical")))
            return service.rejected_faults

        wait_until(rejected, timeout=10, interval=0.05, message="the bad injection to be rejected")
        for reply in client.get(keys.command(INSP), payload=b"not json", timeout=10):
            assert reply.ok is not None
            bad = decode(CommandReply, reply.ok.payload.to_bytes())
            assert not bad.accepted and bad.error_code == "payload"
        assert command(client, keys, INSP, "no_action()", "ok-1").accepted
    assert not service.errors


def _lockstep_twin(lab, session, keys, **options):
    return TwinService(
        session,
        keys,
        twin_with(lab, "arrivals:\n" + carrier_at(INSP, t=0.5), keep_history=False),
        clock="lockstep",
        **options,
    )


def test_lockstep_barrier_gives_up_after_its_timeout_and_counts_it(lab, zenoh_pair):
    """A participant that never catches up holds the clock only for ``lockstep_timeout``."""
    from shopfloor.bus.payloads import ObserverWatermark

    twin_side, client = zenoh_pair
    keys = Keys(lab.plant.name)
    service = _lockstep_twin(lab, twin_side, keys, lockstep_timeout=0.3)
    with service:

        def registered():  # repeat until the twin's subscriptions have reached the client
            client.put(keys.lockstep_watermark, encode(ObserverWatermark(observer="fake", tseq=10**6, seq=5)))
            client.put(
                keys.lockstep("ghost"),
                encode(LockstepFlag(agent="ghost", pending=False, answers_seq=2, role="operator")),
            )
            return "ghost" in service.flags and service._wm is not None

        wait_until(registered, timeout=10, interval=0.05, message="the fake participants to register")
        # The ghost holds the barrier (once the 0.3 s timeout has let the clock tick, the fake
        # observer, whose watermark carries no clock, is listed behind it too).
        assert "ghost at seq 2 < 5" in service.blockers()
        wait_until(lambda: service.barrier_timeouts >= 1, timeout=10, message="the safety timeout")
        assert service.twin.elapsed > 0, "the twin advanced after the timeout"
    assert not service.errors


def test_lockstep_waits_for_the_first_task_and_a_planning_manager_without_timeout(lab, zenoh_pair):
    twin_side, client = zenoh_pair
    keys = Keys(lab.plant.name)
    service = _lockstep_twin(lab, twin_side, keys, lockstep_start="task", lockstep_timeout=0.2)
    with service:

        def planning():
            client.put(
                keys.lockstep("manager"),
                encode(
                    LockstepFlag(agent="manager", pending=True, answers_seq=-1, role="manager", tasks=0, statuses=0)
                ),
            )
            return "manager" in service.flags

        wait_until(planning, timeout=10, interval=0.05, message="the manager to register")
        import time

        time.sleep(0.6)  # three timeouts' worth: a manager that says it is busy is waited for
        assert service.twin.elapsed == 0.0 and service.barrier_timeouts == 0
        client.put(keys.tasks(INSP), encode(TaskAssignment(order_id="o", task_id="o-0", module=INSP, task="inspect")))
        client.put(
            keys.lockstep("manager"),
            encode(LockstepFlag(agent="manager", pending=False, answers_seq=-1, role="manager", tasks=1, statuses=0)),
        )
        wait_until(lambda: service.twin.elapsed > 1.0, timeout=10, message="time to start with the first task")
        assert service.barrier_timeouts == 0 and service.twin.tasks[INSP] == "inspect"
    assert not service.errors


def test_lockstep_turns_go_to_pending_operators_in_plant_order(lab, zenoh_pair):
    """Settled, the twin lets one pending operator decide at a time, in the plant's order."""
    twin_side, client = zenoh_pair
    keys = Keys(lab.plant.name)
    turns = Collector(LockstepTurn)
    sub = client.declare_subscriber(keys.lockstep_turn, turns)
    service = _lockstep_twin(lab, twin_side, keys)
    ops = [a for a, ag in lab.plant.agents.items() if ag.role == "operator"]
    first, second = ops[1], ops[3]
    try:
        with service:

            def flag(agent, pending, turn=None):
                client.put(
                    keys.lockstep(agent),
                    encode(LockstepFlag(agent=agent, pending=pending, answers_seq=-1, role="operator", turn=turn)),
                )

            service.pause()  # both flags in before the twin looks

            def both_pending():
                flag(second, True)
                flag(first, True)
                return all(service.flags.get(a) is not None and service.flags[a].pending for a in (first, second))

            wait_until(both_pending, timeout=10, interval=0.05, message="the operators to register")
            service.resume()
            got = wait_until(turns.snapshot, timeout=10, message="a turn")
            assert got[0].agent == first and service.twin.now == got[0].t, "time stands still for the turn"
            flag(first, False, turn=got[0].turn)
            got = wait_until(
                lambda: [t for t in turns.snapshot() if t.agent == second],
                timeout=10,
                message="the second operator's turn",
            )
            flag(second, False, turn=got[0].turn)
            wait_until(lambda: service.twin.elapsed > 0.5, timeout=10, message="time to move on")
            assert service.stats["turns"] == 2
    finally:
        sub.undeclare()
    assert not service.errors
