"""Variants of given plants with only one kind of edit, each labelled by the SOP teacher on
the twin, their cases on an edited SOP step tagged ``edited_step=yes`` (issue #17).

    .venv/bin/python scripts/edit_variants.py PLANT_DIR... --kind retime --out DIR \
        [--variants 1] [--scenarios 24] [--seed 0] [--edited-only]

Each PLANT_DIR holds a ``plant.yaml`` (and its ``generator.yaml`` when it is a generated
plant; a spec is derived otherwise); a plant file may be given instead of its folder.
Writes ``DIR/plants/<variant>/`` and the dataset ``DIR/<variant>/``, and ``DIR/groups.json``
(what was made, the edits of each variant, its cases on edited steps).

Two uses. Training data that teaches the model to read the number or the order its SOP
states on a plant it has already seen with another (``--edited-only`` keeps just the cases
on an edited step). And a selection group that mirrors the held-out lab edits on plants
the model was trained on unedited: ``benchmarks/generalist_eval.py --heldout PARENT
--group NAME`` (with DIR = PARENT/NAME) reports its edited steps apart, as it does for the
lab's, so a model that answers the trained plant's remembered run time shows there
without looking at the held-out groups.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from generalist_data import PLANTS, _label, _tag_edited_steps, _variant  # noqa: E402

from shopfloor.dataset.model import read_dataset, write_dataset  # noqa: E402
from shopfloor.dataset.variants import KINDS, load_mutator  # noqa: E402


def _plant_file(p: Path) -> Path:
    f = p / "plant.yaml" if p.is_dir() else p
    if not f.is_file():
        raise SystemExit(f"edit_variants: no plant file at {p}")
    return f


def _keep_edited(dataset: Path) -> int:
    """Drop every case not on an edited step (suites left empty go too); the count kept."""
    manifest, suites = read_dataset(dataset)
    kept = {n: [c for c in cs if c.tags.get("edited_step") == "yes"] for n, cs in suites.items()}
    kept = {n: cs for n, cs in kept.items() if cs}
    assert manifest is not None
    write_dataset(dataset, kept, manifest)
    return sum(len(cs) for cs in kept.values())


def _count(dataset: Path) -> int:
    return sum(len(cs) for cs in read_dataset(dataset)[1].values())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("plants", nargs="+", type=Path, help="plant folders (plant.yaml [+ generator.yaml]) or files")
    ap.add_argument("--kind", choices=KINDS, default="retime", help="the only kind of edit the variants get")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--variants", type=int, default=1, help="variants per plant")
    ap.add_argument("--scenarios", type=int, default=24, help="scenarios per variant")
    ap.add_argument("--mutator", type=Path, default=PLANTS / "mutators" / "default.yaml")
    ap.add_argument("--edited-only", action="store_true", help="keep only the cases on an edited step")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    out = args.out.resolve()
    mutator = load_mutator(args.mutator)
    others = tuple(k for k in KINDS if k != args.kind)
    made: list[dict] = []
    for i, given in enumerate(args.plants):
        pf = _plant_file(given)
        spec = pf.parent / "generator.yaml"
        for k in range(args.variants):
            seed = args.seed + 100 * i + k
            try:
                v, vpf = _variant(pf, spec if spec.is_file() else None, mutator, seed, others, out / "plants")
            except (RuntimeError, ValueError) as exc:  # no step this kind of edit applies to
                print(f"  no {args.kind} variant of {pf}: {exc}", file=sys.stderr)
                continue
            visited: list = []
            vspec = vpf.parent / "generator.yaml"
            row = _label(vpf, vspec if vspec.is_file() else None, out / v.name, args.scenarios, seed, visited)
            row.update(_tag_edited_steps(out / v.name, pf, vpf, visited))
            row["edits"] = [str(op) for op in v.ops]
            # Counted again: tagging puts back the balanced-away cases on edited steps.
            row["cases"] = _keep_edited(out / v.name) if args.edited_only else _count(out / v.name)
            made.append(row)
            print(
                f"{v.name}: {row['cases']} cases, {row['cases_on_edited_steps']} on edited steps ({row['seconds']} s)",
                file=sys.stderr,
                flush=True,
            )
    (out / "groups.json").write_text(json.dumps({"kind": args.kind, "variants": made}, indent=2) + "\n")
    print(f"{len(made)} variants, {sum(r['cases'] for r in made)} cases", file=sys.stderr)
    return 0 if made else 1


if __name__ == "__main__":
    raise SystemExit(main())
