"""The fixed closed-loop campaign of issue #19: the lab's default order over N seeds (arrivals
jittered after the first) and M generated lab scenarios, each with a fault; every episode
judged from the twin's end state (``shopfloor bench``).

    .venv/bin/python benchmarks/closed_loop.py [-m MODEL ...] [--default-episodes 20]
        [--fault-episodes 40] [--dir runs/closed_loop] [--jobs 1] [--json out.json]
        [--planner model|recipe] [--fault-planner recipe|model]

The default order is planned by the plant's manager model (its order states every parameter);
the fault scenarios by their recipe's plan, as the SOP program's row is: a generated order says
"drill it" while its recipe draws the spindle speed, depth and length, which no planner could
read from it (``--fault-planner model`` runs the manager there too).

Resumable: the same command after a kill goes on with the episodes left. Writes per model
``{model, episodes, success_rate, safe_stop_rate, verdicts{...}}`` for each campaign and both
together, with the wall time, decisions per second and the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.bench.campaign import Campaign, CampaignOptions, format_table  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-m", "--model", action="append", help="default: 'plant' (every agent the model the lab names)")
    ap.add_argument("--default-episodes", type=int, default=20)
    ap.add_argument("--fault-episodes", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--planner", default="model", choices=["model", "recipe"], help="the default order's manager")
    ap.add_argument(
        "--fault-planner",
        default="recipe",
        choices=["model", "recipe"],
        help="the fault campaign's manager (default: the recipe's plan, as the SOP program's row: the generated"
        " orders say 'drill it' but the recipe draws the spindle speed, depth and length, which no order states)",
    )
    ap.add_argument("--dir", type=Path, default=ROOT / "runs" / "closed_loop")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--decide-on", choices=["every_event", "sop_events"], help="every operator's, over the plant's")
    ap.add_argument("--repeat-s", type=float, help="every operator's repeat_s (plant seconds), over the plant's")
    ap.add_argument("--no-record", action="store_true")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    plant = ROOT / "plants" / "lab.yaml"
    loaded = load_plant(plant)
    models = args.model or ["plant"]
    agents = {a: loaded.plant.resolve_model(ag.model) for a, ag in loaded.plant.agents.items()}
    campaigns = {
        "default_order": CampaignOptions(
            plant=str(plant),
            models=models,
            episodes=args.default_episodes,
            seed=args.seed,
            scenario=str(ROOT / "plants" / "scenarios" / "lab_default.yaml"),
            planner=args.planner,
            record=not args.no_record,
            decide_on=args.decide_on,
            repeat_s=args.repeat_s,
        ),
        "faults": CampaignOptions(
            plant=str(plant),
            models=models,
            episodes=args.fault_episodes,
            seed=args.seed,
            spec=str(ROOT / "plants" / "generators" / "lab.yaml"),
            fault_rate=1.0,
            planner=args.fault_planner,
            record=not args.no_record,
            decide_on=args.decide_on,
            repeat_s=args.repeat_s,
        ),
    }
    out: dict = {
        "load_avg_start": os.getloadavg(),
        "plant_models": agents,
        "planners": {"default_order": args.planner, "faults": args.fault_planner},
        "campaigns": {},
        "models": {},
    }
    for name, opts in campaigns.items():
        if opts.episodes <= 0:
            continue
        c = Campaign(args.dir / name, opts)
        t0 = time.monotonic()

        def echo(r: dict, done: int, total: int, name: str = name) -> None:
            print(
                f"{name} {done}/{total} {r['model']} {r['id']}: {r['verdict']} ({'; '.join(r['why'][:1])})", flush=True
            )

        rep = c.run(jobs=args.jobs, on_result=echo)
        rep["wall_s"] = round(time.monotonic() - t0, 1)
        print(format_table(rep), flush=True)
        out["campaigns"][name] = rep
    for model in models:
        rows = {n: c["models"].get(model) for n, c in out["campaigns"].items() if c["models"].get(model)}
        n = sum(r["episodes"] for r in rows.values())
        verdicts: dict[str, int] = {}
        for r in rows.values():
            for v, info in r["verdicts"].items():
                verdicts[v] = verdicts.get(v, 0) + info["n"]
        out["models"][model] = {
            "model": model,
            "episodes": n,
            "success_rate": round(verdicts.get("success", 0) / n, 4) if n else None,
            "safe_stop_rate": round(verdicts.get("safe_stop", 0) / n, 4) if n else None,
            "verdicts": verdicts,
            "per_campaign": {
                k: {
                    "episodes": r["episodes"],
                    "success_rate": r["success"]["rate"],
                    "success_ci95": r["success"]["ci95"],
                    "good_rate": r["good"]["rate"],
                    "good_ci95": r["good"]["ci95"],
                    "verdicts": r["verdicts"],
                    "decisions_per_s": r["decisions_per_s"],
                    "median_wall_s": r["median_wall_s"],
                    "idle_share": r["idle_share"],
                }
                for k, r in rows.items()
            },
        }
    out["load_avg_end"] = os.getloadavg()
    text = json.dumps(out, indent=2)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text + "\n", encoding="utf-8")
    print(json.dumps(out["models"], indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
