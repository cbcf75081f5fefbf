"""Command accuracy of operator models per held-out group (issue #17), greedy, grammar on.

    .venv/bin/python benchmarks/generalist_eval.py -m local/gemma3-270m+generalist -m local/gemma3-270m+lab4 \
        [--heldout datasets/heldout] [--dev ../shared/benchmarks/paper_dev.jsonl] [--json out.json]

Groups: every ``<heldout>/<group>/<dataset>/`` (each dataset rendered with the plant its
manifest names), the lab's own test split (``datasets/lab``, split test) and the reference
dev file when it is there. For groups whose cases carry the ``edited_step`` tag (the ``lab_*``
edits of the lab, scripts/edit_variants.py folders), the cases on an edited SOP step
(``edited_step=yes``) are reported apart; a seeded sample of ``--edited-limit`` of
them and ``--other-limit`` of the other cases is evaluated per dataset there. For groups
whose cases carry their SOP step (``step``, scripts/confusable_steps.py folders), each step's
accuracy, their mean and the worst step are reported too.
Models run one after another (one llama.cpp model in memory at a time); the SOP program is
the reference (100 % by construction on teacher-labelled cases). Prints a table; ``--json``
writes every report (rows per case included).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.dataset.evaluate import evaluate, model_answerer, sop_program_answerer  # noqa: E402
from shopfloor.dataset.importer import import_reference_jsonl  # noqa: E402
from shopfloor.dataset.metrics import summarize  # noqa: E402
from shopfloor.dataset.model import dataset_plant_file, read_dataset, split_of  # noqa: E402
from shopfloor.llm.backends import backend_for  # noqa: E402
from shopfloor.llm.local import LocalSettings, local_model  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402


def selections(heldout: Path, dev: Path | None, other_limit: int, edited_limit: int, seed: int) -> list[dict]:
    """What is evaluated: (group, dataset, plant, cases) rows."""
    out: list[dict] = []
    for group_dir in sorted(p for p in heldout.iterdir() if p.is_dir() and p.name != "plants"):
        for ds in sorted(p for p in group_dir.iterdir() if (p / "manifest.json").is_file()):
            plant = load_plant(dataset_plant_file(ds) or ROOT / "plants" / "lab.yaml")
            _, suites = read_dataset(ds)
            cases = [c for _, cs in sorted(suites.items()) for c in cs]
            if any("edited_step" in c.tags for c in cases):  # every lab_* group is tagged
                edited = [c for c in cases if c.tags.get("edited_step") == "yes"]
                others = [c for c in cases if c.tags.get("edited_step") != "yes"]
                random.Random(seed).shuffle(edited)
                random.Random(seed).shuffle(others)
                cases = sorted(edited[:edited_limit] + others[:other_limit], key=lambda c: c.id)
            out.append({"group": group_dir.name, "dataset": str(ds), "plant": plant, "cases": cases})
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    _, suites = read_dataset(ROOT / "datasets" / "lab")
    test = [c for name, cs in sorted(suites.items()) if split_of(name) == "test" for c in cs]
    out.append({"group": "lab_test", "dataset": "datasets/lab (split test)", "plant": lab, "cases": test})
    if dev is not None and dev.is_file():
        report = import_reference_jsonl(dev, lab)
        out.append({"group": "dev", "dataset": str(dev), "plant": lab, "cases": report.cases})
    return out


def selection_rows(train_dirs: list[Path], lab_limit: int, seed: int) -> list[dict]:
    """The selection set, for choosing between models without looking at the held-out groups: the
    test split (never trained on) of every dataset under ``train_dirs`` (the training plants), as
    group ``select``, and ``lab_limit`` seeded cases of the lab's validation split, as ``select_lab``."""
    out: list[dict] = []
    for root in train_dirs:
        for ds in sorted(p for p in Path(root).iterdir() if (p / "manifest.json").is_file()):
            _, suites = read_dataset(ds)
            cases = [c for name, cs in sorted(suites.items()) if split_of(name) == "test" for c in cs]
            if cases:
                plant = load_plant(dataset_plant_file(ds) or ROOT / "plants" / "lab.yaml")
                out.append({"group": "select", "dataset": f"{ds} (split test)", "plant": plant, "cases": cases})
    if lab_limit > 0:
        _, suites = read_dataset(ROOT / "datasets" / "lab")
        val = [c for name, cs in sorted(suites.items()) if split_of(name) == "validation" for c in cs]
        random.Random(seed).shuffle(val)
        lab = load_plant(ROOT / "plants" / "lab.yaml")
        cases = sorted(val[:lab_limit], key=lambda c: c.id)
        out.append({"group": "select_lab", "dataset": "datasets/lab (split validation)", "plant": lab, "cases": cases})
    return out


