"""Datasets: import of the reference format, export formats, metrics, splits."""

from __future__ import annotations

import json

import pytest

from shopfloor.dataset import Manifest, TestCase, TestPoint, read_dataset, write_dataset
from shopfloor.dataset.evaluate import evaluate, sop_program_answerer, table
from shopfloor.dataset.export import export, split_cases
from shopfloor.dataset.importer import export_reference_jsonl, import_reference_jsonl
from shopfloor.dataset.metrics import lenient, reason_similarity, strict
from shopfloor.dataset.model import split_new_events, split_of
from shopfloor.events import Event, parse_event_log


def _case(i: int, expected="conveyor_1_run('forward', 13)", type_="sop", module="storage_station") -> TestCase:
    ev = Event(
        seq=0,
        t=100 + i,
        scope="Storage Station",
        source="System",
        text="BG56 detects a carrier at the infeed of conveyor C1.",
    )
    return TestCase(
        id=f"c{i}",
        point=TestPoint(module=module, new=[ev]),
        expected=expected,
        reason="carrier at the infeed",
        type=type_,
    )


def test_import_of_the_dev_file_round_trips(lab, paper_dev, tmp_path):
    from tests.conftest import PAPER_DEV

    report = import_reference_jsonl(PAPER_DEV, lab)
    assert not report.problems and len(report.cases) == len(paper_dev)
    assert {c.type for c in report.cases} == {"sop", "unexpected"}
    again = tmp_path / "again.jsonl"
    again.write_text(export_reference_jsonl(report.cases, lab))
    back = import_reference_jsonl(again, lab)
    assert [c.model_dump(exclude={"tags"}) for c in back.cases] == [
        c.model_dump(exclude={"tags"}) for c in report.cases
    ]
    for orig, case in zip(paper_dev, report.cases):
        assert len(case.point.events) == len([ln for ln in orig["events"].splitlines() if ln.strip()])


def test_import_reports_unknown_agents_and_functions(lab, tmp_path):
    f = tmp_path / "x.jsonl"
    rows = [
        {
            "agent": "Moon Base",
            "id": "a",
            "type": "sop",
            "events": "[X][System][00:00:01] hi",
            "expected_command": "f()",
        },
        {
            "agent": "Robot",
            "id": "b",
            "type": "sop",
            "events": "[Robot][System][00:00:01] hi",
            "expected_command": "fly()",
        },
        {
            "agent": "Robot",
            "id": "c",
            "type": "weird",
            "events": "[Robot][System][00:00:01] hi",
            "expected_command": "load()",
        },
        {
            "agent": "Robot",
            "id": "d",
            "type": "sop",
            "events": "[Robot][System][00:00:01] hi",
            "expected_command": "load()",
        },
    ]
    f.write_text("\n".join(json.dumps(r) for r in rows) + "\nnot json\n")
    report = import_reference_jsonl(f, lab)
    assert [c.id for c in report.cases] == ["d"]
    text = "\n".join(report.problems)
    assert "unknown agent 'Moon Base'" in text and "unknown function 'fly'" in text
    assert "type must be sop or unexpected" in text and "not JSON" in text


def test_new_events_are_those_after_the_last_call():
    events = parse_event_log(
        "[M][System][00:00:01] a\n[M][Operator][00:00:02] M calls function: f().\n"
        "[M][Operator][00:00:02] b\n[M][System][00:00:03] c"
    )
    history, new = split_new_events(events, "M")
    assert [e.text for e in new] == ["b", "c"] and len(history) == 2


def test_dataset_directory_round_trip_and_manifest(lab, tmp_path):
    suites = {"s1": [_case(1), _case(2, "alert_to_supervisor('x')", "unexpected")], "s2": [_case(3)]}
    m = write_dataset(tmp_path / "d", suites, Manifest(plant="lab", plant_digest=lab.digest, generator="test", seed=1))
    assert m.counts["type"] == {"sop": 2, "unexpected": 1} and m.suites == {"s1": 2, "s2": 1}
    manifest, back = read_dataset(tmp_path / "d")
    assert manifest == m and back == suites


