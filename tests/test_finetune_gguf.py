"""The trained adapter runs in the embedded runtime: a LoRA adapter trained for a few steps
on the real base, converted to GGUF, gives in llama.cpp (``Llama(model_path=<Q4_K_M base>,
lora_path=adapter.gguf)``) the greedy answers that transformers + PEFT give.

Slow (the real 270M base: ~1 min once to dequantize it into the cache, then 30-90 s
depending on the load of the machine); skipped without the training extra or when the converter cannot be fetched."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.slow

torch = pytest.importorskip("torch")
pytest.importorskip("transformers")
pytest.importorskip("peft")
llama_cpp = pytest.importorskip("llama_cpp")

from shopfloor.finetune.data import ExampleBuilder  # noqa: E402
from shopfloor.finetune.train import TrainConfig, seed_everything, train  # noqa: E402
from shopfloor.llm.answer import answer_fields  # noqa: E402

N_COMPARE = 2  # prompts compared
PREFIX_TOKENS = 12  # greedy tokens that must agree exactly, near ties or not
MAX_NEW = 64
NEAR_TIE = 0.5  # logit margin below which greedy decoding may go either way


def hf_greedy(model, prompt_ids: list[int], max_new: int, eos: int) -> list[int]:
    ids = torch.tensor([list(prompt_ids)])
    with torch.no_grad():
        out = model.generate(
            input_ids=ids,
            attention_mask=torch.ones_like(ids),
            do_sample=False,
            max_new_tokens=max_new,
            eos_token_id=eos,
            pad_token_id=eos,
        )
    return [int(t) for t in out[0, ids.shape[1] :] if int(t) != eos]


def llama_greedy(llm, prompt_ids: list[int], max_new: int) -> list[int]:
    """Greedy tokens as ``shopfloor.llm.local`` samples them (argmax of the last logits)."""
    import numpy as np

    llm.reset()
    llm.eval(list(prompt_ids))
    out: list[int] = []
    n_vocab = llm.n_vocab()
    for _ in range(max_new):
        logits = np.ctypeslib.as_array(llama_cpp.llama_get_logits_ith(llm.ctx, -1), shape=(n_vocab,))
        token = int(np.argmax(logits))
        if llama_cpp.llama_vocab_is_eog(llm._model.vocab, token):
            break
        out.append(token)
        llm.eval([token])
    return out


@pytest.fixture(scope="module")
def real_base():
    from shopfloor.finetune.model import dequantized_checkpoint
    from shopfloor.llm.catalog import BASES

    try:
        return dequantized_checkpoint(BASES.get("gemma3-270m"), log=lambda m: None)
    except (ImportError, FileNotFoundError) as exc:
        pytest.skip(f"no embedded base model: {exc}")


def test_converted_adapter_answers_like_peft(lab, real_base, tmp_path):
    from llama_cpp import Llama

    from shopfloor.finetune.convert import ConverterError, convert_lora, converter_dir
    from shopfloor.finetune.model import add_lora, load_causal_lm
    from shopfloor.finetune.sample import sop_walk
    from shopfloor.finetune.tokenization import LlamaCppTokenizer

    try:
        converter = converter_dir()
    except ConverterError as exc:
        pytest.skip(f"LoRA converter unavailable: {exc}")
    checkpoint, gguf, _ = real_base
    torch.set_num_threads(1 if torch.get_num_threads() > 1 else torch.get_num_threads())
    tok = LlamaCppTokenizer(gguf)
    try:
        cases = sop_walk(lab, "robot", seed=0) + sop_walk(lab, "robot", seed=1)
        examples, _ = ExampleBuilder(lab, tok, max_tokens=760).build_all(cases)
    finally:
        tok.close()
    # Trained on the prompts it is compared on: confident answers, so greedy decoding is
    # decided by the weights, not by rounding at a near tie.
    # Two SOP steps of different walks (a fault's alert text is not learned in one pass).
    sop = [ex for ex in examples if ex.type == "sop"]
    compare = [sop[0], sop[-1]][:N_COMPARE]
    seed_everything(0)
    model = add_lora(load_causal_lm(checkpoint, torch.float32), dropout=0.0)
    config = TrainConfig(
        epochs=3, lr=1e-3, grad_accum=1, warmup_ratio=0.0, eval_generate=0, precision="bf16", log_every=1000
    )
    train(model, None, compare, [], lab, config, log=lambda m: None)
    peft_dir = tmp_path / "peft"
    model.save_pretrained(str(peft_dir))
    adapter = convert_lora(peft_dir, checkpoint, tmp_path / "adapter.gguf", outtype="f16", converter=converter)
    assert adapter.stat().st_size < 20_000_000

    # One thread: two stall badly whenever other processes take a core (measured: 7x slower decoding).
    settings = dict(n_ctx=2048, n_threads=1, n_threads_batch=1, verbose=False)
    llm = Llama(model_path=str(gguf), lora_path=str(adapter), **settings)
    plain = Llama(model_path=str(gguf), **settings)
    try:
        tok = LlamaCppTokenizer(gguf)
        model.eval()
        for ex in compare:
            want_ids = hf_greedy(model, ex.prompt_ids, MAX_NEW, tok.eos_id)
            got_ids = llama_greedy(llm, ex.prompt_ids, MAX_NEW)
            got, want = tok.decode(got_ids), tok.decode(want_ids)
            print(f"{ex.id}: {got!r}")
            split = next((i for i, (a, b) in enumerate(zip(got_ids, want_ids)) if a != b), None)
            if split is None:
                assert answer_fields(got) == answer_fields(want), (got, want)
                continue
            # Apart only where transformers itself sees a near tie between the two tokens
            # (llama.cpp multiplies Q4_K/Q5_0 weights with 8-bit quantized activations).
            with torch.no_grad():
                logits = model(input_ids=torch.tensor([ex.prompt_ids + want_ids[:split]])).logits[0, -1]
            margin = float(logits[want_ids[split]] - logits[got_ids[split]])
            print(f"  apart at token {split}, margin {margin:.3f}")
            assert margin < NEAR_TIE, (split, margin, got, want)
            assert split >= PREFIX_TOKENS, (split, got, want)
        # The adapter changes the model (else agreement would prove nothing).
        import numpy as np

        def last_logits(m, ids):
            m.reset()
            m.eval(list(ids))
            return np.ctypeslib.as_array(llama_cpp.llama_get_logits_ith(m.ctx, -1), shape=(m.n_vocab(),)).copy()

        ids = compare[0].prompt_ids + compare[0].completion_ids[:3]
        assert np.abs(last_logits(llm, ids) - last_logits(plain, ids)).max() > 0.5
        tok.close()
    finally:
        llm.close()
        plain.close()


def test_full_model_gguf_keeps_the_base_tokenizer_and_weights(real_base, tmp_path):
    """The untrained base written as a whole model.gguf answers like the original file."""
    import numpy as np
    from llama_cpp import Llama

    from shopfloor.finetune.convert import write_full_gguf
    from shopfloor.finetune.model import load_causal_lm

    checkpoint, gguf, _ = real_base
    model = load_causal_lm(checkpoint, torch.float32)
    out = write_full_gguf(model.state_dict(), gguf, tmp_path / "model.gguf", "q8_0", name="test")
    del model
    assert 200_000_000 < out.stat().st_size < 400_000_000
    text = (
        "[Robot][Operator][12:04:00] Robot received a request from Storage Station to transport workpieces.\n\n"
        'Output:\n{"reason":"'
    )
    settings = dict(n_ctx=512, n_threads=1, n_threads_batch=1, verbose=False)
    answers, logits = [], []
    for path in (gguf, out):
        llm = Llama(model_path=str(path), **settings)
        try:
            ids = llm.tokenize(text.encode("utf-8"), add_bos=True, special=False)
            answers.append((ids, llama_greedy(llm, ids, 8)))
            llm.reset()
            llm.eval(ids)
            logits.append(
                np.ctypeslib.as_array(llama_cpp.llama_get_logits_ith(llm.ctx, -1), shape=(llm.n_vocab(),)).copy()
            )
        finally:
            llm.close()
    assert answers[0] == answers[1]  # same tokens in, same greedy tokens out
    assert np.corrcoef(logits[0], logits[1])[0, 1] > 0.99


def test_a_committed_adapter_converts_back_to_peft_exactly(real_base, tmp_path):
    """``models/*/peft`` is not committed; training goes on from ``adapter.gguf`` converted
    back: converting that PEFT folder again gives the very same tensors."""
    import numpy as np
    from gguf import GGUFReader

    from shopfloor.finetune.convert import ConverterError, convert_lora, converter_dir, peft_from_gguf_adapter

    from .conftest import ROOT

    try:
        converter = converter_dir()
    except ConverterError as exc:
        pytest.skip(f"LoRA converter unavailable: {exc}")
    checkpoint, _, _ = real_base
    source = ROOT / "models" / "lab4" / "adapter.gguf"
    peft_dir = peft_from_gguf_adapter(source, tmp_path / "peft", checkpoint)
    again = convert_lora(peft_dir, checkpoint, tmp_path / "again.gguf", outtype="f16", converter=converter)
    want = {t.name: np.array(t.data) for t in GGUFReader(str(source)).tensors}
    got = {t.name: np.array(t.data) for t in GGUFReader(str(again)).tensors}
    assert set(got) == set(want) and len(want) == 252
    assert all(np.array_equal(got[k], want[k]) for k in want)
    assert float(GGUFReader(str(again)).fields["adapter.lora.alpha"].contents()) == 32.0
    with pytest.raises(ConverterError, match="not a LoRA adapter"):
        peft_from_gguf_adapter(real_base[1], tmp_path / "x", checkpoint)
