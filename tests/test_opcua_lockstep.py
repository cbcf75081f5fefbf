"""A whole episode across the OPC UA bridge, line for line the in-process episode's.

Two buses (two key prefixes on linked in-process Zenoh sessions) and two kinds of process:

- the line: the twin, stepped in lockstep, behind its OPC UA server in stepping mode (the test
  double of a simulated line: ``Simulation/Step`` advances it one tick and answers with the
  tick's variable changes, in order);
- the control side: the bridge as an OPC UA client of that server (the twin's place on its bus,
  holding the lockstep barrier), the observer, the operator agents and the manager.

With the scripted stand-in answering every agent (the SOP program), the control side's event log
is the in-process episode's for the same scenario and seed: every line, at the same plant time,
in the same order (``test_bus_loop`` shows the Zenoh-only run over the bus is that same log).
"""

from __future__ import annotations

import asyncio
import threading
import time

import pytest

from services.agent_runner.service import AgentRunnerService, ManagerService, send_order
from services.observer import build_observer_service, fetch_history
from services.twin_mujoco import build_twin_service, load_scenario
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import Order
from shopfloor.interfaces.bus_plant import BusPlant
from shopfloor.orchestration.episode import Episode
from shopfloor.plant.loader import load_plant
from shopfloor.testing import ScriptedBackend, wait_until

from .conftest import ROOT
from .test_bus_loop import ORDER_ID, StatusWatch, mesh
from .test_gateway import BOTTLING, _edited
from .test_opcua import _free_port

asyncua = pytest.importorskip("asyncua")

from shopfloor.interfaces.opcua_bridge import OpcUaBridge, discover_mapping  # noqa: E402
from shopfloor.interfaces.opcua_server import OpcUaGateway  # noqa: E402

SCENARIO = ROOT / "plants" / "scenarios" / "bottling_default.yaml"


def _plant(tmp_path):
    def edit(d):  # the server's identity on the line's bus
        d["gateway"] = {"identities": {"opcua": {"modules": ["*"], "description": "the OPC UA server"}}}

    return load_plant(_edited(tmp_path, BOTTLING, edit))


def _backend(loaded) -> ScriptedBackend:
    """The SOP program for every agent; the manager plans with the plant's planning example."""
    return ScriptedBackend(
        loaded, plans={ex.order: [t.model_dump() for t in ex.tasks] for ex in loaded.plant.planning_examples}
    )


def _line(e):
    return (e.t, e.line(), e.rule, e.module)


