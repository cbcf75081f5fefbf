"""Act-or-wait pairs: a step's decision and the same point just before its event (issue #17).

    .venv/bin/python scripts/wait_pairs.py DATASET... --out OUT [--pairs 3] [--seed 0]

Every miss that training on one family costs another family has one shape: the model answers
"act" where the event the step waits for is not in the log yet (a job just arrived, no sensor
event), or "wait" where it is (the sensor event came, then the task). One answer can be learned
for both only where the data shows one side. This writes both sides, on the same plant:

- **act**: a train-split SOP case whose expected call answers a plant event (a sensor, not the
  outcome of a call: no ``request_id``), the newest event of its log;
- **wait**: the same log cut just before that event, labelled by the plant's SOP program
  (:class:`shopfloor.sop.SopProgram`, the teacher that labels every case on the twin); kept only
  where the program says to wait (the module's idle function), and where the cut log does not
  end with a call line (the runner decides on what follows a call, not on the call itself);
- **early**, where the event came right after the module's task: the same log with the event
  before the task (an object delivered before the manager assigns its task, as the twin
  produces on the lab), kept where the SOP program gives the act case's call there too.

``--at-task`` keeps only the pairs that have an early case: the event came right after the task,
so the wait case is the first decision of a job. ``--no-early`` writes the act and wait cases
only (the pairs are chosen as before; their early case is left out). Up to ``--pairs`` pairs are kept per dataset (seeded), each case tagged
``contrast=act|wait|early`` and ``pair=<act case id>``, and written as ``OUT/<dataset>/`` (train split only, the manifest naming
the source plant file), then ``OUT/pairs.json`` with the counts. Pass the folders to
``shopfloor finetune -d OUT/<dataset>``.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.dataset.model import (  # noqa: E402
    Manifest,
    TestCase,
    TestPoint,
    dataset_plant_file,
    read_dataset,
    split_new_events,
    split_of,
    write_dataset,
)
from shopfloor.plant.loader import load_plant  # noqa: E402
from shopfloor.sop import SopProgram  # noqa: E402


def trigger_index(case: TestCase) -> int | None:
    """Index in the case's log of the plant event its decision answers: the newest event, if it
    is a plant event (source System, level control, not the outcome of a call)."""
    events = case.point.events
    last = events[-1]
    if last.source != "System" or last.level != "control" or (last.data or {}).get("request_id"):
        return None
    return len(events) - 1


def _twin(case: TestCase, events: list, module, contrast: str, expected: str, reason: str) -> TestCase:
    """The case ``case`` paired with: ``events`` as a decision point, with its label."""
    history, new = split_new_events(events, module)
    point = TestPoint(module=case.point.module, agent=case.point.agent, history=history, new=new)
    tags = dict(case.tags, contrast=contrast, pair=case.id)
    return TestCase(id=f"{case.id}-{contrast}", point=point, expected=expected, reason=reason, type="sop", tags=tags)


def wait_twin(case: TestCase, program: SopProgram, module) -> TestCase | None:
    """The point just before the case's trigger event, if the SOP program waits there."""
    i = trigger_index(case)
    if i is None or i < 1:
        return None
    cut = case.point.events[:i]
    if any(r.id == cut[-1].rule for r in module.call_rules()):
        return None
    answer = program.decide(cut)
    if answer.call is not None and answer.call != module.idle_call():
        return None
    return _twin(case, cut, module, "wait", module.idle_call(), answer.reason)


def early_twin(case: TestCase, program: SopProgram, module) -> TestCase | None:
    """The case with its trigger event moved before the task events it directly follows, if
    the SOP program answers it with the same call."""
    i = trigger_index(case)
    events = case.point.events
    if i is None:
        return None
    # The task block the event follows: its planning events (assigned, received) share one time.
    j = i
    while j > 0 and events[j - 1].level == "planning" and events[j - 1].t == events[i - 1].t:
        j -= 1
    if j == i:
        return None
    trigger = events[i].model_copy(update={"t": events[j].t})
    moved = events[:j] + [trigger] + events[j:i]
    answer = program.decide(moved)
    if answer.call != case.expected:
        return None
    return _twin(case, moved, module, "early", case.expected, answer.reason)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("datasets", type=Path, nargs="+")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--pairs", type=int, default=3, help="pairs kept per dataset")
    ap.add_argument(
        "--at-task",
        action="store_true",
        help="only pairs whose event came right after the module's task (the first decision of a job)",
    )
    ap.add_argument(
        "--no-early",
        action="store_true",
        help="write only the act and wait cases (the early case of a pair is left out)",
    )
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    totals: dict[str, dict[str, int]] = {}
    for d in args.datasets:
        manifest, suites = read_dataset(d)
        plant_file = dataset_plant_file(d, manifest)
        if manifest is None or plant_file is None:
            print(f"{d}: no manifest or plant file, skipped", file=sys.stderr)
            continue
        loaded = load_plant(plant_file)
        programs: dict[str, SopProgram] = {}
        pairs: list[list[TestCase]] = []
        candidates = 0
        for name, cases in sorted(suites.items()):
            if split_of(name) != "train":
                continue
            for c in cases:
                module = loaded.plant.modules[c.point.module]
                if c.type != "sop" or c.expected == module.idle_call() or trigger_index(c) is None:
                    continue
                candidates += 1
                program = programs.setdefault(c.point.module, SopProgram(loaded, c.point.module))
                twin = wait_twin(c, program, module)
                if twin is not None:
                    act = c.model_copy(update={"tags": dict(c.tags, contrast="act", pair=c.id)})
                    early = early_twin(c, program, module)
                    if args.at_task and early is None:
                        continue
                    pairs.append([act, twin] + ([early] if early is not None and not args.no_early else []))
        rng.shuffle(pairs)
        kept = pairs[: args.pairs]
        totals[d.name] = {
            "act_candidates": candidates,
            "pairs": len(pairs),
            "kept": len(kept),
            "early": sum(len(p) == 3 for p in kept),
        }
        if not kept:
            continue
        out = args.out / d.name
        by_suite: dict[str, list[TestCase]] = {}
        for group in kept:
            by_suite.setdefault(group[0].tags.get("scenario", "pairs"), []).extend(group)
        # Suite names that split_of puts in train, so finetune trains on every kept pair.
        named = {}
        for suite, cases in sorted(by_suite.items()):
            n = 0
            while split_of(f"{suite}-p{n}") != "train":
                n += 1
            named[f"{suite}-p{n}"] = cases
        m = Manifest(
            plant=manifest.plant,
            plant_digest=manifest.plant_digest,
            plant_file=os.path.relpath(plant_file.resolve(), out.resolve()),
            generator="wait-pairs",
            seed=args.seed,
            params={"source": str(d), "pairs": args.pairs, "at_task": args.at_task, "no_early": args.no_early},
        )
        write_dataset(out, named, m)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "pairs.json").write_text(json.dumps(totals, indent=2) + "\n", encoding="utf-8")
    print(json.dumps(totals))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
