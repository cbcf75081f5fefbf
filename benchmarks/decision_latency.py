"""Decision latency of the embedded model on the operator prompts of a plant: cold and warm.

    .venv/bin/python benchmarks/decision_latency.py [--per-module 4] [--json out.json]

cold: the agent's static prompt prefix is not cached (every saved state dropped first);
cold-disk: as cold, but the prefix state is read from the on-disk cache (a new process);
warm-same: the agent decided last, its prefix (and the events both logs share) is live;
warm-restored: another agent decided in between; the prefix's saved state is restored.
--variants runs the phases once per model configuration in the same process (e.g.
``plain,flash,spec``: no flash attention and no drafting / flash attention / flash
attention and speculative greedy decoding) and counts the answers that differ from the
first variant's. --beside repeats the phases while a second process (this script with
--worker) makes decisions in a loop: the phases then read ``cold+beside`` and so on.
Event logs are the dev points' logs where --dev names a file that has them for a module,
else synthetic logs walked along the module's SOP (rule texts rendered with sample data).
Figures: latency p50/p95, prompt tokens, tokens served from the cache, new tokens
evaluated and tokens generated, per decision.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import jinja2  # noqa: E402

from shopfloor.events import Event, parse_clock, parse_event_log  # noqa: E402
from shopfloor.llm import decide, local_model, provider_for  # noqa: E402
from shopfloor.plant.loader import (
    LoadedPlant,  # noqa: E402
    load_plant,  # noqa: E402
)
from shopfloor.plant.models import Decoding  # noqa: E402
from shopfloor.prompts import PromptRenderer  # noqa: E402

_ENV = jinja2.Environment()  # lenient: a sample value that is missing renders empty


def _sample_data(loaded: LoadedPlant) -> dict:
    modules = [m.name for m in loaded.plant.modules.values()]
    return {
        "time": 8,
        "direction": "forward",
        "position": "A_13",
        "description": "white plastic cylinder",
        "destination": modules[0],
        "station": modules[min(1, len(modules) - 1)],
        "info": "a white plastic cylinder",
        "loaded": True,
        "reason": "failure",
        "action": "divert",
    }


def synthetic_logs(loaded: LoadedPlant, module_id: str, n: int) -> list[list[Event]]:
    """Logs after 1..n SOP steps of the module's first procedure: each step's event, then its call."""
    plant = loaded.plant
    module = plant.modules[module_id]
    if not module.sop:
        return []
    call_rule = next((r for r in module.events if r.trigger.kind == "call"), None)
    task = (module.capabilities or ["do the task"])[0]
    ctx = {"object": "workpiece", "module": module.name, "task": task, "data": _sample_data(loaded)}
    t = parse_clock(plant.plant.clock_start)
    lines = [Event(t=t, scope=module.name, source="Manager", level="planning", text=f"task assigned: {task}.")]
    logs = []
    for step in module.sop[0].steps[:n]:
        ref = step.when or ""
        mid, rid = ref.split(".", 1) if "." in ref else (module_id, ref)
        rule = plant.modules[mid].event_map.get(rid) if mid in plant.modules else None
        if rule is None:
            continue
        t += 3
        lines.append(Event(t=t, scope=module.name, source=rule.source, text=_ENV.from_string(rule.text).render(**ctx)))
        logs.append(list(lines))
        if step.do and call_rule is not None:
            call = _ENV.from_string(step.do).render({**ctx, "task": {"workpiece": "white plastic cylinder"}})
            t += 1
            lines.append(
                Event(
                    t=t,
                    scope=module.name,
                    source=call_rule.source,
                    text=_ENV.from_string(call_rule.text).render({**ctx, "call": call}),
                )
            )
    return logs


def dev_logs(path: Path | None, loaded: LoadedPlant) -> dict[str, list[list[Event]]]:
    out: dict[str, list[list[Event]]] = {}
    if path is None or not path.is_file():
        return out
    for line in path.read_text().splitlines():
        if not line.strip():
            continue
        point = json.loads(line)
        found = loaded.plant.module_by_name(point["agent"])
        if found:
            out.setdefault(found[0], []).append(parse_event_log(point["events"]))
    return out


def pct(values: list[float], q: float) -> float | None:
    if not values:
        return None
    values = sorted(values)
    k = (len(values) - 1) * q
    lo, hi = int(k), min(int(k) + 1, len(values) - 1)
    return values[lo] + (values[hi] - values[lo]) * (k - lo)


def summarize(samples: list[dict]) -> dict:
    lat = [s["latency_s"] for s in samples]
    mean = (lambda key: round(statistics.mean(s[key] for s in samples), 1)) if samples else (lambda key: None)
    return {
        "n": len(samples),
        "p50_s": pct(lat, 0.5),
        "p95_s": pct(lat, 0.95),
        "prompt_tokens": mean("prompt_tokens"),
        "cached_tokens": mean("cached_tokens"),
        "new_tokens": mean("new_tokens"),
        "completion_tokens": mean("completion_tokens"),
        "valid": sum(s["valid"] for s in samples),
        "wait_s": mean("wait_s"),
    }


#: --variants: named LocalSettings changes, combined with '+' (``spec+nolock``).
VARIANTS: dict[str, dict[str, object]] = {
    "default": {},
    "plain": {"flash_attn": False, "speculate": 0},
    "flash": {"flash_attn": True, "speculate": 0},
    "spec": {"flash_attn": True, "speculate": 8},
    "nolock": {"host_lock": False},
    "nodisk": {"disk_cache": False},
    "disk": {"disk_cache": True},
    "lock": {"host_lock": True},
    "force": {"force": True},
    "noforce": {"force": False},
}


def variant_settings(name: str) -> dict:
    out: dict[str, object] = {}
    for part in name.split("+"):
        if part.startswith("spec") and part[4:].isdigit():
            out.update(flash_attn=True, speculate=int(part[4:]))
        elif part in VARIANTS:
            out.update(VARIANTS[part])
        else:
            raise SystemExit(f"unknown variant {part!r}; known: {', '.join(VARIANTS)}, specN")
    return out


def worker_env(settings: dict) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if "flash_attn" in settings:
        env["SHOPFLOOR_LOCAL_FLASH_ATTN"] = "1" if settings["flash_attn"] else "0"
    if "speculate" in settings:
        env["SHOPFLOOR_LOCAL_SPECULATE"] = str(settings["speculate"])
    if "host_lock" in settings:
        env["SHOPFLOOR_LOCAL_HOST_LOCK"] = "1" if settings["host_lock"] else "0"
    if "force" in settings:
        env["SHOPFLOOR_LOCAL_FORCE"] = "1" if settings["force"] else "0"
    if "disk_cache" in settings:
        env["SHOPFLOOR_LOCAL_KV_CACHE"] = "1" if settings["disk_cache"] else "0"
    return env


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plant", default=str(ROOT / "plants" / "lab.yaml"))
    ap.add_argument("--model", default="local/gemma3-270m")
    ap.add_argument(
        "--dev",
        default=str(ROOT.parent / "shared" / "benchmarks" / "paper_dev.jsonl"),
        help="dev points whose event logs to use (synthetic logs where absent)",
    )
    ap.add_argument("--per-module", type=int, default=4, help="decisions per module and phase")
    ap.add_argument("--cold-per-module", type=int, default=1)
    ap.add_argument("--free", action="store_true", help="free-form decoding (no grammar)")
    ap.add_argument("--hint", default="none", choices=["none", "step", "call"])
    ap.add_argument("--json", help="write the figures here")
    ap.add_argument("--variants", default="default", help="model configurations to compare, e.g. plain,flash,spec")
    ap.add_argument("--beside", action="store_true", help="repeat the phases beside a second inference process")
    ap.add_argument("--beside-cold", action="store_true", help="with --beside: the cold phases too")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    provider, _ = provider_for(args.model)
    if provider != "local":
        print("cold/warm phases need the embedded model (local/...)", file=sys.stderr)
        return 2
    loaded = load_plant(args.plant)
    renderer = PromptRenderer(loaded)
    operators = [a.module for a in loaded.plant.agents.values() if a.role == "operator" and a.module]
    from_dev = dev_logs(Path(args.dev) if args.dev else None, loaded)
    n = args.per_module + args.cold_per_module + 1
    logs = {}
    for mid in operators:
        dev = sorted(from_dev.get(mid, []), key=len)
        logs[mid] = dev[:: max(1, len(dev) // n)][:n] if dev else synthetic_logs(loaded, mid, n)
    name = args.model.split("/", 1)[1]
    model = local_model(name)
    decoding = Decoding(grammar=not args.free, max_tokens=160)

    def one(mid: str, events: list[Event], phase: str) -> dict:
        module = loaded.plant.modules[mid]
        prefix, rest = renderer.operator_parts(mid, events, hint=args.hint)
        decision, c, err = decide(args.model, prefix, rest, module.functions, decoding)
        s = {
            "phase": phase,
            "module": mid,
            "latency_s": round(c.latency_s, 3),
            "prompt_tokens": c.prompt_tokens,
            "cached_tokens": c.cached_tokens,
            "new_tokens": c.prompt_tokens - c.cached_tokens,
            "completion_tokens": c.completion_tokens,
            "valid": decision is not None,
            "prefix_tokens": model.count_tokens(prefix),
            "events": len(events),
            "wait_s": round(model.last_wait_s, 3),
            "text": c.text,
        }
        print(
            f"  {phase:<20} {mid:<20} {c.latency_s:6.2f}s prompt {c.prompt_tokens:5d} cached "
            f"{c.cached_tokens:5d} out {c.completion_tokens:3d}",
            file=sys.stderr,
            flush=True,
        )
        return s

    if args.worker:  # the load beside a measurement: decisions round the modules until killed
        print("ready", flush=True)
        while True:
            for k in range(1, n):
                for mid in operators:
                    if k < len(logs[mid]):
                        one(mid, logs[mid][k], "beside-worker")
                        print("ready", flush=True)

    def phases_once(suffix: str, cold: bool = True) -> list[dict]:
        samples: list[dict] = []
        # cold: nothing cached (the state computed goes to the on-disk cache, where that is on)
        model.disk_reads = False
        for mid in operators if cold else []:
            for events in logs[mid][: args.cold_per_module]:
                model.forget_prefixes()
                samples.append(one(mid, events, "cold" + suffix))
        model.disk_reads = True
        # cold-disk: a new process would start so, the prefix state read from the on-disk cache
        if model.kv_cache_dir is not None and cold:
            for mid in operators:
                for events in logs[mid][: args.cold_per_module]:
                    model.forget_prefixes()
                    samples.append(one(mid, events, "cold-disk" + suffix))
        # warm, same agent as the previous decision (the prime call makes it the previous one)
        for mid in operators:
            one(mid, logs[mid][0], "prime" + suffix)
            for events in logs[mid][1 : 1 + args.per_module]:
                samples.append(one(mid, events, "warm-same" + suffix))
        # warm, another agent decided in between (saved prefix state restored)
        for k in range(1, 1 + args.per_module):
            for mid in operators:
                if k < len(logs[mid]):
                    samples.append(one(mid, logs[mid][k], "warm-restored" + suffix))
        return samples

    def beside(settings: dict) -> subprocess.Popen:
        cmd = [sys.executable, __file__, "--worker", "--plant", args.plant, "--model", args.model]
        cmd += ["--dev", args.dev or "", "--per-module", str(args.per_module), "--hint", args.hint]
        cmd += ["--free"] if args.free else []
        proc = subprocess.Popen(cmd, env=worker_env(settings), stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        assert proc.stdout is not None
        for _ in range(2):  # started, then its first decision made (its model loaded, a prefix cached)
            if not proc.stdout.readline():
                raise SystemExit("the --beside worker ended early")
        return proc

    runs: list[dict] = []
    for variant in args.variants.split(","):
        settings = variant_settings(variant)
        model.reconfigure(**settings)
        t0 = time.perf_counter()
        _ = model.llama
        load_s = time.perf_counter() - t0
        stats0 = dict(model.spec_stats)
        force0 = dict(model.force_stats)
        load_avg = os.getloadavg()
        samples = phases_once("")
        spec = {k: v - stats0[k] for k, v in model.spec_stats.items()}
        forced = {k: v - force0[k] for k, v in model.force_stats.items()}
        if args.beside:
            proc = beside(settings)
            try:
                samples += phases_once("+beside", cold=args.beside_cold)
            finally:
                proc.terminate()
                proc.wait()
        names: tuple[str, ...] = ("cold", "cold-disk", "warm-same", "warm-restored")
        names += tuple(p + "+beside" for p in names) if args.beside else ()
        phases = {p: summarize([s for s in samples if s["phase"] == p]) for p in names}
        prefix_tokens = {
            mid: next((s["prefix_tokens"] for s in samples if s["module"] == mid), None) for mid in operators
        }
        threads = model.settings.threads
        print(
            f"model {args.model} ({'grammar' if not args.free else 'free-form'}, hint {args.hint}), variant "
            f"{variant} {model.settings}, {threads} threads, load {load_s:.2f}s, load average "
            f"{load_avg[0]:.2f} at start, {os.getloadavg()[0]:.2f} at end"
        )
        print("static prefix tokens: " + ", ".join(f"{m} {t}" for m, t in prefix_tokens.items()))
        if spec["batches"]:
            print(
                f"speculative: {spec['batches']} batches, {spec['drafted']} tokens drafted, {spec['accepted']} accepted"
            )
        if forced["runs"]:
            print(f"grammar-forced: {forced['tokens']} tokens in {forced['runs']} runs")
        head = (
            f"{'phase':<20} {'n':>3} {'p50 s':>7} {'p95 s':>7} {'prompt':>7} {'cached':>7} {'new':>6} {'out':>5}"
            f" {'wait':>6}"
        )
        print(head)
        print("-" * len(head))
        for p, s in phases.items():
            if s["n"]:
                print(
                    f"{p:<20} {s['n']:>3} {s['p50_s']:>7.2f} {s['p95_s']:>7.2f} {s['prompt_tokens']:>7} "
                    f"{s['cached_tokens']:>7} {s['new_tokens']:>6} {s['completion_tokens']:>5} {s['wait_s']:>6}"
                )
        run = {
            "variant": variant,
            "settings": settings,
            "threads": threads,
            "load_s": round(load_s, 2),
            "load_avg_start": load_avg,
            "load_avg_end": os.getloadavg(),
            "speculative": spec,
            "forced": forced,
            "prefix_tokens": prefix_tokens,
            "phases": phases,
            "samples": samples,
        }
        if runs:
            first = runs[0]["samples"]
            pairs = [(a, b) for a, b in zip(first, samples, strict=False) if a["phase"] == b["phase"]]
            differ = [(a, b) for a, b in pairs if a["text"] != b["text"]]
            run["differs_from_first"] = len(differ)
            print(f"answers that differ from variant {runs[0]['variant']}: {len(differ)} of {len(pairs)}")
            for a, b in differ:
                print(f"  {a['phase']} {a['module']}:\n    {a['text']!r}\n    {b['text']!r}")
        runs.append(run)
        print()
    if args.json:
        Path(args.json).write_text(
            json.dumps(
                {
                    "model": args.model,
                    "grammar": not args.free,
                    "hint": args.hint,
                    "host": platform.node(),
                    "event_logs": "dev+synthetic" if from_dev else "synthetic",
                    # the first variant's figures where earlier versions had them
                    **{k: runs[0][k] for k in ("threads", "load_s", "prefix_tokens", "phases", "samples")},
                    "load_avg": runs[0]["load_avg_start"],
                    "runs": runs,
                },
                indent=1,
            )
        )
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
