"""Generator specs derived from the plant alone (shopfloor.dataset.derive): they validate,
their scenarios run on the twin with the SOP teacher, and the cases reach SOP steps of every
module and faults the SOP does not cover."""

from __future__ import annotations

import json

import pytest
import yaml
from typer.testing import CliRunner

from shopfloor.cli import app
from shopfloor.dataset.derive import DeriveError, derive, plan_for, sop_coverage, spec_to_yaml
from shopfloor.dataset.generate import GeneratorSpec, draw, generate
from shopfloor.dataset.model import read_dataset
from shopfloor.plant.loader import load_plant

from .conftest import ROOT

PLANTS = ROOT / "plants"


@pytest.fixture(scope="module")
def derived():
    return {name: derive(load_plant(PLANTS / f"{name}.yaml")) for name in ("sorter", "bottling")}


@pytest.mark.parametrize("name", ["sorter", "bottling"])
def test_derived_spec_generates_cases_over_the_sop_and_faults(derived, name, tmp_path):
    loaded = load_plant(PLANTS / f"{name}.yaml")
    d = derived[name]
    # What a user sees and edits reads back as the same spec.
    spec = GeneratorSpec.model_validate(yaml.safe_load(spec_to_yaml(d.spec, d.notes)))
    assert spec == d.spec
    assert spec.faults
    visited: list = []
    manifest, stats = generate(loaded, spec, tmp_path / "ds", 3, seed=0, visited=visited)
    assert not stats.failures
    _, suites = read_dataset(tmp_path / "ds")
    cases = [c for cs in suites.values() for c in cs]
    # The decision points the teacher reached (before balancing keeps about 7 sop cases per 3
    # unexpected ones, stratified by function) cover several steps of every module.
    for mid, cov in sop_coverage(loaded, visited).items():
        assert cov["reached"] > 1, f"{name}.{mid}: only {cov['reached']} SOP step(s) reached: {cov}"
    assert sum(cov["reached"] for cov in sop_coverage(loaded, cases).values()) > 1
    faulted = [c for c in cases if c.type == "unexpected" and c.tags.get("fault") in {f["fault"] for f in spec.faults}]
    assert faulted, f"{name}: no unexpected case from an injected fault: {manifest.counts}"
    # Right by construction: every kept label is the SOP teacher's answer at that point.
    assert all(c.expected for c in cases)


def test_bottling_spec_draws_good_and_bad_bottles(derived):
    spec = derived["bottling"].spec
    objects = [v for k, vs in spec.variables.items() if "arrivals" in k for v in vs]
    assert any("vision_check" in (o.get("data") or {}).get("reject", []) for o in objects)
    assert any("reject" not in (o.get("data") or {}) for o in objects)


def test_plan_by_analogy_follows_the_order_words():
    lab = load_plant(PLANTS / "lab.yaml")
    order = "take a white plastic cylinder out of storage, inspect it, drill it, paint it red with a triangle and bring it to me"
    job = plan_for(lab, order)
    assert job is not None and job.how.startswith("analogy")
    tasks = [t["task"] for t in job.tasks]
    assert tasks[0] == "retrieve a 'white plastic cylinder' from the storage station"
    assert "'color': 'red', 'mode': 'triangle'" in tasks[3]
    assert "'material': 'Plastic', 'processing': 'Drilling'" in tasks[4]
    # An order nothing in the plant resembles has no plan.
    assert plan_for(lab, "make me a sandwich") is None


def test_lab_spec_runs_and_covers_import_too(tmp_path):
    lab = load_plant(PLANTS / "lab.yaml")
    d = derive(lab)
    names = {r.name for r in d.spec.recipes}
    assert {"default", "storage_station_import"} <= names  # the import capability no scenario file shows
    assert any("lab_inspection.yaml: skipped" in n and "planning example" in n for n in d.notes)
    spec = d.spec.model_copy(update={"recipes": [r for r in d.spec.recipes if r.name == "storage_station_import"]})
    visited: list = []
    generate(lab, spec, tmp_path / "ds", 1, seed=1, visited=visited, every_fault=False)
    cov = sop_coverage(lab, visited)["storage_station"]
    assert not [m for m in cov["missed"] if m.startswith("import/")], cov


def test_a_plant_without_scenario_files(tmp_path):
    # Planning examples are enough: a scenario is made from the topology.
    bottling = load_plant(PLANTS / "bottling.yaml")
    d = derive(bottling, scenarios=[])
    assert d.spec.recipes and d.spec.recipes[0].name == "example_0"
    assert not [n for n in d.notes if "dry run ends" in n and "example_0:" in n], d.notes
    # Without them the error says what to add.
    raw = yaml.safe_load((PLANTS / "sorter.yaml").read_text())
    raw.pop("planning_examples", None)
    raw["plant"]["prompts"] = str(PLANTS.parent / "prompts")
    bare = tmp_path / "sorter.yaml"
    bare.write_text(yaml.safe_dump(raw, sort_keys=False))
    with pytest.raises(DeriveError, match=r"add a scenario file .*sorter_<name>\.yaml.* or a planning example"):
        derive(load_plant(bare), scenarios=[])


