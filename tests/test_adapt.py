"""``shopfloor adapt``: the stages run in order, a killed run goes on where it stopped, a run
with other options in the same folder is refused, and the plant's default model is set
only when the new model is installed (the rest of the plant file kept as it was).

The data stage runs for real (the twin with the SOP teacher); the training stages need the
training extra and the embedded model, and are exercised by the slow test at the end."""

from __future__ import annotations

import json
import shutil

import pytest
import yaml

from shopfloor.finetune import adapt as adapt_mod
from shopfloor.finetune.adapt import STAGES, AdaptConfig, Adapter, AdaptError, set_default_model
from shopfloor.plant.loader import load_plant
from shopfloor.prompts import PromptRenderer

from .conftest import ROOT


@pytest.fixture(autouse=True)
def _own_machine_rates(tmp_path, monkeypatch):
    """Runs here keep their measured rates in the test's folder, not this machine's cache."""
    monkeypatch.setenv(adapt_mod.RATES_ENV, str(tmp_path / "adapt_rates.json"))


def test_a_new_run_estimates_from_the_rates_the_last_runs_measured_here(tmp_path):
    """The first estimate of a run (before it has measured anything) used fixed rates, a
    bf16 figure four times too fast for fp32 training on these cores; the rates each run
    measures are now the next run's prior, whatever its plant."""
    default = adapt_mod.DEFAULT_RATES["train_example_s"]
    fresh = adapt_mod.AdaptState("a plant")
    assert fresh.rate("train_example_s") == default
    adapt_mod.AdaptState("another plant", rates={"train_example_s": 12.5}).save(tmp_path / "w1")
    fresh = adapt_mod.AdaptState("a plant")
    assert fresh.rate("train_example_s") == 12.5 and fresh.rate("eval_case_s") == adapt_mod.DEFAULT_RATES["eval_case_s"]
    fresh.rates["train_example_s"] = 9.0  # what this run measured comes first
    assert fresh.rate("train_example_s") == 9.0
    adapt_mod.machine_rates_path().write_text("{not json")
    assert adapt_mod.AdaptState("a plant").rate("train_example_s") == default  # a broken cache is no cache


def _plant_copy(tmp_path):
    """plants/lab.yaml and its generator spec where this test may edit them."""
    plants = tmp_path / "plants"
    (plants / "generators").mkdir(parents=True)
    shutil.copyfile(ROOT / "plants" / "lab.yaml", plants / "lab.yaml")
    shutil.copyfile(ROOT / "plants" / "generators" / "lab.yaml", plants / "generators" / "lab.yaml")
    text = (plants / "lab.yaml").read_text()
    (plants / "lab.yaml").write_text(text.replace("prompts: ../prompts", f"prompts: {ROOT / 'prompts'}"))
    return plants / "lab.yaml"


def test_the_training_estimate_goes_with_the_length_of_the_plants_prompts(tmp_path, monkeypatch):
    """A rate per example carried from a plant with short prompts to one with long ones was a
    third short; a rate per prompt token (measured by each training) carries over."""
    plant = _plant_copy(tmp_path)
    a = Adapter(_config(tmp_path, plant), log=lambda m: None)
    assert a.prompt_tokens() is None  # before the data stage
    a.work.mkdir(parents=True)
    a.state.done["spec"] = a.stage_spec()
    a.state.done["data"] = a.stage_data()
    tokens = a.prompt_tokens()
    assert tokens is not None and tokens > 300  # the lab's operator prompts: role, components, SOP, log
    assert a.example_s() == a.state.rate("train_example_s")  # no rate per token measured yet
    card = {"data": {"train": {"examples": 10}}, "wall_seconds": {"train": 100.0}}
    monkeypatch.setattr("shopfloor.finetune.main.finetune_main", lambda *args, **kw: card)
    a._finetune(["x"], None, "lab-adapted-r1")
    assert a.state.rates["train_example_s"] == 10.0
    assert a.state.rates["train_token_s"] == pytest.approx(10.0 / tokens)
    a.state.save(a.work)  # what the next run on this machine starts from
    # a new run elsewhere (other prompts) estimates by its own prompts' length
    b = Adapter(_config(tmp_path / "b", _plant_copy(tmp_path / "b")), log=lambda m: None)
    b._tokens = tokens * 2
    assert b.example_s() == pytest.approx(20.0)
    assert b.estimate("train") == pytest.approx(b.state.rate("load_s") + b.config.scenarios * 4 * 20.0)


