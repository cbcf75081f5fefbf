"""The model card of a trained model: ``card.json`` (for programs) and ``card.md`` (for people)."""

from __future__ import annotations

import hashlib
import json
import subprocess
from pathlib import Path


def code_commit() -> str | None:
    """The project's git commit (``-dirty`` with uncommitted changes to tracked files)."""
    root = Path(__file__).resolve().parents[2]
    try:
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if rev.returncode != 0:
        return None
    return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def file_info(path: Path) -> dict:
    """A card's record of an artifact file: its name, size and sha256."""
    data = Path(path).read_bytes()
    return {"path": Path(path).name, "bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}


def write_card(out: Path, card: dict) -> tuple[Path, Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    j = out / "card.json"
    j.write_text(json.dumps(card, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    m = out / "card.md"
    m.write_text(card_markdown(card), encoding="utf-8")
    return j, m


def add_evaluation(out: Path, reports: list[dict], selection: dict) -> dict:
    """Record evaluation reports (``shopfloor eval --card``) in the card of ``out``.

    One row per model and selection (dataset, split, tags, grammar); a newer result for the
    same model and selection replaces the older one. Returns the updated card."""
    import datetime

    path = Path(out) / "card.json"
    if not path.is_file():
        raise ValueError(f"no card.json in {out} (a folder written by `shopfloor finetune`)")
    card = json.loads(path.read_text(encoding="utf-8"))
    rows = card.setdefault("evaluation", [])
    commit = code_commit()

    def key(x: dict) -> tuple:
        return (x["model"], x["dataset"], x.get("split"), json.dumps(x.get("tags") or {}, sort_keys=True), x["grammar"])

    for r in reports:
        if r.get("kind") == "plans":  # the manager's plans (shopfloor.dataset.plans.evaluate_plans)
            row = {
                **selection,
                "model": r["model"],
                "kind": "plans",
                "plans": dict(r["overall"]),
                "groups": r.get("groups", {}),
                "date": datetime.date.today().isoformat(),
                "commit": commit,
            }
        else:
            row = {
                **selection,
                "model": r["model"],
                **{
                    part: {k: r[part][k] for k in ("n", "strict", "lenient")}
                    for part in ("overall", "sop", "unexpected")
                },
                "date": datetime.date.today().isoformat(),
                "commit": commit,
            }
        rows[:] = [x for x in rows if key(x) != key(row)] + [row]
    write_card(Path(out), card)
    return card


def _pct(block: dict) -> str:
    if not block or not block.get("n"):
        return "-"
    return f"{block['strict'] * 100:.1f} / {block['lenient'] * 100:.1f} ({block['n']})"


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4f}"
    return str(v)


def _selection(row: dict) -> str:
    """An evaluation row's selection in words: its split and tags, or "all"."""
    split = [f"split {row['split']}"] if row.get("split") else []
    return ", ".join(split + [f"{k}={v}" for k, v in (row.get("tags") or {}).items()]) or "all"


def _interpolated(card: dict) -> list[str]:
    """The lines that say a model was interpolated from two others (``shopfloor interpolate``)."""
    it = card.get("interpolated")
    if not it:
        return []
    a, b = it.get("a", {}), it.get("b", {})
    return [
        f"Interpolated, not trained: `(1 - {it.get('weight')}) * {a.get('name')} + {it.get('weight')} * "
        f"{b.get('name')}` (the two adapters' weight changes, exactly; `shopfloor interpolate`). The data and "
        f"training below are those of `{b.get('name')}`.",
        "",
    ]


def card_markdown(card: dict) -> str:
    hp = card.get("hyperparameters", {})
    data = card.get("data", {})
    lines = [
        f"# {card.get('name')}",
        "",
        f"Fine-tuned `{card.get('base')}` ({card.get('method')}) for the "
        f"{'manager (MES) agent' if 'tasks' in str(data.get('completion_layout')) else 'operator agents'} of plant "
        f"`{data.get('plant')}`. Model string: `{card.get('model_string') or '-'}`.",
        "",
        *_interpolated(card),
        "## Data",
        f"- dataset: `{data.get('dataset')}`, manifest sha256 `{data.get('manifest_sha256') or '-'}`",
        *(
            f"  - `{p['dataset']}`: manifest sha256 `{p.get('manifest_sha256') or '-'}`, "
            + (
                f"{p['cases']['train']} of its {p['train_available']} train cases (seeded sample), "
                if p.get("train_sample")
                else f"all {p['cases']['train']} train cases, "
            )
            + f"validation {p['cases']['validation']}, test {p['cases']['test']}"
            for p in data.get("datasets") or []
        ),
        f"- plant digest `{data.get('plant_digest')}`, "
        + (
            "split as the plan dataset states it (test phrasings apart): "
            if "tasks" in str(data.get("completion_layout"))
            else f"split by suite (seed {data.get('split_seed')}): "
        )
        + ", ".join(f"{k} {v}" for k, v in (data.get("cases") or {}).items()),
        f"- trained on {data.get('train', {}).get('examples')} examples"
        f" ({data.get('train', {}).get('shortened', 0)} shown fewer history events, "
        f"{data.get('train', {}).get('skipped', 0)} skipped) with at most {hp.get('max_tokens')} tokens each"
        + (f"; --limit {data.get('limit')}" if data.get("limit") else ""),
        f"- loss on the completion only (prompt tokens masked); completion layout: {data.get('completion_layout')}",
        *(
            [f"- scenarios with fault `{data['holdout_fault']}` held out of training"]
            if data.get("holdout_fault")
            else []
        ),
        *(
            [f"- oversampled `{data['oversample']['spec']}`: {data['oversample']['extra_examples']} extra examples"]
            if data.get("oversample")
            else []
        ),
        *(
            [
                f"- validated on a seeded sample of {data['validation_sample']['cases']} of the "
                f"{data['validation_sample']['of']} validation cases"
            ]
            if data.get("validation_sample")
            else []
        ),
        "",
        "## Training",
        f"- seed {card.get('seed')}, {hp.get('epochs')} epoch(s), lr {hp.get('lr')}, {hp.get('schedule')} schedule, "
        f"warmup {hp.get('warmup_ratio')}, gradient accumulation {hp.get('grad_accum')}, clip {hp.get('max_grad_norm')}, "
        f"precision {hp.get('precision')}, device {hp.get('device')}",
    ]
    if card.get("recipe"):
        manager = "tasks" in str(data.get("completion_layout"))
        lines.append(
            f"- recipe: `{card['recipe']}` (the plant file fixes the prompt layout the examples are "
            "rendered with: "
            + (
                "the manager template, the modules' capabilities and the planning examples)"
                if manager
                else "each operator's template and history window)"
            )
        )
    if card.get("method") == "lora":
        lines.append(
            f"- LoRA r {hp.get('lora_r')}, alpha {hp.get('lora_alpha')}, dropout {hp.get('lora_dropout')} "
            f"on {', '.join(hp.get('lora_targets', []))}; {card.get('trainable_parameters')} trainable parameters"
        )
    wall = card.get("wall_seconds", {})
    lines += [
        f"- wall time {wall.get('with_loading', wall.get('total'))} s (training {wall.get('train')} s), "
        f"peak memory {card.get('peak_rss_gb')} GB, torch threads {hp.get('threads')}",
        "",
        "| epoch | train loss | validation loss | token accuracy | command strict | command lenient | n |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in card.get("epochs", []):
        v = e.get("validation", {})
        c = v.get("command", {})
        lines.append(
            f"| {e['epoch']} | {_fmt(e.get('train_loss'))} | {_fmt(v.get('loss'))} | "
            f"{_fmt(v.get('token_accuracy'))} | {_fmt(c.get('strict'))} | {_fmt(c.get('lenient'))} | "
            f"{_fmt(c.get('n'))} |"
        )
    plan_rows = [e for e in card.get("evaluation") or [] if e.get("kind") == "plans"]
    command_rows = [e for e in card.get("evaluation") or [] if e.get("kind") != "plans"]
    if plan_rows:
        lines += [
            "",
            "## Plan evaluation",
            "",
            "The manager plans each order (greedy); exact: the routed plan equals the expected one; "
            "valid: the manager accepts it; same modules: the right stations in the right order. "
            "Recorded by `shopfloor eval --card` on a plan dataset.",
            "",
            "| model | dataset | selection | decoding | exact % | valid % | same modules % | n |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for e in plan_rows:
            sel = _selection(e)
            p = e["plans"]
            lines.append(
                f"| `{e['model']}` | `{e['dataset']}` | {sel} | {'grammar' if e['grammar'] else 'free-form'} | "
                f"{p['exact'] * 100:.1f} | {p['valid'] * 100:.1f} | {p['modules'] * 100:.1f} | {p['n']} |"
            )
    if command_rows:
        lines += [
            "",
            "## Evaluation",
            "",
            "Command correctness, strict / lenient % (n), greedy; recorded by `shopfloor eval --card` (`add_evaluation`, here from the runs' `--json` reports). "
            "Selection: the dataset, its split (by suite, the split training used) and tags.",
            "",
            "| model | dataset | selection | decoding | overall | sop | unexpected |",
            "|---|---|---|---|---|---|---|",
        ]
        for e in command_rows:
            sel = _selection(e)
            lines.append(
                f"| `{e['model']}` | `{e['dataset']}` | {sel} | "
                f"{'grammar' if e['grammar'] else 'free-form'} | {_pct(e['overall'])} | {_pct(e['sop'])} | "
                f"{_pct(e['unexpected'])} |"
            )
    art = card.get("artifacts", {})
    lines += ["", "## Files"]
    for k, v in art.items():
        lines.append(
            f"- {k}: `{v}`"
            if not isinstance(v, dict)
            else f"- {k}: `{v.get('path')}` ({v.get('bytes')} bytes, sha256 `{v.get('sha256', '')[:16]}`)"
        )
    if card.get("notes"):
        lines += ["", "## Notes"] + [f"- {n}" for n in card["notes"]]
    return "\n".join(lines) + "\n"
