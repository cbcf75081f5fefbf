"""The training pipeline on a tiny randomly initialised Gemma 3 (same architecture, tiny
dimensions) with a word-level tokenizer built here: runs in seconds. Skipped without the
training extra (torch, transformers, peft)."""

from __future__ import annotations

import json

import pytest

torch = pytest.importorskip("torch")
transformers = pytest.importorskip("transformers")
pytest.importorskip("peft")
tokenizers = pytest.importorskip("tokenizers")

from shopfloor.dataset.export import rows  # noqa: E402
from shopfloor.finetune.data import IGNORE, ExampleBuilder, load_splits  # noqa: E402
from shopfloor.finetune.main import run_finetune  # noqa: E402
from shopfloor.finetune.model import add_lora  # noqa: E402
from shopfloor.finetune.sample import sample_dataset  # noqa: E402
from shopfloor.finetune.tokenization import HFTokenizer  # noqa: E402
from shopfloor.finetune.train import (  # noqa: E402
    TrainConfig,
    completion_loss,
    evaluate_loss,
    seed_everything,
    supervised_tail,
    tail_logits,
    train,
)

from .tiny_models import one_thread, tiny_gemma3  # noqa: E402, F401 (one_thread: autouse fixture)

MODULES = ["robot", "inspection_station"]


@pytest.fixture(scope="module")
def sample(lab, tmp_path_factory):
    out = tmp_path_factory.mktemp("finetune") / "sample"
    sample_dataset(lab, out, modules=MODULES, walks=4)
    return out


@pytest.fixture(scope="module")
def tokenizer(lab, sample):
    """A word-level tokenizer whose vocabulary is the sample's prompts and answers."""
    from tokenizers import Tokenizer, models, pre_tokenizers
    from transformers import PreTrainedTokenizerFast

    splits = load_splits(sample, lab)
    texts = [
        t
        for r in rows(lab, splits.train + splits.validation + splits.test, "trl")
        for t in (r["prompt"], r["completion"])
    ]
    pre = pre_tokenizers.Whitespace()
    vocab = {"[PAD]": 0, "[EOS]": 1, "[BOS]": 2, "[UNK]": 3}
    for text in texts + ['{"reason":"x", "command":"y"}']:
        for word, _ in pre.pre_tokenize_str(text):
            vocab.setdefault(word, len(vocab))
    tok = Tokenizer(models.WordLevel(vocab, unk_token="[UNK]"))
    tok.pre_tokenizer = pre
    fast = PreTrainedTokenizerFast(
        tokenizer_object=tok, bos_token="[BOS]", eos_token="[EOS]", pad_token="[PAD]", unk_token="[UNK]"
    )
    return HFTokenizer(fast)


@pytest.fixture()
def examples(lab, sample, tokenizer):
    splits = load_splits(sample, lab)
    builder = ExampleBuilder(lab, tokenizer, max_tokens=4096)
    train_ex, _ = builder.build_all(splits.train)
    return sorted(train_ex, key=len), []  # shortest (the robot's) first: faster steps


def vocab_size(tokenizer) -> int:
    return len(tokenizer.tokenizer)


def test_the_loss_is_on_the_completion_only_and_equals_the_full_sequence_loss(examples, tokenizer):
    model = tiny_gemma3(vocab_size(tokenizer))
    ex = examples[0][0]
    labels = ex.labels
    assert all(v == IGNORE for v in labels[: len(ex.prompt_ids)])
    assert all(v != IGNORE for v in labels[len(ex.prompt_ids) :])
    k = supervised_tail(labels)
    assert k == len(ex.completion_ids) + 1
    model.eval()
    with torch.no_grad():
        tail, n, _ = completion_loss(model, ex)
        full = model(input_ids=torch.tensor([ex.input_ids]), labels=torch.tensor([labels])).loss
    assert n == len(ex.completion_ids)
    assert torch.allclose(tail, full, atol=1e-5)
    assert labels.count(IGNORE) == len(ex.prompt_ids)
    # The 2-D output layer on the tail gives the model's own logits_to_keep logits, under PEFT too.
    lora = add_lora(model, r=4, alpha=8, dropout=0.0)
    torch.nn.init.normal_(lora.base_model.model.model.layers[0].self_attn.q_proj.lora_B.default.weight)
    lora.eval()
    with torch.no_grad():
        ids = torch.tensor([ex.input_ids])
        mine = tail_logits(lora, ids, k)
        theirs = lora(input_ids=ids, logits_to_keep=k).logits[0]
    assert torch.allclose(mine, theirs, atol=1e-5)


