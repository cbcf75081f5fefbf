"""How fast the MuJoCo twin runs: the full reference plant, five workpieces in motion, headless.

    .venv/bin/python benchmarks/twin_speed.py [--plant plants/lab.yaml] [--seconds 600] [--json out.json]

Five carriers with workpieces are put on the stations' belts; every few simulated seconds
every belt of every station is run, every holder released and the switches toggled, and
any object that ran off a belt end is put back at a station's infeed, so that all five
keep moving. Prints simulated seconds per wall second (the real-time factor) and MuJoCo
steps per second, and writes them as JSON with --json.

In the same run, the baseline: a bare MuJoCo loop (``mj_step`` of the same compiled
model from the same state, for the same simulated time, no twin logic). Its real-time
factor says how fast this machine is; the twin's share of it (``ratio``) compares across
machines, and so does the load average printed with both.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import mujoco  # noqa: E402

from services.twin_mujoco.core import Twin  # noqa: E402
from services.twin_mujoco.scenario import Arrival, ObjectSpec, Scenario  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402

PERIOD = 8.0  # simulated s between rounds of calls


def scenario_for(plant, n_objects: int) -> Scenario:
    """``n_objects`` carriers with workpieces, spread over the stations' first belts."""
    starts = []
    for mid, m in plant.modules.items():
        conveyors = [c for c in m.components if c.kind == "conveyor"]
        if conveyors:
            starts.append((mid, conveyors[0].id))
    arrivals = []
    for i in range(n_objects):
        mid, cid = starts[i % len(starts)]
        arrivals.append(
            Arrival(
                t=0.5 * i,
                module=mid,
                conveyor=cid,
                at=0.04 + 0.1 * (i // len(starts)),
                object=ObjectSpec(kind="carrier", carrying=ObjectSpec(description=f"workpiece {i}")),
            )
        )
    return Scenario(plant=plant.name, arrivals=arrivals)


def keep_moving(twin: Twin, k: int) -> None:
    """Run every belt, open every holder, toggle switches; put fallen objects back."""
    for mid, m in twin.plant.modules.items():
        for fn in m.functions:
            t = fn.effect.type
            if t == "conveyor_run":
                twin.execute(f"{fn.name}('forward', {PERIOD + 1:g})", mid, f"bench-{k}-{mid}-{fn.name}")
            elif t == "holder_release":
                twin.execute(f"{fn.name}()", mid, f"bench-{k}-{mid}-{fn.name}")
            elif t == "switch_set":
                action = "divert" if k % 2 else "continue"
                twin.execute(f"{fn.name}('{action}')", mid, f"bench-{k}-{mid}-{fn.name}")
    starts = [c for c in twin.conveyors if not c.fed_by and not c.always_on]
    for i, o in enumerate(o for o in twin.objects if o.kind == "carrier"):
        if o.active and o.owner is None and o.attached is None:
            c = starts[(k + i) % len(starts)]
            p = c.line.at(0.04)
            riders = [
                r
                for r in twin.objects
                if r.kind == "workpiece"
                and r.active
                and r.attached is None
                and r.owner is None
                and abs(r.pos(twin.d)[0] - o.pos(twin.d)[0]) < 0.05
                and abs(r.pos(twin.d)[1] - o.pos(twin.d)[1]) < 0.05
            ]
            twin.place(o, (p[0], p[1], c.line.top + o.shape.half_z + 0.001), c.line.yaw)
            o.owner = c
            for r in riders[:1]:
                twin.place(r, (p[0], p[1], c.line.top + 2 * o.shape.half_z + r.shape.half_z + 0.002), c.line.yaw)


def bare_mujoco(m: mujoco.MjModel, d: mujoco.MjData, seconds: float, nstep: int) -> dict:
    """Step ``m`` from state ``d`` for ``seconds`` of simulated time with ``mj_step`` only."""
    n_calls = max(1, int(round(seconds / (m.opt.timestep * nstep))))
    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    for _ in range(n_calls):
        mujoco.mj_step(m, d, nstep=nstep)
    wall = time.perf_counter() - wall0
    cpu = time.process_time() - cpu0
    sim = n_calls * nstep * m.opt.timestep
    return {
        "simulated_s": round(sim, 3),
        "wall_s": round(wall, 3),
        "realtime_factor": round(sim / wall, 1),
        "steps_per_second": round(n_calls * nstep / wall, 1),
        "cpu_s": round(cpu, 3),
        "realtime_factor_cpu": round(sim / cpu, 1),
        "nstep": nstep,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plant", default=str(ROOT / "plants" / "lab.yaml"))
    ap.add_argument("--seconds", type=float, default=600.0, help="simulated seconds to run")
    ap.add_argument("--objects", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timestep", type=float, default=None, help="MuJoCo timestep (default: the twin's)")
    ap.add_argument("--control-dt", type=float, default=None, help="control tick (default: the twin's)")
    ap.add_argument("--json", type=Path, default=None, help="write the figures here")
    ap.add_argument("--no-baseline", action="store_true", help="skip the bare MuJoCo loop")
    args = ap.parse_args(argv)

    loaded = load_plant(args.plant)
    t_build = time.perf_counter()
    kw = {k: v for k, v in (("timestep", args.timestep), ("control_dt", args.control_dt)) if v is not None}
    twin = Twin(loaded, scenario_for(loaded.plant, args.objects), seed=args.seed, keep_history=False, **kw)
    build_s = time.perf_counter() - t_build
    twin.run_for(3.0)
    twin.drain()
    period = PERIOD
    # The baseline starts from the same model and state as the measured run.
    bare_m, bare_d = copy.deepcopy(twin.m), copy.deepcopy(twin.d)
    load0 = os.getloadavg()
    steps0 = twin.physics_steps
    sim0 = twin.elapsed
    moving_ticks = 0
    ticks = 0
    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    k = 0
    while twin.elapsed - sim0 < args.seconds:
        keep_moving(twin, k)
        k += 1
        for i in range(int(round(period / twin.control_dt))):
            twin.step()
            if i % 10 == 0:  # sample how many objects ride a running belt
                ticks += 1
                moving_ticks += sum(
                    1
                    for o in twin.objects
                    if o.kind == "carrier" and o.owner is not None and (o.owner.velocity() != 0).any()
                )
    wall = time.perf_counter() - wall0
    cpu = time.process_time() - cpu0
    sim = twin.elapsed - sim0
    bare = None if args.no_baseline else bare_mujoco(bare_m, bare_d, sim, twin.substeps)
    load1 = os.getloadavg()
    steps = twin.physics_steps - steps0
    figures = {
        "plant": loaded.plant.name,
        "objects": args.objects,
        "simulated_s": round(sim, 3),
        "wall_s": round(wall, 3),
        "realtime_factor": round(sim / wall, 1),
        "steps_per_second": round(steps / wall, 1),
        "cpu_s": round(cpu, 3),
        "realtime_factor_cpu": round(sim / cpu, 1),
        "timestep": twin.timestep,
        "control_dt": twin.control_dt,
        "mean_objects_moving": round(moving_ticks / max(ticks, 1), 2),
        "build_s": round(build_s, 3),
        "mujoco_warnings": twin.warnings(),
        "machine": f"{platform.processor() or platform.machine()}, python {platform.python_version()}",
        "cpus": os.cpu_count(),
        "mujoco": mujoco.__version__,
        "loadavg_before": [round(x, 2) for x in load0],
        "loadavg_after": [round(x, 2) for x in load1],
        "command": " ".join([Path(sys.executable).name, *sys.argv]),
    }
    if bare is not None:
        figures["bare_mujoco"] = bare
        figures["ratio"] = round(sim / wall / (bare["simulated_s"] / bare["wall_s"]), 3)
    print(
        f"{figures['plant']}: {sim:.0f} simulated s in {wall:.2f} wall s -> "
        f"{figures['realtime_factor']:.0f}x real time ({figures['realtime_factor_cpu']:.0f}x per CPU second), "
        f"{figures['steps_per_second']:.0f} MuJoCo steps/s "
        f"(timestep {twin.timestep} s, {figures['mean_objects_moving']} of {args.objects} objects on a "
        f"running belt on average)"
    )
    if bare is not None:
        print(
            f"bare MuJoCo (mj_step of the same model, nstep={bare['nstep']}, no twin logic): "
            f"{bare['simulated_s']:.0f} simulated s in {bare['wall_s']:.2f} wall s -> "
            f"{bare['realtime_factor']:.0f}x real time, {bare['steps_per_second']:.0f} steps/s"
        )
        print(f"twin / bare MuJoCo: {figures['ratio']:.2f}")
    print(
        f"load average (1, 5, 15 min): {' '.join(f'{x:.2f}' for x in load0)} before, "
        f"{' '.join(f'{x:.2f}' for x in load1)} after; {os.cpu_count()} CPUs"
    )
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