def test_set_default_model_edits_only_that_line(tmp_path):
    plant = _plant_copy(tmp_path)
    before_text = plant.read_text()
    old = set_default_model(plant, "local/gemma3-270m+lab-adapted")
    assert old == yaml.safe_load(before_text)["models"]["default"]
    after = plant.read_text()
    assert yaml.safe_load(after)["models"]["default"] == "local/gemma3-270m+lab-adapted"
    changed = [(a, b) for a, b in zip(before_text.splitlines(), after.splitlines()) if a != b]
    assert len(changed) == 1 and "default:" in changed[0][1]
    assert load_plant(plant).plant.name == "lab"
    # A plant without a models: block gets one.
    bare = tmp_path / "bare.yaml"
    bare.write_text("plant:\n  name: x\nmodules: {}\n")
    assert set_default_model(bare, "local/gemma3-270m") == ""
    assert yaml.safe_load(bare.read_text())["models"] == {"default": "local/gemma3-270m"}


def _config(tmp_path, plant, **kw):
    kw = {"scenarios": 30, "test_scenarios": 4, **kw}
    return AdaptConfig(plant=plant, start="local/gemma3-270m+lab4", name="lab-adapted", work=tmp_path / "work", **kw)


def test_a_killed_run_goes_on_from_the_stage_it_stopped_in(tmp_path, monkeypatch):
    plant = _plant_copy(tmp_path)
    ran: list[str] = []

    def fake(stage):
        def run(self):
            ran.append(stage)
            if stage == "train" and ran.count("train") == 1:
                raise KeyboardInterrupt  # killed part-way through training
            return {"summary": f"{stage} stand-in"}

        return run

    # The heavy stages are stand-ins here (real ones: the slow test below); spec, data and heldout run.
    for stage in ("train", "check", "onpolicy", "retrain", "evaluate", "install"):
        monkeypatch.setattr(Adapter, f"stage_{stage}", fake(stage))
    calls = []
    real_generate = __import__("shopfloor.dataset.generate", fromlist=["generate"]).generate

    def counting_generate(*a, **kw):
        calls.append(1)
        return real_generate(*a, **kw)

    monkeypatch.setattr("shopfloor.dataset.generate.generate", counting_generate)
    logs: list[str] = []
    with pytest.raises(KeyboardInterrupt):
        Adapter(_config(tmp_path, plant), log=logs.append).run()
    state = json.loads((tmp_path / "work" / "state.json").read_text())
    assert list(state["done"]) == ["spec", "data", "heldout"]
    data = state["done"]["data"]
    assert data["test_cases"] > 0 and data["train_cases"] > data["test_cases"]
    # the fresh held-out scenarios: their own seed, the first draws covering every fault kind
    held = state["done"]["heldout"]
    assert held["scenarios"] == 4 and held["seed"] == adapt_mod.HELDOUT_SEED
    assert held["types"].get("unexpected", 0) >= 1 and held["types"].get("sop", 0) >= 1
    # more scenarios are drawn while the test split is too small (each time from the start)
    assert (tmp_path / "work" / "data" / "manifest.json").is_file() and len(calls) >= 1
    made = len(calls)
    assert any("about" in line and "left" in line for line in logs)  # the estimate of the time left

    report = Adapter(_config(tmp_path, plant), log=logs.append).run()
    assert len(calls) == made  # the data were not made again
    assert ran == ["train", "train", "check", "onpolicy", "retrain", "evaluate", "install"]
    assert list(report["stages"]) == list(STAGES)
    assert any("data: done before" in line for line in logs)

    with pytest.raises(AdaptError, match="other options"):
        Adapter(_config(tmp_path, plant, scenarios=31))
    Adapter(_config(tmp_path, plant, scenarios=31), restart=True)  # --restart starts over


