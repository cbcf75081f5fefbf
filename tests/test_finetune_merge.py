"""Interpolating two LoRA adapters (shopfloor.finetune.merge) on a tiny randomly initialised
Gemma 3 with real PEFT: the merged adapter's weights are exactly the weighted sum of the two
fine-tuned models' weights. Skipped without the training extra (torch, transformers, peft)."""

from __future__ import annotations

import json

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("transformers")
pytest.importorskip("peft")

from shopfloor.finetune.merge import MergeError, interpolate_adapters  # noqa: E402
from shopfloor.finetune.model import add_lora  # noqa: E402

from .tiny_models import one_thread, tiny_gemma3  # noqa: E402, F401 (one_thread: autouse fixture)


def tiny_base():
    return tiny_gemma3(64)


def saved_adapter(path, seed: int, r: int, alpha: int, targets=("q_proj", "v_proj", "up_proj")):
    model = add_lora(tiny_base(), r=r, alpha=alpha, dropout=0.0, targets=targets)
    torch.manual_seed(seed)
    with torch.no_grad():
        for name, p in model.named_parameters():
            if "lora_" in name:
                p.copy_(torch.randn_like(p) * 0.1)  # a fresh adapter's B is zero: make it trained-looking
    model.save_pretrained(str(path))
    return path


def merged_weights(adapter_dir) -> dict:
    from peft import PeftModel

    model = PeftModel.from_pretrained(tiny_base(), str(adapter_dir)).merge_and_unload()
    return {k: v.detach().clone() for k, v in model.state_dict().items()}


@pytest.mark.parametrize("weight", [0.0, 0.3, 1.0])
def test_the_interpolated_adapter_is_the_weighted_sum_of_the_two_models(tmp_path, weight):
    # Different ranks and scales (alpha / r = 2 and 4): each adapter's own scale must be kept.
    a = saved_adapter(tmp_path / "a", seed=1, r=4, alpha=8)
    b = saved_adapter(tmp_path / "b", seed=2, r=2, alpha=8)
    out = interpolate_adapters(a, b, weight, tmp_path / "ab")

    cfg = json.loads((out / "adapter_config.json").read_text())
    assert cfg["r"] == 6 and cfg["lora_alpha"] == 6.0
    wa, wb, got = merged_weights(a), merged_weights(b), merged_weights(out)
    base = {k: v for k, v in tiny_base().state_dict().items()}
    changed = [k for k in base if not torch.equal(wa[k], base[k])]
    assert changed, "the test adapters must change some weights"
    for k in base:
        want = (1 - weight) * wa[k] + weight * wb[k]
        assert torch.allclose(got[k], want, atol=1e-6), k


def test_adapters_that_cannot_be_interpolated_are_refused(tmp_path):
    a = saved_adapter(tmp_path / "a", seed=1, r=4, alpha=8)
    other = saved_adapter(tmp_path / "o", seed=2, r=4, alpha=8, targets=("q_proj",))
    with pytest.raises(MergeError, match="target_modules"):
        interpolate_adapters(a, other, 0.5, tmp_path / "x")
    with pytest.raises(MergeError, match=r"weight must lie in \[0, 1\]"):
        interpolate_adapters(a, a, 1.5, tmp_path / "x")
    with pytest.raises(MergeError, match="not a PEFT adapter"):
        interpolate_adapters(a, tmp_path / "missing", 0.5, tmp_path / "x")
    assert not (tmp_path / "x").exists()
