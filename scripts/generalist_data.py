"""Data for the generalist operator (issue #17): plant variants and generated plants, each
labelled by the SOP teacher on the twin, and the held-out groups it is measured on.

    .venv/bin/python scripts/generalist_data.py [--out datasets/generalist] [--heldout datasets/heldout]

Train (``<out>/train/<name>/``, one dataset per plant, its plant in ``<out>/plants/<name>/``):
- variants of the lab with every kind of edit but ``retime`` and ``reorder`` (those kinds
  of edit on the lab are held out), plants/mutators/default.yaml;
- the bottling plant and variants of it (every kind of edit);
- generated plants of the families but the held-out one (shopfloor.dataset.procgen), and
  (``--generated-variants``) variants of them with every kind of edit.
Held out (``<heldout>/<group>/<name>/``), never trained on:
- ``sorter``: plants/sorter.yaml (a derived generator spec);
- ``<family>``: generated plants of the held-out family (default ``divert``);
- ``lab_retime``, ``lab_reorder``: lab variants with only that kind of edit; their cases of
  an edited SOP step are tagged ``edited_step=yes``.
Every dataset's manifest names its plant file (``plant_file``), so ``shopfloor finetune``
and ``shopfloor eval`` render its prompts with that plant. Writes ``<out>/groups.json`` and
``<heldout>/groups.json`` (what was made, with the edits of each variant).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.dataset.derive import derive_spec, spec_to_yaml  # noqa: E402
from shopfloor.dataset.generate import generate, load_spec  # noqa: E402
from shopfloor.dataset.model import read_dataset, write_dataset  # noqa: E402
from shopfloor.dataset.procgen import FAMILIES, generate_plant, write_generated  # noqa: E402
from shopfloor.dataset.variants import KINDS, check_variant, load_mutator, mutate, write_variant  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402

PLANTS = ROOT / "plants"


def _shown(path: Path) -> str:
    """``path`` relative to the repository when it lies inside it (out may be anywhere)."""
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def _label(
    plant_file: Path,
    spec_file: Path | None,
    out: Path,
    scenarios: int,
    seed: int,
    visited: list | None = None,
) -> dict:
    """Generate ``scenarios`` with the SOP teacher into ``out``; the spec derived if none.
    ``visited`` receives every decision point before balancing."""
    loaded = load_plant(plant_file)
    if spec_file is None or not spec_file.is_file():
        # Derived beside the plant when the plant is a generated one, else beside the data's plants.
        base = (
            plant_file.parent
            if plant_file.resolve().parent != PLANTS.resolve()
            else out.parent.parent / "plants" / loaded.plant.name
        )
        base.mkdir(parents=True, exist_ok=True)
        spec_file = base / "generator.yaml"
        spec_file.write_text(spec_to_yaml(derive_spec(loaded)), encoding="utf-8")
    spec = load_spec(spec_file)
    t = time.perf_counter()
    manifest, stats = generate(loaded, spec, out, scenarios, seed=seed, visited=visited)
    return {
        "plant": loaded.plant.name,
        "plant_file": _shown(plant_file),
        "dataset": _shown(out),
        "cases": manifest.counts["total"]["cases"],
        "types": manifest.counts["type"],
        "failed_scenarios": len(stats.failures),
        "seconds": round(time.perf_counter() - t, 1),
    }


def _drop_step_reasons(plant_file: Path) -> int:
    """Remove every SOP step's ``reason:`` template from a plant file (the SOP program then
    gives the step's text as its reason); the number removed."""
    data = yaml.safe_load(plant_file.read_text(encoding="utf-8"))
    n = 0
    for module in (data.get("modules") or {}).values():
        for sop in module.get("sop") or []:
            for step in sop.get("steps") or []:
                if step.pop("reason", None) is not None:
                    n += 1
    if n:
        plant_file.write_text(yaml.safe_dump(data, sort_keys=False, width=120, allow_unicode=True), encoding="utf-8")
    return n


def _steps(loaded) -> set[tuple[str, str]]:
    return {
        (mid, " ".join(step.text.split()))
        for mid, module in loaded.plant.modules.items()
        for proc in module.sop
        for step in proc.steps
        if step.text
    }