def test_another_number_of_fresh_scenarios_redraws_them_and_evaluates_again(tmp_path, monkeypatch):
    plant = _plant_copy(tmp_path)
    ran: list[str] = []
    for stage in ("train", "check", "onpolicy", "retrain", "evaluate", "install"):
        monkeypatch.setattr(Adapter, f"stage_{stage}", lambda self, s=stage: ran.append(s) or {"summary": s})
    Adapter(_config(tmp_path, plant, test_scenarios=2), log=lambda m: None).run()
    first = json.loads((tmp_path / "work" / "heldout" / "manifest.json").read_text())["params"]["scenarios"]
    ran.clear()
    report = Adapter(_config(tmp_path, plant, test_scenarios=3), log=lambda m: None).run()
    assert first == 2 and report["stages"]["heldout"]["scenarios"] == 3
    assert ran == ["evaluate", "install"]  # the model is not trained again
    ran.clear()
    Adapter(_config(tmp_path, plant, test_scenarios=3), log=lambda m: None).run()
    assert ran == []


def test_the_evaluation_reports_each_held_out_set_and_decides_on_both(tmp_path, monkeypatch):
    """Plumbing: every model is answered here by the SOP program (the real models: the slow
    test below). Each held-out set is a row of the card, and the scores carry both."""
    from shopfloor.dataset import evaluate as ev

    plant = _plant_copy(tmp_path)
    models = tmp_path / "start_models"
    (models / "lab4").mkdir(parents=True)
    (models / "lab4" / "adapter.gguf").write_bytes(b"")  # never loaded: the SOP program answers
    shutil.copyfile(ROOT / "models" / "lab4" / "card.json", models / "lab4" / "card.json")
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(models))
    monkeypatch.setattr(ev, "model_answerer", lambda loaded, *a, **kw: ev.sop_program_answerer(loaded))
    for stage in ("train", "onpolicy", "retrain", "install"):
        monkeypatch.setattr(Adapter, f"stage_{stage}", lambda self, s=stage: {"summary": s})
    a = Adapter(_config(tmp_path, plant, onpolicy=False), log=lambda m: None)
    shutil.copytree(models / "lab4", a.models / "lab-adapted")  # the "new" model: a card to write into
    report = a.run()
    ev_stage = report["stages"]["evaluate"]
    n_split, n_fresh = ev_stage["test_split_cases"], ev_stage["fresh_cases"]
    assert n_split > 0 and n_fresh > 0 and ev_stage["cases"] == n_split + n_fresh
    scores = ev_stage["scores"]
    for m in ("sop-program", a.config.start, a.model_string("lab-adapted")):
        assert scores[m]["n"] == n_split + n_fresh
        assert {k: v["n"] for k, v in scores[m]["sets"].items()} == {"test split": n_split, "fresh scenarios": n_fresh}
    card = json.loads((a.models / "lab-adapted" / "card.json").read_text())
    rows = [r for r in card["evaluation"] if r["dataset"].startswith(str(tmp_path))]
    by_set = {(r["dataset"], r["split"]): r["overall"]["n"] for r in rows if r["model"] == "sop-program"}
    assert by_set == {(str(a.work / "data"), "test"): n_split, (str(a.work / "heldout"), None): n_fresh}
    assert len(rows) == 6  # three models, two sets


def test_a_train_limit_samples_every_scenario_with_faults_at_the_specs_ratio(tmp_path):
    from shopfloor.dataset.generate import load_spec
    from shopfloor.dataset.model import read_dataset, split_of

    plant = _plant_copy(tmp_path)
    a = Adapter(_config(tmp_path, plant, train_limit=40), log=lambda m: None)
    a.work.mkdir(parents=True)
    a.state.done["spec"] = a.stage_spec()
    a.stage_data()
    _, suites = read_dataset(tmp_path / "work" / "data")
    train = [c for n, cs in sorted(suites.items()) if split_of(n) == "train" for c in cs]
    assert len(train) > 40
    folder, sample = a.train_selection()
    _, picked = read_dataset(folder)
    chosen = [c for n, cs in picked.items() if split_of(n) == "train" for c in cs]
    ratio = load_spec(tmp_path / "work" / "generator.yaml").unexpected_ratio
    unexpected = sum(c.type == "unexpected" for c in train)
    assert len(chosen) == sample["train_sample"] == 40 and sample["of"] == len(train)
    assert sum(c.type == "unexpected" for c in chosen) == sample["unexpected"] == min(unexpected, round(40 * ratio))
    # "nothing to do" points at IDLE_SHARE (as many as there are, up to it)
    idle = sum(c.type != "unexpected" and c.tags.get("idle") == "true" for c in train)
    picked_idle = sum(c.type != "unexpected" and c.tags.get("idle") == "true" for c in chosen)
    assert idle > 0 and picked_idle == sample["idle"] == min(idle, round(40 * adapt_mod.IDLE_SHARE))
    assert {c.id for c in chosen} <= {c.id for c in train}
    # from more scenarios than the first 40 cases in suite order (what finetune --limit keeps)
    first = {c.id.rsplit("-", 1)[0] for c in train[:40]}
    assert sample["scenarios"] > len(first)
    # validation suites whole, no test suite
    assert {n for n in picked if split_of(n) == "validation"} == {n for n in suites if split_of(n) == "validation"}
    assert not any(split_of(n) == "test" for n in picked)
    assert a.train_selection() == (folder, sample)  # the same seed, the same sample
    a.config.train_limit = None
    assert a.train_selection() == (tmp_path / "work" / "data", {})


