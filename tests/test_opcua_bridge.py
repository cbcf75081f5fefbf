"""The OPC UA client bridge: the twin's own OPC UA server as the test double of a real line's, and
the bridge as its client, presenting the line to a second bus (another key prefix) as the twin
presents itself. An observer on that bus turns the bridged sensor edges into the same event
lines as the twin's own observer; a command on that bus passes the bridge's gateway and runs on
the twin through an OPC UA method; an out-of-range one is refused before the server is asked."""

from __future__ import annotations

import asyncio
import time

import pytest

from services.observer import ObserverService
from services.twin_mujoco import Twin, TwinService, load_scenario
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import CommandReply, CommandRequest, decode, encode
from shopfloor.eventlog import EventLog
from shopfloor.interfaces.bus_plant import BusPlant

from .conftest import ROOT
from .test_opcua import _free_port, _plant

asyncua = pytest.importorskip("asyncua")

from shopfloor.interfaces.opcua_bridge import (  # noqa: E402
    Mapping,
    MappingError,
    OpcUaBridge,
    discover_mapping,
    load_mapping,
    mapping_yaml,
)
from shopfloor.interfaces.opcua_server import OpcUaGateway, plant_seconds, plant_timestamp  # noqa: E402


def _ask(session, key: str, req: CommandRequest) -> CommandReply:
    for reply in session.get(key, payload=encode(req), timeout=10):
        if reply.ok is not None:
            return decode(CommandReply, reply.ok.payload.to_bytes())
    raise AssertionError(f"no reply on {key}")


#: The event kinds the bridge carries: component state edges, accepted calls, function outcomes.
BRIDGED = {"rising", "falling", "call", "outcome"}


def _bridged_lines(path, loaded) -> list[str]:
    """The log's lines of events of the kinds the bridge carries."""
    out = []
    for e in EventLog.read(path):
        rule = loaded.plant.modules[e.module].event_map.get(e.rule) if e.module and e.rule else None
        if rule is not None and rule.trigger.kind in BRIDGED:
            out.append(e.line())
    return out


def test_plant_time_round_trips_through_source_timestamps():
    for t in (0.0, 28802.1, 43200.5, 86399.9):
        assert abs(plant_seconds(plant_timestamp(t)) - t) < 1e-3


def test_a_mapping_that_does_not_fit_the_plant_is_a_clear_error(tmp_path):
    loaded = _plant(tmp_path)
    bad = tmp_path / "map.yaml"
    bad.write_text(
        "plant: bottling\nendpoint: opc.tcp://127.0.0.1:4840/\nnamespace: urn:x\n"
        "states: [{module: bottling_cell, component: no_such_sensor, field: occupied, path: [a]}]\n"
        "functions: [{module: bottling_cell, function: fly, method: {node: 'ns=2;i=1'}}]\n"
    )
    with pytest.raises(MappingError, match="no component 'no_such_sensor'.*no function 'fly'"):
        load_mapping(bad, loaded)
    bad.write_text("plant: bottling\nendpoint: x\nfunctions: [{module: bottling_cell, function: fill_bottle}]\n")
    with pytest.raises(MappingError, match="exactly one of method and write"):
        load_mapping(bad, loaded)


