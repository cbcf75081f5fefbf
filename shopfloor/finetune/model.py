"""The base model in transformers, from the same GGUF file the runtime loads (needs torch).

transformers 5.x dequantizes a GGUF file into a plain model (~30-45 s for Gemma 3 270M).
:func:`dequantized_checkpoint` does that once per GGUF file and keeps the result as an
ordinary safetensors checkpoint in the cache (``save_pretrained`` refuses a GGUF-loaded
model until its quantization marks are removed); later runs load it in a second or two.
Its ``config.json`` is also the ``--base`` the LoRA-to-GGUF converter needs.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

from shopfloor.llm.catalog import BaseSpec

CACHE_ENV = "SHOPFLOOR_CACHE"
#: The projections of every Gemma 3 block (attention and MLP): the paper's LoRA targets.
LORA_TARGETS = ("q_proj", "k_proj", "v_proj", "o_proj", "gate_proj", "up_proj", "down_proj")


def cache_dir() -> Path:
    return Path(os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "shopfloor")


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def dequantized_checkpoint(spec: BaseSpec, log=print) -> tuple[Path, Path, str]:
    """(checkpoint dir, GGUF path, GGUF sha256) of base ``spec``; builds the checkpoint once."""
    import torch
    from transformers import AutoModelForCausalLM

    gguf = Path(spec.gguf())
    if not gguf.is_file():
        raise FileNotFoundError(f"base {spec.name!r}: no GGUF file at {gguf}")
    digest = file_sha256(gguf)
    target = cache_dir() / "bases" / f"{spec.name}-{digest[:12]}"
    if (target / "config.json").is_file() and (target / "model.safetensors").is_file():
        return target, gguf, digest
    log(f"dequantizing {gguf.name} into {target} (once; about a minute)")
    model = AutoModelForCausalLM.from_pretrained(str(gguf.parent), gguf_file=gguf.name, dtype=torch.float32)
    # A GGUF-loaded model refuses save_pretrained ("quantized with gguf and is not
    # serializable"); the weights are plain float32 by now, so drop the marks.
    if hasattr(model.config, "quantization_config"):
        del model.config.quantization_config
    model.hf_quantizer = None  # type: ignore[assignment,unused-ignore]
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=target.name + ".", dir=target.parent))
    try:
        model.save_pretrained(tmp)
        (tmp / "source.json").write_text(json.dumps({"gguf": gguf.name, "sha256": digest}, indent=2) + "\n")
        if target.exists():
            shutil.rmtree(target)
        tmp.rename(target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return target, gguf, digest


def load_causal_lm(checkpoint: Path, dtype):
    from transformers import AutoModelForCausalLM

    return AutoModelForCausalLM.from_pretrained(str(checkpoint), dtype=dtype)


def add_lora(model, r: int = 16, alpha: int = 32, dropout: float = 0.05, targets: tuple[str, ...] = LORA_TARGETS):
    """Wrap ``model`` with trainable LoRA weights (kept in float32 whatever the base dtype)."""
    import torch
    from peft import LoraConfig, get_peft_model

    config = LoraConfig(
        r=r, lora_alpha=alpha, lora_dropout=dropout, target_modules=list(targets), bias="none", task_type="CAUSAL_LM"
    )
    peft_model = get_peft_model(model, config)
    for p in peft_model.parameters():
        if p.requires_grad and p.dtype != torch.float32:
            p.data = p.data.float()
    return peft_model


def restored_peft(adapter_gguf: Path, model) -> Path:
    """A PEFT folder converted from ``adapter_gguf``, cached by the file's digest."""
    from shopfloor.finetune.convert import peft_from_gguf_adapter

    digest = hashlib.sha256(Path(adapter_gguf).read_bytes()).hexdigest()[:16]
    target = cache_dir() / "peft" / digest
    if not (target / "adapter_config.json").is_file():
        base = getattr(getattr(model, "config", None), "_name_or_path", "") or ""
        peft_from_gguf_adapter(Path(adapter_gguf), target, Path(base))
    return target


def load_lora(model, adapter_dir):
    """Wrap ``model`` with a trained LoRA adapter (a ``peft/`` folder), trainable, to go on
    training it (``shopfloor finetune --init-adapter models/NAME``): same rank, alpha and
    targets as it was trained with, weights in float32."""
    import torch
    from peft import PeftModel

    adapter_dir = Path(adapter_dir)
    if (adapter_dir / "peft" / "adapter_config.json").is_file():
        adapter_dir = adapter_dir / "peft"
    elif not (adapter_dir / "adapter_config.json").is_file() and (adapter_dir / "adapter.gguf").is_file():
        # A committed model keeps adapter.gguf, not peft/: convert it back (exact for f16).
        adapter_dir = restored_peft(adapter_dir / "adapter.gguf", model)
    if not (adapter_dir / "adapter_config.json").is_file():
        raise FileNotFoundError(
            f"{adapter_dir}: no LoRA adapter here (expected adapter_config.json, or a "
            "model folder with peft/ as `shopfloor finetune` writes it)"
        )
    peft_model = PeftModel.from_pretrained(model, str(adapter_dir), is_trainable=True)
    for p in peft_model.parameters():
        if p.requires_grad and p.dtype != torch.float32:
            p.data = p.data.float()
    return peft_model


def trainable_parameters(model) -> int:
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
