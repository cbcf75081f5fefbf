"""Accuracy of a model on the dev test points, for several decoding / prompt techniques.

    .venv/bin/python benchmarks/dev_accuracy.py [PATH] [--techniques free,grammar,...] [--json out.json]

PATH defaults to ../shared/benchmarks/paper_dev.jsonl (relative to the repository root).
Each point's agent display name is mapped to its module (``plant.module_by_name``), its
events are parsed (``parse_event_log``) and rendered into the operator prompt, the model
answers, and the answer is scored strict (``calls_equal``) and lenient
(``calls_match_lenient``: free-text parameters such as an alert's reason may differ).
The expected command is used for scoring only: it never reaches a prompt or a grammar.
The JSON written holds figures and our answers per point id, not the expected answers.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.calls import calls_equal, calls_match_lenient  # noqa: E402
from shopfloor.events import parse_event_log  # noqa: E402
from shopfloor.llm import GrammarOptions, decide  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402
from shopfloor.plant.models import Decoding  # noqa: E402
from shopfloor.prompts import PromptRenderer  # noqa: E402


@dataclass(frozen=True)
class Technique:
    name: str
    description: str
    grammar: bool
    hint: str = "none"  # none | step | call (see PromptRenderer.operator_parts)
    options: GrammarOptions = field(default_factory=GrammarOptions)


TECHNIQUES = {
    t.name: t
    for t in [
        Technique("free", "reference prompt, free-form decoding", grammar=False),
        Technique("grammar", "reference prompt, grammar: valid call, numbers in range", grammar=True),
        Technique(
            "grammar_typical",
            "reference prompt, grammar with numbers limited to typical values",
            grammar=True,
            options=GrammarOptions(numbers="typical"),
        ),
        Technique(
            "hint",
            "prompt + task / latest event / SOP step lines, grammar with typical numbers",
            grammar=True,
            hint="step",
            options=GrammarOptions(numbers="typical"),
        ),
        Technique(
            "hint_observed",
            "as hint, and non-free strings / numbers limited to values seen in the log",
            grammar=True,
            hint="step",
            options=GrammarOptions(numbers="observed", strings="observed"),
        ),
        Technique(
            "hint_call",
            "as hint_observed, and the hint shows the SOP step's answer in answer form "
            "(call template variables as ...): the function comes from the SOP matcher, the model copies "
            "and fills the arguments",
            grammar=True,
            hint="call",
            options=GrammarOptions(numbers="observed", strings="observed"),
        ),
    ]
}
DEFAULT = ["free", "grammar", "hint", "hint_observed", "hint_call"]


def load_points(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def run(
    points: list[dict],
    plant_path: Path,
    model: str,
    techniques: list[Technique],
    max_tokens: int,
    progress: bool = True,
) -> dict:
    loaded = load_plant(plant_path)
    renderer = PromptRenderer(loaded)
    results = {}
    for tech in techniques:
        rows = []
        t_start = time.perf_counter()
        for point in points:
            found = loaded.plant.module_by_name(point["agent"])
            if found is None:
                raise SystemExit(f"{point['id']}: no module called {point['agent']!r} in {plant_path}")
            mid, module = found
            events = parse_event_log(point["events"])
            prefix, rest = renderer.operator_parts(mid, events, hint=tech.hint)
            decoding = Decoding(grammar=tech.grammar, max_tokens=max_tokens, temperature=0.0)
            decision, completion, error = decide(model, prefix, rest, module.functions, decoding, grammar=tech.options)
            command = decision.command if decision else None
            expected = point["expected_command"]
            strict = bool(command) and calls_equal(command, expected, module.function_map)
            lenient = bool(command) and calls_match_lenient(command, expected, module.function_map)
            rows.append(
                {
                    "id": point["id"],
                    "type": point["type"],
                    "module": mid,
                    "command": command,
                    "answer": completion.text[:300],
                    "error": str(error) if error else None,
                    "strict": strict,
                    "lenient": lenient,
                    "latency_s": round(completion.latency_s, 3),
                    "prompt_tokens": completion.prompt_tokens,
                    "cached_tokens": completion.cached_tokens,
                    "completion_tokens": completion.completion_tokens,
                }
            )
            if progress:
                mark = "S" if strict else ("L" if lenient else ".")
                print(
                    f"  [{tech.name}] {point['id']:<22} {mark} {completion.latency_s:6.2f}s  "
                    f"{command or ('INVALID: ' + str(error)[:60])}",
                    file=sys.stderr,
                    flush=True,
                )
        results[tech.name] = {
            "description": tech.description,
            "summary": summarize(rows),
            "wall_s": round(time.perf_counter() - t_start, 1),
            "points": rows,
        }
    return results


def summarize(rows: list[dict]) -> dict:
    def part(sel: list[dict]) -> dict:
        n = len(sel)
        return {
            "n": n,
            "strict": sum(r["strict"] for r in sel),
            "lenient": sum(r["lenient"] for r in sel),
            "valid": sum(r["command"] is not None for r in sel),
        }

    lat = sorted(r["latency_s"] for r in rows)
    return {
        "all": part(rows),
        "sop": part([r for r in rows if r["type"] == "sop"]),
        "unexpected": part([r for r in rows if r["type"] == "unexpected"]),
        "latency_p50_s": lat[len(lat) // 2] if lat else None,
    }


def table(results: dict) -> str:
    head = f"{'technique':<15} {'strict':>9} {'lenient':>9} {'sop s/l':>11} {'unexp s/l':>11} {'valid':>7} {'p50 s':>6}"
    lines = [head, "-" * len(head)]
    for name, r in results.items():
        s = r["summary"]
        a, sop, un = s["all"], s["sop"], s["unexpected"]
        lines.append(
            f"{name:<15} {a['strict']:>4}/{a['n']:<4} {a['lenient']:>4}/{a['n']:<4} "
            f"{sop['strict']:>3}/{sop['lenient']:<3}({sop['n']:>2}) {un['strict']:>3}/{un['lenient']:<3}({un['n']:>2}) "
            f"{a['valid']:>3}/{a['n']:<3} {s['latency_p50_s']:>6.2f}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("path", nargs="?", default=str(ROOT.parent / "shared" / "benchmarks" / "paper_dev.jsonl"))
    ap.add_argument("--plant", default=str(ROOT / "plants" / "lab.yaml"))
    ap.add_argument("--model", default="local/gemma3-270m")
    ap.add_argument("--techniques", default=",".join(DEFAULT), help=f"comma-separated, of: {', '.join(TECHNIQUES)}")
    ap.add_argument("--limit", type=int, default=0, help="only the first N points")
    ap.add_argument("--max-tokens", type=int, default=160)
    ap.add_argument("--json", help="write the figures (and our answers per point) here")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    path = Path(args.path)
    if not path.is_file():
        print(f"no dev points at {path}: pass the path of paper_dev.jsonl", file=sys.stderr)
        return 2
    names = [n.strip() for n in args.techniques.split(",") if n.strip()]
    unknown = [n for n in names if n not in TECHNIQUES]
    if unknown:
        print(f"unknown technique(s) {unknown}; known: {', '.join(TECHNIQUES)}", file=sys.stderr)
        return 2
    points = load_points(path)[: args.limit or None]
    t0 = time.perf_counter()
    results = run(
        points, Path(args.plant), args.model, [TECHNIQUES[n] for n in names], args.max_tokens, progress=not args.quiet
    )
    print(f"model {args.model}, {len(points)} points from {path.name}; strict/lenient, sop and unexpected apart")
    print(table(results))
    if args.json:
        out = {
            "model": args.model,
            "points_file": path.name,
            "n": len(points),
            "threads": os.environ.get("SHOPFLOOR_LOCAL_THREADS", "2"),
            "host": platform.node(),
            "load_avg": os.getloadavg(),
            "wall_s": round(time.perf_counter() - t0, 1),
            "techniques": {
                n: {
                    **r,
                    "options": asdict(TECHNIQUES[n].options) | {"observed": ""},
                    "hint": TECHNIQUES[n].hint,
                    "grammar": TECHNIQUES[n].grammar,
                }
                for n, r in results.items()
            },
        }
        Path(args.json).write_text(json.dumps(out, indent=1))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