def test_the_bridge_carries_a_line_over_opc_ua_to_an_unchanged_observer(tmp_path, zenoh_pair):
    loaded = _plant(tmp_path)
    twin_side, bridge_side = zenoh_pair
    keys = Keys(loaded.plant.name)
    bridged = Keys(loaded.plant.name, prefix="bridged")  # the second bus: what agents of a real line see
    sc = load_scenario(ROOT / "plants" / "scenarios" / "bottling_default.yaml", plant=loaded.plant)
    sc = sc.model_copy(update={"plant": loaded.plant.name})
    twin = Twin(loaded, sc, keep_history=True)
    url = f"opc.tcp://127.0.0.1:{_free_port()}/shopfloor/"
    log_a, log_b = tmp_path / "twin_events.jsonl", tmp_path / "bridged_events.jsonl"

    async def scenario(plant: BusPlant):
        async with OpcUaGateway(plant, url):
            mapping = await discover_mapping(loaded, url, wait_s=20)
            assert mapping.states and len(mapping.functions) == sum(
                len(m.functions) for m in loaded.plant.modules.values()
            )
            text = mapping_yaml(mapping)
            (tmp_path / "map.yaml").write_text(text)
            assert load_mapping(tmp_path / "map.yaml", loaded) == Mapping.model_validate(mapping.model_dump())
            loop = asyncio.get_running_loop()
            bridge = OpcUaBridge(bridge_side, bridged, loaded, mapping)
            observer = ObserverService(bridge_side, bridged, loaded, log_b)
            await loop.run_in_executor(None, observer.start)
            await loop.run_in_executor(None, bridge.start)
            try:
                # a command on the bridged bus: the bridge's gateway, then the OPC UA method, then the
                # twin; the bottle it lets go passes the cell's sensors, whose edges come back
                op = "bottling_operator"
                ok = CommandRequest(request_id="b-1", module="bottling_cell", call="open_entry_stop()", agent=op)
                reply = await loop.run_in_executor(None, _ask, bridge_side, bridged.command_as("bottling_cell", op), ok)
                assert reply.accepted, reply
                for _ in range(300):
                    if len(_bridged_lines(log_b, loaded)) >= 3:
                        break
                    await asyncio.sleep(0.1)
                bad = CommandRequest(request_id="b-2", module="bottling_cell", call="fill_bottle(99999)", agent=op)
                reply = await loop.run_in_executor(
                    None, _ask, bridge_side, bridged.command_as("bottling_cell", op), bad
                )
                assert not reply.accepted and reply.check == "form" and "1500" in reply.message
                other = CommandRequest(request_id="b-3", module="palletizing_cell", call="stand_by()", agent=op)
                reply = await loop.run_in_executor(  # another module's operator: the bridge's scope check
                    None, _ask, bridge_side, bridged.command_as("palletizing_cell", op), other
                )
                assert not reply.accepted and reply.check == "scope"
                await asyncio.sleep(1.0)
                return bridge.calls
            finally:
                await loop.run_in_executor(None, bridge.stop)
                await loop.run_in_executor(None, observer.stop)

    t0 = time.monotonic()
    with (
        ObserverService(twin_side, keys, loaded, log_a),
        TwinService(twin_side, keys, twin, clock="fast", snapshot_period=0.2),
        BusPlant(twin_side, loaded, "hmi", timeout=10) as plant,
    ):
        calls = asyncio.run(scenario(plant))
    assert time.monotonic() - t0 < 120
    assert calls == ["open_entry_stop()"]
    assert [o.call for o in twin.history if o.type == "call"] == ["open_entry_stop()"]  # the others never came
    a, b = _bridged_lines(log_a, loaded), _bridged_lines(log_b, loaded)
    assert len(b) >= 3, (a, b)
    # the bridged observer wrote the twin's own lines, in order, from the bridge's start on
    i = a.index(b[0])
    assert a[i : i + len(b)] == b, (a, b)


