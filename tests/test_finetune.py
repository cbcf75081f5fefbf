"""Fine-tuning without torch: names of trained models, examples with the prompt masked,
``--max-tokens`` by showing fewer events, the SOP-walk sample dataset."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from shopfloor.calls import parse_and_bind
from shopfloor.dataset import Manifest, TestCase, TestPoint, write_dataset
from shopfloor.dataset.export import rows
from shopfloor.events import Event
from shopfloor.finetune import adapter_path, resolve_local_model, split_model_name
from shopfloor.finetune.data import (
    IGNORE,
    REASON_MAX,
    ExampleBuilder,
    completion_text,
    grammar_reason,
    load_splits,
    manifest_digest,
)
from shopfloor.finetune.sample import sample_dataset, sop_walk
from shopfloor.llm.catalog import BASES, models_dir, trained_models
from shopfloor.plant.loader import load_plant
from shopfloor.registry import UnknownName
from shopfloor.sop import SopProgram

from .conftest import PLANTS, ROOT


class CharTokenizer:
    """One token per character (BOS 2, EOS 1): enough to check what is masked."""

    eos_id = 1
    bos_id = 2

    def encode(self, text: str, bos: bool = False) -> list[int]:
        return ([self.bos_id] if bos else []) + [ord(c) + 10 for c in text]

    def decode(self, ids) -> str:
        return "".join(chr(i - 10) for i in ids if i >= 10)


def _case(lab, n_history: int = 0, expected="conveyor_1_run('forward', 13)", cid="c0") -> TestCase:
    scope = "Inspection Station"
    history = [
        Event(t=43440 + i, scope=scope, source="System", text=f"A workpiece passes BG{10 + i}.")
        for i in range(n_history)
    ]
    new = [Event(t=43500, scope=scope, source="System", text="BG56 detects a workpiece at the infeed of conveyor C1.")]
    return TestCase(
        id=cid,
        point=TestPoint(module="inspection_station", agent="inspection_operator", history=history, new=new),
        expected=expected,
        reason='carrier at "the" infeed\n',
        type="sop",
    )


# --- names of trained models ------------------------------------------------------------


def test_model_strings_split_into_base_and_trained_model():
    assert split_model_name("local/gemma3-270m+lab-v1") == ("gemma3-270m", "lab-v1")
    assert split_model_name("gemma3-270m") == ("gemma3-270m", None)
    with pytest.raises(ValueError, match="nothing after"):
        split_model_name("local/gemma3-270m+")


def test_adapter_path_names_the_models_there_are(tmp_path, monkeypatch):
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(tmp_path))
    assert models_dir() == tmp_path
    (tmp_path / "lab-v1").mkdir()
    (tmp_path / "lab-v1" / "adapter.gguf").write_bytes(b"GGUF")
    (tmp_path / "lab-v1" / "card.json").write_text(json.dumps({"base": "gemma3-270m"}))
    assert adapter_path("lab-v1") == tmp_path / "lab-v1" / "adapter.gguf"
    assert trained_models() == ["lab-v1"]
    with pytest.raises(UnknownName, match="Did you mean 'lab-v1'") as err:
        adapter_path("lab-v2")
    assert "shopfloor finetune" in str(err.value)
    with pytest.raises(ValueError, match="letters, digits"):
        adapter_path("../etc")


def test_resolving_a_model_string_checks_the_base(tmp_path, monkeypatch):
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(tmp_path))
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "adapter.gguf").write_bytes(b"GGUF")
    (tmp_path / "m" / "card.json").write_text(json.dumps({"base": "gemma3-270m"}))
    files = resolve_local_model("local/gemma3-270m+m")
    assert files.gguf.name.endswith(".gguf") and files.adapter == tmp_path / "m" / "adapter.gguf"
    assert files.base == "gemma3-270m" and files.adapter_name == "m"
    assert resolve_local_model("local/gemma3-270m").adapter is None
    (tmp_path / "m" / "card.json").write_text(json.dumps({"base": "other-base"}))
    with pytest.raises(ValueError, match="trained on base 'other-base'"):
        resolve_local_model("local/gemma3-270m+m")
    with pytest.raises(UnknownName, match="unknown fine-tuning base"):
        resolve_local_model("local/gemma9+m")


def test_a_fully_fine_tuned_model_resolves_to_its_own_gguf(tmp_path, monkeypatch):
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(tmp_path))
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "model.gguf").write_bytes(b"GGUF")
    (tmp_path / "full" / "card.json").write_text(json.dumps({"base": "gemma3-270m", "method": "full"}))
    files = resolve_local_model("local/gemma3-270m+full")
    assert files.gguf == tmp_path / "full" / "model.gguf" and files.adapter is None
    assert trained_models() == ["full"]
    with pytest.raises(UnknownName, match="fully fine-tuned"):
        adapter_path("full")


def test_bases_are_models_the_embedded_runtime_knows():
    local = pytest.importorskip("shopfloor.llm.local")
    assert set(BASES.names()) <= set(local.LOCAL_MODELS.names())


# --- examples -----------------------------------------------------------------------------


def test_only_completion_tokens_carry_labels(lab):
    tok = CharTokenizer()
    case = _case(lab, n_history=3)
    ex = ExampleBuilder(lab, tok).build(case)
    assert ex.input_ids == ex.prompt_ids + ex.completion_ids
    labels = ex.labels
    n_prompt = len(ex.prompt_ids)
    assert labels[:n_prompt] == [IGNORE] * n_prompt
    assert labels[n_prompt:] == ex.completion_ids and IGNORE not in labels[n_prompt:]
    assert ex.completion_ids[-1] == tok.eos_id
    # The prompt is the export's, tokenized as the runtime does (BOS first).
    assert ex.prompt_ids[0] == tok.bos_id
    assert tok.decode(ex.prompt_ids) == rows(lab, [case], "trl")[0]["prompt"]
    answer = json.loads(tok.decode(ex.completion_ids))
    assert answer == {"reason": "carrier at 'the' infeed", "command": "conveyor_1_run('forward', 13)"}


def test_the_agent_sees_its_history_window(lab):
    tok = CharTokenizer()
    case = _case(lab, n_history=45)
    window = lab.plant.agents["inspection_operator"].history
    ex = ExampleBuilder(lab, tok).build(case)
    text = tok.decode(ex.prompt_ids)
    assert text == rows(lab, [case], "trl")[0]["prompt"]
    assert ex.history_dropped == 0  # the window is what the live agent sees, not a loss
    assert f"BG{10 + 45 - window + 1}." in text and f"BG{10 + 45 - window}." not in text


def test_the_completion_has_the_answer_grammars_layout(lab):
    text = completion_text("BG56 sees the carrier", "conveyor_1_run('forward', 13)")
    assert text == '{"reason":"BG56 sees the carrier", "command":"conveyor_1_run(\'forward\', 13)"}'
    long = grammar_reason("word " * 60)
    assert len(long) <= REASON_MAX and not long.endswith(" ")
    assert grammar_reason('a "quoted" \\ thing\n') == "a 'quoted' thing"
    grammar = pytest.importorskip("shopfloor.llm.grammar")
    fns = lab.plant.modules["inspection_station"].functions
    assert grammar.call_grammar(fns).matches(text)


@pytest.mark.parametrize("plant_file", PLANTS, ids=lambda p: p.stem)
def test_every_sop_step_of_the_plants_fits_a_reason_whole(plant_file):
    """A reason copies its step's text; the run time at the end of a conveyor step ("... for 13
    seconds to the inspection point.") must not be cut off (at 120 the lab's longest steps were)."""
    plant = load_plant(plant_file).plant
    texts = [step.text for module in plant.modules.values() for proc in module.sop for step in proc.steps]
    assert texts
    for text in texts:
        assert grammar_reason(text) == grammar_reason(text, limit=10**6), text


