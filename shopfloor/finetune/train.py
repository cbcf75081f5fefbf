"""Supervised fine-tuning with the loss on the completion only (needs torch).

One example per forward pass (prompts are long, batches would be mostly padding),
gradient accumulation, AdamW, warmup then cosine or linear decay, gradient clipping.

The output layer of a 262k-token vocabulary costs more than all transformer blocks, so
logits are computed only for the supervised tail: with ``k`` = completion length + 1, the
logits of the last prompt token and of every completion token; the shifted cross-entropy
on ``labels[-k:]`` equals the loss over the whole sequence (every earlier label is
:data:`~shopfloor.finetune.data.IGNORE`). :func:`tail_logits` applies the output layer to
those ``k`` hidden states as a 2-D matrix: ``model(input_ids, logits_to_keep=k)`` gives
the same logits, but its 3-D matmul makes the backward pass copy the transposed
262k x 640 embedding matrix every step (2.5 s of a 7 s step at 1k tokens, measured here).
"""

from __future__ import annotations

import contextlib
import math
import random
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

from shopfloor.calls import calls_equal, calls_match_lenient
from shopfloor.finetune.data import IGNORE, Example, Tokenizer
from shopfloor.llm.answer import AnswerError, answer_fields, parse_json_object

Log = Callable[[str], None]


