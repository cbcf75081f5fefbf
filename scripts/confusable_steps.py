"""Decision points on confusable SOP steps, labelled by the SOP teacher on the twin, tagged per
step (issue #17).

    .venv/bin/python scripts/confusable_steps.py PLANT... --out DIR \
        [--scenarios 24] [--per-step 4] [--split test] [--seed 0]

Two steps of a module are *confusable* when they call the same function with other
arguments (``samefn``: the storage station's C1 runs for 13 s at the infeed, 8 s after the
RFID check and 2 s at the outlet) or answer the same event with another call (``samewhen``:
BG51 at the holder queries the inventory in the export procedure, verifies the import in
the import procedure). A model that has learnt one of the two answers the other one's call
there, and the average over a plant's cases hides it: the step is a few cases among
hundreds. Here every step gets the same number of cases.

Each PLANT (a ``plant.yaml`` or its folder, with its ``generator.yaml`` when it is a
generated plant; a spec is derived otherwise) gets ``--scenarios`` fresh scenarios from the
SOP teacher on the twin; every decision point before balancing whose SOP step is
confusable is a candidate, and up to ``--per-step`` of them per step are kept (seeded). The
step is the one the plant's SOP program takes there, so the expected call is the teacher's.
Cases are tagged ``step=<procedure>:<index>``, ``step_call=<the step's do template>``,
``tempting=<the confusable steps' do templates>`` and ``confusable=samefn|samewhen|both``.
Writes ``DIR/<plant>/`` (suites of the chosen ``--split``: test for a selection group,
train for training data) and ``DIR/steps.json`` (the confusable steps of each plant and the
cases kept per step).

A selection group: ``benchmarks/generalist_eval.py --heldout PARENT --group NAME`` (DIR =
PARENT/NAME) reports each step apart and the worst one. Training data: ``--split train``,
then ``shopfloor finetune -d DIR/<plant>``.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from generalist_data import _label  # noqa: E402

from shopfloor.calls import calls_equal  # noqa: E402
from shopfloor.dataset.derive import derive_spec, spec_to_yaml  # noqa: E402
from shopfloor.dataset.model import Manifest, TestCase, read_dataset, split_of, write_dataset  # noqa: E402
from shopfloor.plant.loader import LoadedPlant, load_plant  # noqa: E402
from shopfloor.sop import SopProgram  # noqa: E402


@dataclass(frozen=True)
class Step:
    module: str
    key: str  # <procedure>:<index>
    when: str | None
    do: str

    @property
    def function(self) -> str:
        return self.do.split("(", 1)[0].strip()


def _plant_file(p: Path) -> Path:
    f = p / "plant.yaml" if p.is_dir() else p
    if not f.is_file():
        raise SystemExit(f"confusable_steps: no plant file at {p}")
    return f


def confusable_steps(loaded: LoadedPlant) -> dict[tuple[str, str], tuple[Step, list[Step], str]]:
    """(module, step key) → (the step, its confusable steps, samefn|samewhen|both), for every
    step with a call that another step of the module could be mistaken for."""
    out: dict[tuple[str, str], tuple[Step, list[Step], str]] = {}
    for mid, module in loaded.plant.modules.items():
        # One entry per (event, call): the same step in two procedures is one step here.
        unique: dict[tuple[str | None, str], Step] = {}
        for proc in module.sop:
            for i, st in enumerate(proc.steps):
                if st.do:
                    do = " ".join(st.do.split())
                    unique.setdefault((st.when, do), Step(mid, f"{proc.name}:{i}", st.when, do))
        steps = list(unique.values())
        for s in steps:
            kinds: set[str] = set()
            others: list[Step] = []
            for o in steps:
                if o.do == s.do:
                    continue
                fn = o.function == s.function
                when = s.when is not None and o.when == s.when
                if (fn or when) and o.do not in [x.do for x in others]:
                    others.append(o)
                    kinds |= {"samefn"} if fn else set()
                    kinds |= {"samewhen"} if when else set()
            if others:
                kind = "both" if len(kinds) == 2 else next(iter(kinds))
                out[(mid, s.key)] = (s, others, kind)
    return out


def _step_key(loaded: LoadedPlant, module: str, step) -> str | None:
    """The key of the first step with this step's event and call (see confusable_steps)."""
    do = " ".join((step.do or "").split())
    for proc in loaded.plant.modules[module].sop:
        for i, st in enumerate(proc.steps):
            if st.when == step.when and " ".join((st.do or "").split()) == do:
                return f"{proc.name}:{i}"
    return None