def test_the_expected_call_is_written_canonically(lab):
    tok = CharTokenizer()
    ex = ExampleBuilder(lab, tok).build(_case(lab, expected='conveyor_1_run(direction="forward", time=13.0)'))
    assert json.loads(tok.decode(ex.completion_ids))["command"] == "conveyor_1_run('forward', 13)"


def test_max_tokens_shows_fewer_history_events_then_skips(lab):
    tok = CharTokenizer()
    case = _case(lab, n_history=20)
    full = ExampleBuilder(lab, tok).build(case)
    short = ExampleBuilder(lab, tok, max_tokens=len(full) - 100).build(case)
    assert 0 < short.history_dropped < 20 and len(short) <= len(full) - 100
    text = tok.decode(short.prompt_ids)
    assert "BG56 detects a workpiece" in text  # the new event stays
    assert "BG10." not in text and f"BG{10 + 19}." in text  # the oldest go first
    none = ExampleBuilder(lab, tok, max_tokens=len(full) - 100).build(_case(lab, 0))
    assert none.history_dropped == 0
    examples, report = ExampleBuilder(lab, tok, max_tokens=200).build_all([case, _case(lab, 1, cid="c1")])
    assert examples == [] and report.skipped == ["c0", "c1"]
    _, report = ExampleBuilder(lab, tok, max_tokens=len(full) - 100).build_all([case, _case(lab, 0, cid="c1")])
    assert report.shortened == 1 and report.history_events_dropped == short.history_dropped