@pytest.mark.parametrize("method", ["lora", "full"])
def test_the_loss_falls_on_a_small_set(examples, tokenizer, lab, method):
    train_ex, _ = examples
    small = train_ex[:4]
    model = tiny_gemma3(vocab_size(tokenizer))
    if method == "lora":
        model = add_lora(model, r=8, alpha=16, dropout=0.0)
    config = TrainConfig(
        method=method,
        epochs=6,
        lr=3e-2 if method == "lora" else 3e-3,
        grad_accum=2,
        warmup_ratio=0.0,
        eval_generate=0,
        precision="fp32",
        log_every=1000,
    )
    before = evaluate_loss(model, small, config)["loss"]
    seed_everything(0)
    history = train(model, tokenizer, small, small, lab, config, log=lambda m: None)
    after = evaluate_loss(model, small, config)["loss"]
    assert after < 0.8 * before, (before, after, [e.train_loss for e in history])
    assert history[-1].train_loss < history[0].train_loss
    assert [e.epoch for e in history] == list(range(1, 7)) and all(e.steps == 2 for e in history)


def test_same_seed_same_losses(examples, tokenizer, lab):
    train_ex, _ = examples

    def run():
        model = add_lora(tiny_gemma3(vocab_size(tokenizer)), r=4, alpha=8, dropout=0.1)
        config = TrainConfig(epochs=2, lr=1e-2, grad_accum=2, eval_generate=0, precision="bf16", log_every=1000)
        seed_everything(3)
        return [e.train_loss for e in train(model, tokenizer, train_ex[:6], [], lab, config, log=lambda m: None)]

    assert run() == run()


def test_run_finetune_writes_the_adapter_and_the_card(examples, tokenizer, lab, sample, tmp_path):
    splits = load_splits(sample, lab)
    model = add_lora(tiny_gemma3(vocab_size(tokenizer)), r=4, alpha=8)
    config = TrainConfig(epochs=2, lr=1e-2, grad_accum=4, eval_generate=2, max_new_tokens=8, precision="bf16")
    if not splits.validation:  # a sample this small may hash every suite into train
        splits.validation, splits.train = splits.train[-3:], splits.train[:-3]
    converted = []

    def convert(trained, out_dir):
        assert (out_dir / "peft" / "adapter_config.json").is_file()  # saved before
        converted.append(trained)
        (out_dir / "adapter.gguf").write_bytes(b"GGUF stand-in")
        return {"format": "test"}

    longest = max(len(ExampleBuilder(lab, tokenizer).build(c)) for c in splits.train[:10])
    out = tmp_path / "models" / "tiny"
    logs = []
    card = run_finetune(
        model,
        tokenizer,
        lab,
        splits,
        config,
        out,
        base="gemma3-270m",
        dataset=sample,
        max_tokens=longest - 1,
        limit=10,
        base_info={"gguf": "tiny"},
        convert=convert,
        log=logs.append,
    )
    on_disk = json.loads((out / "card.json").read_text())
    assert on_disk == json.loads(json.dumps(card))
    assert card["base"] == "gemma3-270m" and card["method"] == "lora" and card["seed"] == 0
    assert len(card["data"]["manifest_sha256"]) == 64 and card["data"]["plant"] == "lab"
    assert card["data"]["train"]["examples"] <= 10 and card["data"]["limit"] == 10
    assert card["data"]["train"]["shortened"] + card["data"]["train"]["skipped"] > 0  # max_tokens bites
    assert card["hyperparameters"]["lora_r"] == 4 and card["hyperparameters"]["max_tokens"] == longest - 1
    assert [e["epoch"] for e in card["epochs"]] == [1, 2]
    for e in card["epochs"]:
        assert e["train_loss"] > 0 and e["validation"]["loss"] > 0
        assert e["validation"]["command"]["n"] == 2 and 0 <= e["validation"]["command"]["strict"] <= 1
    assert card["validation"]["token_accuracy"] is not None and card["wall_seconds"]["total"] > 0
    assert (out / "peft" / "adapter_config.json").is_file() and converted == [model]
    assert card["artifacts"]["adapter"]["path"] == "adapter.gguf"
    md = (out / "card.md").read_text()
    assert "| epoch | train loss" in md and "manifest sha256" in md
    assert any("fewer history events" in m for m in logs)


def test_full_fine_tuning_writes_a_checkpoint_and_the_card(examples, tokenizer, lab, sample, tmp_path):
    splits = load_splits(sample, lab)
    splits.validation, splits.train = [], splits.train[:4]
    config = TrainConfig(method="full", epochs=1, lr=1e-3, grad_accum=2, eval_generate=0, precision="bf16")
    card = run_finetune(
        tiny_gemma3(vocab_size(tokenizer)),
        tokenizer,
        lab,
        splits,
        config,
        tmp_path / "full",
        base="gemma3-270m",
        dataset=sample,
        max_tokens=None,
        log=lambda m: None,
    )
    assert (tmp_path / "full" / "model" / "config.json").is_file() and card["method"] == "full"
    assert "lora_r" not in card["hyperparameters"] and card["trainable_parameters"] > 20_000
    assert any("no validation split" in n for n in card["notes"]) and card["model_string"] is None


