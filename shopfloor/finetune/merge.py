"""Interpolate two LoRA adapters of one base model: ``(1 - w) * delta_a + w * delta_b``, exactly.

A LoRA adapter changes a weight by ``delta = (alpha / r) * B @ A``. Averaging ``A`` and ``B`` of
two adapters does not average their deltas; concatenating them along the rank does:

    A = [A_a; A_b]                                 (r_a + r_b rows)
    B = [(1 - w) s_a B_a, w s_b B_b]               (s = alpha / r of each adapter)

with ``lora_alpha = r = r_a + r_b`` (scale 1), so ``B @ A`` is the weighted sum of the two deltas.
The result is an ordinary PEFT adapter (rank ``r_a + r_b``) that llama.cpp's converter turns into
a GGUF adapter like any trained one.

The use: where ``b`` was trained from ``a`` (``--init-adapter``), ``w`` between 0 and 1 walks the
straight line between them in weight space (``a + w (b - a)``), the weight-space ensembling of
WiSE-FT (Wortsman et al., 2022). It keeps more of what ``a`` could do than training ``b`` for
fewer steps would, at no training cost. Choose ``w`` before looking at held-out results.
"""

from __future__ import annotations

import json
from pathlib import Path

WEIGHTS_FILE = "adapter_model.safetensors"
CONFIG_FILE = "adapter_config.json"


class MergeError(ValueError):
    """The two adapters cannot be interpolated (another base, other modules, DoRA/rsLoRA, ...)."""


def _check_weight(weight: float) -> None:
    if not 0.0 <= weight <= 1.0:
        raise MergeError(f"weight must lie in [0, 1], got {weight}")


def _config(peft_dir: Path) -> dict:
    path = Path(peft_dir) / CONFIG_FILE
    if not path.is_file():
        raise MergeError(f"{peft_dir}: no {CONFIG_FILE} (not a PEFT adapter folder)")
    cfg = json.loads(path.read_text(encoding="utf-8"))
    if cfg.get("peft_type") != "LORA":
        raise MergeError(f"{peft_dir}: peft_type {cfg.get('peft_type')!r}, only LORA adapters interpolate")
    for flag in ("use_dora", "use_rslora"):
        if cfg.get(flag):
            raise MergeError(f"{peft_dir}: {flag} is set; only plain LoRA adapters interpolate exactly")
    if cfg.get("rank_pattern") or cfg.get("alpha_pattern"):
        raise MergeError(f"{peft_dir}: per-module rank or alpha patterns are not supported")
    if cfg.get("modules_to_save"):
        raise MergeError(f"{peft_dir}: modules_to_save holds full weights, which do not interpolate as LoRA")
    return cfg


def interpolate_state(a: dict, b: dict, weight: float, scale_a: float, scale_b: float) -> dict:
    """The rank-concatenated LoRA state (``lora_A``/``lora_B`` tensors) of ``(1-w) a + w b``, scale 1."""
    import torch

    if set(a) != set(b):
        only = sorted(set(a) ^ set(b))[:3]
        raise MergeError(f"the adapters adapt different weights (e.g. {only})")
    out = {}
    for key in sorted(a):
        if ".lora_A." in key:
            out[key] = torch.cat([a[key], b[key]], dim=0).contiguous()
        elif ".lora_B." in key:
            out[key] = torch.cat([(1 - weight) * scale_a * a[key], weight * scale_b * b[key]], dim=1).contiguous()
        else:
            raise MergeError(f"{key}: not a lora_A or lora_B weight")
    return out


def interpolate_adapters(a_dir: Path, b_dir: Path, weight: float, out_dir: Path) -> Path:
    """Write to ``out_dir`` the PEFT adapter ``(1 - weight) * a + weight * b`` (see the module doc)."""
    from safetensors.torch import load_file, save_file

    _check_weight(weight)
    ca, cb = _config(a_dir), _config(b_dir)
    for field in ("base_model_name_or_path", "target_modules", "bias", "task_type"):
        va, vb = ca.get(field), cb.get(field)
        if field == "target_modules":
            va, vb = sorted(va or []), sorted(vb or [])
        if va != vb:
            raise MergeError(f"the adapters differ in {field}: {va!r} and {vb!r}")
    state = interpolate_state(
        load_file(str(Path(a_dir) / WEIGHTS_FILE)),
        load_file(str(Path(b_dir) / WEIGHTS_FILE)),
        weight,
        ca["lora_alpha"] / ca["r"],
        cb["lora_alpha"] / cb["r"],
    )
    rank = int(ca["r"]) + int(cb["r"])
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    save_file(state, str(out_dir / WEIGHTS_FILE))
    cfg = {**ca, "r": rank, "lora_alpha": float(rank), "inference_mode": True}
    (out_dir / CONFIG_FILE).write_text(json.dumps(cfg, indent=2) + "\n", encoding="utf-8")
    return out_dir


