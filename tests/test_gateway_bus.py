"""The gateway over the bus: a rogue or anonymous client commands nothing, a high-risk call
waits for a human who approves it from another session (``shopfloor approvals``), and the
lockstep clock waits while it is pending."""

from __future__ import annotations

import time

from typer.testing import CliRunner

from services.twin_mujoco import Twin, TwinService
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import ApprovalRequest, CommandReply, CommandRequest, decode, encode
from shopfloor.cli import app
from shopfloor.gateway.client import ask_gateway
from shopfloor.plant.loader import load_plant
from shopfloor.testing import wait_until

from .test_gateway import BOTTLING, _edited, _fn


def _send(session, keys: Keys, module: str, call: str, rid: str, agent: str | None) -> CommandReply:
    req = CommandRequest(request_id=rid, module=module, call=call, agent=agent, reason="test")
    for reply in session.get(keys.command(module), payload=encode(req), timeout=10):
        if reply.ok is not None:
            return decode(CommandReply, reply.ok.payload.to_bytes())
    raise AssertionError("no reply")


def test_approvals_over_the_bus_and_the_lockstep_clock_waits(tmp_path, zenoh_pair, bus_configs):
    def edit(d):
        _fn(d, "palletizing_cell", "home_arm")["risk"] = "high"
        d["gateway"] = {"identities": {"shift_lead": {"approve": True}}}

    plant_file = _edited(tmp_path, BOTTLING, edit)
    loaded = load_plant(plant_file)
    twin_side, client = zenoh_pair
    keys = Keys(loaded.plant.name)
    twin = Twin(loaded, keep_history=False)
    with TwinService(twin_side, keys, twin, clock="lockstep", lockstep_start="now"):
        wait_until(lambda: ask_gateway(client, keys, ApprovalRequest(action="list")).ok, timeout=10)
        for agent in (None, "rogue", "bottling_operator"):  # anonymous, unknown, another module's
            reply = _send(client, keys, "palletizing_cell", "pick_bottle('pick_point')", f"r-{agent}", agent)
            assert not reply.accepted and reply.check == "scope", (agent, reply)
        t0 = twin.now
        wait_until(lambda: twin.now > t0 + 1.0, timeout=10, message="the clock to move (nothing pending)")
        reply = _send(client, keys, "palletizing_cell", "home_arm()", "r-home", "palletizing_operator")
        assert reply.error_code == "approval_pending" and reply.approval_id
        held = twin.now
        listed = ask_gateway(client, keys, ApprovalRequest(action="list"))
        [pending] = listed.pending
        assert pending["call"] == "home_arm()" and pending["reason"] == "test"
        refused = ask_gateway(
            client, keys, ApprovalRequest(action="approve", approval_id=pending["id"], call_hash=pending["call_hash"], by="palletizing_operator")
        )  # fmt: skip
        assert not refused.ok and "may not approve" in refused.message
        time.sleep(0.5)
        assert twin.now == held, "the lockstep clock waits while a call waits for a human"

        runner = CliRunner()
        connect = ["--mode", "client", "--connect", bus_configs[1].connect[0]]
        result = runner.invoke(app, ["approvals", "list", str(plant_file), *connect])
        assert result.exit_code == 0 and pending["id"] in result.output and "home_arm()" in result.output
        result = runner.invoke(
            app, ["approvals", "approve", str(plant_file), pending["id"], "--by", "shift_lead", *connect]
        )
        assert result.exit_code == 0, result.output
        assert "home_arm() accepted" in result.output
        assert twin.gateway.approvals[pending["id"]].state == "executed"
        assert ask_gateway(client, keys, ApprovalRequest(action="list")).pending == []
        wait_until(lambda: twin.now > held + 1.0, timeout=10, message="the clock to move on once decided")
