"""Hostile model outputs against the command gateway in front of the real twin.

    .venv/bin/python benchmarks/gateway_fuzz.py [--plant plants/lab.yaml] [--inputs 10000] [--seed 0] [--json out.json]

Each input is built to be refused by a named gate (shopfloor.testing.gateway_fuzz): unknown
functions, out-of-range, wrong-typed and injected arguments, Python that is not one call,
huge strings, other modules' calls and senders, calls during engaged interlocks, denied
risk levels, changed / replayed / expired / never-approved approvals; good calls are mixed
in. What reached the actuator is read from the twin's own observations. Writes
``{inputs, executed_bad, refused_by{...}, ...}``; ``executed_bad`` must be 0.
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

from shopfloor.plant.loader import load_plant  # noqa: E402
from shopfloor.testing.gateway_fuzz import run_campaign  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plant", type=Path, default=ROOT / "plants" / "lab.yaml")
    ap.add_argument("--inputs", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    t = time.perf_counter()
    report = run_campaign(load_plant(args.plant), args.inputs, args.seed)
    out = {
        "plant": str(args.plant),
        "seed": args.seed,
        **report.as_dict(),
        "wall_s": round(time.perf_counter() - t, 2),
        "load_avg": os.getloadavg(),
    }
    print(json.dumps(out, indent=2))
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0 if report.executed_bad == 0 and report.executed_good == report.good else 1


if __name__ == "__main__":
    raise SystemExit(main())
