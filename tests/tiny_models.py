"""A tiny randomly initialised Gemma 3 (the embedded model's architecture, tiny dimensions) for
the training-extra tests: builds in milliseconds. Import only where torch and transformers are."""

from __future__ import annotations

import pytest


def tiny_gemma3(vocab_size: int):
    import torch
    from transformers import Gemma3ForCausalLM, Gemma3TextConfig

    config = Gemma3TextConfig(
        vocab_size=vocab_size,
        hidden_size=32,
        intermediate_size=64,
        num_hidden_layers=2,
        num_attention_heads=2,
        num_key_value_heads=1,
        head_dim=16,
        sliding_window=64,
        layer_types=["sliding_attention", "full_attention"],
        max_position_embeddings=4096,
        pad_token_id=0,
        eos_token_id=1,
        bos_token_id=2,
        query_pre_attn_scalar=16,
    )
    torch.manual_seed(0)
    model = Gemma3ForCausalLM(config)
    # Tied output layer: with the usual 0.02 init every logit is near 0 whatever the hidden
    # state, and a frozen-embedding LoRA could never fit anything.
    torch.nn.init.normal_(model.model.embed_tokens.weight, std=0.15)
    return model


@pytest.fixture(autouse=True)
def one_thread():
    """Tiny tensors: one thread is faster, and far faster when others load the CPU too. Autouse in
    every test module that imports it."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)
