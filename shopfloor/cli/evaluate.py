"""``shopfloor eval``: command accuracy of operator models, plan accuracy of managers."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import dataset_plant_or_exit, fail, has_tags, load_cases, load_or_exit, parse_tags


@app.command("eval")
def eval_cmd(
    plant: Path | None = typer.Option(
        None, "--plant", "-p", help="Default: the plant file the dataset's manifest names (plant_file)."
    ),
    dataset: Path = typer.Option(..., "--dataset", "-d", help="Dataset directory or reference-format file."),
    model: list[str] = typer.Option(
        ["sop-program"],
        "--model",
        "-m",
        help="Model strings (litellm, local/...), or sop-program for the SOP baseline.",
    ),
    json_out: Path | None = typer.Option(None, "--json", help="Write the report(s) as JSON here."),
    judge: str | None = typer.Option(None, help="Judge model for reason plausibility (off when unset)."),
    no_grammar: bool = typer.Option(False, "--no-grammar", help="Free-form decoding (no constraint)."),
    concurrency: int = typer.Option(1, help="Parallel requests (remote models)."),
    split: str | None = typer.Option(None, help="Only this split of a dataset directory (train|validation|test)."),
    tag: list[str] = typer.Option(
        [],
        "--tag",
        help="Only cases whose tag KEY has VALUE (KEY=VALUE, repeatable; e.g. scenario_fault=switch_stuck).",
    ),
    card: Path | None = typer.Option(
        None, help="A trained model's folder (models/NAME): add these results to its card.json and card.md."
    ),
) -> None:
    """Score models on test cases: strict and lenient command correctness, reason
    similarity (and plausibility with --judge), split all / sop / unexpected."""
    from shopfloor.dataset.evaluate import (
        Judge,
        evaluate,
        failed_model,
        misses,
        model_answerer,
        sop_program_answerer,
        table,
    )
    from shopfloor.dataset.model import split_of

    lp = load_or_exit(plant or dataset_plant_or_exit(dataset))
    wanted = parse_tags(tag)
    from shopfloor.dataset.plans import is_plan_dataset

    if dataset.is_dir() and is_plan_dataset(dataset):
        eval_plans(lp, dataset, model, split, wanted, not no_grammar, card, json_out)
        return
    suites = load_cases(lp, dataset)
    cases = [
        c
        for name, cs in sorted(suites.items())
        if split is None or split_of(name) == split
        for c in cs
        if has_tags(c, wanted)
    ]
    if not cases:
        fail("no test cases selected")
    reports = []
    judge_obj = None
    if judge:
        from shopfloor.llm.backends import backend_for

        judge_obj = Judge(backend_for(judge), judge)
    for m in model:
        if m == "sop-program":
            answerer = sop_program_answerer(lp)
        else:
            from shopfloor.llm.backends import backend_for

            answerer = model_answerer(
                lp, backend_for(lp.plant.resolve_model(m)), lp.plant.resolve_model(m), grammar=not no_grammar
            )
        report = evaluate(lp, cases, answerer, m, str(dataset), judge=judge_obj, concurrency=concurrency)
        broken = failed_model(report)
        if broken is not None:
            fail(f"{m} answered none of the {len(cases)} cases: {broken}")
        reports.append(report)
        typer.echo(misses(report))
    typer.echo(table(reports))
    if card is not None:
        from shopfloor.finetune.card import add_evaluation

        selection = {"dataset": str(dataset), "split": split, "tags": wanted, "grammar": not no_grammar}
        try:
            add_evaluation(card, reports, selection)
        except (OSError, ValueError) as exc:
            fail(f"--card {card}: {exc}")
        typer.echo(f"added to {card / 'card.md'}")
    if json_out:
        json_out.parent.mkdir(parents=True, exist_ok=True)
        json_out.write_text(json.dumps(reports[0] if len(reports) == 1 else reports, indent=2, ensure_ascii=False))


def eval_plans(
    lp,
    dataset: Path,
    models: list[str],
    split: str | None,
    wanted: dict,
    grammar: bool,
    card: Path | None,
    json_out: Path | None,
) -> None:
    """``shopfloor eval`` on a plan dataset: the manager plans each order; exact / valid plans."""
    from shopfloor.dataset.plans import evaluate_plans, load_plan_cases, plan_misses, plan_table
    from shopfloor.llm.backends import backend_for

    try:
        _, cases = load_plan_cases(dataset, lp)
    except (ValueError, OSError) as exc:
        fail(str(exc))
    cases = [c for c in cases if (split is None or c.split == split) and has_tags(c, wanted)]
    if not cases:
        fail("no orders selected")
    reports = []
    for m in models:
        if m == "sop-program":
            fail("sop-program answers operator decisions; a plan dataset needs a model (-m MODEL)")
        resolved = lp.plant.resolve_model(m)
        report = evaluate_plans(lp, cases, backend_for(resolved), resolved, grammar=grammar, dataset=str(dataset))
        report["model"] = m
        reports.append(report)
        typer.echo(plan_misses(report))
    typer.echo(plan_table(reports))
    if card is not None:
        from shopfloor.finetune.card import add_evaluation

        try:
            add_evaluation(card, reports, {"dataset": str(dataset), "split": split, "tags": wanted, "grammar": grammar})
        except (OSError, ValueError) as exc:
            fail(f"--card {card}: {exc}")
        typer.echo(f"added to {card / 'card.md'}")
    if json_out:
        json_out.parent.mkdir(parents=True, exist_ok=True)
        json_out.write_text(json.dumps(reports[0] if len(reports) == 1 else reports, indent=2, ensure_ascii=False))
