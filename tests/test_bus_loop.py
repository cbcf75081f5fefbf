"""The distributed closed loop: twin, observer, agent runner and manager as separate services
on a real Zenoh bus (one in-process session each, linked over loopback, scouting off), with
the scripted stand-in for the models.

In lockstep the event log over the bus is line for line the in-process episode's (same
scenario, seed and answers): the twin's barrier, not a wall-clock grace, decides when time
moves and who decides next, so the wall-clock latencies of the bus do not show in the log.
"""
from __future__ import annotations

import itertools
import threading
import time

import pytest

from services.agent_runner.episode import Episode
from services.agent_runner.service import AgentRunnerService, ManagerService, send_order
from services.observer import build_observer_service, fetch_history
from services.twin_mujoco import build_twin_service, load_scenario
from shopfloor.bus.config import BusConfig, free_port
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import Order, OrderStatus, decode
from shopfloor.testing import ScriptedBackend, wait_until

from .conftest import ROOT

pytestmark = pytest.mark.slow

SCENARIO = ROOT / "plants" / "scenarios" / "lab_default.yaml"
PLAN = [
    {"module": "storage_station", "task": "retrieve a 'white plastic cylinder' from the storage station"},
    {"module": "inspection_station", "task": "inspect the workpiece and load the workpiece on transport robot"},
    {"module": "robot", "task": "load the workpiece from Inspection Station and transport it to Painting Station"},
    {"module": "painting_station", "task": "paint the workpiece with the parameter {'color': 'red', 'mode': 'triangle'}"},
    {"module": "cnc_station", "task": "process the workpiece with the parameter {'material': 'Plastic', "
                                      "'processing': 'Drilling', 'spindle_rpm': 1200, 'cutting_depth': 1.0, "
                                      "'cutting_length': 12}"},
    {"module": "robot", "task": "load the workpiece from CNC Station and transport it to user"},
]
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
        wait_until(lambda: all(len(list(s.info.peers_zid())) >= n - 1 for s in sessions), timeout=20,
                   message=f"{n} Zenoh peers to link")
    except BaseException:
        for s in sessions:
            s.close()
        raise
    return sessions


def episode_events(lab, tmp_path):
    sc = load_scenario(SCENARIO, plant=lab.plant)
    backend = ScriptedBackend(lab, default_plan=PLAN)
    run = tmp_path / "episode"
    run.mkdir()
    with Episode(lab, lambda model: backend, scenario=sc, seed=0, run_dir=run, record=False) as ep:
        result = ep.run(max_sim_s=1500)
    assert result.state == "completed", result.message
    return ep.events, sc.order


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


def run_order(client, keys: Keys, order: str, timeout: float) -> list:
    """Put the order on the bus, wait for it to complete, return the whole event log."""
    watch = StatusWatch(client, keys)
    try:
        send_order(client, keys, Order(order_id=ORDER_ID, text=order))
        final = wait_until(lambda: watch.state(ORDER_ID) in ("completed", "failed", "stopped", "timeout")
                           and watch.state(ORDER_ID), timeout=timeout, interval=0.05,
                           message="the order to end")
        assert final == "completed", final
    finally:
        watch.close()
    events, _ = fetch_history(client, keys)
    return events


def test_lockstep_over_the_bus_gives_the_episode_log(lab, tmp_path):
    expected, order = episode_events(lab, tmp_path)
    keys = Keys(lab.plant.name)
    sessions = mesh(5)
    s_obs, s_twin, s_agents, s_manager, client = sessions
    backend = ScriptedBackend(lab, default_plan=PLAN)
    ids = itertools.count(1)  # the episode's request ids: one counter for all operators
    observer = build_observer_service(lab, s_obs, keys, tmp_path / "bus")
    twin = build_twin_service(lab, s_twin, keys, scenario_path=SCENARIO, clock="lockstep", seed=0,
                              lockstep_start="task", lockstep_timeout=60.0)
    agents = AgentRunnerService(s_agents, keys, lab, lambda model: backend, lockstep=True,
                                request_ids=lambda agent: f"{agent}-{next(ids)}")
    manager = ManagerService(s_manager, keys, lab, backend, lockstep=True)
    services = [observer, manager, agents, twin]  # the order of shopfloor.app.ORDER
    started = []
    t0 = time.monotonic()
    try:
        for svc in services:
            svc.start()
            started.append(svc)
        # Registered: the twin holds time at the start until the order's first task.
        wait_until(lambda: {"manager", *[a.agent_id for a in agents.agents]} <= set(twin.flags)
                   and twin._wm is not None, timeout=20, message="the participants to register")
        assert twin.twin.elapsed == 0.0
        events = run_order(client, keys, order, timeout=75)
        wall = time.monotonic() - t0
        for svc in started:
            assert not svc.errors, (svc.kind, svc.errors)
        assert twin.barrier_timeouts == 0, twin.stats
        assert agents.turns == twin.stats["turns"] > 0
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
    print(f"lockstep bus loop: {len(expected)} events equal to the episode's in {wall:.1f} s wall")
