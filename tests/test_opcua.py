"""The plant as an OPC UA server (asyncua) on a free loopback port, over a real twin and observer on
in-process Zenoh, tested with asyncua's own client: browse, read, a data-change subscription that
follows a sensor edge, a method call executed through the command gateway, an out-of-range
argument refused before the twin acts."""

from __future__ import annotations

import asyncio
import socket

import pytest

from services.observer import ObserverService
from services.twin_mujoco import Twin, TwinService, load_scenario
from shopfloor.bus.keys import Keys
from shopfloor.interfaces.bus_plant import BusPlant
from shopfloor.plant.loader import load_plant

from .conftest import ROOT
from .test_gateway import BOTTLING, _edited

asyncua = pytest.importorskip("asyncua")
from asyncua import Client, ua  # noqa: E402

from shopfloor.interfaces.opcua_server import OpcUaGateway, is_loopback, plant_seconds  # noqa: E402


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _plant(tmp_path):
    def edit(d):
        d["gateway"] = {"identities": {"hmi": {"modules": ["bottling_cell"], "description": "an OPC UA client"}}}

    return load_plant(_edited(tmp_path, BOTTLING, edit))


class Edges:
    def __init__(self):
        self.values: list = []
        self.events: list = []

    def datachange_notification(self, node, val, data):
        self.values.append(val)

    def event_notification(self, event):
        self.events.append(event)


def test_opc_ua_clients_browse_follow_and_call_through_the_gateway(tmp_path, zenoh_pair):
    loaded = _plant(tmp_path)
    twin_side, client_side = zenoh_pair
    keys = Keys(loaded.plant.name)
    sc = load_scenario(ROOT / "plants" / "scenarios" / "bottling_default.yaml", plant=loaded.plant)
    sc = sc.model_copy(update={"plant": loaded.plant.name})
    twin = Twin(loaded, sc, keep_history=True)
    url = f"opc.tcp://127.0.0.1:{_free_port()}/shopfloor/"

    async def scenario(plant: BusPlant):
        async with OpcUaGateway(plant, url), Client(url) as c:
            idx = await c.get_namespace_index(f"urn:shopfloor:{loaded.plant.name}")
            root = await c.nodes.objects.get_child(f"{idx}:{loaded.plant.name}")
            modules = {(await n.read_browse_name()).Name for n in await root.get_children()}
            assert modules == {m.name for m in loaded.plant.modules.values()} | {"PlantTime"}
            cell = await root.get_child(f"{idx}:Bottling Cell")
            fill = await cell.get_child(f"{idx}:fill_bottle")
            args = await (await fill.get_child("0:InputArguments")).read_value()
            assert [a.Name for a in args] == ["volume_ml"] and "1500" in args[0].Description.Text
            # a sensor's state variable appears with the twin's first snapshot; follow its edges
            sensor = next(
                x.id for x in loaded.plant.modules["bottling_cell"].components if x.kind == "proximity_sensor"
            )
            comp = await cell.get_child(f"{idx}:{sensor}")
            for _ in range(100):
                kids = {(await n.read_browse_name()).Name: n for n in await comp.get_children()}
                if "occupied" in kids:
                    break
                await asyncio.sleep(0.1)
            occupied = kids["occupied"]
            assert isinstance(await occupied.read_value(), bool)
            edges = Edges()
            sub = await c.create_subscription(50, edges)
            await sub.subscribe_data_change(occupied)
            for _ in range(150):
                if True in edges.values:
                    break
                await asyncio.sleep(0.1)
            assert True in edges.values, f"no rising edge of {sensor} seen: {edges.values}"
            # the module's log lines as OPC UA events, emitted by the module's object
            await sub.subscribe_events(cell)
            # a method call: the gateway executes it on the twin
            gate = await cell.get_child(f"{idx}:set_reject_gate")
            executed, check, message, approval, t = await cell.call_method(gate, "pass")
            assert executed is True and check == "" and t > 0, message
            # out of range: refused by the gateway's form check, before the twin acts
            executed, check, message, _, _ = await cell.call_method(fill, ua.Variant(99999, ua.VariantType.Int64))
            assert executed is False and check == "form" and "1500" in message
            # the variables are read-only: a write would go around the gateway
            with pytest.raises(ua.UaStatusCodeError):
                await occupied.write_value(False)
            # the module's newest log line; the first one reaches the gateway over the bus, so wait for it
            latest_node = await cell.get_child(f"{idx}:LatestEvent")
            for _ in range(100):
                latest = await latest_node.read_value()
                if latest:
                    break
                await asyncio.sleep(0.1)
            assert latest.startswith("[Bottling Cell]"), f"LatestEvent: {latest!r}"
            line = "Bottling Cell issues set_reject_gate('pass')."
            for _ in range(100):
                if any(line in e.Message.Text for e in edges.events):
                    break
                await asyncio.sleep(0.1)
            called = next(e for e in edges.events if line in e.Message.Text)
            assert called.SourceName == "Bottling Cell" and called.Severity == 500  # an operator's line
            assert abs(plant_seconds(called.Time) - t) < 1.0  # its plant time

    with (
        ObserverService(twin_side, keys, loaded, tmp_path / "events.jsonl"),
        TwinService(twin_side, keys, twin, clock="fast", snapshot_period=0.2),
        BusPlant(client_side, loaded, "hmi", timeout=10) as plant,
    ):
        asyncio.run(scenario(plant))
    calls = [o.call for o in twin.history if o.type == "call"]
    assert calls == ["set_reject_gate('pass')"]