# --- data sets ------------------------------------------------------------------------------


def test_splits_are_the_exports_and_the_manifest_is_hashed(lab, tmp_path):
    suites = {f"s{i}": [_case(lab, 1, cid=f"s{i}-0")] for i in range(20)}
    write_dataset(tmp_path / "d", suites, Manifest(plant="lab", plant_digest=lab.digest, generator="test"))
    splits = load_splits(tmp_path / "d", lab)
    from shopfloor.dataset.export import split_cases

    assert splits.counts() == {k: len(v) for k, v in split_cases(suites, 0).items()}
    digest = manifest_digest(tmp_path / "d")
    assert digest and len(digest) == 64 and manifest_digest(tmp_path) is None
    write_dataset(tmp_path / "o", suites, Manifest(plant="sorter", plant_digest="x", generator="test"))
    with pytest.raises(ValueError, match="made for plant 'sorter'"):
        load_splits(tmp_path / "o", lab)
    with pytest.raises(FileNotFoundError, match="no such dataset directory"):
        load_splits(tmp_path / "missing", lab)


def test_sop_walk_cases_are_the_sop_programs_answers(lab):
    cases = sop_walk(lab, "inspection_station", seed=1)
    assert {c.type for c in cases} == {"sop", "unexpected"}
    fm = lab.plant.modules["inspection_station"].function_map
    program = SopProgram(lab, "inspection_station")
    for c in cases:
        parse_and_bind(c.expected, fm)
        if c.type == "sop":
            assert program.decide(c.point.events).call == c.expected
    assert [c.expected for c in cases if c.type == "sop"][:2] == [
        "conveyor_1_run('forward', 13)",
        "RFID_read_workpiece_info()",
    ]
    assert sop_walk(lab, "inspection_station", seed=1) == cases  # deterministic


def test_sample_dataset_reads_back(lab, tmp_path):
    m = sample_dataset(lab, tmp_path / "s", modules=["robot", "inspection_station"], walks=2)
    assert set(m.counts["module"]) == {"robot", "inspection_station"}
    splits = load_splits(tmp_path / "s", lab)
    assert sum(splits.counts().values()) == m.counts["total"]["cases"]


