"""What the command gateway adds to a command: p50 / p99 of ``Twin.execute``, in one run,
for the twin as it was before the gateway (parse and bind only), with the gateway, and with
the gateway and its audit log (fsync'd per record).

    .venv/bin/python benchmarks/gateway_latency.py [--plant plants/lab.yaml] [--n 3000] [--json out.json]

The calls are valid low-effect calls (alerts and idles of every module, from its operator),
interleaved round-robin across the three set-ups so that machine noise hits them alike.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from services.twin_mujoco import Twin  # noqa: E402
from shopfloor.calls import CallError, parse_and_bind  # noqa: E402
from shopfloor.gateway import AuditLog, Gateway, Verdict  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402


class RawGateway(Gateway):
    """The twin before the gateway: a call is parsed and bound, then executed."""

    def admit(self, module, text, **kw) -> Verdict:
        try:
            bound = parse_and_bind(text, self.plant.modules[module].function_map)
        except CallError as exc:
            return Verdict("refused", "form", str(exc), exc.code)
        return Verdict("execute", None, "", None, bound.canonical(), bound)

    def executed(self, *a, **kw) -> None:
        return None


def _pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plant", type=Path, default=ROOT / "plants" / "lab.yaml")
    ap.add_argument("--n", type=int, default=3000, help="commands per set-up")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    loaded = load_plant(args.plant)
    ops = {ag.module: a for a, ag in loaded.plant.agents.items() if ag.role == "operator"}
    calls = []
    for mid, m in loaded.plant.modules.items():
        for f in m.functions:
            if f.effect.type == "no_action":
                calls.append((mid, f"{f.name}()", ops[mid]))
            elif f.effect.type == "alert" and f.params:
                calls.append((mid, f"{f.name}('benchmark')", ops[mid]))
    with tempfile.TemporaryDirectory() as tmp:
        raw = Twin(loaded, keep_history=False)
        raw.gateway = RawGateway(loaded.plant)
        raw.reporter.listeners = []
        gated = Twin(loaded, keep_history=False)
        audit = AuditLog(Path(tmp) / "audit.jsonl")
        audited = Twin(loaded, keep_history=False, audit=audit)
        setups = {"raw": raw, "gateway": gated, "gateway_audit_fsync": audited}
        times: dict[str, list[float]] = {k: [] for k in setups}
        for i in range(args.n):
            mid, call, op = calls[i % len(calls)]
            for name, twin in setups.items():
                t = time.perf_counter()
                reply = twin.execute(call, mid, f"{name}-{i}", op, identity=op)
                times[name].append(time.perf_counter() - t)
                assert reply.accepted, reply
                twin.drain()
        audit.close()
    base = statistics.median(times["raw"])
    out = {
        "plant": str(args.plant),
        "n": args.n,
        **{
            name: {
                "p50_ms": round(statistics.median(ts) * 1e3, 4),
                "p99_ms": round(_pct(ts, 0.99) * 1e3, 4),
                "added_p50_ms": round((statistics.median(ts) - base) * 1e3, 4),
                "ratio_p50": round(statistics.median(ts) / base, 2),
            }
            for name, ts in times.items()
        },
        "load_avg": os.getloadavg(),
    }
    print(json.dumps(out, indent=2))
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
