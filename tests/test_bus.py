"""The bus: key expressions, payloads, config, the service base class, in-process sessions."""

from __future__ import annotations

import pytest

from shopfloor.bus import BusConfig, Keys, PayloadError, Service, decode, encode
from shopfloor.bus.payloads import CommandRequest, EventBatch, ObservationBatch, Outcome, StateChange
from shopfloor.events import Event
from shopfloor.testing import wait_until


def test_keys_are_namespaced_and_refuse_bad_parts():
    k = Keys("lab")
    assert k.command("storage") == "sf/lab/cmd/storage"
    assert k.state("m", "c1").startswith(k.root + "/state/")
    with pytest.raises(ValueError):
        k.command("a/b")
    with pytest.raises(ValueError):
        k.decisions("x*")


def test_payload_round_trip_and_errors():
    batch = ObservationBatch(
        items=[
            StateChange(tseq=1, t=1.0, module="m", component="s", field="occupied", old=False, new=True),
            Outcome(tseq=2, t=1.0, module="m", component="c", outcome="started", data={"time": 13}),
        ]
    )
    assert decode(ObservationBatch, encode(batch)) == batch
    with pytest.raises(PayloadError, match="CommandRequest"):
        decode(CommandRequest, b'{"request_id": "x"}')
    with pytest.raises(PayloadError):
        decode(CommandRequest, b"\xff\xfe")
    with pytest.raises(PayloadError):
        decode(
            CommandRequest, encode(CommandRequest(request_id="1", module="m", call="f()")).replace(b'"v":1', b'"v":2')
        )


def test_bus_config_builds_zenoh_config():
    cfg = BusConfig(mode="client", connect=["tcp/127.0.0.1:7447"]).to_zenoh()
    assert '"client"' in cfg.get_json("mode")
    assert "tcp/127.0.0.1:7447" in cfg.get_json("connect/endpoints")
    assert "false" in cfg.get_json("scouting/multicast/enabled")


def test_fixture_sessions_deliver_a_message(zenoh_pair):
    a, b = zenoh_pair
    k = Keys("t")
    got: list[EventBatch] = []
    sub = b.declare_subscriber(k.events, lambda s: got.append(decode(EventBatch, s.payload.to_bytes())))
    try:
        batch = EventBatch(events=[Event(seq=0, t=1, scope="Cell", source="System", text="hello")])
        pub = a.declare_publisher(k.events)
        wait_until(lambda: pub.matching_status.matching, timeout=5, message="subscriber to match")
        pub.put(encode(batch))
        wait_until(lambda: got, timeout=5, message="the batch")
        assert got[0] == batch
        pub.undeclare()
    finally:
        sub.undeclare()


class _Echo(Service):
    kind = "echo"

    def _on_start(self) -> None:
        self.seen = []
        self.declare_subscriber(self.keys.orders, self._on_order)

    def _on_order(self, sample) -> None:
        if sample.payload.to_bytes() == b"boom":
            raise RuntimeError("bad order")
        self.seen.append(sample.payload.to_bytes())


def test_service_lifecycle_liveliness_and_callback_errors(zenoh_pair):
    a, b = zenoh_pair
    k = Keys("t")
    alive = []
    token_sub = b.liveliness().declare_subscriber(k.alive_all, lambda s: alive.append((str(s.key_expr), s.kind)))
    try:
        with _Echo(a, k, name="e1") as svc:
            assert svc.running
            wait_until(lambda: any("alive/echo/e1" in key for key, _ in alive), message="liveliness token")
            b.put(k.orders, b"boom")
            b.put(k.orders, b"ok")
            wait_until(lambda: svc.seen == [b"ok"], message="the good message")
            assert svc.errors and "bad order" in svc.errors[0]
        assert not svc.running
        wait_until(lambda: len(alive) >= 2, message="liveliness token to drop")
    finally:
        token_sub.undeclare()


def test_service_constructor_does_no_io():
    # No session needed to construct: the constructor only stores what it is given.
    svc = _Echo(session=None, keys=Keys("t"))  # type: ignore[arg-type]
    assert not svc.running
    svc.stop()  # stopping a never-started service is harmless