def test_bad_input_is_a_clear_error(tmp_path):
    plant = _plant_copy(tmp_path)
    with pytest.raises(AdaptError, match="no adapter"):
        Adapter(AdaptConfig(plant=plant, start="local/gemma3-270m+nothing-here", name="x", work=tmp_path / "w"))
    with pytest.raises(ValueError, match="model name"):
        Adapter(AdaptConfig(plant=plant, start="local/gemma3-270m", name="a b", work=tmp_path / "w"))
    config = _config(tmp_path, plant)
    config.scenarios = 3  # too few for a test split
    with pytest.raises(AdaptError, match="no test suites|no train suites"):
        Adapter(config).run()


def test_install_only_when_the_new_model_beats_the_start(tmp_path, monkeypatch):
    plant = _plant_copy(tmp_path)
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(ROOT / "models"))
    a = Adapter(_config(tmp_path, plant))
    a.repo_models = tmp_path / "repo_models"
    new = a.model_string("lab-adapted")
    (a.models / "lab-adapted").mkdir(parents=True)
    (a.models / "lab-adapted" / "card.json").write_text("{}")
    a.state.done["evaluate"] = {
        "scores": {new: {"lenient": 0.9, "strict": 0.8}, a.config.start: {"lenient": 0.9, "strict": 0.8}}
    }
    got = a.stage_install()
    assert not got["installed"] and "does not beat" in got["summary"]
    assert "lab-adapted" not in plant.read_text()
    a.state.done["evaluate"]["scores"][new] = {"lenient": 0.95, "strict": 0.8}
    got = a.stage_install()
    assert got["installed"] and (tmp_path / "repo_models" / "lab-adapted" / "card.json").is_file()
    assert yaml.safe_load(plant.read_text())["models"]["default"] == new


def test_an_earlier_runs_model_on_the_plant_must_be_beaten_too(tmp_path, monkeypatch):
    """A plant that already runs an adapted model of the same base and prompt layout keeps it
    unless the new model beats it as well: it is evaluated beside the start model."""
    plant = _plant_copy(tmp_path)
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(ROOT / "models"))
    current = "local/gemma3-270m+generalist3"  # stands for an earlier run's model (same layout as lab4)
    set_default_model(plant, current)
    a = Adapter(_config(tmp_path, plant))
    assert a.incumbent == current and a.incumbent_dir == ROOT / "models" / "generalist3"
    assert a.estimate("evaluate") > Adapter(_config(tmp_path, _plant_copy(tmp_path / "b"))).estimate("evaluate")
    a.repo_models = tmp_path / "repo_models"
    new = a.model_string("lab-adapted")
    (a.models / "lab-adapted").mkdir(parents=True)
    (a.models / "lab-adapted" / "card.json").write_text("{}")
    a.state.done["evaluate"] = {
        "incumbent": current,
        "scores": {
            new: {"lenient": 0.95, "strict": 0.9},
            a.config.start: {"lenient": 0.9, "strict": 0.8},
            current: {"lenient": 0.97, "strict": 0.9},
        },
    }
    got = a.stage_install()
    assert not got["installed"] and f"the plant's current model {current}" in got["summary"]
    assert yaml.safe_load(plant.read_text())["models"]["default"] == current
    a.state.done["evaluate"]["scores"][current] = {"lenient": 0.93, "strict": 0.9}
    assert a.stage_install()["installed"]
    assert yaml.safe_load(plant.read_text())["models"]["default"] == new
    # the start model, a model of another layout or one not installed: no such rival
    for other in ("local/gemma3-270m+lab4", "local/gemma3-270m+generalist25", "local/gemma3-270m+nothing-here"):
        set_default_model(plant, other)
        assert Adapter(_config(tmp_path, plant)).incumbent is None, other


