"""How big is the recording of a long run? Simulates one and prints the .rrd size.

Default: 10 minutes of simulated time, 30 bodies whose poses come at 20 Hz of simulated
time and all keep moving (worst case; the recorder downsamples to ``--rate`` Hz and logs
only moved bodies), ~3000 events, ~500 decisions, component states that change every few
seconds, a 1 Hz snapshot with moving workpieces. The goal: under 50 MB.

    .venv/bin/python benchmarks/recording_size.py --json /tmp/recording_size.json

Rerun cuts chunks by wall-clock time, so the run is fed ``--speedup`` times faster than
real time with the recorder's chunk tick scaled down by the same factor: the file is then
chunked as a real-time run's would be.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from shopfloor.bus.payloads import ComponentState, Decision, Snapshot, WorkpieceState  # noqa: E402
from shopfloor.events import Event  # noqa: E402
from shopfloor.recording import RunRecorder, SceneGeom  # noqa: E402

T0 = 12 * 3600.0
LIMIT_MB = 50.0

_TEXTS = [
    "{c} sees a workpiece.",
    "{c} is free again.",
    "The belt {c} started forward for 4 s.",
    "The belt {c} stopped.",
    "The holder {c} released the workpiece.",
    "RFID {c} read: part 17, blue.",
    "Task assigned: process the workpiece at {c}.",
    "{c} calls function: run_belt('forward', 4).",
    "The arm at {c} failed to pick the workpiece.",
    "The workpiece at {c} is not verified.",
    "No event for 60 s at {c}: timeout.",
]


def scene(bodies: int) -> list[SceneGeom]:
    geoms = [
        SceneGeom(
            name="floor",
            kind="plane",
            body="world",
            body_id=0,
            size=(10, 10, 0.1),
            rgba=(0.8, 0.8, 0.8, 1),
            body_fixed=True,
        )
    ]
    for b in range(bodies):
        geoms.append(
            SceneGeom(
                name=f"b{b}_box",
                kind="box",
                body=f"body{b}",
                body_id=b + 1,
                size=(0.05, 0.05, 0.05),
                rgba=(0.2, 0.4, 0.8, 1),
            )
        )
        geoms.append(
            SceneGeom(
                name=f"b{b}_cap",
                kind="capsule",
                body=f"body{b}",
                body_id=b + 1,
                size=(0.01, 0.05, 0),
                rgba=(0.9, 0.6, 0.1, 1),
                pos=(0, 0, 0.06),
            )
        )
    for f in range(20):  # fixed plant furniture
        geoms.append(
            SceneGeom(
                name=f"frame{f}",
                kind="box",
                body=f"frame{f}",
                body_id=bodies + 1 + f,
                size=(0.5, 0.1, 0.4),
                rgba=(0.5, 0.5, 0.5, 1),
                body_fixed=True,
                body_pos=(f * 1.0, 2.0, 0.4),
            )
        )
    return geoms


def simulate(
    out_dir: Path,
    *,
    minutes: float,
    bodies: int,
    pose_hz: float,
    rate: float,
    moving: float,
    n_events: int,
    n_decisions: int,
    components: int,
    workpieces: int,
    seed: int,
    speedup: float,
    flush_tick: float,
) -> dict:
    rng = random.Random(seed)
    duration = minutes * 60.0
    scopes = [f"Module {i}" for i in range(6)]
    agents = [f"op{i}" for i in range(6)]
    modules = {f"m{i}": f"Module {i}" for i in range(6)}
    comps = [(f"m{i % 6}", f"C{i}", "proximity_sensor" if i % 2 else "conveyor") for i in range(components)]
    # Which bodies move when: each moving body moves all the time when moving == 1.0,
    # otherwise during random stretches adding up to that fraction.
    phase = [rng.uniform(0, 2 * math.pi) for _ in range(bodies)]
    # Everything happens in simulated-time order, as a run would feed it.
    timed: list[tuple[float, int, str, object]] = []
    for i in range(n_events):
        t = T0 + duration * i / n_events
        scope = rng.choice(scopes)
        text = rng.choice(_TEXTS).format(c=f"S{rng.randrange(9)}")
        timed.append(
            (
                t,
                1,
                "event",
                Event(
                    seq=i,
                    t=t,
                    scope=scope,
                    source="System",
                    text=text,
                    module=f"m{scopes.index(scope)}",
                    rule=f"r{rng.randrange(40)}",
                ),
            )
        )
    for i in range(n_decisions):
        t = T0 + duration * (i + 0.5) / n_decisions
        valid = rng.random() > 0.1
        timed.append(
            (
                t,
                2,
                "decision",
                Decision(
                    agent=rng.choice(agents),
                    model="local/model",
                    prompt_digest=f"{rng.getrandbits(64):016x}",
                    answers_seq=i * 6,
                    raw_output='{"reason": "the sensor sees a workpiece", "command": "run_belt(\'forward\', 4)"}',
                    reason="the sensor sees a workpiece",
                    call="run_belt('forward', 4)" if valid else "run_bel()",
                    valid=valid,
                    error=None if valid else "unknown_function",
                    executed=valid,
                    latency_s=rng.uniform(0.2, 3.0),
                    prompt_tokens=900,
                    completion_tokens=30,
                    t=t,
                ),
            )
        )
    for mid, comp, kind in comps:
        t, on = T0, False
        while t < T0 + duration:
            t += rng.uniform(2.0, 8.0)
            on = not on
            state = (
                {"occupied": on, "object": "workpiece" if on else None}
                if kind == "proximity_sensor"
                else {"running": on, "direction": "forward", "speed": 0.1 if on else 0.0}
            )
            timed.append((t, 3, "state", ComponentState(t=t, module=mid, component=comp, kind=kind, state=state)))
    n_snap = int(duration)
    for s in range(n_snap):
        t = T0 + s
        wps = [
            WorkpieceState(
                id=f"wp{w}",
                kind="workpiece" if w % 2 else "carrier",
                position=(0.1 * ((s + 7 * w) % 40), 0.3 * w, 0.1),
                data={"colour": "red"},
            )
            for w in range(workpieces)
        ]
        cs = [
            ComponentState(t=t, module=mid, component=comp, kind=kind, state={"ok": True}) for mid, comp, kind in comps
        ]
        timed.append((t, 4, "snapshot", Snapshot(t=t, components=cs, workpieces=wps)))
    timed.sort(key=lambda x: (x[0], x[1]))

    path = out_dir / "run.rrd"
    started = time.perf_counter()
    n_pose_calls = 0
    # Rerun cuts chunks by wall time: scaling its tick by the speed-up gives the chunks of a
    # real-time run, fed here `speedup` times faster.
    tick = flush_tick / speedup if speedup > 0 else flush_tick
    with RunRecorder(out_dir, "bench", agents=agents, modules=modules, pose_rate_hz=rate, flush_tick_s=tick) as rec:
        rec.log_model(scene(bodies), t=T0)
        k = 0
        steps = int(duration * pose_hz)
        for step in range(steps + 1):
            t = T0 + step / pose_hz
            if speedup > 0:
                ahead = started + (t - T0) / speedup - time.perf_counter()
                if ahead > 0:
                    time.sleep(ahead)
            while k < len(timed) and timed[k][0] <= t:
                _, _, kind, item = timed[k]
                k += 1
                if kind == "event":
                    rec.log_event(item)
                elif kind == "decision":
                    rec.log_decision(item)
                elif kind == "state":
                    rec.log_component_state(item)
                else:
                    rec.log_snapshot(item)
            poses = {}
            for b in range(bodies):
                active = moving >= 1.0 or math.sin(0.05 * (t - T0) + phase[b]) > math.cos(math.pi * moving)
                x = 0.1 * (t - T0) % 10.0 if active else 0.0
                a = 0.5 * (t - T0) if active else 0.0
                poses[f"body{b}"] = (
                    (x, 0.2 * b, 0.5 + 0.1 * math.sin(a)),
                    (math.cos(a / 2), 0.0, 0.0, math.sin(a / 2)),
                )
            rec.log_poses(t, poses)
            n_pose_calls += 1
        enqueued = time.perf_counter() - started
    elapsed = time.perf_counter() - started
    size = path.stat().st_size
    return {
        "path": str(path),
        "size_bytes": size,
        "size_mb": round(size / 1e6, 3),
        "limit_mb": LIMIT_MB,
        "under_limit": size / 1e6 < LIMIT_MB,
        "elapsed_s": round(elapsed, 2),
        "enqueue_s": round(enqueued, 2),
        "params": {
            "sim_minutes": minutes,
            "bodies": bodies,
            "pose_input_hz": pose_hz,
            "pose_rate_hz": rate,
            "moving_fraction": moving,
            "events": n_events,
            "decisions": n_decisions,
            "components": components,
            "workpieces": workpieces,
            "snapshots_hz": 1,
            "speedup": speedup,
            "flush_tick_s": flush_tick,
            "scaled_flush_tick_s": tick,
        },
        "written": {k: v for k, v in rec.stats.items()},
        "pose_calls": n_pose_calls,
        "errors": rec.errors[:5],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0, help="simulated minutes (default 10)")
    ap.add_argument("--bodies", type=int, default=30)
    ap.add_argument("--pose-hz", type=float, default=20.0, help="pose updates per simulated second fed in")
    ap.add_argument("--rate", type=float, default=10.0, help="recorder pose rate (Hz of simulated time)")
    ap.add_argument("--moving", type=float, default=1.0, help="fraction of the time a body moves (1: always)")
    ap.add_argument("--events", type=int, default=3000)
    ap.add_argument("--decisions", type=int, default=500)
    ap.add_argument("--components", type=int, default=40)
    ap.add_argument("--workpieces", type=int, default=6)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--speedup",
        type=float,
        default=20.0,
        help="feed the run this many times faster than real time (0: as fast as possible); "
        "the recorder's chunk tick is scaled to match a real-time run",
    )
    ap.add_argument("--flush-tick", type=float, default=5.0, help="recorder chunk tick of a real-time run (s)")
    ap.add_argument("--out", type=Path, default=None, help="run directory to write (default: a temp dir)")
    ap.add_argument("--json", type=Path, default=None, help="write the result as JSON here")
    args = ap.parse_args(argv)
    kw = dict(
        minutes=args.minutes,
        bodies=args.bodies,
        pose_hz=args.pose_hz,
        rate=args.rate,
        moving=args.moving,
        n_events=args.events,
        n_decisions=args.decisions,
        components=args.components,
        workpieces=args.workpieces,
        seed=args.seed,
        speedup=args.speedup,
        flush_tick=args.flush_tick,
    )
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        result = simulate(args.out, **kw)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            result = simulate(Path(tmp), **kw)
            result["path"] = "(temporary, removed)"
    p = result["params"]
    print(
        f"{p['sim_minutes']:g} simulated minutes, {p['bodies']} bodies at {p['pose_input_hz']:g} Hz "
        f"(recorded at {p['pose_rate_hz']:g} Hz, moving {p['moving_fraction']:.0%}), {p['events']} events, "
        f"{p['decisions']} decisions: {result['size_mb']:.2f} MB "
        f"({'under' if result['under_limit'] else 'OVER'} {LIMIT_MB:g} MB), written in {result['elapsed_s']} s; "
        f"{result['written'].get('transforms', 0)} transforms"
    )
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return 0 if result["under_limit"] and not result["errors"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
