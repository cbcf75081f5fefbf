"""The plant as an MCP server, tested with the MCP SDK's own client (in memory) against a real
twin and observer on in-process Zenoh: every call the client asks for goes through the
command gateway on the twin."""

from __future__ import annotations

import anyio
import pytest

from services.observer import ObserverService
from services.twin_mujoco import Twin, TwinService
from shopfloor.bus.keys import Keys
from shopfloor.interfaces.bus_plant import BusPlant, PlantLinkError
from shopfloor.interfaces.mcp_server import build_server
from shopfloor.plant.loader import load_plant
from shopfloor.testing import wait_until

from .test_gateway import BOTTLING, _edited, _fn

mcp_client = pytest.importorskip("mcp.client")


def _plant(tmp_path, approve: bool = True):
    def edit(d):
        _fn(d, "bottling_cell", "fill_bottle")["risk"] = "high"
        d["gateway"] = {
            "identities": {"assistant": {"modules": ["bottling_cell"], "approve": approve, "description": "MCP"}}
        }

    return load_plant(_edited(tmp_path, BOTTLING, edit))


def _structured(result):
    assert not result.is_error, result.content
    return result.structured_content.get("result", result.structured_content)


def test_mcp_client_reads_the_plant_and_asks_the_gateway(tmp_path, zenoh_pair):
    loaded = _plant(tmp_path)
    twin_side, client_side = zenoh_pair
    keys = Keys(loaded.plant.name)
    twin = Twin(loaded, keep_history=True)
    with (
        ObserverService(twin_side, keys, loaded, tmp_path / "events.jsonl"),
        TwinService(twin_side, keys, twin, clock="fast", snapshot_period=0.5),
        BusPlant(client_side, loaded, "assistant", timeout=10) as plant,
    ):
        srv = build_server(plant)

        async def session():
            async with mcp_client.Client(srv) as c:
                tools = {t.name: t for t in (await c.list_tools()).tools}
                assert {"get_events", "get_state", "list_functions", "request_call", "send_order"} <= set(tools)
                assert {"list_approvals", "approve", "reject"} <= set(tools)
                # one typed tool per function of the modules it may command, annotated from its risk
                fill = tools["bottling_cell__fill_bottle"]
                assert fill.annotations.destructive_hint is True
                assert fill.input_schema["properties"]["volume_ml"]["type"] == "integer"
                assert tools["bottling_cell__check_bottle"].annotations.read_only_hint is True
                assert "palletizing_cell__pick_bottle" not in tools  # not its module
                fns = _structured(await c.call_tool("list_functions", {"module": "bottling_cell"}))
                assert any(f["name"] == "set_reject_gate" and f["risk"] == "medium" for f in fns)
                sop = (await c.read_resource("plant://bottling_cell/sop")).contents[0].text
                assert "fill" in sop.lower()
                # a valid call: executed on the twin, and its event reaches the log
                ok = _structured(
                    await c.call_tool(
                        "request_call",
                        {"module": "bottling_cell", "call": "set_reject_gate('pass')", "reason": "test"},
                    )
                )
                assert ok["executed"] is True, ok
                # out of range: refused by the gateway's form check, with the reason
                bad = _structured(
                    await c.call_tool("bottling_cell__fill_bottle", {"volume_ml": 99999, "reason": "too much"})
                )
                assert bad["executed"] is False and bad["check"] == "form" and "1500" in bad["message"], bad
                # another module: refused by the scope check
                other = _structured(
                    await c.call_tool("request_call", {"module": "palletizing_cell", "call": "home_arm()"})
                )
                assert other["executed"] is False and other["check"] == "scope", other
                # a high-risk call: waits for a human's approval
                held = _structured(await c.call_tool("bottling_cell__fill_bottle", {"volume_ml": 500}))
                assert held["executed"] is False and held.get("pending_approval"), held
                listed = _structured(await c.call_tool("list_approvals", {}))
                assert [p["id"] for p in listed["pending"]] == [held["pending_approval"]]
                # the log, read through the tool and the resource
                wait_until(lambda: any("set_reject_gate" in e["line"] for e in plant.events()), timeout=10)
                events = _structured(await c.call_tool("get_events", {"scope": "bottling_cell", "limit": 20}))
                assert any("set_reject_gate('pass')" in e["line"] for e in events)
                text = (await c.read_resource("log://bottling_cell")).contents[0].text
                assert "Bottling Cell" in text
                wait_until(lambda: plant.state("bottling_cell")["t"] is not None, timeout=10)
                state = _structured(await c.call_tool("get_state", {"module": "bottling_cell"}))
                assert state["components"]["reject_gate"]["kind"] == "switch"

        anyio.run(session)
    calls = [o.call for o in twin.history if o.type == "call"]
    assert calls == ["set_reject_gate('pass')"]  # nothing else reached an actuator


def test_an_identity_the_plant_does_not_declare_is_refused_and_approval_tools_need_the_right(tmp_path, zenoh_session):
    loaded = _plant(tmp_path, approve=False)
    with pytest.raises(PlantLinkError, match="not in the plant's gateway"):
        BusPlant(zenoh_session, loaded, "someone")
    plant = BusPlant(zenoh_session, loaded, "assistant")
    srv = build_server(plant)

    async def names():
        async with mcp_client.Client(srv) as c:
            return {t.name for t in (await c.list_tools()).tools}

    assert "approve" not in anyio.run(names)
    with pytest.raises(PermissionError):
        plant.approvals("list")


def test_shopfloor_mcp_serves_streamable_http_to_the_sdk_client(tmp_path):
    """`shopfloor mcp PLANT --http HOST:PORT` in its own process, on the plant's bus over loopback;
    the SDK's streamable-HTTP client lists the tools and a call it asks for runs on the twin."""
    import socket
    import subprocess
    import sys

    from shopfloor.bus.config import BusConfig, free_port

    plant_file = _edited(
        tmp_path,
        BOTTLING,
        lambda d: d.update(gateway={"identities": {"assistant": {"modules": ["bottling_cell"], "description": "MCP"}}}),
    )
    loaded = load_plant(plant_file)
    keys = Keys(loaded.plant.name)
    bus = f"tcp/127.0.0.1:{free_port()}"
    port = free_port()
    twin = Twin(loaded, keep_history=True)
    cmd = [sys.executable, "-m", "shopfloor.cli", "mcp", str(plant_file), "--identity", "assistant"]
    cmd += ["--connect", bus, "--http", f"127.0.0.1:{port}"]
    with BusConfig(listen=[bus]).open() as session, TwinService(session, keys, twin, clock="fast"):
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:

            def listening() -> bool:
                if proc.poll() is not None:
                    raise AssertionError(proc.stdout.read() if proc.stdout else "shopfloor mcp exited")
                with socket.socket() as s:
                    return s.connect_ex(("127.0.0.1", port)) == 0

            wait_until(listening, timeout=60, interval=0.2, message="shopfloor mcp to listen")

            async def session_():
                async with mcp_client.Client(f"http://127.0.0.1:{port}/mcp") as c:
                    tools = {t.name for t in (await c.list_tools()).tools}
                    assert {"request_call", "bottling_cell__set_reject_gate"} <= tools, tools
                    return _structured(
                        await c.call_tool("bottling_cell__set_reject_gate", {"action": "reject", "reason": "http"})
                    )

            verdict = anyio.run(session_)
        finally:
            proc.terminate()
            proc.communicate(timeout=30)
    assert verdict["executed"] is True, verdict
    assert [o.call for o in twin.history if o.type == "call"] == ["set_reject_gate('reject')"]