def test_retrain_only_when_the_on_policy_round_found_enough_to_fix(tmp_path, monkeypatch):
    """The retrain stage trains on the learner's mistakes only where it was right at fewer
    than ``retrain_below`` of the points it reached; else the first round's model is the
    model (the heat-treatment line: wrong at 1 of 97, twenty minutes for nothing to fix)."""
    plant = _plant_copy(tmp_path)
    trained: list[list[str]] = []

    def fake_finetune(self, datasets, init, name):
        trained.append(datasets)
        return {"data": {"train": {"examples": 7}}}

    monkeypatch.setattr(Adapter, "_finetune", fake_finetune)
    a = Adapter(_config(tmp_path, plant))
    r1 = a.models / "lab-adapted-r1"
    r1.mkdir(parents=True)
    (r1 / "card.json").write_text(json.dumps({"name": "lab-adapted-r1"}))
    (r1 / "card.md").write_text("# lab-adapted-r1\n")
    for wrong, cases, retrains in [(1, 97, False), (0, 40, False), (2, 97, True), (29, 140, True)]:
        a.state.done["onpolicy"] = {"learner_wrong": wrong, "cases": cases}
        before = len(trained)
        out = a.stage_retrain()
        assert (len(trained) > before) is retrains, (wrong, cases, out)
        assert bool(out.get("examples")) is retrains
        if not retrains:
            assert "first round's model" in out["summary"] and (a.models / "lab-adapted" / "card.json").is_file()
        assert a.estimate("retrain") == 0.0 or retrains
    a.state.done["onpolicy"] = {"learner_wrong": 1, "cases": 97}
    assert "99.0% of the points" in a.stage_retrain()["summary"]
    # 1.0: retrain on any mistake.
    a.config.retrain_below = 1.0
    assert a.stage_retrain().get("examples") == 7


def test_a_first_round_at_its_target_on_the_validation_suites_is_kept_as_it_is(tmp_path, monkeypatch):
    """The check stage scores the first round's model on the data's validation suites (here the
    SOP program answers for it: plumbing; the real model: the slow test below). At the target
    the on-policy round and the retraining are skipped; under it, or with --target above 1,
    they run; with --budget they are skipped when they would not fit."""
    from shopfloor.dataset import evaluate as ev
    from shopfloor.dataset.model import read_dataset, split_of

    plant = _plant_copy(tmp_path)
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(ROOT / "models"))
    monkeypatch.setattr(ev, "model_answerer", lambda loaded, *a, **kw: ev.sop_program_answerer(loaded))
    monkeypatch.setattr("shopfloor.llm.local.local_model", lambda name: type("M", (), {"unload": lambda s: None})())
    a = Adapter(_config(tmp_path, plant), log=lambda m: None)
    a.work.mkdir(parents=True)
    a.state.done["spec"] = a.stage_spec()
    a.state.done["data"] = a.stage_data()
    a.state.done["train"] = {"model": a.model_string("lab-adapted-r1")}
    _, suites = read_dataset(a.work / "data")
    n_val = sum(len(cs) for n, cs in suites.items() if split_of(n) == "validation")
    assert n_val > 0
    assert a.estimate("onpolicy") > 0 and a.estimate("retrain") > 0  # before the check: as if they run
    check = a.stage_check()
    assert check["cases"] == n_val and check["lenient"] == 1.0 and check["kept"]
    a.state.done["check"] = check
    assert a.estimate("onpolicy") == 0.0 and a.estimate("retrain") == 0.0
    onp = a.stage_onpolicy()
    assert onp["skipped"] and f"on {n_val} validation cases" in onp["summary"]
    # a run that goes on after an on-policy round made before the check: no retraining either
    a.state.done["onpolicy"] = {"learner_wrong": 50, "cases": 158}
    assert not a._retrain_needed() and "validation cases" in (a._skip_retrain() or "")
    del a.state.done["onpolicy"]
    # under the target: the on-policy round would run
    a.config.target = 1.01
    assert a._skip_onpolicy() is None and a.estimate("onpolicy") > 0
    # a budget the on-policy round, the retraining and the evaluation cannot fit in
    a.config.budget_min = 1.0
    a.state.done["data"]["seconds"] = 30.0
    assert "budget" in (a._skip_onpolicy() or "") and a.estimate("retrain") == 0.0
    a.config.budget_min = 10_000.0
    assert a._skip_onpolicy() is None
    # the on-policy round found mistakes, and the retraining alone would not fit
    a.state.done["onpolicy"] = {"learner_wrong": 50, "cases": 158, "seconds": 200.0}
    assert a._retrain_needed()
    a.config.budget_min = 5.0
    assert "budget" in (a._skip_retrain() or "")
    del a.state.done["onpolicy"]
    # before the check, its estimate counts against the budget: the estimate of the time left knows early
    del a.state.done["check"]
    need = sum(a._if_run(s) for s in ("onpolicy", "retrain", "evaluate", "install"))
    ahead = a.estimate("check")
    assert ahead > 0
    a.config.budget_min = (a.spent() + need + ahead / 2) / 60  # room for them, not for the check too
    assert "budget" in (a._skip_onpolicy() or "") and a.estimate("onpolicy") == 0.0
    a.config.budget_min = (a.spent() + need + ahead * 2) / 60
    assert a._skip_onpolicy() is None
    # without the on-policy round there is nothing to decide
    a.config.onpolicy = False
    assert a.stage_check()["skipped"]