def test_a_mixture_concatenates_datasets_and_samples_a_replay_part(lab, tmp_path):
    """Several --dataset: each split by suite as alone (its test suites stay out of
    training), PATH:N samples N train cases reproducibly; the card lists every part."""
    from shopfloor.finetune.card import card_markdown
    from shopfloor.finetune.data import DatasetPart, load_mixture, load_splits, parse_oversample
    from shopfloor.finetune.main import recipe

    src = ROOT / "datasets" / "lab"
    a = load_splits(src, lab)
    parts = [DatasetPart.parse(src), DatasetPart.parse(f"{src}:25")]
    assert parts[1] == DatasetPart(src, 25) and str(parts[1]) == f"{src}:25"
    splits, info = load_mixture(parts, lab)
    assert len(splits.train) == len(a.train) + 25
    assert len(splits.test) == 2 * len(a.test)
    sampled = splits.train[len(a.train) :]
    assert {c.id for c in sampled} <= {c.id for c in a.train}
    again, _ = load_mixture(parts, lab)
    assert [c.id for c in again.train] == [c.id for c in splits.train]
    other, _ = load_mixture(parts, lab, sample_seed=1)
    assert [c.id for c in other.train] != [c.id for c in splits.train]
    assert info[1]["train_sample"] == 25 and info[1]["train_available"] == len(a.train)
    with pytest.raises(ValueError, match="positive"):
        DatasetPart.parse(f"{src}:0")
    text = recipe(
        dataset=parts,
        plant=Path("plants/lab.yaml"),
        base="gemma3-270m",
        method="lora",
        epochs=1,
        out=Path("models/x"),
        device="cpu",
        seed=0,
        lr=1e-4,
        max_tokens=2500,
        grad_accum=4,
        validation_limit=80,
        oversample="learner=wrong:4",
    )
    assert f"--dataset {src} --dataset {src}:25" in text
    assert "--validation-limit 80" in text and "--oversample learner=wrong:4" in text
    assert parse_oversample("learner=wrong:4") == ("learner", "wrong", 4)
    for bad in ("learner=wrong", "learner:4", "learner=wrong:1"):
        with pytest.raises(ValueError, match="TAG=VALUE:K"):
            parse_oversample(bad)
    md = card_markdown(
        {"name": "x", "data": {"dataset": " + ".join(map(str, parts)), "datasets": info}, "hyperparameters": {}}
    )
    assert f"25 of its {len(a.train)} train cases" in md


def test_reshape_repeats_tagged_train_cases_and_caps_validation(lab):
    from shopfloor.finetune.data import load_splits, reshape

    splits = load_splits(ROOT / "datasets" / "lab", lab)
    train, validation = list(splits.train), list(splits.validation)
    tagged = [c for c in train if c.tags.get("fault")]
    assert tagged and len(validation) > 5
    record = reshape(splits, ("fault", tagged[0].tags["fault"], 3), validation_limit=5, seed=1)
    same = [c for c in train if c.tags.get("fault") == tagged[0].tags["fault"]]
    assert len(splits.train) == len(train) + 2 * len(same)
    assert record["oversample"] == {
        "spec": f"fault={tagged[0].tags['fault']}:3",
        "cases": len(same),
        "extra_examples": 2 * len(same),
    }
    assert len(splits.validation) == 5 and {c.id for c in splits.validation} <= {c.id for c in validation}
    assert record["validation_sample"] == {"cases": 5, "of": len(validation)}


def test_an_evaluation_rows_selection_names_its_split_and_its_tags():
    from shopfloor.finetune.card import _selection

    assert _selection({"split": "validation", "tags": {"learner": "wrong"}}) == "split validation, learner=wrong"
    assert _selection({"split": None, "tags": {"scenario_fault": "switch_stuck"}}) == "scenario_fault=switch_stuck"
    assert _selection({"split": "test", "tags": {}}) == "split test"
    assert _selection({}) == "all"