def test_an_adapter_reloads_trainable_to_go_on_training(examples, tokenizer, tmp_path):
    """`--init-adapter`: the saved adapter comes back with the same weights, trainable, and
    a training step moves it; a folder without an adapter is a clear error."""
    from shopfloor.finetune.model import load_lora

    seed_everything(0)
    trained = add_lora(tiny_gemma3(vocab_size(tokenizer)), r=4, alpha=8)
    with torch.no_grad():
        for name, p in trained.named_parameters():
            if "lora_B" in name:
                p.add_(0.01)  # a fresh adapter's B is zero: make it a trained-looking one
    (tmp_path / "m").mkdir()
    trained.save_pretrained(str(tmp_path / "m" / "peft"))
    saved = {n: p.detach().clone() for n, p in trained.named_parameters() if p.requires_grad}

    seed_everything(0)
    again = load_lora(tiny_gemma3(vocab_size(tokenizer)), tmp_path / "m")
    loaded = {n: p for n, p in again.named_parameters() if p.requires_grad}
    assert set(loaded) == set(saved) and loaded
    for n, p in loaded.items():
        assert p.dtype == torch.float32 and torch.equal(p.detach(), saved[n]), n
    ex = examples[0][0]
    ids = torch.tensor([ex.input_ids])
    labels = torch.tensor([ex.labels])
    loss = again(input_ids=ids, labels=labels).loss
    loss.backward()
    assert any(p.grad is not None and p.grad.abs().sum() > 0 for p in loaded.values())

    with pytest.raises(FileNotFoundError, match="no LoRA adapter"):
        load_lora(tiny_gemma3(vocab_size(tokenizer)), tmp_path / "empty")


def test_the_recipe_names_every_choice():
    from pathlib import Path

    from shopfloor.finetune.main import recipe

    r = recipe(
        dataset=Path("datasets/lab"),
        plant=Path("plants/lab.yaml"),
        base="gemma3-270m",
        method="lora",
        epochs=1,
        out=Path("models/lab2"),
        device="cpu",
        seed=3,
        lr=1e-4,
        max_tokens=2500,
        grad_accum=4,
        holdout_fault="switch_stuck",
        init_adapter=Path("models/lab"),
        operator_options={"sop_calls": True, "latest_event": True},
    )
    for part in (
        "--sop-calls",
        "--latest-event",
        "--dataset datasets/lab",
        "--epochs 1",
        "--lr 0.0001",
        "--grad-accum 4",
        "--max-tokens 2500",
        "--holdout-fault switch_stuck",
        "--init-adapter models/lab",
        "--seed 3",
        "--out models/lab2",
    ):
        assert part in r, part


def test_a_plan_dataset_trains_the_manager_and_scores_its_plans(lab, tmp_path):
    """`finetune --dataset <plans>`: the examples are the manager prompt and the plan, the
    validation generates plans and scores them exactly, and the card says it is the manager's."""
    from tokenizers import Tokenizer, models, pre_tokenizers
    from transformers import PreTrainedTokenizerFast

    from shopfloor.dataset.plans import generate_plans, load_order_spec, plan_json
    from shopfloor.prompts import PromptRenderer

    from .conftest import ROOT

    generate_plans(
        lab, load_order_spec(ROOT / "plants" / "generators" / "lab_orders.yaml"), tmp_path / "plans", 24, seed=5
    )
    splits = load_splits(tmp_path / "plans", lab)
    assert splits.train and splits.validation
    renderer = PromptRenderer(lab)
    pre = pre_tokenizers.Whitespace()
    vocab = {"[PAD]": 0, "[EOS]": 1, "[BOS]": 2, "[UNK]": 3}
    for c in splits.train + splits.validation:
        for text in (renderer.manager(c.order), plan_json(c.reason, c.tasks)):
            for word, _ in pre.pre_tokenize_str(text):
                vocab.setdefault(word, len(vocab))
    tok = Tokenizer(models.WordLevel(vocab, unk_token="[UNK]"))
    tok.pre_tokenizer = pre
    tokenizer = HFTokenizer(
        PreTrainedTokenizerFast(
            tokenizer_object=tok, bos_token="[BOS]", eos_token="[EOS]", pad_token="[PAD]", unk_token="[UNK]"
        )
    )
    ex = ExampleBuilder(lab, tokenizer).build(splits.train[0])
    assert ex.type == "plan" and ex.labels.count(IGNORE) == len(ex.prompt_ids)
    model = add_lora(tiny_gemma3(len(vocab)), r=4, alpha=8)
    config = TrainConfig(epochs=1, lr=1e-2, grad_accum=4, eval_generate=2, precision="bf16")
    card = run_finetune(
        model,
        tokenizer,
        lab,
        splits,
        config,
        tmp_path / "models" / "mes",
        base="gemma3-270m",
        dataset=tmp_path / "plans",
        limit=8,
        log=lambda m: None,
    )
    assert "tasks" in card["data"]["completion_layout"]
    command = card["epochs"][0]["validation"]["command"]
    assert command["n"] == 2 and command["strict"] == command["lenient"] in (0.0, 0.5, 1.0)
    assert "manager (MES) agent" in (tmp_path / "models" / "mes" / "card.md").read_text()