@pytest.mark.slow
def test_adapt_end_to_end_on_the_real_model(tmp_path):
    """All stages for real, tiny: a few scenarios, a few training steps on the real base."""
    pytest.importorskip("torch")
    pytest.importorskip("peft")
    pytest.importorskip("llama_cpp")
    from shopfloor.finetune.convert import ConverterError, converter_dir

    try:
        converter_dir()
    except ConverterError as exc:
        pytest.skip(f"LoRA converter unavailable: {exc}")
    plant = _plant_copy(tmp_path)
    config = _config(
        tmp_path, plant, train_limit=4, onpolicy_scenarios=1, eval_limit=3, test_scenarios=2, max_tokens=2200
    )
    a = Adapter(config, log=lambda m: None)
    a.repo_models = tmp_path / "repo_models"
    report = a.run()
    scores = report["stages"]["evaluate"]["scores"]
    main = {"sop-program", config.start, a.model_string(config.name)}
    # with a retraining, its first round is scored too (and kept as -r2 when the first round wins)
    rounds = {a.model_string(f"{config.name}-r1"), a.model_string(f"{config.name}-r2")}
    retrained = bool(report["stages"]["retrain"].get("examples"))
    assert main <= set(scores) <= (main | rounds if retrained else main), scores
    assert scores["sop-program"]["lenient"] == 1.0
    card = json.loads((a.models / config.name / "card.json").read_text())
    assert {row["model"] for row in card["evaluation"]} == main
    fresh = [row for row in card["evaluation"] if row["dataset"] == str(a.work / "heldout")]
    assert {row["model"] for row in fresh} == main and all(row["overall"]["n"] == 3 for row in fresh)
    assert report["stages"]["install"]["installed"] in (True, False)
    assert adapt_mod.STATE_FILE in {p.name for p in (tmp_path / "work").iterdir()}


def _start_model(tmp_path, monkeypatch, options):
    """A models folder holding a start model ``g`` whose card says the layout it was trained for."""
    models = tmp_path / "start_models"
    (models / "g").mkdir(parents=True)
    (models / "g" / "adapter.gguf").write_bytes(b"")
    (models / "g" / "card.json").write_text(json.dumps({"data": {"operator_options": options}}))
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(models))
    return "local/gemma3-270m+g"