def test_metrics_strict_versus_lenient(lab):
    fm = lab.plant.modules["storage_station"].function_map
    assert strict("conveyor_1_run('forward', 13.0)", "conveyor_1_run('forward', 13)", fm)
    assert strict('conveyor_1_run(direction="forward", time=13)', "conveyor_1_run('forward', 13)", fm)
    assert not strict("conveyor_1_run('forward', 8)", "conveyor_1_run('forward', 13)", fm)
    assert not strict(None, "conveyor_1_run('forward', 13)", fm)
    assert lenient("alert_to_supervisor('H2 is stuck')", "alert_to_supervisor('Holder H2 failure')", fm)
    assert not strict("alert_to_supervisor('H2 is stuck')", "alert_to_supervisor('Holder H2 failure')", fm)
    assert not lenient("emergency_stop()", "alert_to_supervisor('Holder H2 failure')", fm)
    assert not lenient("garbage(", "alert_to_supervisor('x')", fm)
    assert reason_similarity("carrier at the infeed", "Carrier detected at the infeed") > 0.5
    assert reason_similarity("", "x") == 0.0


def test_splits_are_by_suite_and_never_leak(lab):
    suites = {f"scenario-{i}": [_case(i * 10 + j) for j in range(3)] for i in range(40)}
    splits = split_cases(suites, seed=3)
    assert sum(len(v) for v in splits.values()) == 120
    owner = {}
    for split, cases in splits.items():
        for c in cases:
            suite = f"scenario-{int(c.id[1:]) // 10}"
            assert owner.setdefault(suite, split) == split
    assert {split_of(f"scenario-{i}", 3) for i in range(40)} == {"train", "validation", "test"}
    assert split_cases(suites, seed=3) == splits  # deterministic


@pytest.mark.parametrize("fmt", ["openai", "trl"])
def test_export_formats_hold_prompt_and_answer_only(lab, tmp_path, fmt):
    suites = {f"s{i}": [_case(i)] for i in range(12)}
    counts = export(lab, suites, fmt, tmp_path / fmt, seed=0)
    assert sum(counts.values()) == 12
    rows = [
        json.loads(line)
        for split in ("train", "validation", "test")
        for line in (tmp_path / fmt / f"{split}.jsonl").read_text().splitlines()
    ]
    for row in rows:
        if fmt == "openai":
            user, assistant = row["messages"]
            prompt, completion = user["content"], assistant["content"]
        else:
            prompt, completion = row["prompt"], row["completion"]
        assert prompt.rstrip().endswith("Output:") and "BG56 detects a carrier" in prompt
        answer = json.loads(completion)  # the completion is the answer only: nothing of the prompt
        assert answer == {"reason": "carrier at the infeed", "command": "conveyor_1_run('forward', 13)"}


def test_hf_export_loads_with_datasets(lab, tmp_path):
    datasets = pytest.importorskip("datasets")
    if not hasattr(datasets, "DatasetDict"):  # the repository's own datasets/ folder, not the library
        pytest.skip("the Hugging Face datasets library is not installed")
    suites = {f"s{i}": [_case(i)] for i in range(6)}
    export(lab, suites, "hf", tmp_path / "hf")
    dd = datasets.load_from_disk(str(tmp_path / "hf"))
    assert sum(len(dd[k]) for k in dd) == 6 and set(dd["train"].column_names) >= {"prompt", "completion"}


def test_sop_program_row_on_hand_made_cases(lab):
    cases = [_case(1), _case(2, "conveyor_1_run('forward', 8)")]
    report = evaluate(lab, cases, sop_program_answerer(lab), "sop-program", "hand", progress=False)
    assert report["overall"]["n"] == 2 and report["overall"]["strict"] == 0.5
    assert report["cases"][1]["got"] == "conveyor_1_run('forward', 13)"
    assert set(report) >= {"model", "dataset", "overall", "sop", "unexpected", "cases"}
    assert set(report["cases"][0]) >= {"id", "type", "expected", "got", "strict", "lenient", "reason", "latency_s"}
    assert "sop-program" in table([report])
