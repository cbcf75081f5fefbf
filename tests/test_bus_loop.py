"""The distributed closed loop: twin, observer, agent runner and manager as separate services
on a real Zenoh bus (one in-process session each, linked over loopback, scouting off), with
the scripted stand-in for the models.

In lockstep the event log over the bus is line for line the in-process episode's (same
scenario, seed and answers): the twin's barrier, not a wall-clock grace, decides when time
moves and who decides next, so the wall-clock latencies of the bus do not show in the log.
Everything is compared: seq, time, scope, source, level, text, rule and data (twin tseq,
task ids and, where the runner is given the episode's scheme, request ids). The bus log is
compared up to the episode's last event (the episode stops at the order's end; the bus
plant runs on), and the order must end over the bus as it ended in the episode (whether
the scripted operators complete the default order is test_closed_loop's concern).
"""

from __future__ import annotations

import itertools
import json
import threading
import time

import pytest

from services.agent_runner.service import AgentRunnerService, ManagerService, send_order
from services.observer import build_observer_service, fetch_history
from services.twin_mujoco import build_twin_service, load_scenario
from shopfloor.bus.config import BusConfig, free_port
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import Order, OrderStatus, decode
from shopfloor.orchestration.episode import Episode
from shopfloor.testing import ScriptedBackend, wait_until

from .conftest import LAB_PLAN as PLAN
from .conftest import ROOT

SCENARIO = ROOT / "plants" / "scenarios" / "lab_default.yaml"
ORDER_ID = "order-1"  # the episode's order id (it shows in the events' data)


def mesh(n: int) -> list:
    """``n`` linked in-process Zenoh peers: each listens on loopback and connects to the earlier ones."""
    endpoints: list[str] = []
    sessions = []
    try:
        for _ in range(n):
            ep = f"tcp/127.0.0.1:{free_port()}"
            sessions.append(BusConfig(listen=[ep], connect=list(endpoints)).open())
            endpoints.append(ep)
        wait_until(
            lambda: all(len(list(s.info.peers_zid())) >= n - 1 for s in sessions),
            timeout=20,
            message=f"{n} Zenoh peers to link",
        )
    except BaseException:
        for s in sessions:
            s.close()
        raise
    return sessions


def episode_events(lab, tmp_path, scenario=SCENARIO):
    sc = load_scenario(scenario, plant=lab.plant)
    backend = ScriptedBackend(lab, default_plan=PLAN)
    run = tmp_path / "episode"
    run.mkdir()
    with Episode(lab, lambda model: backend, scenario=sc, seed=0, run_dir=run, record=False) as ep:
        result = ep.run(max_sim_s=1500)
    # The order's outcome is test_closed_loop's business; here the bus must give the same one.
    assert result.state in ("completed", "stopped"), result.message
    return ep.events, sc.order, result.state


class StatusWatch:
    def __init__(self, session, keys: Keys) -> None:
        self.items: list[OrderStatus] = []
        self.lock = threading.Lock()
        self.sub = session.declare_subscriber(keys.order_status, self._on)

    def _on(self, sample) -> None:
        with self.lock:
            self.items.append(decode(OrderStatus, sample.payload.to_bytes()))

    def state(self, order_id: str) -> str | None:
        with self.lock:
            states = [s.state for s in self.items if s.order_id == order_id]
        return states[-1] if states else None

    def close(self) -> None:
        self.sub.undeclare()


def _key(e):
    return (e.seq, e.t, e.scope, e.source, e.level, e.text, e.rule, e.module, e.data)


def run_order(client, keys: Keys, order: str, expected_state: str, timeout: float) -> list:
    """Put the order on the bus, wait for its final OrderStatus, return the whole event log."""
    watch = StatusWatch(client, keys)
    try:
        send_order(client, keys, Order(order_id=ORDER_ID, text=order))
        final = wait_until(
            lambda: watch.state(ORDER_ID) in ("completed", "failed", "stopped", "timeout") and watch.state(ORDER_ID),
            timeout=timeout,
            interval=0.05,
            message="the order to end",
        )
        assert final == expected_state, final
    finally:
        watch.close()
    events, _ = fetch_history(client, keys)
    return events


