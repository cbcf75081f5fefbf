"""A secured bus on loopback: mTLS with the development CA of ``shopfloor certs init`` and the
router access-control list generated from the plant. A session without a certificate does
not connect, a viewer's or another operator's certificate cannot command, the sender is the
key's identity, and the whole order still completes with every service on its own
certificate."""

from __future__ import annotations

import json
import time

import pytest
import zenoh
from typer.testing import CliRunner

from services.twin_mujoco import Twin, TwinService
from shopfloor.app import UpContext, build
from shopfloor.bus.config import BusConfig, free_port
from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import ApprovalRequest, CommandReply, CommandRequest, decode, encode
from shopfloor.cli import app
from shopfloor.gateway.client import NoGateway, ask_gateway
from shopfloor.testing import ScriptedBackend, wait_until

from .conftest import LAB_PLAN, ROOT
from .test_bus_loop import SCENARIO, episode_events, run_order

pytest.importorskip("cryptography")


@pytest.fixture
def secured(lab, tmp_path):
    """(certs dir, the router session): certificates and configurations for a free port."""
    endpoint = f"tls/127.0.0.1:{free_port()}"
    out = tmp_path / "certs"
    result = CliRunner().invoke(
        app, ["certs", "init", str(out), "--plant", str(ROOT / "plants" / "lab.yaml"), "--endpoint", endpoint]
    )
    assert result.exit_code == 0, result.output
    assert (out / "ca.key").stat().st_mode & 0o077 == 0 and (out / "twin.key").stat().st_mode & 0o077 == 0
    router = BusConfig(config_file=out / "router.json5").open()
    try:
        yield out, router
    finally:
        router.close()


def _open(certs, name: str) -> zenoh.Session:
    return BusConfig(config_file=certs / f"{name}.json5").open()


def _ask(session, key: str, req: CommandRequest) -> CommandReply | None:
    for reply in session.get(key, payload=encode(req), timeout=2):
        if reply.ok is not None:
            return decode(CommandReply, reply.ok.payload.to_bytes())
    return None  # the router's access control dropped it


def test_certificates_and_the_acl_decide_who_may_command(lab, secured, tmp_path):
    certs, _router = secured
    keys = Keys(lab.plant.name)
    twin = Twin(lab)
    twin_session = _open(certs, "twin")
    sessions = [twin_session]
    try:
        with TwinService(twin_session, keys, twin, clock="realtime", keyed_identity=True):
            # No client certificate: the TLS handshake fails, nothing connects.
            no_cert = json.loads((certs / "viewer.json5").read_text())
            tls = no_cert["transport"]["link"]["tls"]
            del tls["connect_private_key"], tls["connect_certificate"]
            (tmp_path / "nocert.json5").write_text(json.dumps(no_cert))
            with pytest.raises(zenoh.ZError):
                BusConfig(config_file=tmp_path / "nocert.json5").open()

            op = _open(certs, "storage_operator")
            viewer = _open(certs, "viewer")
            cnc = _open(certs, "cnc_operator")
            sessions += [op, viewer, cnc]
            call = "conveyor_1_run('forward', 3)"

            def req(agent, rid):
                return CommandRequest(request_id=rid, module="storage_station", call=call, agent=agent)

            reply = wait_until(
                lambda: _ask(
                    op, keys.command_as("storage_station", "storage_operator"), req("storage_operator", "ok-1")
                ),
                timeout=10,
                message="the operator's own command key to answer",
            )
            assert reply.accepted, reply
            # The viewer may not command, as itself or as the operator; the operator's
            # certificate may not use another identity's key, nor the bare key.
            assert _ask(viewer, keys.command_as("storage_station", "viewer"), req("viewer", "v-1")) is None
            assert _ask(viewer, keys.command_as("storage_station", "storage_operator"), req(None, "v-2")) is None
            assert _ask(cnc, keys.command_as("storage_station", "storage_operator"), req(None, "c-1")) is None
            assert _ask(op, keys.command("storage_station"), req("storage_operator", "b-1")) is None
            # A wildcard in the identity chunk gets through the list's literal keys: the twin refuses it.
            wild = _ask(op, keys.command_any("storage_station"), req(None, "w-1"))
            assert wild is None or (not wild.accepted and wild.error_code == "identity_mismatch")
            # Operators may not answer approvals: no gateway answers them.
            with pytest.raises(NoGateway):
                ask_gateway(op, keys, ApprovalRequest(action="list"), timeout=1)
            # The viewer only reads: its put under the plant's keys is dropped, an operator's is not.
            seen: list = []
            sub = twin_session.declare_subscriber(
                f"{keys.root}/probe/*", lambda sample: seen.append(str(sample.key_expr))
            )
            # (puts repeat until one arrives: a new subscriber reaches the router a moment later)

            def probe() -> bool:
                viewer.put(f"{keys.root}/probe/viewer", b"x")
                op.put(f"{keys.root}/probe/operator", b"x")
                time.sleep(0.05)
                return bool(seen)

            wait_until(probe, timeout=10, message="the operator's put")
            time.sleep(0.2)  # a viewer put in flight would land now
            sub.undeclare()
            assert seen and set(seen) == {f"{keys.root}/probe/operator"}, seen
            calls = [o for o in twin.history if o.type == "call"]
            assert [c.request_id for c in calls] == ["ok-1"], calls
    finally:
        for s in sessions:
            s.close()


def test_the_order_completes_with_every_service_on_its_own_certificate(lab, secured, tmp_path):
    """Observer, manager, one runner per operator and the twin, each on its own certificate
    behind the router's list: the order ends as the in-process episode's does."""
    from shopfloor.gateway import read_records, verify

    certs, _router = secured
    _, order, state = episode_events(lab, tmp_path)
    keys = Keys(lab.plant.name)
    backend = ScriptedBackend(lab, default_plan=LAB_PLAN)
    run_dir = tmp_path / "up"
    run_dir.mkdir()
    operators = [a for a, ag in lab.plant.agents.items() if ag.role == "operator"]
    parts = [("observer", "observer"), ("manager", "manager")] + [("agents", a) for a in operators] + [("twin", "twin")]
    sessions, services = [], []
    try:
        for service, identity in parts:
            s = _open(certs, identity)
            sessions.append(s)
            ctx = UpContext(
                lab, s, keys, run_dir / identity, scenario=SCENARIO, clock="lockstep", seed=0,
                backend_for=lambda model: backend, agents=[identity] if service == "agents" else None,
                extra={"keyed_identity": True},
            )  # fmt: skip
            (run_dir / identity).mkdir()
            services += build(ctx, [service])
        for svc in services:
            svc.start()
        client = _open(certs, "manager")  # the order comes from the MES side
        sessions.append(client)
        run_order(client, keys, order, state, timeout=90)
        for svc in services:
            assert not svc.errors, (svc.kind, svc.errors)
    finally:
        for svc in reversed(services):
            svc.stop()
        for s in sessions:
            s.close()
    audit = run_dir / "twin" / "audit.jsonl"
    assert verify(audit).ok
    gates = [r for r in read_records(audit) if r["kind"] == "gate"]
    assert gates and all(r["status"] == "execute" for r in gates), [r for r in gates if r["status"] != "execute"][:3]
    assert {r["identity"] for r in gates} <= set(operators)