def test_a_start_models_prompt_layout_is_trained_evaluated_and_installed_with_it(tmp_path, monkeypatch):
    """A start model trained with ``--sop-calls`` (its card's ``data.operator_options``) is
    adapted in that layout: the plant every stage renders has it, training gets it, and the
    install writes it onto the plant file's operators beside the new default model."""
    plant = _plant_copy(tmp_path)
    start = _start_model(tmp_path, monkeypatch, {"sop_calls": True})
    a = Adapter(AdaptConfig(plant=plant, start=start, name="lab-adapted", work=tmp_path / "work"), log=lambda m: None)
    ops = [aid for aid, ag in a.loaded.plant.agents.items() if ag.role == "operator"]
    assert len(ops) == 5 and all(a.loaded.plant.agents[o].sop_calls for o in ops)
    assert " -> " in PromptRenderer(a.loaded).operator(ops[0], [])  # each SOP step's call after its text
    seen = {}

    def fake_finetune_main(datasets, plant_file, **kw):
        seen.update(kw)
        return {"data": {"train": {"examples": 1}}, "wall_seconds": {"train": 1.0}}

    monkeypatch.setattr("shopfloor.finetune.main.finetune_main", fake_finetune_main)
    a._finetune(["x"], None, "lab-adapted-r1")
    assert seen["operator_options"] == {"sop_calls": True}

    a.repo_models = tmp_path / "repo_models"
    (a.models / "lab-adapted").mkdir(parents=True)
    (a.models / "lab-adapted" / "card.json").write_text("{}")
    new = a.model_string("lab-adapted")
    a.state.done["evaluate"] = {
        "scores": {new: {"lenient": 0.95, "strict": 0.9}, start: {"lenient": 0.9, "strict": 0.8}}
    }
    before = plant.read_text()
    got = a.stage_install()
    assert got["installed"] and got["operator_options"] == {"sop_calls": True} and "sop_calls: True" in got["summary"]
    installed = load_plant(plant).plant
    assert all(installed.agents[o].sop_calls for o in ops)
    assert installed.agents["manager"] == load_plant(ROOT / "plants" / "lab.yaml").plant.agents["manager"]
    # Only the operators' lines and the default model's line changed; nothing was removed.
    removed = set(before.splitlines()) - set(plant.read_text().splitlines())
    assert all("role: operator" in ln or "<<: *operator" in ln or "default:" in ln for ln in removed), removed

    # Set again, a flow mapping's value is replaced, not repeated.
    count = plant.read_text().count("sop_calls")
    adapt_mod.set_operator_options_in_file(plant, {"sop_calls": False})
    assert plant.read_text().count("sop_calls") == count
    assert not any(load_plant(plant).plant.agents[o].sop_calls for o in ops)

    # A card naming an option no agent has is refused when the run is set up.
    bad = _start_model(tmp_path / "bad", monkeypatch, {"sop_callz": True})
    with pytest.raises(AdaptError, match="sop_callz"):
        Adapter(AdaptConfig(plant=plant, start=bad, name="x", work=tmp_path / "w2"))


def test_setting_operator_options_in_a_plant_file_keeps_the_rest_of_it(tmp_path):
    # Block-style operator with comments (the sorter), then the value replaced, not repeated.
    sorter = tmp_path / "sorter.yaml"
    text = (ROOT / "plants" / "sorter.yaml").read_text()
    sorter.write_text(text.replace("prompts: ../prompts", f"prompts: {ROOT / 'prompts'}"))
    original = sorter.read_text()
    assert adapt_mod.set_operator_options_in_file(sorter, {"sop_calls": True}) == {"sorter_operator": {}}
    edited = sorter.read_text()
    assert [ln for ln in edited.splitlines() if ln not in original.splitlines()] == ["    sop_calls: true"]
    assert load_plant(sorter).plant.agents["sorter_operator"].sop_calls
    assert adapt_mod.set_operator_options_in_file(sorter, {"sop_calls": False}) == {
        "sorter_operator": {"sop_calls": True}
    }
    assert (
        sorter.read_text().count("sop_calls") == 1 and not load_plant(sorter).plant.agents["sorter_operator"].sop_calls
    )
    # An operator written as a flow mapping over several lines, or agents written as one flow
    # mapping, cannot be edited line by line: a clear error, and the file as it was.
    for name, agents in [
        ("odd", "agents:\n  op: {role: operator,\n    module: m}\n"),
        ("flow", "agents: {op: {role: operator, module: m}}\n"),
    ]:
        bad = tmp_path / f"{name}.yaml"
        bad.write_text("plant: {name: x}\nmodules: {}\n" + agents)
        kept = bad.read_text()
        with pytest.raises(AdaptError, match="by hand"):
            adapt_mod.set_operator_options_in_file(bad, {"sop_calls": True})
        assert bad.read_text() == kept, name
