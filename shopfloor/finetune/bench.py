"""Benchmark: seconds per LoRA step and peak memory on the real base, for a typical prompt.

    python -m shopfloor.finetune.bench --plant plants/lab.yaml --module inspection_station \
        --events 5 --steps 4 --threads 1,2 [--json out.json]

One "step" is what training does per example: forward with logits on the completion
only, backward, AdamW step. Each thread count runs in its own process (so peak memory is
its own). Prints a table and the load average: other processes on the machine change
the figures a lot (two OpenMP threads on two cores stall whenever a core is taken).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path


def _one(args) -> dict:
    import torch

    from shopfloor.finetune.data import ExampleBuilder
    from shopfloor.finetune.main import peak_rss_gb
    from shopfloor.finetune.model import add_lora, dequantized_checkpoint, load_causal_lm
    from shopfloor.finetune.sample import sop_walk
    from shopfloor.finetune.tokenization import LlamaCppTokenizer
    from shopfloor.finetune.train import TrainConfig, autocast, completion_loss
    from shopfloor.llm.catalog import BASES
    from shopfloor.plant.loader import load_plant

    torch.set_num_threads(args.threads)
    loaded = load_plant(Path(args.plant))
    checkpoint, gguf, _ = dequantized_checkpoint(BASES.get(args.base))
    tok = LlamaCppTokenizer(gguf)
    cases = sop_walk(loaded, args.module, seed=0)
    case = min((c for c in cases if c.type == "sop"), key=lambda c: abs(len(c.point.events) - args.events))
    example = ExampleBuilder(loaded, tok).build(case)
    tok.close()
    if args.precision == "auto":
        from shopfloor.finetune.threads import auto_precision

        args.precision = auto_precision("cpu")[0]
    config = TrainConfig(precision=args.precision)
    dtype = torch.bfloat16 if args.precision == "bf16" else torch.float32
    torch.manual_seed(0)
    model = add_lora(load_causal_lm(checkpoint, dtype))
    model.train()
    opt = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=1e-4)
    times = []
    load_before = os.getloadavg()[0]
    for i in range(args.steps + 1):  # the first is a warm-up
        t = time.perf_counter()
        with autocast(config):
            loss, _, _ = completion_loss(model, example)
        loss.backward()
        opt.step()
        opt.zero_grad(set_to_none=True)
        if i:
            times.append(time.perf_counter() - t)
    return {
        "threads": args.threads,
        "precision": args.precision,
        "module": args.module,
        "events": len(case.point.events),
        "prompt_tokens": len(example.prompt_ids),
        "completion_tokens": len(example.completion_ids),
        "steps": len(times),
        "s_per_step_median": round(statistics.median(times), 2),
        "s_per_step_min": round(min(times), 2),
        "s_per_step_max": round(max(times), 2),
        "peak_rss_gb": peak_rss_gb(),
        "loadavg_before": round(load_before, 2),
        "loadavg_after": round(os.getloadavg()[0], 2),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plant", default="plants/lab.yaml")
    ap.add_argument("--base", default="gemma3-270m")
    ap.add_argument("--module", default="inspection_station")
    ap.add_argument("--events", type=int, default=5, help="about this many events in the prompt")
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--threads", default="1,2", help="comma-separated torch thread counts")
    ap.add_argument(
        "--precision", default="auto", choices=["auto", "bf16", "fp32"], help="auto: bf16 where native, else fp32"
    )
    ap.add_argument("--json", type=Path)
    ap.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        args.threads = int(args.threads)
        print(json.dumps(_one(args)))
        return 0
    results = []
    for n in [int(x) for x in args.threads.split(",") if x]:
        cmd = [
            sys.executable,
            "-m",
            "shopfloor.finetune.bench",
            "--one",
            "--plant",
            args.plant,
            "--base",
            args.base,
            "--module",
            args.module,
            "--events",
            str(args.events),
            "--steps",
            str(args.steps),
            "--threads",
            str(n),
            "--precision",
            args.precision,
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            print(proc.stderr[-2000:], file=sys.stderr)
            return proc.returncode
        results.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    cols = [
        "threads",
        "precision",
        "prompt_tokens",
        "completion_tokens",
        "s_per_step_median",
        "s_per_step_min",
        "s_per_step_max",
        "peak_rss_gb",
        "loadavg_before",
        "loadavg_after",
    ]
    print(" ".join(f"{c:>18}" for c in cols))
    for r in results:
        print(" ".join(f"{r[c]!s:>18}" for c in cols))
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