def _fills(template: str, call: str) -> bool:
    """Whether ``call`` is ``template`` with its ``{{ ... }}`` parts filled in somehow."""
    parts = re.split(r"\{\{.*?\}\}", " ".join(template.split()))
    return re.fullmatch(".+?".join(re.escape(p) for p in parts), " ".join(call.split())) is not None


def per_step(reports: list[dict], rows: list[dict]) -> dict:
    """For cases tagged with their SOP step (scripts/confusable_steps.py): lenient accuracy per
    step, their mean (each step counts once) and the worst step; and per step how many wrong
    answers are a confusable step's call (``tempting``). Empty when no case is tagged."""
    by: dict[str, list[tuple[bool, bool]]] = {}
    for rep, row in zip(reports, rows, strict=True):
        tagged = {c.id: c.tags for c in row["cases"] if "step" in c.tags}
        for c in rep["cases"]:
            tags = tagged.get(c["id"])
            if tags is None:
                continue
            # A step of another plant is another step, though its key may read the same.
            key = tags["step"] if len(rows) == 1 else f"{Path(row['dataset']).name}:{tags['step']}"
            ok = bool(c["lenient"])
            others = [t for t in tags.get("tempting", "").split(" | ") if t]
            tempted = not ok and any(_fills(t, str(c.get("got") or "")) for t in others)
            by.setdefault(key, []).append((ok, tempted))
    if not by:
        return {}
    steps = {
        k: {"n": len(v), "lenient": sum(ok for ok, _ in v) / len(v), "tempting": sum(t for _, t in v)}
        for k, v in by.items()
    }
    worst = min(steps, key=lambda k: (steps[k]["lenient"], k))
    return {
        "steps": steps,
        "step_mean": sum(v["lenient"] for v in steps.values()) / len(steps),
        "worst_step": {"step": worst, **steps[worst]},
        "wrong": sum(round(v["n"] * (1 - v["lenient"])) for v in steps.values()),
        "tempting": sum(v["tempting"] for v in steps.values()),
    }