def _peft_of(folder: Path, checkpoint: Path, scratch: Path) -> Path:
    """The PEFT folder of a model folder: its ``peft/``, else its ``adapter.gguf`` converted back."""
    from shopfloor.finetune.convert import peft_from_gguf_adapter
    from shopfloor.llm.catalog import ADAPTER_FILE

    folder = Path(folder)
    if (folder / "peft" / CONFIG_FILE).is_file():
        return folder / "peft"
    if (folder / CONFIG_FILE).is_file():
        return folder
    if (folder / ADAPTER_FILE).is_file():
        return peft_from_gguf_adapter(folder / ADAPTER_FILE, scratch / folder.name, checkpoint)
    raise MergeError(f"{folder}: no LoRA adapter (peft/{CONFIG_FILE} or {ADAPTER_FILE})")


def _card(folder: Path) -> dict:
    path = Path(folder) / "card.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def interpolate_models(a: Path, b: Path, weight: float, out: Path, base: str = "gemma3-270m", log=print) -> dict:
    """Model folder ``out``: the adapter ``(1 - weight) * a + weight * b`` of two trained model
    folders (``models/NAME``, with ``peft/`` or only ``adapter.gguf``) of base ``base``, as GGUF
    for the runtime, with a card that records both parents and the weight. Both must have been
    trained on the same prompt layout (their cards' ``data.operator_options``). Returns the card."""
    import tempfile
    from datetime import UTC, datetime

    from shopfloor.finetune.card import code_commit, file_info, write_card
    from shopfloor.finetune.convert import convert_lora
    from shopfloor.finetune.model import dequantized_checkpoint
    from shopfloor.llm.catalog import ADAPTER_FILE, BASES

    card_a, card_b = _card(a), _card(b)
    for name, card in ((a, card_a), (b, card_b)):
        if card and card.get("base") not in (None, base):
            raise MergeError(f"{name}: trained on base {card.get('base')!r}, not {base!r}")
        if card and card.get("method") not in (None, "lora"):
            raise MergeError(f"{name}: method {card.get('method')!r}; only LoRA adapters interpolate")
    layout_a = (card_a.get("data") or {}).get("operator_options") or {}
    layout_b = (card_b.get("data") or {}).get("operator_options") or {}
    if layout_a != layout_b:
        raise MergeError(f"the models were trained on different prompt layouts: {layout_a} and {layout_b}")
    _check_weight(weight)
    checkpoint, _, _ = dequantized_checkpoint(BASES.get(base), log=log)
    out = Path(out)
    with tempfile.TemporaryDirectory(prefix="shopfloor-merge-") as tmp:
        pa, pb = _peft_of(a, checkpoint, Path(tmp) / "a"), _peft_of(b, checkpoint, Path(tmp) / "b")
        interpolate_adapters(pa, pb, weight, out / "peft")
    log(f"converting the interpolated adapter to {out / ADAPTER_FILE}")
    convert_lora(out / "peft", checkpoint, out / ADAPTER_FILE)
    parents = {
        "a": {"name": Path(a).name, "path": str(a), "recipe": card_a.get("recipe")},
        "b": {"name": Path(b).name, "path": str(b), "recipe": card_b.get("recipe")},
    }
    card = {
        **{k: v for k, v in card_b.items() if k not in ("validation", "evaluation", "epochs", "wall_seconds")},
        "name": out.name,
        "model_string": None,
        "base": base,
        "method": "lora",
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "code": code_commit(),
        "interpolated": {"weight": weight, "formula": "(1 - weight) * a + weight * b", **parents},
        "artifacts": {"peft": "peft/", "adapter": file_info(out / ADAPTER_FILE)},
        "recipe": f"shopfloor interpolate {a} {b} --weight {weight} --out {out}",
    }
    write_card(out, card)
    return card