def test_an_insecure_endpoint_serves_only_loopback_and_calls_can_be_refused(tmp_path, zenoh_session):
    loaded = _plant(tmp_path)
    plant = BusPlant(zenoh_session, loaded, "hmi")
    assert is_loopback("opc.tcp://127.0.0.1:4840/x") and is_loopback("opc.tcp://localhost:4840")
    with pytest.raises(ValueError, match="must be on loopback"):
        OpcUaGateway(plant, "opc.tcp://0.0.0.0:4840/shopfloor/")
    url = f"opc.tcp://127.0.0.1:{_free_port()}/shopfloor/"

    async def refused():
        async with OpcUaGateway(plant, url, allow_insecure_calls=False) as gw, Client(url) as c:
            idx = await c.get_namespace_index(f"urn:shopfloor:{loaded.plant.name}")
            cell = await c.nodes.objects.get_child([f"{idx}:{loaded.plant.name}", f"{idx}:Bottling Cell"])
            gate = await cell.get_child(f"{idx}:set_reject_gate")
            assert gw.secure is False
            return await cell.call_method(gate, "pass")

    executed, check, message, _, _ = asyncio.run(refused())
    assert executed is False and check == "security" and "Basic256Sha256" in message


def test_one_command_starts_the_twin_and_an_opc_ua_server_a_client_can_browse(tmp_path):
    """`shopfloor up PLANT --service twin --service observer --service opcua`, in its own process."""
    import subprocess
    import sys

    plant = _edited(tmp_path, BOTTLING, lambda d: d.update(gateway={"identities": {"opcua": {"modules": ["*"]}}}))
    url = f"opc.tcp://127.0.0.1:{_free_port()}/shopfloor/"
    cmd = [sys.executable, "-m", "shopfloor.cli", "up", str(plant), "-s", "twin", "-s", "observer", "-s", "opcua"]
    cmd += ["--opcua-endpoint", url, "--duration", "60", "--run-dir", str(tmp_path / "run")]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    async def browse():
        for _ in range(200):
            try:
                async with Client(url) as c:
                    idx = await c.get_namespace_index("urn:shopfloor:bottling")
                    root = await c.nodes.objects.get_child(f"{idx}:bottling")
                    return {(await n.read_browse_name()).Name for n in await root.get_children()}
            except (TimeoutError, OSError, ua.UaError):
                if proc.poll() is not None:
                    raise AssertionError(proc.stdout.read()) from None
                await asyncio.sleep(0.2)
        raise AssertionError("the OPC UA server did not come up")

    try:
        assert asyncio.run(browse()) == {"Bottling Cell", "Palletizing Cell", "PlantTime"}
    finally:
        proc.terminate()
        out, _ = proc.communicate(timeout=30)
    assert "started opcua" in out, out


def _app_cert(folder, name: str, uri: str, server: bool):
    from asyncua.crypto.cert_gen import setup_self_signed_certificate
    from cryptography.x509.oid import ExtendedKeyUsageOID

    key, cert = folder / f"{name}.pem", folder / f"{name}.der"
    use = [ExtendedKeyUsageOID.SERVER_AUTH if server else ExtendedKeyUsageOID.CLIENT_AUTH]
    asyncio.run(setup_self_signed_certificate(key, cert, uri, "localhost", use, {"commonName": name}))
    return cert, key