def test_a_whole_episode_across_the_opc_ua_bridge_is_the_episode_log_line_for_line(tmp_path):
    loaded = _plant(tmp_path)
    sc = load_scenario(SCENARIO, plant=loaded.plant)
    run = tmp_path / "episode"
    run.mkdir()
    with Episode(loaded, lambda model: _backend(loaded), scenario=sc, seed=0, run_dir=run, record=False) as ep:
        result = ep.run(max_sim_s=600)
    assert result.state == "completed", result.message
    expected = ep.events

    line_keys, keys = Keys(loaded.plant.name), Keys(loaded.plant.name, prefix="bridged")
    sessions = mesh(6)
    s_twin, s_server, s_bridge, s_agents, s_obs, client = sessions
    backend = _backend(loaded)
    twin = build_twin_service(loaded, s_twin, line_keys, scenario_path=SCENARIO, clock="lockstep", seed=0, stepped=True)
    observer = build_observer_service(loaded, s_obs, keys, tmp_path / "bridged")
    line_observer = build_observer_service(loaded, s_server, line_keys, tmp_path / "line")  # the server's log
    agents = AgentRunnerService(s_agents, keys, loaded, lambda model: backend, lockstep=True)
    manager = ManagerService(s_agents, keys, loaded, backend, lockstep=True)
    url = f"opc.tcp://127.0.0.1:{_free_port()}/shopfloor/"
    server_up, stop_server, server_ready = threading.Event(), threading.Event(), threading.Event()
    errors: list[BaseException] = []
    holder: dict = {}

    def serve() -> None:  # the line's OPC UA server, on its own loop (its own process in a plant)
        async def main():
            with BusPlant(s_server, loaded, "opcua", timeout=10) as plant:
                async with OpcUaGateway(plant, url, stepping=True) as gw:
                    holder["server"] = gw
                    await asyncio.to_thread(server_ready.wait, 30)  # the twin has started (after this server)
                    holder["mapping"] = await discover_mapping(loaded, url, wait_s=20)
                    server_up.set()
                    while not stop_server.is_set():
                        await asyncio.sleep(0.05)

        try:
            asyncio.run(main())
        except BaseException as exc:  # reported below
            errors.append(exc)
            server_up.set()

    thread = threading.Thread(target=serve, daemon=True)
    started = []
    bridge = None
    t0 = time.monotonic()
    try:
        line_observer.start()
        started.append(line_observer)
        thread.start()  # the server listens before the twin reports its first states
        wait_until(lambda: "server" in holder or errors, timeout=30, message="the OPC UA server to start")
        # ... and the twin's session knows it listens (subscriptions reach other peers a little later)
        probe = s_twin.declare_publisher(line_keys.state("bottling_cell", "PX1"))
        try:
            wait_until(lambda: probe.matching_status.matching, timeout=10, message="the server's subscription")
        finally:
            probe.undeclare()
        twin.start()
        server_ready.set()
        started.append(twin)
        assert server_up.wait(40) and not errors, errors
        mapping = holder["mapping"]
        assert mapping.step is not None  # a stepping server: the bridge can hold the barrier
        bridge = OpcUaBridge(s_bridge, keys, loaded, mapping, lockstep=True, lockstep_start="task")
        for svc in (observer, manager, agents, bridge):  # the order of shopfloor.app.ORDER
            svc.start()
            started.append(svc)
        participants = {a for a, ag in loaded.plant.agents.items() if ag.role in ("operator", "manager")}
        wait_until(
            lambda: participants <= set(bridge.flags) and bridge.barrier.watermark is not None,
            timeout=20,
            message="the control side's participants to register with the bridge",
        )
        assert twin.twin.elapsed == 0.0  # the line waits for its steps
        watch = StatusWatch(client, keys)
        try:
            send_order(client, keys, Order(order_id=ORDER_ID, text=sc.order))
            final = wait_until(
                lambda: (
                    watch.state(ORDER_ID) in ("completed", "failed", "stopped", "timeout") and watch.state(ORDER_ID)
                ),
                timeout=150,
                interval=0.05,
                message="the order to end",
            )
        finally:
            watch.close()
        events, _ = fetch_history(client, keys)
        wall = time.monotonic() - t0
        for svc in started:
            assert not svc.errors, (svc.kind, svc.errors)
        assert bridge.barrier_timeouts == 0, bridge.barrier.stats
    finally:
        for svc in reversed(started):
            svc.stop()
        # counted once the bridge has stopped (its step thread joined): a step in flight while the
        # order ended would be counted by the server and not yet by the bridge
        counts = (bridge.steps, holder["server"].steps) if bridge is not None and "server" in holder else None
        server_ready.set()
        stop_server.set()
        thread.join(10)
        for s in sessions:
            s.close()
    assert not errors, errors
    assert counts is not None and counts[0] == counts[1] > 0, counts
    got = events[: len(expected)]
    diff = next((i for i, (a, b) in enumerate(zip(got, expected, strict=False)) if _line(a) != _line(b)), None)
    assert diff is None and len(got) == len(expected), (
        f"first difference at event {diff} of {len(expected)}:\n"
        + "\n".join(f"  episode: {_line(e)}" for e in expected[max(0, (diff or 0) - 2) : (diff or 0) + 3])
        + "\n"
        + "\n".join(f"  bridged: {_line(e)}" for e in got[max(0, (diff or 0) - 2) : (diff or 0) + 3])
    )
    assert final == result.state
    print(
        f"across the OPC UA bridge: {len(expected)} events equal to the episode's, {counts[0]} steps, {wall:.1f} s wall"
    )
