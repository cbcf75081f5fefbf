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
    oversample: str | None = typer.Option(
        None,
        help="TAG=VALUE:K: train cases with this tag appear K times (e.g. learner=wrong:4 for on-policy mistakes).",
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
            oversample=oversample,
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
