"""Event latency and throughput: twin-like state change → observer → subscriber, over loopback.

Three processes on tcp/127.0.0.1 (a free port, scouting off):

- *observer*: ``python -m services.observer`` with a real log file (published after the
  write reaches the OS, fsync in the background: the default; ``--durability fsync``
  publishes after the fsync);
- *publisher* (the twin stand-in): StateChange observations of one proximity sensor of
  the plant, alternating on/off, each its own ObservationBatch;
- *subscriber* (an agent stand-in): receives EventBatch on keys.events and decodes it.

Phases: a warm-up; a *latency* phase at ``--rate`` events per second (isolated events:
end-to-end latency from the put in the publisher to the decoded event in the subscriber,
clocks are CLOCK_MONOTONIC, shared by the processes of one host); a *saturation* phase
of ``--burst`` events published as fast as possible (events per second sustained =
events / time from the first put to the last event received).

    .venv/bin/python benchmarks/event_latency.py --json /tmp/latency.json
    .venv/bin/python benchmarks/event_latency.py --durability flush --log-dir /dev/shm

Baselines at the same rate, without the observer: raw Zenoh put → callback (one hop), and
put → a relay process that re-puts every sample → callback (two hops: the observer's
topology with no work in the middle), so the host's own floor is printed beside the
observer's figures.

Prints p50 / p99 / max latency (ms) and events per second; ``--json`` writes
``p50_ms, p99_ms, max_ms, events_per_second`` and the details.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.bus import RELIABLE, Keys, encode  # noqa: E402
from shopfloor.bus.config import BusConfig, free_port  # noqa: E402
from shopfloor.bus.payloads import EventBatch, ObservationBatch, StateChange, decode  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402


def pick_sensor(plant_path: str) -> tuple[str, str, str]:
    """(plant name, module id, sensor id) of the first proximity sensor with edge rules."""
    from services.observer.rules import RuleBook

    loaded = load_plant(plant_path, check_files=False)
    book = RuleBook(loaded)
    for mid, module in loaded.plant.modules.items():
        for comp in module.components:
            if (
                comp.kind == "proximity_sensor"
                and book.lookup("rising", mid, comp.id)
                and book.lookup("falling", mid, comp.id)
            ):
                return loaded.plant.name, mid, comp.id
    raise SystemExit(f"{plant_path}: no proximity sensor with rising and falling rules")


def wait_for(cond, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise SystemExit(f"timed out waiting for {what}")
        time.sleep(0.002)


# --- roles ---------------------------------------------------------------------------------


def run_publisher(args) -> None:
    plant, module, sensor = pick_sensor(args.plant)
    keys = Keys(plant)
    sent: dict[int, int] = {}
    with BusConfig(connect=[args.connect]).open() as session:
        pub = session.declare_publisher(keys.observations, **RELIABLE)
        wait_for(lambda: pub.matching_status.matching, 20, "the observer to subscribe")
        t0 = 12 * 3600.0
        tseq = 0

        def change(i: int) -> StateChange:
            on = i % 2 == 0
            return StateChange(
                tseq=i,
                t=t0 + i * 0.001,
                module=module,
                component=sensor,
                field="occupied",
                old=not on,
                new=on,
                data={"object": "workpiece"},
            )

        def put(items: list[StateChange]) -> None:
            payload = encode(ObservationBatch(items=items))
            now = time.monotonic_ns()
            for it in items:
                sent[it.tseq] = now
            pub.put(payload)

        phases = {}
        # Warm-up, then isolated events at --rate.
        for name, count in (("warmup", args.warmup), ("latency", args.events)):
            start = tseq
            period = 1.0 / args.rate
            nxt = time.perf_counter()
            for _ in range(count):
                put([change(tseq)])
                tseq += 1
                nxt += period
                delay = nxt - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
            phases[name] = [start, tseq]
        time.sleep(0.5)  # let the latency phase drain before saturating
        start = tseq
        t_begin = time.monotonic_ns()
        while tseq < start + args.burst:
            n = min(args.batch, start + args.burst - tseq)
            put([change(tseq + k) for k in range(n)])
            tseq += n
        phases["burst"] = [start, tseq]
        publish_s = (time.monotonic_ns() - t_begin) / 1e9
        Path(args.out).write_text(json.dumps({"sent": sent, "phases": phases, "publish_s": publish_s}))
        time.sleep(0.5)
        pub.undeclare()


def run_subscriber(args) -> None:
    plant, _, _ = pick_sensor(args.plant)
    keys = Keys(plant)
    recv: dict[int, int] = {}
    last = [time.monotonic()]
    lock = threading.Lock()

    def on_events(sample) -> None:
        batch = decode(EventBatch, sample.payload.to_bytes())
        now = time.monotonic_ns()
        with lock:
            for ev in batch.events:
                tseq = ev.data.get("tseq")
                if tseq is not None:
                    recv[tseq] = now
            last[0] = time.monotonic()

    with BusConfig(connect=[args.connect]).open() as session:
        sub = session.declare_subscriber(keys.events, on_events)
        wait_for(lambda: list(session.info.peers_zid()), 20, "the observer peer")
        print("ready", flush=True)
        while True:
            time.sleep(0.05)
            with lock:
                done = len(recv) >= args.expect
                idle = time.monotonic() - last[0]
            if done or (recv and idle > 10) or (not recv and idle > 60):
                break
        sub.undeclare()
    Path(args.out).write_text(json.dumps({"recv": recv}))


def run_raw(args) -> None:
    """Baselines without the observer: one put → one callback (``--hops 1``), or put →
    a relay process that re-puts each sample → callback (``--hops 2``, the observer's
    topology with no work in the middle). Same host, same rate."""
    k_in, k_out = Keys("baseline").events, Keys("baseline").event_log
    two = args.hops == 2
    if args.role == "raw-relay":
        with BusConfig(listen=[args.connect]).open() as session:
            pub = session.declare_publisher(k_out, **RELIABLE)
            sub = session.declare_subscriber(k_in, lambda sample: pub.put(sample.payload.to_bytes()))
            print("ready", flush=True)
            sys.stdin.read()  # until the orchestrator closes our stdin
            sub.undeclare()
            pub.undeclare()
        return
    if args.role == "raw-subscriber":
        lat: list[float] = []

        def on_sample(sample) -> None:
            lat.append((time.monotonic_ns() - int(sample.payload.to_bytes())) / 1e6)

        cfg = BusConfig(connect=[args.connect]) if two else BusConfig(listen=[args.connect])
        with cfg.open() as session:
            sub = session.declare_subscriber(k_out if two else k_in, on_sample)
            if two:
                time.sleep(0.5)  # the declaration reaches the relay
            print("ready", flush=True)
            deadline = time.monotonic() + 60
            while len(lat) < args.expect and time.monotonic() < deadline:
                time.sleep(0.05)
            sub.undeclare()
        Path(args.out).write_text(json.dumps(lat))
        return
    with BusConfig(connect=[args.connect]).open() as session:
        pub = session.declare_publisher(k_in, **RELIABLE)
        wait_for(lambda: pub.matching_status.matching, 20, "the baseline subscriber")
        time.sleep(0.3)
        nxt = time.perf_counter()
        for _ in range(args.expect):
            pub.put(str(time.monotonic_ns()).encode())
            nxt += 1.0 / args.rate
            delay = nxt - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
        time.sleep(0.3)
        pub.undeclare()


def baseline(args, work: Path, env: dict, hops: int = 1) -> list[float]:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    me = [sys.executable, str(Path(__file__).resolve())]
    common = ["--connect", endpoint, "--expect", str(args.events), "--rate", str(args.rate), "--hops", str(hops)]
    procs = []
    try:
        if hops == 2:
            relay = subprocess.Popen(
                me + ["--role", "raw-relay", *common],
                cwd=ROOT,
                env=env,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                text=True,
            )
            procs.append(relay)
            if relay.stdout.readline().strip() != "ready":
                raise SystemExit("the baseline relay did not start")
        sub = subprocess.Popen(
            me + ["--role", "raw-subscriber", *common, "--out", str(work / "raw.json")],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            text=True,
        )
        procs.append(sub)
        if sub.stdout.readline().strip() != "ready":
            raise SystemExit("the baseline subscriber did not start")
        subprocess.run(me + ["--role", "raw-publisher", *common], cwd=ROOT, env=env, timeout=300, check=True)
        sub.wait(timeout=120)
    finally:
        for p in procs:
            if p.stdin:
                p.stdin.close()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
    return json.loads((work / "raw.json").read_text())


# --- the orchestrator ------------------------------------------------------------------------


def fsync_probe(folder: Path, n: int = 50) -> float:
    fd, name = tempfile.mkstemp(dir=folder)
    try:
        times = []
        for _ in range(n):
            os.write(fd, b"x" * 300 + b"\n")
            t = time.perf_counter()
            os.fsync(fd)
            times.append(time.perf_counter() - t)
        return statistics.median(times) * 1e3
    finally:
        os.close(fd)
        os.unlink(name)


def pct(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, max(0, round(q / 100 * (len(s) - 1))))]


def orchestrate(args) -> dict:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    work = Path(tempfile.mkdtemp(prefix="sf-latency-"))
    log_dir = Path(args.log_dir) if args.log_dir else work
    log_dir = Path(tempfile.mkdtemp(prefix="sf-log-", dir=log_dir))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    me = [sys.executable, str(Path(__file__).resolve())]
    common = ["--plant", args.plant, "--connect", endpoint]
    procs = []
    try:
        observer = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "services.observer",
                "--plant",
                args.plant,
                "--log",
                str(log_dir),
                "--listen",
                endpoint,
                "--durability",
                args.durability,
            ],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            text=True,
        )
        procs.append(observer)
        if observer.stdout.readline().strip() != "ready":
            raise SystemExit("the observer did not start")
        total = args.warmup + args.events + args.burst
        sub = subprocess.Popen(
            me + ["--role", "subscriber", *common, "--expect", str(total), "--out", str(work / "recv.json")],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            text=True,
        )
        procs.append(sub)
        if sub.stdout.readline().strip() != "ready":
            raise SystemExit("the subscriber did not start")
        time.sleep(0.3)  # the subscriber's declaration reaches the observer
        pub = subprocess.Popen(
            me
            + [
                "--role",
                "publisher",
                *common,
                "--out",
                str(work / "sent.json"),
                "--events",
                str(args.events),
                "--warmup",
                str(args.warmup),
                "--rate",
                str(args.rate),
                "--burst",
                str(args.burst),
                "--batch",
                str(args.batch),
            ],
            cwd=ROOT,
            env=env,
        )
        procs.append(pub)
        pub.wait(timeout=600)
        sub.wait(timeout=600)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
    sent_doc = json.loads((work / "sent.json").read_text())
    recv = {int(k): v for k, v in json.loads((work / "recv.json").read_text())["recv"].items()}
    sent = {int(k): v for k, v in sent_doc["sent"].items()}
    lat_a, lat_b = sent_doc["phases"]["latency"]
    lat = [(recv[i] - sent[i]) / 1e6 for i in range(lat_a, lat_b) if i in recv]
    b_a, b_b = sent_doc["phases"]["burst"]
    burst_recv = [recv[i] for i in range(b_a, b_b) if i in recv]
    burst_lat = [(recv[i] - sent[i]) / 1e6 for i in range(b_a, b_b) if i in recv]
    span_s = (max(burst_recv) - sent[b_a]) / 1e9 if burst_recv else float("nan")
    lines = sum(1 for _ in open(log_dir / "events.jsonl"))
    raw = baseline(args, work, env) if args.baseline else []
    raw2 = baseline(args, work, env, hops=2) if args.baseline else []
    result = {
        "p50_ms": round(pct(lat, 50), 3),
        "p99_ms": round(pct(lat, 99), 3),
        "max_ms": round(max(lat), 3),
        "p90_ms": round(pct(lat, 90), 3),
        "p95_ms": round(pct(lat, 95), 3),
        "events_per_second": round(len(burst_recv) / span_s, 1),
        "latency_events": len(lat),
        "latency_missing": (lat_b - lat_a) - len(lat),
        "rate": args.rate,
        "burst_events": len(burst_recv),
        "burst_missing": (b_b - b_a) - len(burst_recv),
        "burst_publish_rate": round((b_b - b_a) / sent_doc["publish_s"], 1),
        "burst_p50_ms": round(pct(burst_lat, 50), 3) if burst_lat else None,
        "burst_p99_ms": round(pct(burst_lat, 99), 3) if burst_lat else None,
        "batch": args.batch,
        "durability": args.durability,
        "log_dir": str(log_dir),
        "logged_events": lines,
        "fsync_median_ms": round(fsync_probe(log_dir), 3),
        "cpus": os.cpu_count(),
        "loadavg_1min": round(os.getloadavg()[0], 2),
    }
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
        shutil.rmtree(log_dir, ignore_errors=True)
    if raw:
        result.update(
            baseline_p50_ms=round(pct(raw, 50), 3),
            baseline_p95_ms=round(pct(raw, 95), 3),
            baseline_p99_ms=round(pct(raw, 99), 3),
            baseline_max_ms=round(max(raw), 3),
        )
    if raw2:
        result.update(
            baseline2_p50_ms=round(pct(raw2, 50), 3),
            baseline2_p95_ms=round(pct(raw2, 95), 3),
            baseline2_p99_ms=round(pct(raw2, 99), 3),
            baseline2_max_ms=round(max(raw2), 3),
        )
    if args.trace:
        result["latency_trace_ms"] = [round(x, 3) for x in lat]
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--role",
        choices=["orchestrate", "publisher", "subscriber", "raw-publisher", "raw-subscriber", "raw-relay"],
        default="orchestrate",
    )
    ap.add_argument("--plant", default=str(ROOT / "plants" / "lab.yaml"))
    ap.add_argument("--connect", default="")
    ap.add_argument("--out", default="")
    ap.add_argument("--expect", type=int, default=0)
    ap.add_argument("--hops", type=int, choices=[1, 2], default=1, help=argparse.SUPPRESS)
    ap.add_argument("--events", type=int, default=2000, help="events of the latency phase")
    ap.add_argument("--warmup", type=int, default=200)
    ap.add_argument("--rate", type=float, default=200.0, help="events per second in the latency phase")
    ap.add_argument("--burst", type=int, default=30000, help="events of the saturation phase")
    ap.add_argument("--batch", type=int, default=1, help="observations per ObservationBatch in the burst")
    ap.add_argument("--durability", choices=["fsync", "flush"], default="flush")
    ap.add_argument("--log-dir", default=None, help="where the observer's log goes (default: a temp dir)")
    ap.add_argument("--json", default=None, help="write the figures here")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folders and the log")
    ap.add_argument("--trace", action="store_true", help="also write every latency of the latency phase")
    ap.add_argument(
        "--no-baseline",
        dest="baseline",
        action="store_false",
        help="skip the raw Zenoh put→callback baseline at the same rate",
    )
    args = ap.parse_args()
    if args.role == "publisher":
        return run_publisher(args)
    if args.role == "subscriber":
        return run_subscriber(args)
    if args.role.startswith("raw-"):
        return run_raw(args)
    result = orchestrate(args)
    print(
        f"latency ({result['latency_events']} events at {args.rate:g}/s, durability={args.durability}, "
        f"log in {result['log_dir']}, fsync median {result['fsync_median_ms']} ms):"
    )
    print(
        f"  p50 {result['p50_ms']:.3f} ms   p90 {result['p90_ms']:.3f} ms   p95 {result['p95_ms']:.3f} ms   "
        f"p99 {result['p99_ms']:.3f} ms   max {result['max_ms']:.3f} ms"
    )
    print(
        f"saturation ({result['burst_events']} events, batch {args.batch}): "
        f"{result['events_per_second']:.0f} events/s sustained "
        f"(publisher {result['burst_publish_rate']:.0f}/s; latency under load p50 {result['burst_p50_ms']} ms, "
        f"p99 {result['burst_p99_ms']} ms); missing {result['latency_missing'] + result['burst_missing']}"
    )
    if raw_line := result.get("baseline_p99_ms"):
        print(
            f"baseline, raw Zenoh put → callback at the same rate, no observer: p50 {result['baseline_p50_ms']:.3f} ms"
            f"   p95 {result['baseline_p95_ms']:.3f} ms"
            f"   p99 {raw_line:.3f} ms   max {result['baseline_max_ms']:.3f} ms   "
            f"(load average {result['loadavg_1min']} on {result['cpus']} CPUs)"
        )
    if "baseline2_p99_ms" in result:
        print(
            f"baseline, raw Zenoh put → relay process → callback (the observer's two hops, no work): "
            f"p50 {result['baseline2_p50_ms']:.3f} ms   p95 {result['baseline2_p95_ms']:.3f} ms   "
            f"p99 {result['baseline2_p99_ms']:.3f} ms   max {result['baseline2_max_ms']:.3f} ms"
        )
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