@pytest.mark.parametrize("scenario", ["lab_default.yaml", "lab_holder_fault.yaml"])
def test_lockstep_over_the_bus_gives_the_episode_log(lab, tmp_path, scenario):
    scenario = ROOT / "plants" / "scenarios" / scenario
    expected, order, state = episode_events(lab, tmp_path, scenario)
    keys = Keys(lab.plant.name)
    sessions = mesh(5)
    s_obs, s_twin, s_agents, s_manager, client = sessions
    backend = ScriptedBackend(lab, default_plan=PLAN)
    ids = itertools.count(1)  # the episode's request ids: one counter for all operators
    observer = build_observer_service(lab, s_obs, keys, tmp_path / "bus")
    twin = build_twin_service(
        lab,
        s_twin,
        keys,
        scenario_path=scenario,
        clock="lockstep",
        seed=0,
        lockstep_start="task",
        lockstep_timeout=60.0,
    )
    agents = AgentRunnerService(
        s_agents, keys, lab, lambda model: backend, lockstep=True, request_ids=lambda agent: f"{agent}-{next(ids)}"
    )
    manager = ManagerService(s_manager, keys, lab, backend, lockstep=True)
    services = [observer, manager, agents, twin]  # the order of shopfloor.app.ORDER
    started = []
    t0 = time.monotonic()
    try:
        for svc in services:
            svc.start()
            started.append(svc)
        # Registered: the twin holds time at the start until the order's first task.
        wait_until(
            lambda: {"manager", *[a.agent_id for a in agents.agents]} <= set(twin.flags) and twin._wm is not None,
            timeout=20,
            message="the participants to register",
        )
        assert twin.twin.elapsed == 0.0
        assert twin._listening == {observer.name}, "the observer was listening before the twin started"
        events = run_order(client, keys, order, state, timeout=75)
        wall = time.monotonic() - t0
        for svc in started:
            assert not svc.errors, (svc.kind, svc.errors)
        assert twin.barrier_timeouts == 0, twin.stats
        assert twin.stats["turns"] > 0
        # A turn granted as the order ended may still be on its way to the runner: every
        # granted turn is taken, eventually.
        wait_until(
            lambda: agents.turns == twin.stats["turns"],
            timeout=10,
            message=f"the runner to take every granted turn ({agents.turns} of {twin.stats['turns']})",
        )
    finally:
        for svc in reversed(started):
            svc.stop()
        for s in sessions:
            s.close()
    assert len(events) >= len(expected)
    got = events[: len(expected)]
    # Line for line: text, time, order, scope, source, and the data (tseq, request ids) too.
    assert [e.line() for e in got] == [e.line() for e in expected]
    assert [_key(e) for e in got] == [_key(e) for e in expected]
    print(
        f"lockstep bus loop ({scenario.name}, {state}): {len(expected)} events equal to the episode's "
        f"in {wall:.1f} s wall"
    )


def _without_request_ids(e):
    data = {k: v for k, v in e.data.items() if k != "request_id"}
    return (e.seq, e.t, e.scope, e.source, e.level, e.text, e.rule, e.module, data)


def test_shopfloor_up_all_in_lockstep_and_an_order_from_another_session(lab, tmp_path, zenoh_pair):
    """What ``shopfloor up plants/lab.yaml --service all --clock lockstep --scenario ...`` builds,
    on one session, and ``shopfloor order`` from another: the same log as the episode (request
    ids aside: the services draw random ones, unique per twin)."""
    from shopfloor.app import UpContext, build

    expected, order, state = episode_events(lab, tmp_path)
    up_session, client = zenoh_pair
    keys = Keys(lab.plant.name)
    backend = ScriptedBackend(lab, default_plan=PLAN)
    run_dir = tmp_path / "up"
    run_dir.mkdir()
    ctx = UpContext(
        lab, up_session, keys, run_dir, scenario=SCENARIO, clock="lockstep", seed=0, backend_for=lambda model: backend
    )
    services = build(ctx, ["all"])
    assert [s.kind for s in services] == ["observer", "recorder", "summarizer", "manager", "agent_runner", "twin"]
    twin = services[-1]
    assert twin.clock == "lockstep" and twin.lockstep_start == "task"
    assert services[3].lockstep and services[4].lockstep
    started = []
    try:
        for svc in services:
            svc.start()
            started.append(svc)
        events = run_order(client, keys, order, state, timeout=75)
        for svc in started:
            assert not svc.errors, (svc.kind, svc.errors)
        assert twin.barrier_timeouts == 0
    finally:
        for svc in reversed(started):
            svc.stop()
    got = events[: len(expected)]
    assert [e.line() for e in got] == [e.line() for e in expected]
    assert [_without_request_ids(e) for e in got] == [_without_request_ids(e) for e in expected]
    assert (run_dir / "events.jsonl").stat().st_size > 0
    # `shopfloor up` persists its decisions and the gateway's audit log, which verifies.
    from shopfloor.gateway import read_records, verify

    decisions = [json.loads(line) for line in (run_dir / "decisions.jsonl").read_text().splitlines()]
    assert decisions and all(d["agent"] for d in decisions)
    assert verify(run_dir / "audit.jsonl").ok
    executed = [r for r in read_records(run_dir / "audit.jsonl") if r["kind"] == "executed"]
    assert len(executed) == sum(d["executed"] for d in decisions)


def test_fast_clock_smoke(lab, tmp_path, zenoh_pair):
    """Fast mode is unchanged: no barrier, no turns; the agents decide as events come while
    time runs on (so the outcome depends on latencies, and is not compared)."""
    from shopfloor.app import UpContext, build

    up_session, client = zenoh_pair
    keys = Keys(lab.plant.name)
    backend = ScriptedBackend(lab, default_plan=PLAN)
    ctx = UpContext(
        lab, up_session, keys, tmp_path, scenario=SCENARIO, clock="fast", seed=0, backend_for=lambda model: backend
    )
    services = build(ctx, ["observer", "manager", "agents", "twin"])
    observer, manager, agents, twin = services
    assert not manager.lockstep and not agents.lockstep and twin.clock == "fast"
    watch = StatusWatch(client, keys)
    try:
        for svc in services:
            svc.start()
        send_order(client, keys, Order(order_id=ORDER_ID, text=load_scenario(SCENARIO, plant=lab.plant).order))
        wait_until(
            lambda: agents.decisions >= 3 and twin.twin.elapsed > 60,
            timeout=30,
            message="the operators to act while time runs",
        )
        assert watch.state(ORDER_ID) is not None
        assert twin.stats["turns"] == 0 and agents.turns == 0 and twin.barrier_timeouts == 0
        for svc in services:
            assert not svc.errors, (svc.kind, svc.errors)
        events, _ = fetch_history(client, keys)
        assert any("calls function" in e.text for e in events)
    finally:
        watch.close()
        for svc in reversed(services):
            svc.stop()