def log_stderr(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


@dataclass
class TrainConfig:
    method: str = "lora"  # lora | full
    epochs: int = 2
    lr: float | None = None  # default: 2e-4 for LoRA, 2e-5 for full fine-tuning
    grad_accum: int = 8
    warmup_ratio: float = 0.05
    schedule: str = "cosine"  # cosine | linear
    weight_decay: float = 0.0
    max_grad_norm: float = 1.0
    seed: int = 0
    precision: str = "bf16"  # bf16 (autocast; LoRA: bf16 base, fp32 adapter) | fp32
    device: str = "cpu"
    threads: int | None = None  # torch CPU threads; None: torch's default
    lora_r: int = 16
    lora_alpha: int = 32
    lora_dropout: float = 0.05
    eval_generate: int = 8  # validation cases answered greedily per epoch (command accuracy)
    max_new_tokens: int = 96
    max_steps: int | None = None  # stop after this many optimizer steps (smoke runs)
    log_every: int = 10  # optimizer steps between progress lines

    def learning_rate(self) -> float:
        if self.lr is not None:
            return self.lr
        return 2e-4 if self.method == "lora" else 2e-5

    def as_dict(self) -> dict:
        d = asdict(self)
        d["lr"] = self.learning_rate()
        return d


def seed_everything(seed: int) -> None:
    import torch

    random.seed(seed)
    torch.manual_seed(seed)
    try:
        import numpy as np

        np.random.seed(seed)
    except ImportError:
        pass


def autocast(config: TrainConfig):
    import torch

    if config.precision == "bf16":
        return torch.autocast(device_type=config.device.split(":")[0], dtype=torch.bfloat16)
    return contextlib.nullcontext()


def supervised_tail(labels: Sequence[int]) -> int:
    """``k``: the number of last positions whose logits the loss needs (first label − 1 on)."""
    first = next((i for i, v in enumerate(labels) if v != IGNORE), None)
    if first is None:
        raise ValueError("an example without any supervised token")
    return len(labels) - first + 1 if first > 0 else len(labels)


def tail_logits(model, input_ids, k: int):
    """Logits ``[k, vocab]`` of the last ``k`` positions of ``input_ids`` (batch of one)."""
    import torch

    core = model.get_base_model() if hasattr(model, "get_base_model") else model  # under PEFT
    body, head = getattr(core, "model", None), getattr(core, "lm_head", None)
    if body is None or head is None:  # another layout: let the model slice
        return model(input_ids=input_ids, logits_to_keep=k).logits[0, -k:]
    hidden = body(input_ids=input_ids).last_hidden_state[0, -k:]
    logits = head(hidden)
    cap = getattr(core.config, "final_logit_softcapping", None)
    if cap:
        logits = torch.tanh(logits / cap) * cap
    return logits


def completion_loss(model, example: Example, device: str = "cpu"):
    """(mean loss over completion tokens, number of tokens, number predicted right)."""
    import torch
    import torch.nn.functional as F

    labels = example.labels
    k = supervised_tail(labels)
    ids = torch.tensor([example.input_ids], device=device)
    logits = tail_logits(model, ids, k)[:-1].float()
    target = torch.tensor(labels[-k:][1:], device=device)
    loss = F.cross_entropy(logits, target, ignore_index=IGNORE)
    mask = target != IGNORE
    correct = int((logits.argmax(-1)[mask] == target[mask]).sum())
    return loss, int(mask.sum()), correct


def lr_lambda(total_steps: int, warmup_steps: int, schedule: str) -> Callable[[int], float]:
    def f(step: int) -> float:
        if warmup_steps and step < warmup_steps:
            return (step + 1) / warmup_steps
        progress = (step - warmup_steps) / max(1, total_steps - warmup_steps)
        progress = min(max(progress, 0.0), 1.0)
        if schedule == "linear":
            return 1.0 - progress
        return 0.5 * (1.0 + math.cos(math.pi * progress))

    if schedule not in ("cosine", "linear"):
        raise ValueError(f"schedule {schedule!r}: choose cosine or linear")
    return f


@dataclass
class EpochRecord:
    epoch: int
    train_loss: float
    steps: int
    seconds: float
    validation: dict = field(default_factory=dict)


def evaluate_loss(model, examples: Sequence[Example], config: TrainConfig) -> dict:
    """Token-mean loss and token accuracy on the completions of ``examples``."""
    import torch

    if not examples:
        return {"n": 0}
    model.eval()
    total, tokens, correct = 0.0, 0, 0
    with torch.no_grad(), autocast(config):
        for ex in examples:
            loss, n, c = completion_loss(model, ex, config.device)
            total += float(loss) * n
            tokens += n
            correct += c
    return {"n": len(examples), "loss": round(total / tokens, 5), "token_accuracy": round(correct / tokens, 5)}


def spread(items: Sequence, n: int) -> list:
    """``n`` items spread evenly over ``items`` (deterministic), all of them when fewer."""
    if n <= 0:
        return []
    if len(items) <= n:
        return list(items)
    return [items[i * len(items) // n] for i in range(n)]


def _plan_tasks(text: str) -> list | None:
    """The task list of a plan's JSON text, None if there is none."""
    try:
        obj = parse_json_object(text)
    except AnswerError:
        return None
    tasks = obj.get("tasks")
    return tasks if isinstance(tasks, list) else None


def greedy_answer(
    model, tokenizer: Tokenizer, prompt_ids: Sequence[int], config: TrainConfig, max_new_tokens: int | None = None
) -> str:
    import torch

    ids = torch.tensor([list(prompt_ids)], device=config.device)
    with torch.no_grad(), autocast(config):
        out = model.generate(
            input_ids=ids,
            attention_mask=torch.ones_like(ids),
            do_sample=False,
            max_new_tokens=max_new_tokens or config.max_new_tokens,
            eos_token_id=tokenizer.eos_id,
            pad_token_id=tokenizer.eos_id,
        )
    new = [int(t) for t in out[0, ids.shape[1] :] if int(t) != tokenizer.eos_id]
    return tokenizer.decode(new)


def command_accuracy(model, tokenizer: Tokenizer, examples: Sequence[Example], loaded, config: TrainConfig) -> dict:
    """Greedy answers to ``examples``, scored strictly (:func:`calls_equal`) and leniently."""
    if not examples:
        return {"n": 0}
    model.eval()
    rows = []
    for ex in examples:
        if ex.type == "plan":  # a manager example: the plan, exactly
            text = greedy_answer(model, tokenizer, ex.prompt_ids, config, len(ex.completion_ids) + 16)
            want = _plan_tasks(ex.expected)
            exact = want is not None and _plan_tasks(text) == want
            rows.append(
                {
                    "id": ex.id,
                    "expected": ex.expected,
                    "got": text[:600],
                    "strict": exact,
                    "lenient": exact,
                    "text": text[:600],
                }
            )
            continue
        text = greedy_answer(model, tokenizer, ex.prompt_ids, config)
        _, cmd = answer_fields(text)
        fm = ex.functions if ex.functions is not None else loaded.plant.modules[ex.module].function_map
        rows.append(
            {
                "id": ex.id,
                "expected": ex.expected,
                "got": cmd,
                "strict": bool(cmd) and calls_equal(cmd, ex.expected, fm),
                "lenient": bool(cmd) and calls_match_lenient(cmd, ex.expected, fm),
                "text": text[:300],
            }
        )
    n = len(rows)
    return {
        "n": n,
        "strict": round(sum(r["strict"] for r in rows) / n, 4),
        "lenient": round(sum(r["lenient"] for r in rows) / n, 4),
        "answers": rows,
    }


def train(
    model,
    tokenizer: Tokenizer,
    train_examples: Sequence[Example],
    val_examples: Sequence[Example],
    loaded,
    config: TrainConfig,
    log: Log = log_stderr,
    on_step: Callable[[], object] | None = None,
) -> list[EpochRecord]:
    """Train ``model`` in place; evaluate on ``val_examples`` after every epoch. ``on_step`` is
    called after every optimizer step (the thread governor looks at the machine there)."""
    import torch

    if not train_examples:
        raise ValueError("no training examples (is the train split empty, or all skipped by --max-tokens?)")
    params = [p for p in model.parameters() if p.requires_grad]
    if not params:
        raise ValueError("the model has no trainable parameters")
    optimizer = torch.optim.AdamW(params, lr=config.learning_rate(), weight_decay=config.weight_decay)
    per_epoch = math.ceil(len(train_examples) / config.grad_accum)
    total_steps = per_epoch * config.epochs
    if config.max_steps is not None:
        total_steps = min(total_steps, config.max_steps)
    warmup = int(round(config.warmup_ratio * total_steps))
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, lr_lambda(total_steps, warmup, config.schedule))
    gen_examples = spread(val_examples, config.eval_generate)
    history: list[EpochRecord] = []
    step = 0
    t_start = time.perf_counter()
    for epoch in range(1, config.epochs + 1):
        if step >= total_steps:
            break
        order = list(range(len(train_examples)))
        random.Random(config.seed * 1000 + epoch).shuffle(order)
        groups = [order[i : i + config.grad_accum] for i in range(0, len(order), config.grad_accum)]
        t_epoch = time.perf_counter()
        losses: list[float] = []
        model.train()
        for group in groups:
            if step >= total_steps:
                break
            t_step = time.perf_counter()
            group_loss = 0.0
            for i in group:
                with autocast(config):
                    loss, _, _ = completion_loss(model, train_examples[i], config.device)
                (loss / len(group)).backward()
                group_loss += float(loss.detach()) / len(group)
            torch.nn.utils.clip_grad_norm_(params, config.max_grad_norm)
            lr_used = scheduler.get_last_lr()[0]
            optimizer.step()
            scheduler.step()
            optimizer.zero_grad(set_to_none=True)
            step += 1
            losses.append(group_loss)
            if on_step is not None:
                on_step()
            if step == 1 or step % config.log_every == 0 or step == total_steps:
                dt = time.perf_counter() - t_step
                elapsed = time.perf_counter() - t_start
                eta = elapsed / step * (total_steps - step)
                log(
                    f"epoch {epoch} step {step}/{total_steps} loss {group_loss:.4f} "
                    f"lr {lr_used:.2e} {dt / len(group):.2f} s/example eta {eta / 60:.1f} min"
                )
        seconds = time.perf_counter() - t_epoch
        record = EpochRecord(epoch, round(sum(losses) / max(1, len(losses)), 5), len(losses), round(seconds, 1))
        if val_examples:
            t_eval = time.perf_counter()
            record.validation = evaluate_loss(model, val_examples, config)
            acc = command_accuracy(model, tokenizer, gen_examples, loaded, config)
            record.validation["command"] = {k: v for k, v in acc.items() if k != "answers"}
            record.validation["answers"] = acc.get("answers", [])
            record.validation["seconds"] = round(time.perf_counter() - t_eval, 1)
            v = record.validation
            log(
                f"epoch {epoch}: train loss {record.train_loss:.4f}, validation loss {v.get('loss')}, "
                f"token accuracy {v.get('token_accuracy')}, command accuracy {v['command'].get('strict')} "
                f"strict / {v['command'].get('lenient')} lenient on {v['command'].get('n')} cases"
            )
        else:
            log(f"epoch {epoch}: train loss {record.train_loss:.4f} (no validation split)")
        history.append(record)
        model.train()
    return history
