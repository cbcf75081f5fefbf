"""The command line: validate, prompt, schema."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from shopfloor.cli import app

from .conftest import PLANTS, ROOT

runner = CliRunner()


def test_validate_ok_for_every_plant():
    result = runner.invoke(app, ["validate", *map(str, PLANTS)])
    assert result.exit_code == 0, result.output
    assert result.output.count("ok: ") == len(PLANTS)


def test_validate_warns_where_an_operator_renders_another_layout_than_its_model_was_trained_on(tmp_path, monkeypatch):
    """A model trained with ``--sop-calls`` (its card's ``data.operator_options``) on an operator
    that does not set ``sop_calls``: the plant is valid, and validate says what to set."""
    from shopfloor.llm.catalog import layout_mismatch
    from shopfloor.plant.loader import load_plant

    models = tmp_path / "models"
    (models / "g").mkdir(parents=True)
    (models / "g" / "card.json").write_text(json.dumps({"data": {"operator_options": {"sop_calls": True}}}))
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(models))
    text = (ROOT / "plants" / "sorter.yaml").read_text().replace("prompts: ../prompts", f"prompts: {ROOT / 'prompts'}")
    plant = tmp_path / "sorter.yaml"
    plant.write_text(text.replace("    model: default\n", "    model: local/gemma3-270m+g\n", 1))
    result = runner.invoke(app, ["validate", str(plant)])
    assert result.exit_code == 0 and "ok: " in result.output, result.output
    assert "warning: " in result.output and "'sorter_operator'" in result.output
    assert "Set sop_calls: true on the agent" in result.output
    loaded = load_plant(plant)
    assert layout_mismatch(loaded.plant, "dispatcher") is None  # not an operator
    loaded.plant.set_operator_options(sop_calls=True)
    assert layout_mismatch(loaded.plant, "sorter_operator") is None
    # The committed plants and models agree.
    monkeypatch.delenv("SHOPFLOOR_MODELS_DIR")
    assert "warning" not in runner.invoke(app, ["validate", *map(str, PLANTS)]).output


def test_validate_broken_plant_is_one_line_per_problem_and_exit_1(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("plant: {name: x}\nmodules:\n  m: {name: M, role: r, componets: []}\n")
    result = runner.invoke(app, ["validate", str(bad)])
    assert result.exit_code == 1
    assert f"{bad}:3:" in result.output
    assert "Did you mean 'components'?" in result.output


def test_validate_missing_file(tmp_path):
    result = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 1
    assert "cannot read plant file" in result.output


def test_prompt_for_a_module_with_events(tmp_path):
    events = tmp_path / "events.txt"
    events.write_text("[Inspection Station][System][00:01:41] BG56 detects a workpiece at the infeed of conveyor C1.\n")
    result = runner.invoke(
        app, ["prompt", str(ROOT / "plants" / "lab.yaml"), "--module", "inspection_station", "--events", str(events)]
    )
    assert result.exit_code == 0, result.output
    assert "BG56 detects a workpiece" in result.output
    assert result.output.startswith("# Your role definition:")


def test_prompt_unknown_module_says_did_you_mean():
    result = runner.invoke(app, ["prompt", str(ROOT / "plants" / "lab.yaml"), "--module", "inspection_statoin"])
    assert result.exit_code == 1
    assert "Did you mean 'inspection_station'?" in result.output


def test_prompt_bad_events_file(tmp_path):
    events = tmp_path / "events.txt"
    events.write_text("not an event\n")
    result = runner.invoke(app, ["prompt", str(ROOT / "plants" / "lab.yaml"), "-m", "robot", "-e", str(events)])
    assert result.exit_code == 1
    assert "not an event line" in result.output


def test_schema_prints_json():
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0
    assert json.loads(result.output)["title"] == "Shopfloor plant"


def test_help_explains_each_command():
    for cmd in ("validate", "prompt", "schema"):
        result = runner.invoke(app, [cmd, "--help"])
        assert result.exit_code == 0 and len(result.output) > 100


def test_order_reaches_a_manager_on_the_bus(lab, bus_configs):
    """``shopfloor order`` from its own Zenoh session: the order waits for a live manager,
    reaches it, and the command prints the order's status."""
    from services.agent_runner.service import ManagerService
    from shopfloor.bus.keys import Keys
    from shopfloor.testing import ScriptedBackend

    listen, connect = bus_configs
    plan = [{"module": "storage_station", "task": "retrieve a 'white plastic cylinder' from the storage station"}]
    with listen.open() as session:
        manager = ManagerService(session, Keys(lab.plant.name), lab, ScriptedBackend(lab, default_plan=plan))
        with manager:
            result = runner.invoke(
                app,
                [
                    "order",
                    str(ROOT / "plants" / "lab.yaml"),
                    "bring me a cylinder",
                    "--connect",
                    connect.connect[0],
                    "--wait",
                    "2",
                ],
            )
        assert result.exit_code == 0, result.output
        assert "sent" in result.output and ": running" in result.output, result.output
        assert [s.state for s in manager.statuses] == ["planning", "running"]
        assert manager.statuses[-1].tasks[0].task == plan[0]["task"]


def test_eval_selects_cases_by_split_and_tag(tmp_path):
    """`eval --split test --tag scenario_fault=...` scores only those cases (the held-out
    fault check of the fine-tuning card uses it); a bad tag is a clear error."""
    from shopfloor.dataset.model import read_dataset, split_of

    dataset = ROOT / "datasets" / "lab"
    _, suites = read_dataset(dataset)
    fault = "switch_stuck"
    want = [
        c
        for name, cs in suites.items()
        if split_of(name) == "test"
        for c in cs
        if c.tags.get("scenario_fault") == fault
    ]
    assert want, "the committed dataset has test cases of this fault"
    out = tmp_path / "report.json"
    result = runner.invoke(
        app,
        [
            "eval",
            "--plant",
            str(ROOT / "plants" / "lab.yaml"),
            "--dataset",
            str(dataset),
            "--split",
            "test",
            "--tag",
            f"scenario_fault={fault}",
            "--json",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert report["overall"]["n"] == len(want)
    assert len(report["cases"]) == len(want)

    result = runner.invoke(
        app,
        ["eval", "--plant", str(ROOT / "plants" / "lab.yaml"), "--dataset", str(dataset), "--tag", "scenario_fault"],
    )
    assert result.exit_code != 0 and "KEY=VALUE" in result.output
    result = runner.invoke(
        app,
        [
            "eval",
            "--plant",
            str(ROOT / "plants" / "lab.yaml"),
            "--dataset",
            str(dataset),
            "--tag",
            "scenario_fault=no_such_fault",
        ],
    )
    assert result.exit_code != 0 and "no test cases selected" in result.output


def test_eval_card_records_the_results_in_the_models_card(tmp_path):
    """`eval --card models/NAME` adds one row per model and selection to card.json and
    card.md; the same selection again replaces its row; a folder without a card is an error."""
    model_dir = tmp_path / "m"
    model_dir.mkdir()
    (model_dir / "card.json").write_text(json.dumps({"name": "m", "base": "gemma3-270m", "method": "lora"}))
    args = [
        "eval",
        "--plant",
        str(ROOT / "plants" / "lab.yaml"),
        "--dataset",
        str(ROOT / "datasets" / "lab"),
        "--split",
        "test",
        "--card",
        str(model_dir),
    ]
    for _ in range(2):
        result = runner.invoke(app, args)
        assert result.exit_code == 0, result.output
    card = json.loads((model_dir / "card.json").read_text())
    assert len(card["evaluation"]) == 1
    row = card["evaluation"][0]
    assert row["model"] == "sop-program" and row["split"] == "test" and row["grammar"] is True
    assert row["overall"]["n"] == row["sop"]["n"] + row["unexpected"]["n"] > 0
    md = (model_dir / "card.md").read_text()
    assert "## Evaluation" in md and "`sop-program`" in md and "split test" in md

    result = runner.invoke(app, [*args[:-1], str(tmp_path / "nocard")])
    assert result.exit_code != 0 and "no card.json" in result.output


def test_finetune_init_adapter_needs_lora(tmp_path):
    result = runner.invoke(
        app,
        [
            "finetune",
            "--dataset",
            str(ROOT / "datasets" / "lab"),
            "--plant",
            str(ROOT / "plants" / "lab.yaml"),
            "--method",
            "full",
            "--init-adapter",
            str(tmp_path),
            "--out",
            str(tmp_path / "x"),
        ],
    )
    assert result.exit_code != 0 and "--method lora" in result.output


def test_generate_intervene_needs_a_learner(tmp_path):
    result = runner.invoke(
        app,
        [
            "dataset",
            "generate",
            "--plant",
            str(ROOT / "plants" / "lab.yaml"),
            "--spec",
            str(ROOT / "plants" / "generators" / "lab.yaml"),
            "--scenarios",
            "1",
            "--intervene",
            "--out",
            str(tmp_path / "x"),
        ],
    )
    assert result.exit_code != 0 and "--intervene needs --learner" in result.output
    assert not (tmp_path / "x").exists()


def test_finetune_oversample_is_checked_before_any_loading(tmp_path):
    result = runner.invoke(
        app,
        [
            "finetune",
            "--dataset",
            str(ROOT / "datasets" / "lab"),
            "--plant",
            str(ROOT / "plants" / "lab.yaml"),
            "--oversample",
            "learner=wrong",
            "--out",
            str(tmp_path / "x"),
        ],
    )
    assert result.exit_code != 0 and "TAG=VALUE:K" in result.output


def test_dataset_plans_then_eval_scores_the_manager_and_records_it_in_the_card(tmp_path, monkeypatch):
    """`dataset plans` writes a plan dataset; `eval` on it plans each order with the manager
    (here a canned stand-in answering the expected plan of the first test order, then
    garbage) and records exact / valid plans in the card's own table."""
    from shopfloor.dataset.plans import plan_json, read_plans
    from shopfloor.llm import backends
    from shopfloor.testing import CannedBackend

    out = tmp_path / "plans"
    result = runner.invoke(
        app,
        [
            "dataset",
            "plans",
            "--plant",
            str(ROOT / "plants" / "lab.yaml"),
            "--spec",
            str(ROOT / "plants" / "generators" / "lab_orders.yaml"),
            "--n",
            "30",
            "--seed",
            "2",
            "--out",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    _, cases = read_plans(out)
    test = [c for c in cases if c.split == "test"]
    assert test
    monkeypatch.setattr(
        backends, "backend_for", lambda m: CannedBackend([plan_json("x", test[0].tasks)] + ["garbage"] * 40)
    )
    model_dir = tmp_path / "m"
    model_dir.mkdir()
    (model_dir / "card.json").write_text(json.dumps({"name": "m", "base": "gemma3-270m", "method": "lora"}))
    result = runner.invoke(
        app,
        [
            "eval",
            "--plant",
            str(ROOT / "plants" / "lab.yaml"),
            "--dataset",
            str(out),
            "--split",
            "test",
            "-m",
            "canned/x",
            "--card",
            str(model_dir),
            "--json",
            str(tmp_path / "r.json"),
        ],
    )
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["overall"]["n"] == len(test) and report["overall"]["exact"] == round(1 / len(test), 4)
    row = json.loads((model_dir / "card.json").read_text())["evaluation"][0]
    assert row["kind"] == "plans" and row["plans"]["n"] == len(test)
    assert "## Plan evaluation" in (model_dir / "card.md").read_text()
    result = runner.invoke(app, ["eval", "--plant", str(ROOT / "plants" / "lab.yaml"), "--dataset", str(out)])
    assert result.exit_code != 0 and "needs a model" in result.output


def test_dataset_select_keeps_the_cases_of_a_call_suite_by_suite(tmp_path):
    from shopfloor.dataset.model import read_dataset

    src = ROOT / "datasets" / "lab"
    out = tmp_path / "cnc"
    result = runner.invoke(app, ["dataset", "select", "--dataset", str(src), "--call", "run_CNC", "--out", str(out)])
    assert result.exit_code == 0, result.output
    manifest, suites = read_dataset(out)
    _, source = read_dataset(src)
    assert suites and all(c.expected.startswith("run_CNC(") for cs in suites.values() for c in cs)
    assert sum(len(cs) for cs in suites.values()) == sum(
        c.expected.startswith("run_CNC(") for cs in source.values() for c in cs
    )
    assert set(suites) <= set(source) and manifest.params["select"]["call"] == ["run_CNC"]
    assert len(manifest.params["source_manifest_sha256"]) == 64
    result = runner.invoke(app, ["dataset", "select", "--dataset", str(src), "--out", str(tmp_path / "x")])
    assert result.exit_code != 0 and "nothing to select by" in result.output
    result = runner.invoke(
        app, ["dataset", "select", "--dataset", str(src), "--call", "fly", "--out", str(tmp_path / "y")]
    )
    assert result.exit_code != 0 and "no case matches" in result.output


def test_demo_refuses_a_run_directory_that_holds_a_run(tmp_path):
    (tmp_path / "events.jsonl").write_text("")
    result = runner.invoke(
        app,
        [
            "demo",
            "--plant",
            "plants/sorter.yaml",
            "--scenario",
            "plants/scenarios/sorter_default.yaml",
            "--model",
            "sop-program",
            "--run-dir",
            str(tmp_path),
            "--quiet",
        ],
    )
    assert result.exit_code == 1 and "holds a run already" in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)


def test_eval_of_a_model_that_cannot_load_is_an_error_not_a_score_of_zero(tmp_path, monkeypatch):
    """A model that answers no case (an adapter that is not there) fails the command with the
    reason, instead of reading as 0 % in the table."""
    monkeypatch.setenv("SHOPFLOOR_MODELS_DIR", str(tmp_path))
    result = runner.invoke(
        app,
        [
            "eval",
            "--plant",
            str(ROOT / "plants" / "lab.yaml"),
            "--dataset",
            str(ROOT / "datasets" / "lab"),
            "--split",
            "test",
            "-m",
            "local/gemma3-270m+no-such-adapter",
            "--json",
            str(tmp_path / "r.json"),
        ],
    )
    assert result.exit_code != 0
    assert "answered none of the" in result.output and "no trained model 'no-such-adapter'" in result.output
    assert not (tmp_path / "r.json").exists()
