"""Round trip of a command through the plant's OPC UA server, next to the Zenoh path, in one run:
an OPC UA method call -> the gateway on the twin executes it -> the client sees the data change;
and a Zenoh command request -> the twin executes it -> the state sample arrives.

    .venv/bin/python benchmarks/opcua_roundtrip.py [--n 200] [--json out.json]

The call flips the bottling cell's reject gate (``set_reject_gate('reject' | 'pass')``) and the
client waits for the switch's ``diverted`` to change: one actuator's full path, the gateway and
its checks included. The two paths alternate so that machine noise hits them alike. Twin, observer,
OPC UA server and clients run in this process on in-process Zenoh (loopback).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from asyncua import Client  # noqa: E402

from services.observer import ObserverService  # noqa: E402
from services.twin_mujoco import Twin, TwinService  # noqa: E402
from shopfloor.bus.config import loopback_pair  # noqa: E402
from shopfloor.bus.keys import Keys  # noqa: E402
from shopfloor.bus.payloads import CommandReply, CommandRequest, ComponentState, decode, encode  # noqa: E402
from shopfloor.interfaces.bus_plant import BusPlant  # noqa: E402
from shopfloor.interfaces.opcua_server import OpcUaGateway  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402

MODULE, GATE = "bottling_cell", "reject_gate"


def _plant(tmp: Path):
    data = yaml.safe_load((ROOT / "plants" / "bottling.yaml").read_text())
    data["gateway"] = {"identities": {"bench": {"modules": [MODULE]}}}
    data["plant"]["prompts"] = str((ROOT / "prompts").resolve())
    out = tmp / "bottling.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_plant(out)


def _pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return round(1000 * xs[min(len(xs) - 1, int(q * len(xs)))], 3)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="opcua-rt-"))
    loaded = _plant(tmp)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    url = f"opc.tcp://127.0.0.1:{port}/shopfloor/"
    ca, cb = loopback_pair()
    a, b = ca.open(), cb.open()
    keys = Keys(loaded.plant.name)
    twin = Twin(loaded, keep_history=False)
    times: dict[str, list[float]] = {"opcua": [], "zenoh": []}
    changed = threading.Condition()
    last: dict[str, bool | None] = {"zenoh": None}

    def on_state(sample) -> None:
        c = decode(ComponentState, sample.payload.to_bytes())
        if c.module == MODULE and c.component == GATE:
            with changed:
                last["zenoh"] = bool(c.state.get("diverted"))
                changed.notify_all()

    sub = b.declare_subscriber(keys.state(MODULE, GATE), on_state)

    def zenoh_once(value: str) -> float:
        want = value == "reject"
        req = CommandRequest(
            request_id=f"z{time.monotonic_ns()}", module=MODULE, call=f"set_reject_gate('{value}')", agent="bench"
        )
        t0 = time.perf_counter()
        for reply in b.get(keys.command_as(MODULE, "bench"), payload=encode(req), timeout=10):
            r = decode(CommandReply, reply.ok.payload.to_bytes())
            assert r.accepted, r
        with changed:
            changed.wait_for(lambda: last["zenoh"] == want, timeout=10)
        return time.perf_counter() - t0

    async def run(plant: BusPlant) -> None:
        async with OpcUaGateway(plant, url), Client(url) as c:
            idx = await c.get_namespace_index(f"urn:shopfloor:{loaded.plant.name}")
            cell = await c.nodes.objects.get_child([f"{idx}:{loaded.plant.name}", f"{idx}:Bottling Cell"])
            method = await cell.get_child(f"{idx}:set_reject_gate")
            comp = await cell.get_child(f"{idx}:{GATE}")
            for _ in range(200):
                names = {(await n.read_browse_name()).Name: n for n in await comp.get_children()}
                if "diverted" in names:
                    break
                await asyncio.sleep(0.05)
            diverted = names["diverted"]
            seen: asyncio.Queue = asyncio.Queue()

            class Handler:
                def datachange_notification(self, node, val, data):
                    seen.put_nowait(val)

            sub_ua = await c.create_subscription(0, Handler())
            await sub_ua.subscribe_data_change(diverted)
            await seen.get()  # the initial value
            state = bool(await diverted.read_value())
            for i in range(args.n):
                for path in ("opcua", "zenoh") if i % 2 == 0 else ("zenoh", "opcua"):
                    state = not state
                    value = "reject" if state else "pass"
                    if path == "zenoh":
                        times["zenoh"].append(await asyncio.get_running_loop().run_in_executor(None, zenoh_once, value))
                        while not seen.empty():
                            seen.get_nowait()
                        continue
                    t0 = time.perf_counter()
                    executed, *_ = await cell.call_method(method, value)
                    assert executed is True
                    while (await seen.get()) != state:
                        pass
                    times["opcua"].append(time.perf_counter() - t0)

    try:
        with (
            ObserverService(a, keys, loaded, None),
            TwinService(a, keys, twin, clock="fast", snapshot_period=0.5),
            BusPlant(b, loaded, "bench") as plant,
        ):
            asyncio.run(run(plant))
    finally:
        sub.undeclare()
        b.close()
        a.close()
    out = {
        "n": args.n,
        "load_avg": os.getloadavg(),
        **{
            path: {"p50_ms": _pct(xs, 0.5), "p99_ms": _pct(xs, 0.99), "mean_ms": round(1000 * statistics.mean(xs), 3)}
            for path, xs in times.items()
        },
    }
    out["opcua_over_zenoh_p50"] = round(out["opcua"]["p50_ms"] / out["zenoh"]["p50_ms"], 2)
    print(json.dumps(out, indent=2))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
