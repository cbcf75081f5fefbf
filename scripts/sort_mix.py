"""A training mix of task-conditional decisions from generated ``sort`` plants (issue #17).

    .venv/bin/python scripts/sort_mix.py DATA --out OUT [--divert 80] [--pass 60] [--after-divert 999] [--other 0.5]

``DATA`` is a ``scripts/generalist_data.py --only train --families sort`` output. Each of its
plants has one step whose call depends on the order (``fn('{{ 'D' if task.criterion ... else
'P' }}')``): the switch is set to the divert value when the tag names the condition the job
rejects, else to the pass value. Every train-split case is sorted into:

- ``divert``: the expected call sets the divert value;
- ``pass``: it sets the pass value and no earlier call of that function is in the history;
- ``after_divert``: it sets the pass value right after the function set the divert value for
  an earlier object: the history's last call pulls the model toward repeating it
  (benchmarks/choice_probe.py), so these are the hard ones;
- ``other``: every other decision of the plant.

It keeps up to ``--divert`` / ``--pass`` / ``--after-divert`` of the first three over all
plants (spread evenly: plants take turns) and ``--other`` cases of the rest per plant (a
fraction is a chance), and writes ``OUT/<plant>/`` datasets (train split only, manifests
naming the plant file, each case tagged ``conditional=divert|pass|after_divert|no``), then
``OUT/mix.json`` with the counts. Pass the folders to ``shopfloor finetune -d OUT/<plant>``.

``--history-from task`` writes a copy of each plant file as ``OUT/<plant>/plant.yaml`` whose
operators set ``history_from: task`` (the prompt's events start at the module's newest task, as
``plants/sorter.yaml`` does), and the manifest names that copy: the training prompts then show
each object's decision without the previous object's.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.dataset.model import dataset_plant_file, read_dataset, split_of, write_dataset  # noqa: E402

#: ``fn('{{ 'divert' if <match> else 'pass' }}')``: the task-conditional step of a sort plant.
_CONDITIONAL = re.compile(r"^(\w+)\('\{\{\s*'([^']+)'\s+if\s+.*task\.criterion.*\belse\s+'([^']+)'\s*\}\}'\)$")
_CALL = re.compile(r"^(\w+)\('([^']*)'")


def conditional_step(plant_file: Path) -> tuple[str, str, str] | None:
    """(function, divert value, pass value) of the plant's task-conditional step, if any."""
    data = yaml.safe_load(Path(plant_file).read_text(encoding="utf-8"))
    for module in (data.get("modules") or {}).values():
        for sop in module.get("sop") or []:
            for step in sop.get("steps") or []:
                m = _CONDITIONAL.match(" ".join(str(step.get("do", "")).split()))
                if m:
                    return m[1], m[2], m[3]
    return None


