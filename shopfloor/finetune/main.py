"""``shopfloor finetune``: train the embedded model on a dataset and put it back into the runtime.

:func:`finetune_main` loads the plant and the dataset (split by suite), the base model
from its GGUF file (dequantized once, cached) and llama.cpp's tokenizer, trains LoRA
(or all weights) with the loss on the completions, evaluates on the validation split
every epoch, and writes ``<out>/``: ``peft/`` (the adapter for transformers),
``adapter.gguf`` (the adapter for llama.cpp), ``card.json`` and ``card.md``.
:func:`run_finetune` is the same with the model and tokenizer given (tests use a tiny one).
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import json
import resource
import sys
import time
from pathlib import Path

from shopfloor.finetune.card import code_commit as _git_commit
from shopfloor.finetune.card import file_info, write_card
from shopfloor.finetune.data import (
    DatasetPart,
    DatasetSplits,
    ExampleBuilder,
    Tokenizer,
    build_examples,
    load_mixture,
    manifest_digest,
    parse_oversample,
    reshape,
)
from shopfloor.finetune.threads import ThreadGovernor, auto_precision, choose_threads, others_busy_cores
from shopfloor.finetune.train import TrainConfig, log_stderr, seed_everything, train
from shopfloor.llm.catalog import ADAPTER_FILE, BASES, FULL_MODEL_FILE, check_name, models_dir

METHODS = ("lora", "full")
DEVICES = ("cpu", "cuda")
DEFAULT_MAX_TOKENS = 3072


def _versions() -> dict:
    out = {"python": sys.version.split()[0]}
    for pkg in ("torch", "transformers", "peft", "llama_cpp_python", "gguf"):
        try:
            out[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            out[pkg] = None
    return out


def peak_rss_gb() -> float:
    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6, 2)  # KiB on Linux


def auto_threads(log=log_stderr) -> int:
    """torch threads for this machine now: one when other processes keep the cores busy
    (:func:`~shopfloor.finetune.threads.choose_threads`; why, measured, in that module). What
    other processes use is read over a second (:func:`others_busy_cores`), else from the load
    average."""
    import os

    import torch

    cores = torch.get_num_threads()
    others = others_busy_cores()
    if others is not None:
        n = choose_threads(cores, others)
        log(f"torch threads: {n} (other processes busy on {others:.1f} of {cores} cores; set threads= to choose)")
        return n
    load = os.getloadavg()[0]
    n = 1 if cores > 1 and load >= cores - 0.5 else cores
    log(f"torch threads: {n} (load average {load:.1f} on {cores} cores; set threads= to choose)")
    return n


def check_options(method: str, device: str, epochs: int, max_tokens: int | None) -> None:
    if method not in METHODS:
        raise ValueError(f"method {method!r}: choose one of {', '.join(METHODS)}")
    if device not in DEVICES:
        raise ValueError(f"device {device!r}: choose one of {', '.join(DEVICES)}")
    if epochs < 1:
        raise ValueError("epochs must be at least 1")
    if max_tokens is not None and max_tokens < 64:
        raise ValueError(f"max_tokens {max_tokens}: too small for a prompt and an answer")


def run_finetune(
    model,
    tokenizer: Tokenizer,
    loaded,
    splits: DatasetSplits,
    config: TrainConfig,
    out: Path,
    *,
    base: str,
    dataset: Path,
    max_tokens: int | None = DEFAULT_MAX_TOKENS,
    limit: int | None = None,
    base_info: dict | None = None,
    convert=None,
    governor: ThreadGovernor | None = None,
    log=log_stderr,
) -> dict:
    """Train ``model`` (already wrapped with LoRA for ``method='lora'``) and write ``out``.

    ``convert(model, out_dir) -> dict`` writes the runtime's file after ``peft/`` (LoRA) or
    ``model/`` (full) is saved: ``adapter.gguf`` or ``model.gguf`` (None: no runtime files).
    Returns the card."""
    t0 = time.perf_counter()
    out = Path(out)
    notes: list[str] = []
    builders: dict[int, ExampleBuilder] = {}

    def builder_of(case) -> ExampleBuilder:  # one per plant: a mixture may hold generated variants
        plant = splits.plant_for(case, loaded)
        if id(plant) not in builders:
            builders[id(plant)] = ExampleBuilder(plant, tokenizer, max_tokens)
        return builders[id(plant)]

    train_cases = splits.train[:limit] if limit else splits.train
    train_ex, train_rep = build_examples(train_cases, builder_of)
    val_ex, val_rep = build_examples(splits.validation, builder_of)
    for name, rep in (("train", train_rep), ("validation", val_rep)):
        if rep.shortened or rep.skipped:
            log(
                f"{name}: {rep.shortened} example(s) shown with fewer history events "
                f"({rep.history_events_dropped} events left out), {len(rep.skipped)} skipped: longer than "
                f"{max_tokens} tokens even without history"
            )
    if not splits.validation:
        notes.append("no validation split: no validation loss or command accuracy")
    log(
        f"training on {len(train_ex)} examples (mean {train_rep.mean_len:.0f}, max {train_rep.max_len} tokens), "
        f"validating on {len(val_ex)}; {config.method}, {config.epochs} epoch(s), device {config.device}"
    )
    seed_everything(config.seed)
    t_train = time.perf_counter()
    history = train(
        model,
        tokenizer,
        train_ex,
        val_ex,
        loaded,
        config,
        log=log,
        on_step=governor.poll if governor is not None else None,
    )
    train_s = time.perf_counter() - t_train

    out.mkdir(parents=True, exist_ok=True)
    artifacts: dict = {}
    runtime = None
    if config.method == "lora":
        model.save_pretrained(str(out / "peft"))
        artifacts["peft"] = "peft/"
    else:
        model.save_pretrained(str(out / "model"))  # transformers checkpoint (to evaluate or train on)
        artifacts["model"] = "model/"
    if convert is not None:
        t_conv = time.perf_counter()
        runtime = convert(model, out)
        runtime["seconds"] = round(time.perf_counter() - t_conv, 1)
        runtime_file = out / (ADAPTER_FILE if config.method == "lora" else FULL_MODEL_FILE)
        artifacts["adapter" if config.method == "lora" else "gguf"] = file_info(runtime_file)
    else:
        notes.append("not converted for the embedded runtime (no converter given)")
    answers = [{"epoch": e.epoch, "answers": e.validation.pop("answers", [])} for e in history]
    if any(a["answers"] for a in answers):
        (out / "validation_answers.json").write_text(json.dumps(answers, indent=2, ensure_ascii=False) + "\n")
        artifacts["validation_answers"] = "validation_answers.json"
    name = out.name
    in_models = out.resolve().parent == models_dir().resolve()
    model_string = f"local/{base}+{name}" if convert is not None and in_models else None
    if convert is not None and not in_models:
        notes.append(
            f"written outside {models_dir()}: local/{base}+{name} resolves only from there "
            f"(or set SHOPFLOOR_MODELS_DIR={out.resolve().parent})"
        )
    last = history[-1].validation if history else {}
    hp = config.as_dict()
    hp["max_tokens"] = max_tokens
    peft_config = getattr(model, "peft_config", {}).get("default")
    if peft_config is not None:  # what the model has, whatever the config asked for
        hp.update(
            lora_r=peft_config.r,
            lora_alpha=peft_config.lora_alpha,
            lora_dropout=peft_config.lora_dropout,
            lora_targets=sorted(peft_config.target_modules),
        )
    else:
        for k in ("lora_r", "lora_alpha", "lora_dropout"):
            hp.pop(k, None)
    card = {
        "v": 1,
        "name": name,
        "model_string": model_string,
        "base": base,
        "base_files": base_info or {},
        "method": config.method,
        "seed": config.seed,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "code": _git_commit(),
        "data": {
            "dataset": str(dataset),
            "manifest_sha256": manifest_digest(dataset),
            "plant": loaded.plant.name,
            "plant_digest": loaded.digest,
            **(
                {"other_plants": sorted({f"{p.plant.name} {p.digest}" for p in splits.plants})} if splits.plants else {}
            ),
            "split_seed": 0,
            "cases": splits.counts(),
            "limit": limit,
            "train": train_rep.as_dict(),
            "validation": val_rep.as_dict(),
            "completion_layout": (
                '{"reason": "...", "tasks": [{"module": "<id>", "task": "<text>"}, ...]} + EOS (the plan grammar\'s)'
                if train_ex and all(e.type == "plan" for e in train_ex)
                else '{"reason":"...", "command":"<canonical call>"} + EOS (the answer grammar\'s)'
            ),
        },
        "hyperparameters": hp,
        "trainable_parameters": sum(p.numel() for p in model.parameters() if p.requires_grad),
        "epochs": [
            {
                "epoch": e.epoch,
                "train_loss": e.train_loss,
                "steps": e.steps,
                "seconds": e.seconds,
                "validation": e.validation,
            }
            for e in history
        ],
        "validation": {
            "loss": last.get("loss"),
            "token_accuracy": last.get("token_accuracy"),
            "command": last.get("command"),
        },
        "wall_seconds": {"train": round(train_s, 1), "total": round(time.perf_counter() - t0, 1)},
        "peak_rss_gb": peak_rss_gb(),
        "runtime": runtime,
        "artifacts": artifacts,
        "versions": _versions(),
        "notes": notes,
    }
    write_card(out, card)
    log(f"wrote {out}/card.json" + (f"; run it as {model_string}" if model_string else ""))
    return card


def finetune_main(
    dataset,
    plant: Path,
    base: str = "gemma3-270m",
    method: str = "lora",
    epochs: int = 2,
    out: Path | None = None,
    device: str = "cpu",
    seed: int = 0,
    lr: float | None = None,
    max_tokens: int | None = DEFAULT_MAX_TOKENS,
    limit: int | None = None,
    *,
    grad_accum: int = 8,
    eval_generate: int = 8,
    max_steps: int | None = None,
    threads: int | None = None,
    precision: str = "auto",
    outtype: str = "f16",
    full_outtype: str = "q8_0",
    holdout_fault: str | None = None,
    init_adapter: Path | None = None,
    validation_limit: int | None = None,
    oversample: str | None = None,
    operator_options: dict | None = None,
    log=log_stderr,
) -> dict:
    """Fine-tune ``base`` on the train split of ``dataset`` and write ``out`` (default
    ``models/<plant>-<method>``); return the card (also in ``out/card.json``).

    ``dataset``: a dataset directory, or a list of them (a mixture, e.g. on-policy data with
    replay of the earlier stage's); each entry may be ``PATH:N`` to sample N of its train
    cases (:class:`~shopfloor.finetune.data.DatasetPart`).

    ``lr`` None: 2e-4 for LoRA, 2e-5 for full. ``max_tokens``: longest example (prompt +
    answer); longer ones show fewer history events, or are skipped. ``limit``: train on the
    first N train cases only (smoke runs). ``threads`` None: chosen by the load average
    (:func:`auto_threads`). ``init_adapter``: a trained LoRA model's folder (``models/NAME``)
    to go on training instead of a fresh adapter (its rank, alpha and targets). ``outtype``: the GGUF adapter's type (f16; f32 also works);
    ``full_outtype``: the full model's (q8_0, f16, f32). ``eval_generate``: validation
    cases answered greedily each epoch for the command accuracy. ``precision``: auto (bf16 where
    the hardware computes it natively, else fp32: :func:`~shopfloor.finetune.threads.auto_precision`),
    bf16 or fp32. ``operator_options``: operator agent fields set on every plant the examples are
    rendered with (the prompt layout the model is for, e.g. ``{"sop_calls": True}``); the card
    records them.

    Raises ``ValueError`` / ``FileNotFoundError`` with a message for people on bad input,
    ``ImportError`` naming ``pip install -e '.[train]'`` without the training extra."""
    t0 = time.perf_counter()
    check_options(method, device, epochs, max_tokens)
    if init_adapter is not None and method != "lora":
        raise ValueError("--init-adapter goes on training a LoRA adapter: use it with --method lora")
    init_info = _init_info(Path(init_adapter)) if init_adapter is not None else None  # before out is rewritten
    wanted = parse_oversample(oversample) if oversample else None  # bad input fails before any loading
    try:
        import peft  # noqa: F401
        import torch  # noqa: F401
        import transformers  # noqa: F401
    except ImportError as exc:
        raise ImportError(
            f"fine-tuning needs the training extra ({exc.name} is missing): "
            "pip install -e '.[train]' or pip install -r requirements-train.txt"
        ) from None
    import torch

    from shopfloor.finetune.convert import convert_lora
    from shopfloor.finetune.model import add_lora, dequantized_checkpoint, load_causal_lm, load_lora
    from shopfloor.finetune.tokenization import LlamaCppTokenizer
    from shopfloor.plant.loader import load_plant

    spec = BASES.get(base)
    loaded = load_plant(Path(plant))
    parts = [DatasetPart.parse(d) for d in (dataset if isinstance(dataset, (list, tuple)) else [dataset])]
    if operator_options:
        loaded.plant.set_operator_options(**operator_options)
    splits, parts_info = load_mixture(
        parts, loaded, holdout_fault=holdout_fault, sample_seed=seed, operator_options=operator_options
    )
    selection = reshape(splits, wanted, validation_limit, seed)
    if "oversample" in selection:
        o = selection["oversample"]
        log(f"oversample {o['spec']}: {o['cases']} train cases, {o['extra_examples']} extra examples")
    out = Path(out) if out is not None else models_dir() / f"{loaded.plant.name}-{method}"
    check_name(out.name)
    if device == "cuda" and not torch.cuda.is_available():
        raise ValueError("device cuda: torch sees no CUDA device (torch.cuda.is_available() is False)")
    if precision == "auto":
        precision, why = auto_precision(device)
        log(f"precision: {precision} ({why}; precision= to choose)")
    elif precision not in ("bf16", "fp32"):
        raise ValueError(f"precision {precision!r}: choose auto, bf16 or fp32")
    cores = torch.get_num_threads()
    governor = None
    if not threads:
        threads = auto_threads(log)
        if device == "cpu":  # chosen again every minute from what other processes leave free
            governor = ThreadGovernor(cores=cores, threads=threads, apply=torch.set_num_threads, log=log)
    torch.set_num_threads(threads)
    config = TrainConfig(
        method=method,
        epochs=epochs,
        lr=lr,
        grad_accum=grad_accum,
        seed=seed,
        device=device,
        precision=precision,
        threads=threads,
        eval_generate=eval_generate,
        max_steps=max_steps,
    )
    checkpoint, gguf, gguf_sha = dequantized_checkpoint(spec, log=log)
    tokenizer = LlamaCppTokenizer(gguf)
    seed_everything(seed)
    if method == "lora":
        # Frozen base in bf16 (half the memory, no per-step casts), adapter weights in fp32.
        dtype = torch.bfloat16 if precision == "bf16" else torch.float32
        if init_adapter is not None:
            model = load_lora(load_causal_lm(checkpoint, dtype), init_adapter)
        else:
            model = add_lora(load_causal_lm(checkpoint, dtype), config.lora_r, config.lora_alpha, config.lora_dropout)
    else:
        model = load_causal_lm(checkpoint, torch.float32)
    model.to(device)
    base_info = {
        "gguf": gguf.name,
        "gguf_sha256": gguf_sha,
        "checkpoint": str(checkpoint),
        "tokenizer": "llama.cpp (vocab of the GGUF file)",
    }

    def convert(trained, out_dir: Path) -> dict:
        from shopfloor.finetune.convert import converter_dir, write_full_gguf

        if method == "full":
            write_full_gguf(
                trained.state_dict(), gguf, out_dir / FULL_MODEL_FILE, outtype=full_outtype, name=out_dir.name
            )
            return {
                "format": "gguf model",
                "outtype": full_outtype,
                "load": "Llama(model_path=model.gguf)",
                "tokenizer": f"metadata of {gguf.name}",
            }
        conv = converter_dir()
        convert_lora(out_dir / "peft", checkpoint, out_dir / ADAPTER_FILE, outtype=outtype, converter=conv)
        source = (conv / "SOURCE").read_text().strip() if (conv / "SOURCE").is_file() else None
        return {
            "format": "gguf lora",
            "outtype": outtype,
            "load": "Llama(model_path=<base gguf>, lora_path=adapter.gguf)",
            "converter": f"{conv.name}/convert_lora_to_gguf.py",
            "converter_source": source,
        }

    try:
        card = run_finetune(
            model,
            tokenizer,
            loaded,
            splits,
            config,
            out,
            base=base,
            dataset=parts[0].path,
            max_tokens=max_tokens,
            limit=limit,
            base_info=base_info,
            convert=convert,
            governor=governor,
            log=log,
        )
    finally:
        tokenizer.close()
    if governor is not None and governor.changes:
        card["hyperparameters"]["thread_changes"] = governor.changes
    card["wall_seconds"]["with_loading"] = round(time.perf_counter() - t0, 1)
    if device == "cuda":
        card["peak_cuda_gb"] = round(torch.cuda.max_memory_allocated() / 1e9, 2)
    card["data"]["operator_options"] = operator_options or {}
    card["data"]["holdout_fault"] = holdout_fault  # scenarios with this fault never reached training
    card["data"].update(selection)
    if len(parts) > 1 or parts[0].train_sample:
        card["data"]["dataset"] = " + ".join(str(p) for p in parts)
        card["data"]["manifest_sha256"] = None  # one per part, below
        card["data"]["datasets"] = parts_info
    if init_adapter is not None:
        card["init_adapter"] = init_info
    card["recipe"] = recipe(
        dataset=parts,
        plant=plant,
        base=base,
        method=method,
        epochs=epochs,
        out=out,
        device=device,
        seed=seed,
        lr=card["hyperparameters"].get("lr"),
        max_tokens=max_tokens,
        grad_accum=grad_accum,
        holdout_fault=holdout_fault,
        limit=limit,
        init_adapter=init_adapter,
        validation_limit=validation_limit,
        oversample=oversample,
        operator_options=operator_options,
    )
    write_card(out, card)
    return card


def _init_info(folder: Path) -> dict:
    """What the adapter training went on from: its folder, and its card's name, recipe and
    adapter digest when it has one (so the card chain reproduces)."""
    info: dict = {"path": str(folder)}
    card = folder / "card.json"
    if card.is_file():
        prev = json.loads(card.read_text(encoding="utf-8"))
        info.update(
            name=prev.get("name"),
            recipe=prev.get("recipe"),
            adapter_sha256=(prev.get("artifacts", {}).get("adapter") or {}).get("sha256"),
        )
    return info


def recipe(
    *,
    dataset,
    plant,
    base,
    method,
    epochs,
    out,
    device,
    seed,
    lr,
    max_tokens,
    grad_accum,
    holdout_fault=None,
    limit=None,
    init_adapter=None,
    validation_limit=None,
    oversample=None,
    operator_options=None,
) -> str:
    """The ``shopfloor finetune`` command line that trains this model again (the card's recipe)."""
    datasets = dataset if isinstance(dataset, (list, tuple)) else [dataset]
    parts = [
        "shopfloor finetune",
        *(f"--dataset {d}" for d in datasets),
        f"--plant {plant}",
        f"--base {base}",
        f"--method {method}",
        f"--epochs {epochs}",
        f"--lr {lr:g}" if lr is not None else "",
        f"--grad-accum {grad_accum}",
        f"--max-tokens {max_tokens}" if max_tokens else "",
        f"--holdout-fault {holdout_fault}" if holdout_fault else "",
        f"--limit {limit}" if limit else "",
        f"--init-adapter {init_adapter}" if init_adapter else "",
        f"--validation-limit {validation_limit}" if validation_limit else "",
        f"--oversample {oversample}" if oversample else "",
        *(f"--{k.replace('_', '-')}" for k, v in (operator_options or {}).items() if v is True),
        f"--seed {seed}",
        f"--device {device}",
        f"--out {out}",
    ]
    return " ".join(p for p in parts if p)