def test_fault_templates_render_to_valid_faults(derived):
    spec = derived["bottling"].spec
    import random

    for kind in sorted({f["fault"] for f in spec.faults}):
        d = draw(spec, random.Random(0), 0, fault_kind=kind)
        assert d.fault is not None and d.fault["fault"] == kind
        call = d.fault.get("on_call")
        assert call is None or isinstance(call["n"], int)


runner = CliRunner()


def test_cli_generate_without_spec_derives_one(tmp_path):
    out = tmp_path / "sorter"
    result = runner.invoke(
        app, ["dataset", "generate", "--plant", str(PLANTS / "sorter.yaml"), "--scenarios", "2", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    assert f"{out}/generator.yaml" in result.output
    assert "SOP steps reached by the teacher: " in result.output
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["params"]["spec"] == str(out / "generator.yaml") and manifest["params"]["spec_derived"]
    # The written spec is a spec `--spec` takes.
    again = runner.invoke(
        app,
        [
            "dataset",
            "derive-spec",
            "--plant",
            str(PLANTS / "sorter.yaml"),
            "--no-dry-run",
            "--out",
            str(tmp_path / "g.yaml"),
        ],
    )
    assert again.exit_code == 0, again.output
    GeneratorSpec.model_validate(yaml.safe_load((tmp_path / "g.yaml").read_text()))


def test_cli_derive_spec_says_what_to_add(tmp_path):
    plant = yaml.safe_load((PLANTS / "sorter.yaml").read_text())
    plant["plant"]["name"] = "lonely"
    plant.pop("planning_examples", None)
    plant["plant"]["prompts"] = str(ROOT / "prompts")
    path = tmp_path / "lonely.yaml"
    path.write_text(yaml.safe_dump(plant))
    result = runner.invoke(app, ["dataset", "derive-spec", "--plant", str(path)])
    assert result.exit_code == 1
    assert "add a scenario file" in result.output and "Traceback" not in result.output


def test_derived_spec_draws_the_values_tasks_pass_into_calls(tmp_path):
    """plants/heat_treat.yaml's SOP heats to `{{ task.temperature }}` and engraves
    `{{ task.code }}`: its one scenario file names 850 degrees and 'B-3107'. The derived spec
    draws other temperatures within heat_shaft's range (at the example's step of 10) and codes of
    the example's shape, each the same in the order and all four tasks, so the labelled calls
    differ by what the task says."""
    loaded = load_plant(PLANTS / "heat_treat.yaml")
    d = derive(loaded, dry_run=False)
    jobs = d.spec.variables["default_job"]
    assert jobs[0]["order"] == "harden two shafts at 850 degrees and mark the good ones with batch code 'B-3107'"
    temps, codes = set(), set()
    for job in jobs:
        t = int(job["order"].split(" at ")[1].split()[0])
        code = job["order"].split("'")[1]
        assert 700 <= t <= 1000 and t % 10 == 0
        assert len(code) == 6 and code[0].isupper() and code[1] == "-" and code[2:].isdigit()
        assert (
            job["tasks"]
            == [f"harden one shaft at {t} degrees", f"mark the shaft with batch code '{code}' and rack it"] * 2
        )
        temps.add(t)
        codes.add(code)
    assert len(temps) == len(codes) == len(jobs) >= 5
    # The teacher's calls carry the drawn values, read from each scenario's own task.
    visited: list = []
    generate(loaded, d.spec, tmp_path / "ds", 8, seed=0, visited=visited)
    calls = {c.expected for c in visited}
    heats = {c for c in calls if c.startswith("heat_shaft(")}
    engraves = {c for c in calls if c.startswith("engrave(")}
    assert len(heats) > 1 and len(engraves) > 1, calls
    assert {int(c[len("heat_shaft(") : -1]) for c in heats} <= temps


def test_task_arguments_are_the_call_parameters_a_step_fills_from_its_task():
    from shopfloor.dataset.derive import task_arguments

    loaded = load_plant(PLANTS / "heat_treat.yaml")
    hard = task_arguments(loaded.plant.modules["hardening_cell"])
    assert {k: (p.name, p.min, p.max) for k, p in hard.items()} == {"temperature": ("temperature_c", 700, 1000)}
    assert {k: p.name for k, p in task_arguments(loaded.plant.modules["marking_cell"]).items()} == {"code": "text"}
    # A step whose argument is computed (a condition on the task) passes nothing straight in.
    sorter = load_plant(PLANTS / "sorter.yaml")
    assert task_arguments(sorter.plant.modules["sorting_cell"]) == {}