def test_a_mixture_renders_each_dataset_with_the_plant_its_manifest_names(lab, tmp_path):
    """A dataset made on another plant (a generated variant) names its plant file in the
    manifest: training renders its cases with that plant's prompt and scores its calls with
    that plant's functions, beside cases of the plant training was given."""
    from shopfloor.finetune.data import DatasetPart, build_examples, load_mixture
    from shopfloor.plant.loader import load_plant

    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    scope = sorter.plant.modules["sorting_cell"].name
    case = TestCase(
        id="s0",
        point=TestPoint(
            module="sorting_cell",
            agent="sorter_operator",
            history=[],
            new=[
                Event(t=28800, scope=scope, source="System", text="PE1 sees a parcel at the start of the infeed belt.")
            ],
        ),
        expected="run_belts('forward', 6)",
        reason="parcel at PE1",
        type="sop",
    )
    suites = {f"s{i}": [case.model_copy(update={"id": f"s{i}-0"})] for i in range(12)}
    out = tmp_path / "sorter_cases"
    write_dataset(
        out,
        suites,
        Manifest(
            plant="sorter",
            plant_digest=sorter.digest,
            plant_file=str((ROOT / "plants" / "sorter.yaml").resolve()),
            generator="test",
        ),
    )
    lab_suites = {f"l{i}": [_case(lab, 1, cid=f"l{i}-0")] for i in range(12)}
    write_dataset(tmp_path / "lab_cases", lab_suites, Manifest(plant="lab", plant_digest=lab.digest, generator="test"))
    splits, info = load_mixture([DatasetPart(tmp_path / "lab_cases"), DatasetPart(out)], lab)
    assert [p["plant"] for p in info] == ["lab", "sorter"]
    sorter_cases = [c for c in splits.train if c.point.module == "sorting_cell"]
    assert sorter_cases and all(splits.plant_for(c, lab) is splits.plants[0] for c in sorter_cases)
    assert all(splits.plant_for(c, lab) is lab for c in splits.train if c.point.module == "inspection_station")

    tok = CharTokenizer()
    builders: dict = {}

    def builder_of(c):
        plant = splits.plant_for(c, lab)
        return builders.setdefault(id(plant), ExampleBuilder(plant, tok))

    examples, report = build_examples(splits.train, builder_of)
    assert report.examples == len(splits.train)
    by_module = {e.module: tok.decode(e.prompt_ids) for e in examples}
    assert "run_belts" in by_module["sorting_cell"] and "conveyor_1_run" not in by_module["sorting_cell"]
    assert "conveyor_1_run" in by_module["inspection_station"]
    sorter_ex = next(e for e in examples if e.module == "sorting_cell")
    assert "run_belts" in sorter_ex.functions  # scored with the sorter's functions

    # Trained for the sop_calls layout: every part's plant renders each step's call after its text.
    fresh = load_plant(ROOT / "plants" / "lab.yaml")
    splits, _ = load_mixture(
        [DatasetPart(tmp_path / "lab_cases"), DatasetPart(out)], fresh, operator_options={"sop_calls": True}
    )
    examples, _ = build_examples(splits.train, lambda c: ExampleBuilder(splits.plant_for(c, fresh), tok))
    shown = {e.module: tok.decode(e.prompt_ids) for e in examples}
    assert "run the belts forward for 6 seconds. -> run_belts('forward', 6)" in shown["sorting_cell"]
    assert " -> conveyor_1_run(" in shown["inspection_station"]
    assert " -> " not in by_module["inspection_station"]

    # A manifest naming a plant file that is not there is a clear error, not the wrong prompt.
    bad = tmp_path / "bad"
    write_dataset(bad, suites, Manifest(plant="sorter", plant_digest="x", plant_file="nowhere.yaml", generator="t"))
    with pytest.raises(ValueError, match="plant_file 'nowhere.yaml' does not exist"):
        load_mixture([DatasetPart(bad)], lab)


def test_interpolate_refuses_models_of_different_prompt_layouts(tmp_path):
    """`shopfloor interpolate`, before any conversion (no training extra needed): two models trained
    on other prompt layouts would give prompts neither knows."""
    from typer.testing import CliRunner

    from shopfloor.cli import app

    for name, options in (("a", {"sop_calls": True}), ("b", {})):
        (tmp_path / name).mkdir()
        card = {"base": "gemma3-270m", "method": "lora", "data": {"operator_options": options}}
        (tmp_path / name / "card.json").write_text(json.dumps(card))
    result = CliRunner().invoke(
        app, ["interpolate", str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(tmp_path / "ab")]
    )
    assert result.exit_code == 1
    assert "different prompt layouts" in result.output
    assert not (tmp_path / "ab").exists()