def _tag_edited_steps(dataset: Path, source: Path, variant_plant: Path, visited: list) -> dict:
    """Tag each case ``edited_step=yes|no``: yes where its SOP step is one the edit changed.
    Balancing keeps few cases of a rare step, so every decision point on an edited step the
    teacher visited is put back into its scenario's suite (its split stays its suite's)."""
    edited = _steps(load_plant(variant_plant)) - _steps(load_plant(source))

    def on_edited(c) -> bool:
        return c.type == "sop" and (c.point.module, " ".join(c.reason.split())) in edited

    manifest, suites = read_dataset(dataset)
    kept = {(name, c.id) for name, cases in suites.items() for c in cases}
    added = 0
    for c in visited:
        name = c.tags.get("scenario")
        if on_edited(c) and name in suites and (name, c.id) not in kept:
            suites[name].append(c)
            kept.add((name, c.id))
            added += 1
    n = 0
    for cases in suites.values():
        for c in cases:
            hit = on_edited(c)
            c.tags["edited_step"] = "yes" if hit else "no"
            n += hit
    assert manifest is not None
    write_dataset(dataset, suites, manifest)
    return {"edited_steps": len(edited), "cases_on_edited_steps": n, "edited_cases_put_back": added}


def _variant(plant: Path, spec: Path | None, mutator, seed: int, exclude, plants_dir: Path, tries: int = 6):
    """A variant that passes the twin check (seeds seed, seed + 1000, ... until one does)."""
    for k in range(tries):
        v = mutate(plant, spec, mutator, seed + 1000 * k, exclude_kinds=exclude)
        if not v.ops:
            continue
        ok, why = check_variant(v)
        if ok:
            target = plants_dir / v.name
            write_variant(v, target)
            return v, target / "plant.yaml"
        print(f"  {v.name}: rejected by the twin check: {why}", file=sys.stderr)
    raise RuntimeError(f"no valid variant of {plant} from seed {seed}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "datasets" / "generalist")
    ap.add_argument("--heldout", type=Path, default=ROOT / "datasets" / "heldout")
    ap.add_argument("--mutator", type=Path, default=PLANTS / "mutators" / "default.yaml")
    ap.add_argument("--lab-variants", type=int, default=6)
    ap.add_argument("--bottling-variants", type=int, default=4)
    ap.add_argument("--generated", type=int, default=5, help="generated plants per trained family")
    ap.add_argument(
        "--generated-variants",
        type=int,
        default=0,
        help="mutated variants (every kind of edit) of the trained families' generated plants, per family",
    )
    ap.add_argument(
        "--prechecks",
        type=float,
        default=0.0,
        help="chance a trained family's machine gets the verify-then-status chain (reorderable)",
    )
    ap.add_argument(
        "--reorder-variants",
        type=int,
        default=0,
        help="variants of the trained families' generated plants with their step order edited, per family",
    )
    ap.add_argument("--heldout-family", default="divert", choices=sorted(FAMILIES))
    ap.add_argument(
        "--families",
        action="append",
        choices=sorted(FAMILIES),
        help="generate only these trained families (repeatable; default: all but the held-out one)",
    )
    ap.add_argument("--no-bottling", action="store_true", help="leave the bottling plant itself out")
    ap.add_argument(
        "--step-text-reasons",
        action="store_true",
        help="generated plants' SOP steps keep no reason: template (a sort plant's conditional step "
        "is then reasoned with its text, as every step of a plant that declares none)",
    )
    ap.add_argument("--heldout-generated", type=int, default=3)
    ap.add_argument("--heldout-lab-variants", type=int, default=2, help="per held-out kind of edit")
    ap.add_argument("--scenarios", type=int, default=14, help="scenarios per trained plant")
    ap.add_argument("--heldout-scenarios", type=int, default=16)
    ap.add_argument(
        "--heldout-lab-scenarios",
        type=int,
        default=48,
        help="per held-out lab variant (few cases reach an edited step)",
    )
    ap.add_argument("--only", choices=["train", "heldout"], help="make only one side")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    args.out, args.heldout = args.out.resolve(), args.heldout.resolve()
    mutator = load_mutator(args.mutator)
    lab, lab_spec, bottling = PLANTS / "lab.yaml", PLANTS / "generators" / "lab.yaml", PLANTS / "bottling.yaml"
    held_kinds = ("retime", "reorder")
    s = args.seed

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    if args.only in (None, "train"):
        out, plants_dir = args.out, args.out / "plants"
        made: list[dict] = []

        def add(plant_file: Path, spec: Path | None, name: str, **extra) -> None:
            row = _label(plant_file, spec, out / "train" / name, args.scenarios, s + len(made))
            made.append({**row, **extra})
            log(f"train {name}: {row['cases']} cases ({row['seconds']} s)")

        for k in range(args.lab_variants):
            v, pf = _variant(lab, lab_spec, mutator, s + 1 + k, held_kinds, plants_dir)
            add(pf, pf.parent / "generator.yaml", v.name, edits=[str(op) for op in v.ops])
        if not args.no_bottling:
            add(bottling, None, "bottling")
        for k in range(args.bottling_variants):
            v, pf = _variant(bottling, None, mutator, s + 1 + k, (), plants_dir)
            add(pf, None, v.name, edits=[str(op) for op in v.ops])
        for family in sorted(args.families or FAMILIES):
            if family == args.heldout_family:
                continue
            for k in range(args.generated):
                gp = generate_plant(family, s + 1 + k, prechecks=args.prechecks)
                target = plants_dir / f"{family}_{s + 1 + k}"
                pf = write_generated(gp, target)
                if args.step_text_reasons:
                    _drop_step_reasons(pf)
                add(pf, target / "generator.yaml", target.name, family=family)
                if k < args.generated_variants:
                    # Step order and run times edited on plants other than the lab: the
                    # model learns to follow the order it reads, not an order it remembers.
                    v, vpf = _variant(pf, target / "generator.yaml", mutator, s + 1 + k, (), plants_dir)
                    add(vpf, vpf.parent / "generator.yaml", v.name, family=family, edits=[str(op) for op in v.ops])
                if k < args.reorder_variants:
                    only = tuple(x for x in KINDS if x != "reorder")
                    try:
                        v, vpf = _variant(pf, target / "generator.yaml", mutator, s + 501 + k, only, plants_dir)
                    except RuntimeError as exc:  # a plant without a chain that commutes
                        log(f"  no reordered variant of {target.name}: {exc}")
                    else:
                        if any(op.kind == "reorder" for op in v.ops):
                            add(
                                vpf,
                                vpf.parent / "generator.yaml",
                                v.name,
                                family=family,
                                edits=[str(op) for op in v.ops],
                            )
        (out / "groups.json").write_text(
            json.dumps({"kinds_held_out_on_the_lab": list(held_kinds), "train": made}, indent=2) + "\n"
        )
        log(f"train: {sum(r['cases'] for r in made)} cases on {len(made)} plants")

    if args.only in (None, "heldout"):
        out, plants_dir = args.heldout, args.heldout / "plants"
        groups: dict[str, list[dict]] = {}

        def hold(
            group: str, plant_file: Path, spec: Path | None, name: str, n: int | None = None, visited=None, **extra
        ) -> dict:
            seed = s + 500 + len(groups)
            row = _label(plant_file, spec, out / group / name, n or args.heldout_scenarios, seed, visited)
            row.update(extra)
            groups.setdefault(group, []).append(row)
            log(f"heldout {group}/{name}: {row['cases']} cases ({row['seconds']} s)")
            return row

        sorter_dir = plants_dir / "sorter"
        sorter_dir.mkdir(parents=True, exist_ok=True)
        spec_file = sorter_dir / "generator.yaml"
        spec_file.write_text(spec_to_yaml(derive_spec(load_plant(PLANTS / "sorter.yaml"))), encoding="utf-8")
        hold("sorter", PLANTS / "sorter.yaml", spec_file, "sorter", n=3 * args.heldout_scenarios)
        for k in range(args.heldout_generated):
            gp = generate_plant(args.heldout_family, s + 101 + k)
            target = plants_dir / f"{args.heldout_family}_{s + 101 + k}"
            pf = write_generated(gp, target)
            hold(args.heldout_family, pf, target / "generator.yaml", target.name)
        for i, kind in enumerate(held_kinds):
            others = [k for k in KINDS if k != kind]
            for k in range(args.heldout_lab_variants):
                v, pf = _variant(lab, lab_spec, mutator, s + 100 * (i + 1) + k, others, plants_dir)
                visited: list = []
                row = hold(
                    f"lab_{kind}",
                    pf,
                    pf.parent / "generator.yaml",
                    v.name,
                    n=args.heldout_lab_scenarios,
                    visited=visited,
                    edits=[str(op) for op in v.ops],
                )
                row.update(_tag_edited_steps(out / f"lab_{kind}" / v.name, lab, pf, visited))
        (out / "groups.json").write_text(json.dumps(groups, indent=2) + "\n")
        for g, rows in groups.items():
            log(f"heldout {g}: {sum(r['cases'] for r in rows)} cases on {len(rows)} plants")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