def test_the_secured_endpoint_rejects_a_client_without_a_trusted_certificate(tmp_path, zenoh_pair):
    from asyncua.crypto.security_policies import SecurityPolicyBasic256Sha256

    loaded = _plant(tmp_path)
    twin_side, client_side = zenoh_pair
    keys = Keys(loaded.plant.name)
    twin = Twin(loaded, keep_history=True)
    server_cert, server_key = _app_cert(tmp_path, "server", "urn:shopfloor:server", server=True)
    good_cert, good_key = _app_cert(tmp_path, "hmi", "urn:shopfloor:hmi", server=False)
    trusted = tmp_path / "trusted"  # the client certificates the server accepts (no keys)
    trusted.mkdir()
    (trusted / "hmi.der").write_bytes(good_cert.read_bytes())
    rogue_dir = tmp_path / "rogue"
    rogue_dir.mkdir()
    rogue_cert, rogue_key = _app_cert(rogue_dir, "rogue", "urn:shopfloor:rogue", server=False)
    url = f"opc.tcp://127.0.0.1:{_free_port()}/shopfloor/"

    async def client(cert, key, uri):
        c = Client(url)
        c.application_uri = uri
        await c.set_security(SecurityPolicyBasic256Sha256, str(cert), str(key), server_certificate=str(server_cert))
        return c

    async def scenario(plant: BusPlant):
        async with OpcUaGateway(plant, url, certificate=server_cert, private_key=server_key, trusted=trusted) as gw:
            assert gw.secure and gw.allow_insecure_calls is False
            async with await client(good_cert, good_key, "urn:shopfloor:hmi") as c:
                idx = await c.get_namespace_index(f"urn:shopfloor:{loaded.plant.name}")
                cell = await c.nodes.objects.get_child([f"{idx}:{loaded.plant.name}", f"{idx}:Bottling Cell"])
                executed, check, message, _, _ = await cell.call_method(f"{idx}:set_reject_gate", "reject")
                assert executed is True, message
            with pytest.raises(Exception):  # noqa: B017 - asyncua raises several kinds here
                async with await client(rogue_cert, rogue_key, "urn:shopfloor:rogue") as c:
                    await c.nodes.objects.get_children()
            with pytest.raises(Exception):  # noqa: B017 - no endpoint without security
                async with Client(url) as c:
                    await c.nodes.objects.get_children()

    with (
        TwinService(twin_side, keys, twin, clock="fast"),
        BusPlant(client_side, loaded, "hmi", timeout=10) as plant,
    ):
        asyncio.run(scenario(plant))
    assert [o.call for o in twin.history if o.type == "call"] == ["set_reject_gate('reject')"]


def test_the_bus_development_ca_issues_the_opc_ua_certificates(tmp_path, zenoh_pair):
    """`shopfloor certs init --opcua NAME` issues RSA application certificates from the bus's own
    development CA: a server that trusts the CA accepts a client it issued, and not a self-signed one."""
    from asyncua.crypto.security_policies import SecurityPolicyBasic256Sha256
    from cryptography import x509

    from shopfloor.bus.certs import init_ca, init_opcua, opcua_uri

    loaded = _plant(tmp_path)
    twin_side, client_side = zenoh_pair
    keys = Keys(loaded.plant.name)
    twin = Twin(loaded, keep_history=True)
    pki = tmp_path / "pki"
    init_ca(pki, ["twin"])  # the bus's certificates first: the OPC UA ones come from the same CA
    made = init_opcua(pki, ["opcua", "hmi"])
    (server_cert, server_key), (hmi_cert, hmi_key) = made["opcua"], made["hmi"]
    ca = x509.load_pem_x509_certificate((pki / "ca.pem").read_bytes())
    issued = x509.load_der_x509_certificate(hmi_cert.read_bytes())
    assert issued.issuer == ca.subject and issued.public_key().key_size == 2048
    assert (pki / "opcua" / "hmi.pem").stat().st_mode & 0o077 == 0  # the key is the owner's only
    trusted = tmp_path / "trusted"
    trusted.mkdir()
    (trusted / "ca.pem").write_bytes((pki / "ca.pem").read_bytes())  # the CA, not each client
    rogue_cert, rogue_key = _app_cert(tmp_path, "rogue", opcua_uri("hmi"), server=False)
    url = f"opc.tcp://127.0.0.1:{_free_port()}/shopfloor/"

    async def client(cert, key):
        c = Client(url)
        c.application_uri = opcua_uri("hmi")
        await c.set_security(SecurityPolicyBasic256Sha256, str(cert), str(key), server_certificate=str(server_cert))
        return c

    async def scenario(plant: BusPlant):
        async with OpcUaGateway(plant, url, certificate=server_cert, private_key=server_key, trusted=trusted):
            async with await client(hmi_cert, hmi_key) as c:
                idx = await c.get_namespace_index(f"urn:shopfloor:{loaded.plant.name}")
                cell = await c.nodes.objects.get_child([f"{idx}:{loaded.plant.name}", f"{idx}:Bottling Cell"])
                executed, _, message, _, _ = await cell.call_method(f"{idx}:set_reject_gate", "reject")
                assert executed is True, message
            with pytest.raises(Exception):  # noqa: B017 - asyncua raises several kinds here
                async with await client(rogue_cert, rogue_key) as c:
                    await c.nodes.objects.get_children()

    with (
        TwinService(twin_side, keys, twin, clock="fast"),
        BusPlant(client_side, loaded, "hmi", timeout=10) as plant,
    ):
        asyncio.run(scenario(plant))
