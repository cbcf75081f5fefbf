"""Wall time and accuracy of evaluating a dev/test file (or a dataset directory) with a model.

    .venv/bin/python benchmarks/dev_eval_time.py [--dev FILE|DIR] [--model M] [--variants plain,spec] [--json out]

--dev: a file in the reference JSON Lines format (default ../shared/benchmarks/paper_dev.jsonl
beside the repository) or a dataset directory (its --split, default all). Each variant
(see benchmarks/decision_latency.py: plain, flash, spec, nolock ...) evaluates every case
once, from a cold start of the model (its saved prefix states dropped; the on-disk prefix
cache, where on, is what it is: --cold-disk empties it first). Cases are asked grouped by
agent (--original-order: in the file's order). Answers are compared with the first
variant's, case by case.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from decision_latency import variant_settings  # noqa: E402

from shopfloor.dataset import read_dataset  # noqa: E402
from shopfloor.dataset.evaluate import evaluate, model_answerer  # noqa: E402
from shopfloor.dataset.importer import import_reference_jsonl  # noqa: E402
from shopfloor.dataset.model import split_of  # noqa: E402
from shopfloor.llm import local_model  # noqa: E402
from shopfloor.llm.backends import backend_for  # noqa: E402
from shopfloor.plant.loader import PlantError, load_plant  # noqa: E402


def load_cases(loaded, dev: Path, split: str | None) -> list:
    if dev.is_dir():
        _, suites = read_dataset(dev)
        return [c for name, cs in sorted(suites.items()) if split is None or split_of(name) == split for c in cs]
    if not dev.is_file():
        raise SystemExit(f"{dev}: no such dataset directory or file")
    report = import_reference_jsonl(dev, loaded)
    for p in report.problems:
        print(f"warning: {p}", file=sys.stderr)
    return report.cases


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plant", default=str(ROOT / "plants" / "lab.yaml"))
    ap.add_argument("--model", default="local/gemma3-270m+lab4")
    ap.add_argument("--dev", default=str(ROOT.parent / "shared" / "benchmarks" / "paper_dev.jsonl"))
    ap.add_argument("--split", help="with a dataset directory: only this split (train/val/test)")
    ap.add_argument("--limit", type=int, help="only the first N cases")
    ap.add_argument("--variants", default="default")
    ap.add_argument("--original-order", action="store_true", help="ask the cases in the file's order")
    ap.add_argument("--cold-disk", action="store_true", help="empty the on-disk prefix cache before each variant")
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args(argv)

    try:
        loaded = load_plant(args.plant)
    except PlantError as exc:
        raise SystemExit(f"{args.plant}: {exc}") from None
    cases = load_cases(loaded, Path(args.dev), args.split)[: args.limit]
    if not cases:
        raise SystemExit(f"{args.dev}: no test cases")
    model_name = loaded.plant.resolve_model(args.model)
    if not model_name.startswith("local/"):
        raise SystemExit("this benchmark times the embedded model (local/...)")
    model = local_model(model_name.split("/", 1)[1])
    answerer = model_answerer(loaded, backend_for(model_name), model_name)
    runs: list[dict] = []
    for variant in args.variants.split(","):
        settings = variant_settings(variant)
        model.reconfigure(**settings)
        if args.cold_disk and model.kv_cache_dir is not None:
            shutil.rmtree(model.kv_cache_dir, ignore_errors=True)
        load_avg = os.getloadavg()
        t0 = time.perf_counter()
        _ = model.llama
        load_s = time.perf_counter() - t0
        stats0 = dict(model.spec_stats)
        force0 = dict(model.force_stats)
        hits0 = model.disk_hits
        t0 = time.perf_counter()
        report = evaluate(loaded, cases, answerer, model_name, args.dev, progress=False, group=not args.original_order)
        wall = time.perf_counter() - t0
        rows = report["cases"]
        lat = sorted(r["latency_s"] for r in rows)
        run = {
            "variant": variant,
            "settings": settings,
            "threads": model.settings.threads,
            "cases": len(rows),
            "wall_s": round(wall, 2),
            "load_s": round(load_s, 2),
            "per_case_p50_s": lat[len(lat) // 2],
            "strict": report["overall"]["strict"],
            "lenient": report["overall"]["lenient"],
            "errors": sum("error" in r for r in rows),
            "speculative": {k: v - stats0[k] for k, v in model.spec_stats.items()},
            "forced": {k: v - force0[k] for k, v in model.force_stats.items()},
            "load_avg_start": load_avg,
            "load_avg_end": os.getloadavg(),
            "answers": [[r["id"], r["reason"], r["got"]] for r in rows],
            "latency_s": {r["id"]: r["latency_s"] for r in rows},
            "disk_hits": model.disk_hits - hits0,
        }
        line = (
            f"{variant:<16} {len(rows)} cases in {wall:6.1f}s (model load {load_s:.1f}s, per case p50 "
            f"{run['per_case_p50_s']:.2f}s), strict {run['strict']:.1%} lenient {run['lenient']:.1%}, "
            f"{run['disk_hits']} prefixes from disk, {run['forced']['tokens']} tokens forced, load average {load_avg[0]:.2f} → {run['load_avg_end'][0]:.2f}"
        )
        if runs:
            first = runs[0]["answers"]
            differ = [a[0] for a, b in zip(first, run["answers"], strict=True) if a != b]
            run["differs_from_first"] = differ
            line += f"; {len(differ)} answers differ from {runs[0]['variant']}"
        print(line, flush=True)
        runs.append(run)
    if args.json:
        Path(args.json).write_text(
            json.dumps(
                {
                    "model": model_name,
                    "dev": args.dev,
                    "order": "file" if args.original_order else "grouped",
                    "runs": runs,
                },
                indent=1,
            )
        )
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