def kind_of(case, fn: str, divert: str, passed: str) -> str:
    m = _CALL.match(case.expected)
    if not m or m[1] != fn:
        return "other"
    if m[2] == divert:
        return "divert"
    if m[2] != passed:
        return "other"
    earlier = [c[2] for e in case.point.history if (c := _CALL.match(str(e.data.get("call") or ""))) and c[1] == fn]
    return "after_divert" if earlier and earlier[-1] == divert else "pass"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("data", type=Path, help="a generalist_data.py --only train output (its train/ folder or above)")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--divert", type=int, default=80, help="divert decisions over all plants")
    ap.add_argument("--pass", dest="passed", type=int, default=60, help="pass decisions (none earlier) over all plants")
    ap.add_argument("--after-divert", type=int, default=10**6, help="pass decisions right after a divert")
    ap.add_argument("--other", type=float, default=0.5, help="other decisions per plant (a fraction is a chance)")
    ap.add_argument(
        "--history-from",
        choices=("all", "task"),
        default=None,
        help="set history_from on every operator of a copy of each plant file (default: the plant's own)",
    )
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    root = args.data / "train" if (args.data / "train").is_dir() else args.data
    pools: dict[str, dict[str, list]] = {}
    kept_other: dict[str, list] = {}
    sources: dict[str, tuple] = {}
    for d in sorted(p for p in root.iterdir() if (p / "manifest.json").is_file()):
        manifest, suites = read_dataset(d)
        plant_file = dataset_plant_file(d, manifest)
        step = conditional_step(plant_file) if plant_file else None
        if step is None:
            print(f"{d.name}: no task-conditional step, skipped", file=sys.stderr)
            continue
        by_kind: dict[str, list] = {"divert": [], "pass": [], "after_divert": [], "other": []}
        for name, cases in suites.items():
            if split_of(name) != "train":
                continue
            for c in cases:
                k = kind_of(c, *step)
                c.tags["conditional"] = k if k != "other" else "no"
                c.tags["scenario"] = c.tags.get("scenario", name)
                by_kind[k].append(c)
        for cases in by_kind.values():
            rng.shuffle(cases)
        n_other = int(args.other) + (rng.random() < args.other - int(args.other))
        kept_other[d.name] = by_kind.pop("other")[:n_other]
        pools[d.name] = by_kind
        sources[d.name] = (manifest, plant_file)
    picked: dict[str, list] = {name: list(o) for name, o in kept_other.items()}
    totals = {"divert": 0, "pass": 0, "after_divert": 0, "other": sum(map(len, kept_other.values()))}
    caps = {"divert": args.divert, "pass": args.passed, "after_divert": args.after_divert}
    for kind, cap in caps.items():
        order = list(pools)
        rng.shuffle(order)
        while totals[kind] < cap and any(pools[n][kind] for n in order):
            for n in order:
                if totals[kind] < cap and pools[n][kind]:
                    picked[n].append(pools[n][kind].pop())
                    totals[kind] += 1
    args.out.mkdir(parents=True, exist_ok=True)
    # One suite whose name hashes to the train split, so finetune trains on every case.
    suite = next(f"mix{i}" for i in range(1000) if split_of(f"mix{i}") == "train")
    written = 0
    for name, cases in picked.items():
        if not cases:
            continue
        manifest, plant_file = sources[name]
        target = args.out / name
        target.mkdir(parents=True, exist_ok=True)
        if args.history_from:
            plant_file = with_history_from(Path(plant_file), target / "plant.yaml", args.history_from)
        shown = os.path.relpath(Path(plant_file).resolve(), target.resolve())
        manifest = manifest.model_copy(
            update={"plant_file": shown, "params": {**manifest.params, "sort_mix": vars_of(args)}}
        )
        write_dataset(target, {suite: cases}, manifest)
        written += 1
    report = {"plants": written, "examples": sum(totals.values()), **totals, "args": vars_of(args)}
    (args.out / "mix.json").write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    print(json.dumps(report))
    return 0


def with_history_from(plant_file: Path, out: Path, history_from: str) -> Path:
    """Write ``plant_file`` to ``out`` with ``history_from`` set on every operator; checked by loading it."""
    from shopfloor.plant.loader import load_plant

    data = yaml.safe_load(plant_file.read_text(encoding="utf-8"))
    operators = [a for a in (data.get("agents") or {}).values() if isinstance(a, dict) and a.get("role") == "operator"]
    if not operators:
        raise SystemExit(f"{plant_file}: no operator agent to set history_from on")
    for agent in operators:
        agent["history_from"] = history_from
    meta = data.get("plant") or {}
    if isinstance(meta.get("prompts"), str) and not Path(meta["prompts"]).is_absolute():
        # a path relative to the plant file: the same folder, seen from the copy
        meta["prompts"] = os.path.relpath((plant_file.parent / meta["prompts"]).resolve(), out.parent.resolve())
    out.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True), encoding="utf-8")
    load_plant(out)
    return out


def vars_of(args) -> dict:
    return {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()}


if __name__ == "__main__":
    raise SystemExit(main())