def pick_cases(
    loaded: LoadedPlant, visited: list[TestCase], per_step: int, rng: random.Random
) -> tuple[list[TestCase], dict[str, dict]]:
    """Up to ``per_step`` visited SOP cases per confusable step, tagged; and the count per step."""
    table = confusable_steps(loaded)
    programs: dict[str, SopProgram] = {}
    by_step: dict[tuple[str, str], list[TestCase]] = {k: [] for k in table}
    fns = {mid: {f.name: f for f in m.functions} for mid, m in loaded.plant.modules.items()}
    for c in visited:
        if c.type != "sop":
            continue
        mid = c.point.module
        prog = programs.setdefault(mid, SopProgram(loaded, mid))
        ans = prog.decide(c.point.events)
        if ans.step is None or ans.call is None or not calls_equal(ans.call, c.expected, fns[mid]):
            continue  # not an SOP step's call (should not happen on teacher-labelled cases)
        key = _step_key(loaded, mid, ans.step)
        if key is not None and (mid, key) in by_step:
            by_step[(mid, key)].append(c)
    kept: list[TestCase] = []
    counts: dict[str, dict] = {}
    for (mid, key), cases in sorted(by_step.items()):
        step, others, kind = table[(mid, key)]
        # One case per scenario first, so the kept ones come from as many scenarios as there are.
        rng.shuffle(cases)
        rank: dict[str, int] = {}
        order = []
        for c in cases:
            scenario = c.tags.get("scenario", "")
            order.append((rank.get(scenario, 0), len(order), c))
            rank[scenario] = rank.get(scenario, 0) + 1
        chosen = [c for _, _, c in sorted(order, key=lambda x: x[:2])][:per_step]
        tempting = " | ".join(o.do for o in others)
        for c in chosen:
            c.tags.update({"step": f"{mid}/{key}", "step_call": step.do, "tempting": tempting, "confusable": kind})
        kept += chosen
        counts[f"{mid}/{key}"] = {
            "do": step.do,
            "confusable": kind,
            "tempting": [o.do for o in others],
            "candidates": len(cases),
            "kept": len(chosen),
        }
    return kept, counts


def _suite_name(scenario: str, split: str) -> str:
    n = 0
    while split_of(f"{scenario}-c{n}") != split:
        n += 1
    return f"{scenario}-c{n}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("plants", nargs="+", type=Path, help="plant folders (plant.yaml [+ generator.yaml]) or files")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--scenarios", type=int, default=24, help="fresh scenarios per plant")
    ap.add_argument("--per-step", type=int, default=4, help="cases kept per confusable step")
    ap.add_argument("--split", choices=("train", "validation", "test"), default="test")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    out = args.out.resolve()
    rng = random.Random(args.seed)
    report: dict = {"split": args.split, "per_step": args.per_step, "plants": {}}
    total = 0
    for i, given in enumerate(args.plants):
        pf = _plant_file(given)
        spec = pf.parent / "generator.yaml"
        loaded = load_plant(pf)
        if not confusable_steps(loaded):
            print(f"{pf}: no confusable steps, skipped", file=sys.stderr)
            continue
        visited: list[TestCase] = []
        with tempfile.TemporaryDirectory() as tmp:
            if not spec.is_file():  # derived into the scratch folder: never written beside a plant of plants/
                spec = Path(tmp) / "generator.yaml"
                spec.write_text(spec_to_yaml(derive_spec(loaded)), encoding="utf-8")
            row = _label(pf, spec, Path(tmp) / "ds", args.scenarios, args.seed + i, visited)
            manifest, _ = read_dataset(Path(tmp) / "ds")
        kept, counts = pick_cases(loaded, visited, args.per_step, rng)
        name = loaded.plant.name
        while name in report["plants"]:
            name += "_"
        target = out / name
        suites: dict[str, list[TestCase]] = {}
        for c in sorted(kept, key=lambda c: c.id):
            suites.setdefault(_suite_name(c.tags.get("scenario", "case"), args.split), []).append(c)
        assert manifest is not None
        m = Manifest(
            plant=manifest.plant,
            plant_digest=manifest.plant_digest,
            plant_file=os.path.relpath(pf.resolve(), target.resolve()),
            generator="confusable-steps",
            seed=args.seed + i,
            params={"source": str(pf), "scenarios": args.scenarios, "per_step": args.per_step, "split": args.split},
        )
        write_dataset(target, suites, m)
        report["plants"][name] = {"plant_file": str(pf), "cases": len(kept), "seconds": row["seconds"], "steps": counts}
        total += len(kept)
        short = sum(1 for v in counts.values() if v["kept"] < args.per_step)
        print(
            f"{name}: {len(kept)} cases on {len(counts)} confusable steps ({short} with fewer than {args.per_step})",
            file=sys.stderr,
            flush=True,
        )
    out.mkdir(parents=True, exist_ok=True)
    (out / "steps.json").write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    print(f"{len(report['plants'])} plants, {total} cases", file=sys.stderr)
    return 0 if total else 1


if __name__ == "__main__":
    raise SystemExit(main())