def test_the_bridge_gateway_holds_a_high_risk_call_for_approval_over_a_secured_session(tmp_path, zenoh_pair):
    """The line's enforcement point is the bridge's gateway: a high-risk call waits for a human
    (its notice in the bridged log), an identity that may not approve is refused, an approval
    runs the call on the line through the method; the session is Basic256Sha256 SignAndEncrypt,
    and a bridge whose certificate the server does not trust cannot start."""
    from shopfloor.bus.payloads import ApprovalReply, ApprovalRequest
    from shopfloor.interfaces.opcua_bridge import Security
    from shopfloor.plant.loader import load_plant

    from .test_gateway import BOTTLING, _edited
    from .test_opcua import _app_cert

    twin_plant = _plant(tmp_path)  # the line itself: runs what its server is asked

    def edit(d):
        d["gateway"] = {
            "policy": {"low": "auto", "medium": "auto", "high": "approve"},
            "approval_ttl_s": 100000,
            "identities": {"shift_lead": {"modules": ["*"], "approve": True, "description": "a person"}},
        }
        fill = next(f for f in d["modules"]["bottling_cell"]["functions"] if f["name"] == "fill_bottle")
        fill["risk"] = "high"

    (tmp_path / "line").mkdir()
    loaded = load_plant(_edited(tmp_path / "line", BOTTLING, edit))  # the bridge's rules
    twin_side, bridge_side = zenoh_pair
    keys, bridged = Keys(loaded.plant.name), Keys(loaded.plant.name, prefix="bridged")
    twin = Twin(twin_plant, keep_history=True)
    server_cert, server_key = _app_cert(tmp_path, "server", "urn:shopfloor:server", server=True)
    bridge_cert, bridge_key = _app_cert(tmp_path, "bridge", "urn:shopfloor:opcua-bridge", server=False)
    trusted = tmp_path / "trusted"
    trusted.mkdir()
    (trusted / "bridge.der").write_bytes(bridge_cert.read_bytes())
    rogue_dir = tmp_path / "rogue"
    rogue_dir.mkdir()
    rogue_cert, rogue_key = _app_cert(rogue_dir, "rogue", "urn:shopfloor:opcua-bridge", server=False)
    security = Security(certificate=bridge_cert, private_key=bridge_key, server_certificate=server_cert)
    url = f"opc.tcp://127.0.0.1:{_free_port()}/shopfloor/"
    log_b = tmp_path / "bridged_events.jsonl"
    op = "bottling_operator"

    def approvals(req: ApprovalRequest) -> ApprovalReply:
        for reply in bridge_side.get(bridged.approvals, payload=encode(req), timeout=10):
            if reply.ok is not None:
                return decode(ApprovalReply, reply.ok.payload.to_bytes())
        raise AssertionError("no approvals reply")

    async def scenario(plant: BusPlant):
        async with OpcUaGateway(plant, url, certificate=server_cert, private_key=server_key, trusted=trusted):
            mapping = await discover_mapping(loaded, url, wait_s=20, security=security)
            (tmp_path / "map.yaml").write_text(mapping_yaml(mapping))
            reread = load_mapping(tmp_path / "map.yaml", loaded)
            assert reread.security is not None and reread.security.certificate == bridge_cert
            loop = asyncio.get_running_loop()
            rogue = mapping.model_copy(
                update={"security": security.model_copy(update={"certificate": rogue_cert, "private_key": rogue_key})}
            )
            with pytest.raises(RuntimeError, match="opcua bridge"):  # the server does not trust it
                await loop.run_in_executor(
                    None, OpcUaBridge(bridge_side, bridged, loaded, rogue, resolve_timeout_s=3).start
                )
            bridge = OpcUaBridge(bridge_side, bridged, loaded, mapping)
            observer = ObserverService(bridge_side, bridged, loaded, log_b)
            await loop.run_in_executor(None, observer.start)
            await loop.run_in_executor(None, bridge.start)
            try:
                held = CommandRequest(request_id="h-1", module="bottling_cell", call="fill_bottle(500)", agent=op)
                reply = await loop.run_in_executor(
                    None, _ask, bridge_side, bridged.command_as("bottling_cell", op), held
                )
                assert not reply.accepted and reply.error_code == "approval_pending" and reply.approval_id, reply
                listed = await loop.run_in_executor(None, approvals, ApprovalRequest(action="list", by="shift_lead"))
                (pending,) = listed.pending
                assert pending["id"] == reply.approval_id and pending["call"] == "fill_bottle(500)"
                assert not twin.history or all(o.type != "call" for o in twin.history)  # nothing ran yet
                ask = ApprovalRequest(
                    action="approve", by=op, approval_id=pending["id"], call_hash=pending["call_hash"]
                )
                refused = await loop.run_in_executor(None, approvals, ask)
                assert not refused.ok and "may not approve" in refused.message
                approved = await loop.run_in_executor(None, approvals, ask.model_copy(update={"by": "shift_lead"}))
                assert approved.ok and approved.reply is not None and approved.reply.accepted, approved
                assert not approved.pending
                for _ in range(100):
                    lines = [e.line() for e in EventLog.read(log_b)] if log_b.exists() else []
                    if any("approved by shift_lead" in x for x in lines):
                        break
                    await asyncio.sleep(0.1)
                return bridge.calls, lines
            finally:
                await loop.run_in_executor(None, bridge.stop)
                await loop.run_in_executor(None, observer.stop)

    with (
        TwinService(twin_side, keys, twin, clock="fast", snapshot_period=0.2),
        BusPlant(twin_side, twin_plant, "hmi", timeout=10) as plant,
    ):
        calls, lines = asyncio.run(scenario(plant))
    assert calls == ["fill_bottle(500)"]
    assert [o.call for o in twin.history if o.type == "call"] == ["fill_bottle(500)"]
    waits = next(i for i, x in enumerate(lines) if "fill_bottle(500) waits for approval" in x)
    call = next(i for i, x in enumerate(lines) if "issues fill_bottle(500)" in x)
    approved_line = next(i for i, x in enumerate(lines) if "approved by shift_lead" in x)
    assert waits < call < approved_line, lines  # as on the twin: the call, then the approval's notice
