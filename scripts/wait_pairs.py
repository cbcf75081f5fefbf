"""Act-or-wait pairs: a step's decision and the same point just before its event (issue #17).

    .venv/bin/python scripts/wait_pairs.py DATASET... --out OUT [--pairs 3] [--seed 0]

Every miss that training on one family costs another family has one shape: the model answers
"act" where the event the step waits for is not in the log yet (a job just arrived, no sensor
event), or "wait" where it is (the sensor event came, then the task). One answer can be learned
for both only where the data shows one side. This writes both sides, on the same plant, from
the train split (the contrasts of :mod:`shopfloor.dataset.pairs`):

- **act**: an SOP case whose expected call answers a plant event (a sensor, not the outcome of
  a call), the newest event of its log;
- **wait**: the same log cut just before that event, labelled by the plant's SOP program (the
  teacher that labels every case on the twin), where the program waits;
- **early**, where the event came right after the module's task: the same log with the event
  before the task (an object delivered before the manager assigns its task, as the twin
  produces on the lab), where the program gives the act case's call there too.

``--at-task`` keeps only the pairs that have an early case: the event came right after the task,
so the wait case is the first decision of a job. ``--no-early`` writes the act and wait cases
only (the pairs are chosen as before; their early case is left out). Up to ``--pairs`` pairs
are kept per dataset (seeded), each case tagged ``contrast=act|wait|early`` and ``pair=<act
case id>``, and written as ``OUT/<dataset>/`` (train split only, the manifest naming the source
plant file), then ``OUT/pairs.json`` with the counts. Pass the folders to ``shopfloor finetune
-d OUT/<dataset>``. ``benchmarks/trigger_probe.py`` scores the same contrasts under a model.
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
    dataset_plant_file,
    read_dataset,
    split_of,
    write_dataset,
)
from shopfloor.dataset.pairs import contrasts  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402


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
        train = [c for name, cs in sorted(suites.items()) if split_of(name) == "train" for c in cs]
        counter: list[int] = []
        pairs = [
            x.cases(early=not args.no_early)
            for x in contrasts(train, loaded, counter)
            if not (args.at_task and x.early is None)
        ]
        candidates = counter[0]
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
