"""benchmarks/generalist_eval.py's selection groups: cases to choose between models on that were
never trained on (a training plant's test split, the lab's validation split) and are not held out."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from shopfloor.dataset.model import read_dataset, split_of

ROOT = Path(__file__).resolve().parents[1]


def load_benchmark():
    spec = importlib.util.spec_from_file_location("generalist_eval", ROOT / "benchmarks" / "generalist_eval.py")
    module = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(module)
    return module


def test_the_selection_groups_hold_only_untrained_cases_of_training_plants():
    bench = load_benchmark()
    train_dir = ROOT / "datasets" / "generalist2" / "train"
    rows = bench.selection_rows([train_dir], lab_limit=7, seed=0)
    select = [r for r in rows if r["group"] == "select"]
    assert select, "the committed training plants have test suites"
    for row in select:
        ds = Path(row["dataset"].removesuffix(" (split test)"))
        assert ds.parent == train_dir
        _, suites = read_dataset(ds)
        split = {c.id: split_of(name) for name, cs in suites.items() for c in cs}
        assert row["cases"] and {split[c.id] for c in row["cases"]} == {"test"}
        assert len(row["cases"]) == sum(v == "test" for v in split.values())
    (lab,) = [r for r in rows if r["group"] == "select_lab"]
    _, suites = read_dataset(ROOT / "datasets" / "lab")
    validation = {c.id for name, cs in suites.items() if split_of(name) == "validation" for c in cs}
    assert len(lab["cases"]) == 7 and {c.id for c in lab["cases"]} <= validation
    # Seeded: the same cases each time; none of the held-out groups' datasets appear.
    again = bench.selection_rows([train_dir], lab_limit=7, seed=0)
    assert [c.id for c in again[-1]["cases"]] == [c.id for c in lab["cases"]]
    assert not any("heldout" in r["dataset"] for r in rows)