def add_to_card(results: dict, folder: Path) -> None:
    """Add the rows of ``folder``'s model (``models/NAME``: ``...+NAME``) to its card, one per
    group, with the prompt layout and decoding the report was measured with."""
    from shopfloor.finetune.card import add_evaluation

    how = (
        f"history_from {results.get('history_from')}, sop_calls {results.get('sop_calls')}, "
        f"latest_event {results.get('latest_event', False)}, "
        f"latest_plant_event {results.get('latest_plant_event', False)}, "
        f"command_branches {results.get('command_branches')}"
    )
    for group, by_model in results["groups"].items():
        for model, reports in by_model.items():
            if not model.endswith("+" + folder.name):
                continue
            cases = [c for rep in reports for c in rep["cases"]]
            merged = {"model": model, "dataset": f"held-out group {group} ({how})", **summarize(cases), "cases": cases}
            selection = {"dataset": f"group {group} ({how})", "split": None, "tags": {}, "grammar": True}
            add_evaluation(folder, [merged], selection)
    print(f"added to {folder / 'card.md'}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-m", "--model", action="append", default=[])
    ap.add_argument("--heldout", type=Path, default=ROOT / "datasets" / "heldout")
    ap.add_argument("--dev", type=Path, default=ROOT.parent / "shared" / "benchmarks" / "paper_dev.jsonl")
    ap.add_argument("--group", action="append", help="only these groups (repeatable)")
    ap.add_argument("--other-limit", type=int, default=12, help="cases not on an edited step, per lab_* dataset")
    ap.add_argument("--edited-limit", type=int, default=40, help="cases on an edited step, per lab_* dataset")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    ap.add_argument(
        "--card", type=Path, action="append", default=[], help="a model folder (models/NAME): add its rows to its card"
    )
    ap.add_argument(
        "--history-from",
        choices=("all", "task"),
        help="every operator's history_from, whatever its plant file says (the prompt's events from the newest task on)",
    )
    ap.add_argument(
        "--sop-calls",
        action="store_true",
        help="every operator's prompt shows each SOP step's call after its text (agent option sop_calls)",
    )
    ap.add_argument(
        "--latest-event",
        action="store_true",
        help="every operator's prompt names the newest event again after the log (agent option latest_event)",
    )
    ap.add_argument(
        "--latest-plant-event",
        action="store_true",
        help="every operator's prompt names the newest plant event since its last call (agent option latest_plant_event)",
    )
    ap.add_argument(
        "--select",
        type=Path,
        action="append",
        default=[],
        help="also the selection groups: the test split of every dataset in this folder of training "
        "datasets (group select) and --select-lab-limit cases of the lab's validation split (select_lab); "
        "choose between models on these, then report the held-out groups",
    )
    ap.add_argument("--select-lab-limit", type=int, default=30)
    ap.add_argument(
        "--report",
        type=Path,
        help="a --json report written before: add its rows to the --card folders, evaluate nothing",
    )
    args = ap.parse_args(argv)
    if args.report:
        saved = json.loads(args.report.read_text(encoding="utf-8"))
        for folder in args.card:
            add_to_card(saved, folder)
        return 0
    if not args.model:
        ap.error("-m/--model is required (or --report with --card)")
    rows = selections(args.heldout, args.dev, args.other_limit, args.edited_limit, args.seed)
    if args.select:
        rows += selection_rows(args.select, args.select_lab_limit, args.seed)
    override: dict = {"history_from": args.history_from} if args.history_from else {}
    if args.sop_calls:
        override["sop_calls"] = True
    if args.latest_event:
        override["latest_event"] = True
    if args.latest_plant_event:
        override["latest_plant_event"] = True
    if override:
        for plant in {id(r["plant"]): r["plant"].plant for r in rows}.values():
            plant.set_operator_options(**override)
    results: dict = {"models": args.model, "load_avg_start": os.getloadavg(), "groups": {}}
    results["history_from"] = args.history_from or "as the plant files say"
    results["sop_calls"] = args.sop_calls
    results["latest_event"] = args.latest_event
    results["latest_plant_event"] = args.latest_plant_event
    results["command_branches"] = LocalSettings.from_env().command_branches
    if args.group:
        rows = [r for r in rows if r["group"] in args.group]
    for model in args.model:
        t0 = time.perf_counter()
        for r in rows:
            lp = r["plant"]
            if model == "sop-program":  # the SOP program of each case's own plant file
                answerer = sop_program_answerer(lp)
            else:
                resolved = lp.plant.resolve_model(model)
                answerer = model_answerer(lp, backend_for(resolved), resolved, grammar=True)
            report = evaluate(lp, r["cases"], answerer, model, r["dataset"], progress=True)
            g = results["groups"].setdefault(r["group"], {}).setdefault(model, [])
            g.append(report)
        if model.startswith("local/"):
            lm = local_model(model.split("/", 1)[1])
            results.setdefault("branch_stats", {})[model] = dict(lm.branch_stats)
            print(f"{model}: command branching {lm.branch_stats}")
            lm.unload()
        results.setdefault("wall_s", {})[model] = round(time.perf_counter() - t0, 1)
    results["load_avg_end"] = os.getloadavg()
    summary: dict = {}
    edited_rows: dict = {}
    print(f"{'group':<14}{'model':<34}{'all':>18}{'sop':>18}{'unexpected':>18}{'edited steps':>18}")
    for group, by_model in results["groups"].items():
        for model, reports in by_model.items():
            cases = [c for rep in reports for c in rep["cases"]]
            s = summarize(cases)
            edited = []
            for rep, sel in zip(reports, [x for x in rows if x["group"] == group], strict=True):
                ids = {c.id for c in sel["cases"] if c.tags.get("edited_step") == "yes"}
                edited += [c for c in rep["cases"] if c["id"] in ids]
            s["edited_step"] = summarize(edited)["overall"] if edited else None
            s.update(per_step(reports, [x for x in rows if x["group"] == group]))
            edited_rows.setdefault(group, {})[model] = edited
            summary.setdefault(group, {})[model] = s

            def cell(b):
                return f"{b['strict']:.1%}/{b['lenient']:.1%} ({b['n']})" if b and b.get("n") else "-"

            print(
                f"{group:<14}{model[-32:]:<34}{cell(s['overall']):>18}{cell(s['sop']):>18}"
                f"{cell(s['unexpected']):>18}{cell(s['edited_step']):>18}"
            )
    for group, by_model in summary.items():
        for model, s in by_model.items():
            if s.get("steps"):
                low = [f"{k} {v['lenient']:.0%}" for k, v in sorted(s["steps"].items()) if v["lenient"] < 0.5]
                print(
                    f"steps {group} {model[-32:]}: {len(s['steps'])} steps, mean {s['step_mean']:.1%}, "
                    f"worst {s['worst_step']['lenient']:.0%} ({s['worst_step']['step']}); "
                    f"{s['tempting']} of {s['wrong']} wrong answers a confusable step's call; "
                    f"under 50%: {', '.join(low) or '-'}"
                )
    results["summary"] = summary
    for folder in args.card:
        add_to_card(results, folder)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=2, ensure_ascii=False, default=str) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
