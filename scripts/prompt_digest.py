"""One sha256 over every prompt the project renders from committed data.

Refactors promise byte-identical prompts: run this before and after and compare. It
renders, with the current plant files and templates, the operator prompt of every case
of the given datasets (as ``shopfloor eval`` renders it: the agent's window plus its
history), the manager prompt of every order of the plan datasets and the summarizer
prompt of each plant, and prints one digest per part and one over all.

    python scripts/prompt_digest.py [--dev ../shared/benchmarks/paper_dev.jsonl] [--json OUT]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from shopfloor.dataset.model import read_dataset  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402
from shopfloor.prompts import PromptRenderer  # noqa: E402

OPERATOR_SETS = ["lab", "lab_cnc", "lab_b"]


def operator_prompts(renderer, loaded, cases):
    for case in cases:
        agent_id = case.point.agent or case.point.module
        agent = loaded.plant.agents.get(agent_id)
        events = case.point.events[-agent.history :] if agent is not None else case.point.events
        prefix, rest = renderer.operator_parts(agent_id, events, history=case.point.events)
        yield prefix + rest


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dev", type=Path, help="the reference JSONL dev file (optional)")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    lab = load_plant(ROOT / "plants/lab.yaml")
    renderer = PromptRenderer(lab)
    parts: dict[str, tuple[int, str]] = {}

    def add(name, texts):
        h, n = hashlib.sha256(), 0
        for t in texts:
            h.update(t.encode("utf-8") + b"\0")
            n += 1
        parts[name] = (n, h.hexdigest())

    for name in OPERATOR_SETS:
        path = ROOT / "datasets" / name
        if path.is_dir():
            _, suites = read_dataset(path)
            add(f"datasets/{name}", operator_prompts(renderer, lab, [c for s in suites.values() for c in s]))
    plans = ROOT / "datasets/lab_plans"
    if plans.is_dir():
        orders = []
        for f in sorted(plans.glob("*.jsonl")):
            for line in f.read_text(encoding="utf-8").splitlines():
                if line.strip():
                    orders.append(json.loads(line)["order"])
        add("datasets/lab_plans (manager)", (a + b for a, b in (renderer.manager_parts(o) for o in orders)))
    if args.dev:
        from shopfloor.dataset.importer import import_reference_jsonl

        report = import_reference_jsonl(args.dev, lab)
        add("dev", operator_prompts(renderer, lab, report.cases))
    for plant_file in sorted((ROOT / "plants").glob("*.yaml")):
        loaded = load_plant(plant_file)
        r = PromptRenderer(loaded)
        texts = [r.summarizer("")]
        for agent_id in loaded.plant.agents:
            texts.append(r.for_agent(agent_id, "", order="bring me a part"))
        add(f"plants/{plant_file.name} (empty-log prompts)", texts)
    total = hashlib.sha256("".join(f"{k}:{v[1]}" for k, v in sorted(parts.items())).encode()).hexdigest()
    for k, (n, h) in parts.items():
        print(f"{h[:16]}  {n:6d}  {k}")
    print(f"{total[:16]}  all")
    if args.json:
        args.json.write_text(json.dumps({"all": total, "parts": parts}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
