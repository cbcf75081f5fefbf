"""``shopfloor finetune``: LoRA fine-tuning of the embedded model (the ``train`` extra)."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import fail


@app.command()
def finetune(
    dataset: list[str] = typer.Option(
        ["datasets/lab"],
        "--dataset",
        "-d",
        help="Dataset directory; repeat for a mixture; PATH:N samples N of its "
        "train cases (e.g. replay of an earlier stage's data).",
    ),
    plant: Path = typer.Option(Path("plants/lab.yaml"), "--plant", "-p"),
    base: str = typer.Option("gemma3-270m", help="Embedded base model."),
    method: str = typer.Option("lora", help="lora | full"),
    epochs: int = typer.Option(2),
    out: Path | None = typer.Option(None, help="Output directory (default models/<plant>-<method>)."),
    device: str = typer.Option("cpu", help="cpu | cuda"),
    seed: int = typer.Option(0),
    lr: float | None = typer.Option(None, help="Learning rate (default 2e-4 LoRA, 2e-5 full)."),
    max_tokens: int = typer.Option(4000, help="Longest example in tokens (history events are dropped to fit)."),
    grad_accum: int = typer.Option(8, help="Examples per optimizer step."),
    holdout_fault: str | None = typer.Option(None, help="Keep scenarios with this fault kind out of training."),
    limit: int | None = typer.Option(None, help="Train on at most this many examples (smoke runs)."),
    init_adapter: Path | None = typer.Option(
        None, help="Go on training this LoRA model (models/NAME) instead of a fresh adapter."
    ),
    validation_limit: int | None = typer.Option(
        None, help="Validate on a seeded sample of this many validation cases (each epoch's pass stays short)."
    ),
    threads: int | None = typer.Option(None, help="Torch CPU threads (default: chosen by the load average)."),
    precision: str = typer.Option(
        "auto", help="auto (bf16 where the CPU or GPU computes it natively, else fp32), bf16 or fp32."
    ),
    oversample: str | None = typer.Option(
        None,
        help="TAG=VALUE:K: train cases with this tag appear K times (e.g. learner=wrong:4 for on-policy mistakes).",
    ),
    sop_calls: bool = typer.Option(
        False,
        "--sop-calls",
        help="Render every prompt with each SOP step's call after its text (operator option sop_calls); "
        "run the model on plants whose operators set sop_calls: true.",
    ),
    latest_event: bool = typer.Option(
        False,
        "--latest-event",
        help="Render every prompt with the newest event named again after the log (operator option "
        "latest_event); run the model on plants whose operators set latest_event: true.",
    ),
    latest_plant_event: bool = typer.Option(
        False,
        "--latest-plant-event",
        help="Render every prompt with the newest plant event since the module's last call named "
        "after the log, or none (operator option latest_plant_event); run the model on plants whose "
        "operators set latest_plant_event: true.",
    ),
) -> None:
    """Fine-tune the embedded model on a dataset's train split (loss on the answer only),
    validate every epoch, convert the adapter to GGUF and write a card; the result runs
    as local/<base>+<name>. Needs the training extra: pip install -e '.[train]'."""
    from shopfloor.finetune import finetune_main

    try:
        card = finetune_main(
            dataset,
            plant,
            base=base,
            method=method,
            epochs=epochs,
            out=out,
            device=device,
            seed=seed,
            lr=lr,
            max_tokens=max_tokens,
            limit=limit,
            grad_accum=grad_accum,
            holdout_fault=holdout_fault,
            init_adapter=init_adapter,
            validation_limit=validation_limit,
            threads=threads,
            precision=precision,
            oversample=oversample,
            operator_options={
                k: True
                for k, on in (
                    ("sop_calls", sop_calls),
                    ("latest_event", latest_event),
                    ("latest_plant_event", latest_plant_event),
                )
                if on
            }
            or None,
        )
    except (ImportError, ValueError, FileNotFoundError) as exc:
        fail(str(exc))
    typer.echo(
        json.dumps(
            {
                "model": card.get("model_string"),
                "validation": card.get("validation"),
                "wall_seconds": card.get("wall_seconds"),
            },
            indent=2,
        )
    )


@app.command()
def interpolate(
    a: Path = typer.Argument(..., help="Model folder the line starts at (models/NAME)."),
    b: Path = typer.Argument(..., help="Model folder it ends at (usually trained from A with --init-adapter)."),
    weight: float = typer.Option(0.5, help="w in (1 - w) * A + w * B: 0 gives A, 1 gives B."),
    out: Path = typer.Option(..., help="Output model folder (models/NAME to use it as local/<base>+NAME)."),
    base: str = typer.Option("gemma3-270m", help="Embedded base model both were trained on."),
) -> None:
    """Interpolate two LoRA adapters of one base and prompt layout: the model whose weight changes are
    (1 - w) * A + w * B, exactly (the adapters concatenated along the rank), written as a model folder
    with its card. From a model to one trained on from it, this keeps more of what the first could
    do (WiSE-FT); choose w on data that is not held out. Needs the training extra."""
    from shopfloor.finetune.merge import MergeError, interpolate_models

    try:
        card = interpolate_models(a, b, weight, out, base=base, log=lambda m: typer.echo(m, err=True))
    except ImportError as exc:
        fail(f"shopfloor interpolate needs the training extra (pip install -e '.[train]'): {exc}")
    except (MergeError, FileNotFoundError) as exc:
        fail(str(exc))
    typer.echo(
        f"wrote {out} ({card['artifacts']['adapter']['bytes']} bytes): (1 - {weight}) * {a.name} + {weight} * {b.name}"
    )


#: The generalist operator models, newest first (the default start of `shopfloor adapt`).
GENERALISTS = ("generalist3", "generalist")


@app.command()
def adapt(
    plant: Path = typer.Argument(..., help="The plant file to adapt an operator model to."),
    spec: Path | None = typer.Option(
        None, help="Generator spec (default: plants/generators/<plant>.yaml, else derived from the plant)."
    ),
    start: str | None = typer.Option(
        None,
        "--from",
        help="Model to start from (default: the newest generalist installed, generalist3 then generalist, "
        "else the base).",
    ),
    name: str | None = typer.Option(None, help="The new model's name (default <plant>-adapted)."),
    work: Path | None = typer.Option(None, help="Working folder (default runs/adapt/<plant>); a rerun goes on there."),
    scenarios: int = typer.Option(60, help="Scenarios labelled by the SOP teacher for the first round."),
    onpolicy_scenarios: int = typer.Option(16, help="Scenarios of the on-policy round (the trained model acts)."),
    onpolicy: bool = typer.Option(True, help="Run the on-policy round."),
    retrain_below: float = typer.Option(
        0.98,
        min=0.0,
        max=1.0,
        help="Retrain on the on-policy mistakes only if the learner was right at fewer than this share "
        "of the points it reached (1: on any mistake).",
    ),
    target: float = typer.Option(
        0.95,
        min=0.0,
        help="Keep the first round's model as it is (no on-policy round, no retraining) when it scores this "
        "share or more of the data's validation cases (above 1: always run them).",
    ),
    budget: float | None = typer.Option(
        None,
        min=1.0,
        help="Minutes the whole run may take: the on-policy round and the retraining are skipped when, by the "
        "estimates, they and the evaluation would not fit in what is left.",
    ),
    device: str = typer.Option("cpu", help="cpu | cuda"),
    epochs: int = typer.Option(1),
    lr: float | None = typer.Option(None, help="Learning rate (default 2e-4)."),
    max_tokens: int = typer.Option(2500, help="Longest training example in tokens."),
    train_limit: int | None = typer.Option(
        None,
        help="Train on at most this many examples per round (the first: a seeded sample from every scenario, "
        "faults at the spec's unexpected ratio).",
    ),
    replay: int = typer.Option(120, help="First-round train cases replayed in the on-policy round."),
    eval_limit: int | None = typer.Option(
        None, help="Evaluate on at most this many cases of each held-out set (test split, fresh scenarios)."
    ),
    test_scenarios: int = typer.Option(
        16,
        min=0,
        help="Fresh scenarios (another seed, never trained on) evaluated beside the test split; 0: the split alone.",
    ),
    install: bool = typer.Option(True, help="Install the new model if it beats the start model."),
    seed: int = typer.Option(0),
    restart: bool = typer.Option(False, help="Start over in the working folder instead of going on."),
) -> None:
    """From a plant file to an operator model for it: generate scenarios, label them with the
    SOP teacher on the twin, train a LoRA from the generalist, check it on the validation suites
    and, below --target, run the on-policy round and retrain,
    evaluate on held-out cases (the test split and fresh scenarios) against the SOP program and
    the start model, write the card,
    and install the model in the plant's models: only if it beats the start model. Resumable:
    run the same command again after a kill. Needs the training extra."""
    from shopfloor.finetune.adapt import AdaptConfig, Adapter, AdaptError
    from shopfloor.llm.catalog import models_dir
    from shopfloor.plant.loader import PlantError

    if start is None:
        found = [g for g in GENERALISTS if (models_dir() / g / "adapter.gguf").is_file()]
        start = f"local/gemma3-270m+{found[0]}" if found else "local/gemma3-270m"
    stem = plant.stem
    config = AdaptConfig(
        plant=plant,
        start=start,
        name=name or f"{stem}-adapted",
        work=work or Path("runs") / "adapt" / stem,
        spec=spec,
        scenarios=scenarios,
        onpolicy_scenarios=onpolicy_scenarios,
        seed=seed,
        device=device,
        epochs=epochs,
        lr=lr,
        max_tokens=max_tokens,
        train_limit=train_limit,
        replay=replay,
        eval_limit=eval_limit,
        test_scenarios=test_scenarios,
        install=install,
        onpolicy=onpolicy,
        retrain_below=retrain_below,
        target=target,
        budget_min=budget,
    )
    try:
        report = Adapter(config, restart=restart, log=lambda m: typer.echo(m, err=True)).run()
    except (AdaptError, PlantError, ImportError, ValueError, FileNotFoundError) as exc:
        fail(str(exc))
    typer.echo(
        json.dumps(
            {k: report[k] for k in ("plant", "start", "model")}
            | {
                "evaluate": report["stages"].get("evaluate", {}).get("scores"),
                "install": report["stages"].get("install", {}).get("summary"),
            },
            indent=2,
        )
    )
