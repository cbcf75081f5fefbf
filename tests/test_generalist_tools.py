"""The generalist's data and analysis tools (issue #17): scripts/generalist_data.py's
``--step-text-reasons``, benchmarks/choice_probe.py's choice of the probed argument, and the
act-or-wait pairs of scripts/wait_pairs.py."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import yaml

from shopfloor.dataset.evaluate import sop_program_answerer
from shopfloor.dataset.generate import generate, load_spec
from shopfloor.dataset.model import TestCase, dataset_plant_file, read_dataset, split_of
from shopfloor.dataset.procgen import generate_plant, write_generated
from shopfloor.plant.loader import load_plant
from shopfloor.sop import SopProgram

ROOT = Path(__file__).resolve().parents[1]


def _script(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    return module


def _steps(plant_file: Path) -> list[dict]:
    data = yaml.safe_load(plant_file.read_text())
    return [st for m in data["modules"].values() for sop in m["sop"] for st in sop["steps"]]


def test_step_text_reasons_leave_a_generated_plant_whose_teacher_reasons_with_the_steps_text(tmp_path):
    gen = _script(ROOT / "scripts" / "generalist_data.py")
    pf = write_generated(generate_plant("sort", 3), tmp_path / "sort_3")
    before = _steps(pf)
    conditional = next(st for st in before if " if " in st.get("do", ""))
    assert "reason" in conditional  # the family reasons its conditional step with both texts

    assert gen._drop_step_reasons(pf) == sum("reason" in st for st in before)
    after = _steps(pf)
    assert not any("reason" in st for st in after)
    # nothing else of the plant changed, and it still loads
    assert [{k: v for k, v in st.items() if k != "reason"} for st in before] == after
    loaded = load_plant(pf)
    assert gen._drop_step_reasons(pf) == 0

    # the SOP program now gives the conditional step's text as its reason
    teacher = sop_program_answerer(loaded)
    mid = next(iter(loaded.plant.modules))
    generate(loaded, load_spec(pf.parent / "generator.yaml"), tmp_path / "data", 12, seed=1)
    _, suites = read_dataset(tmp_path / "data")
    fn = conditional["do"].split("(")[0]
    cases = [c for cs in suites.values() for c in cs if (c.expected or "").startswith(fn + "(")]
    assert cases, "no case reached the conditional step"
    for case in cases:
        assert case.point.module == mid
        reason, call, _, _ = teacher(case)
        assert call == case.expected
        assert reason == conditional["text"]


def test_the_choice_probe_reads_the_enum_argument_of_the_expected_call():
    probe = _script(ROOT / "benchmarks" / "choice_probe.py")
    ds = ROOT / "datasets" / "heldout" / "sorter" / "sorter"
    loaded = load_plant(dataset_plant_file(ds))
    _, suites = read_dataset(ds)
    cases: list[TestCase] = [c for cs in suites.values() for c in cs]
    picked = probe.choice_cases(cases, loaded, None)
    assert picked, "the held-out sorter has diverter decisions"
    diverter = [p for p in picked if p[1].name == "set_diverter"]
    assert diverter, "the held-out sorter has diverter decisions"
    for case, fn, param, value, head in picked:
        assert value in param.enum and case.expected.startswith(f"{head}{value}'")
    assert all(p[2].name == "action" and p[4] == "set_diverter('" for p in diverter)
    # run_belts('forward', 6) has an enum too: its direction
    belts = [p for p in picked if p[1].name == "run_belts"]
    assert all(p[3] == "forward" and p[4] == "run_belts('" for p in belts)
    assert probe.choice_cases(cases, loaded, "set_diverter") == [p for p in picked if p[1].name == "set_diverter"]


def test_sort_mix_sorts_a_sort_plants_conditional_decisions_by_branch(tmp_path):
    mix = _script(ROOT / "scripts" / "sort_mix.py")
    pf = write_generated(generate_plant("sort", 3), tmp_path / "plants" / "sort_3")
    fn, divert, passed = mix.conditional_step(pf)
    assert divert != passed
    data = tmp_path / "data"
    generate(load_plant(pf), load_spec(pf.parent / "generator.yaml"), data / "train" / "sort_3", 24, seed=1)
    manifest = data / "train" / "sort_3" / "manifest.json"
    m = json.loads(manifest.read_text())
    m["plant_file"] = "../../../plants/sort_3/plant.yaml"
    manifest.write_text(json.dumps(m))

    _, suites = read_dataset(data / "train" / "sort_3")
    train = [c for name, cs in suites.items() if split_of(name) == "train" for c in cs]
    sets = [c.expected for c in train if c.expected.startswith(fn + "(")]
    assert f"{fn}('{divert}')" in sets and f"{fn}('{passed}')" in sets, "both branches were labelled"

    assert mix.main([str(data), "--out", str(tmp_path / "mix"), "--divert", "1", "--pass", "1", "--other", "1"]) == 0
    report = json.loads((tmp_path / "mix" / "mix.json").read_text())
    assert report["divert"] == 1 and report["other"] == 1
    assert report["pass"] + report["after_divert"] >= 1
    out = tmp_path / "mix" / "sort_3"
    assert dataset_plant_file(out) == pf.resolve()
    _, suites = read_dataset(out)
    (cases,) = suites.values()
    assert len(cases) == report["examples"]
    for c in cases:
        kind = c.tags["conditional"]
        if kind == "no":
            assert not c.expected.startswith(fn + "(")
            continue
        assert c.expected == f"{fn}('{divert if kind == 'divert' else passed}')"
        earlier = [e.data["call"] for e in c.point.history if str(e.data.get("call", "")).startswith(fn + "(")]
        assert (kind == "after_divert") == (bool(earlier) and earlier[-1] == f"{fn}('{divert}')")

    # --history-from task: the mix names a copy of the plant whose operators show events from the
    # newest task on, so a later object's prompt no longer shows the earlier object's decision.
    # (one level deeper than the plant: the copy's relative prompts folder is the same folder)
    args = [str(data), "--out", str(tmp_path / "runs" / "mix_task"), "--divert", "2", "--pass", "2", "--other", "1"]
    assert mix.main([*args, "--history-from", "task"]) == 0
    out = tmp_path / "runs" / "mix_task" / "sort_3"
    copy = dataset_plant_file(out)
    assert copy == (out / "plant.yaml").resolve() and copy != pf.resolve()
    loaded, original = load_plant(copy), load_plant(pf)
    ops = [aid for aid, a in loaded.plant.agents.items() if a.role == "operator"]
    assert ops and all(loaded.plant.agents[a].history_from == "task" for a in ops)
    assert all(original.plant.agents[a].history_from == "all" for a in ops)
    assert loaded.plant.modules.keys() == original.plant.modules.keys()
    _, suites = read_dataset(out)
    cut = 0
    for c in (c for cs in suites.values() for c in cs):
        events = c.point.history + c.point.new
        window = loaded.plant.agent_window(ops[0], events)
        assert window[0].rule in loaded.plant.modules[loaded.plant.agents[ops[0]].module].task_rules
        cut += len(window) < len(original.plant.agent_window(ops[0], events))
    assert cut, "some decision had an earlier task's events, which the window leaves out"


def test_eval_diff_pairs_cases_by_id_and_counts_fixed_and_broken(tmp_path, capsys):
    d = _script(ROOT / "benchmarks" / "eval_diff.py")

    def report(model, rows):
        cases = [{"id": i, "expected": e, "got": g, "lenient": e == g, "reason": "r"} for i, e, g in rows]
        return {"models": [model], "groups": {"divert": {model: [{"cases": cases}]}}}

    before = report("a", [("1", "x()", "x()"), ("2", "y()", "x()"), ("3", "z()", "z()"), ("4", "w()", "w()")])
    after = report("b", [("1", "x()", "y()"), ("2", "y()", "y()"), ("3", "z()", "z()"), ("5", "v()", "v()")])
    (tmp_path / "a.json").write_text(json.dumps(before))
    (tmp_path / "b.json").write_text(json.dumps(after))
    assert d.main([str(tmp_path / "a.json"), str(tmp_path / "b.json"), "--json", str(tmp_path / "d.json")]) == 0
    g = json.loads((tmp_path / "d.json").read_text())["groups"]["divert"]
    assert (g["n"], g["unpaired"], g["fixed"], g["broken"]) == (3, 2, 1, 1)
    assert g["before"] == g["after"] == 2 / 3
    assert [(c["id"], c["change"], c["before"], c["after"]) for c in g["changed"]] == [
        ("1", "broken", "x()", "y()"),
        ("2", "fixed", "x()", "y()"),
    ]
    assert g["p_exact"] == 1.0, "one fixed, one broken: no evidence either way"
    assert "+1 -1  p=1, 2 unpaired" in capsys.readouterr().out


def test_eval_diffs_sign_test_is_the_exact_two_sided_binomial_tail():
    d = _script(ROOT / "benchmarks" / "eval_diff.py")
    assert d.sign_test(0, 0) == 1.0
    assert d.sign_test(0, 9) == d.sign_test(9, 0) == 2 / 2**9
    # +2 -7: P(X <= 2) for X ~ Bin(9, 1/2) is (1 + 9 + 36) / 512, doubled.
    assert abs(d.sign_test(2, 7) - 92 / 512) < 1e-12
    assert d.sign_test(5, 5) == 1.0, "an even split is capped at 1"
    assert d.sign_test(3, 4) == 1.0


def test_wait_pairs_cut_a_steps_log_before_its_event_and_label_it_with_the_sop_program(tmp_path):
    pairs = _script(ROOT / "scripts" / "wait_pairs.py")
    source = ROOT / "datasets" / "generalist2" / "train" / "cell_1"
    assert pairs.main([str(source), "--out", str(tmp_path / "pairs"), "--pairs", "100"]) == 0
    report = json.loads((tmp_path / "pairs" / "pairs.json").read_text())["cell_1"]
    out = tmp_path / "pairs" / "cell_1"
    assert dataset_plant_file(out) == dataset_plant_file(source)
    loaded = load_plant(dataset_plant_file(out))
    _, suites = read_dataset(out)
    assert all(split_of(name) == "train" for name in suites), "finetune trains on every pair"
    cases = {c.id: c for cs in suites.values() for c in cs}
    acts = [c for c in cases.values() if c.tags["contrast"] == "act"]
    assert len(acts) == report["kept"] >= 2

    def program(case: TestCase) -> str:
        call = SopProgram(loaded, case.point.module).decide(case.point.events).call
        return call or loaded.plant.modules[case.point.module].idle_call()

    early = 0
    for act in acts:
        idle = loaded.plant.modules[act.point.module].idle_call()
        events = act.point.events
        assert act.expected != idle and events[-1].source == "System"
        assert not (events[-1].data or {}).get("request_id"), "a plant event, not the outcome of a call"
        wait = cases[f"{act.id}-wait"]
        assert wait.tags["pair"] == act.id and wait.expected == idle
        assert [e.seq for e in wait.point.events] == [e.seq for e in events[:-1]], "the same log, cut before the event"
        # Each label is the SOP program's on its own log, not copied from the act case.
        assert program(act) == act.expected and program(wait) == idle
        if f"{act.id}-early" not in cases:
            continue
        early += 1
        moved = cases[f"{act.id}-early"].point.events
        seqs = [e.seq for e in moved]
        assert sorted(seqs) == sorted(e.seq for e in events) and seqs != [e.seq for e in events]
        after = moved[seqs.index(events[-1].seq) + 1 :]
        assert after and all(e.level == "planning" for e in after), "the event now comes before its task"
        assert cases[f"{act.id}-early"].expected == act.expected == program(cases[f"{act.id}-early"])
    assert early == report["early"] >= 1

    # --at-task: only the pairs at a job's first decision, each with its early case.
    assert pairs.main([str(source), "--out", str(tmp_path / "task"), "--pairs", "100", "--at-task"]) == 0
    _, suites = read_dataset(tmp_path / "task" / "cell_1")
    kept = [c for cs in suites.values() for c in cs]
    acts = {c.id for c in kept if c.tags["contrast"] == "act"}
    assert len(acts) == early and {c.tags["pair"] for c in kept} == acts
    assert sorted(c.tags["contrast"] for c in kept) == sorted(["act", "early", "wait"] * early)

    # --no-early: the same pairs, the early case left out.
    assert pairs.main([str(source), "--out", str(tmp_path / "no"), "--pairs", "100", "--at-task", "--no-early"]) == 0
    _, suites = read_dataset(tmp_path / "no" / "cell_1")
    left = [c for cs in suites.values() for c in cs]
    assert sorted(c.id for c in left) == sorted(c.id for c in kept if c.tags["contrast"] != "early")


def test_edit_variants_label_run_time_edits_on_the_twin_and_eval_reports_their_edited_steps_apart(tmp_path):
    ev = _script(ROOT / "scripts" / "edit_variants.py")
    ge = _script(ROOT / "benchmarks" / "generalist_eval.py")
    train, held = tmp_path / "train", tmp_path / "held" / "edit_retime"
    args = [str(ROOT / "plants" / "bottling.yaml"), "--kind", "retime", "--scenarios", "6", "--seed", "2"]
    assert ev.main([*args, "--edited-only", "--out", str(train)]) == 0
    (row,) = json.loads((train / "groups.json").read_text())["variants"]
    assert row["edits"] and all(e.startswith("retime: ") for e in row["edits"])
    new_calls = {part.split(" -> ")[1].strip() for e in row["edits"] for part in e.split("; ")}
    _, suites = read_dataset(Path(row["dataset"]))  # tmp_path lies outside the repository: shown whole
    cases = [c for cs in suites.values() for c in cs]
    assert cases and len(cases) == row["cases"]
    # only the cases on an edited step are kept, and each answers with the edited number
    assert all(c.tags["edited_step"] == "yes" and c.expected in new_calls for c in cases)
    assert dataset_plant_file(train / row["plant"]).parent.name == row["plant"]
    assert load_plant(dataset_plant_file(train / row["plant"])).plant.name == row["plant"]

    # all cases kept: the benchmark samples the edited ones apart, as for the lab's edits
    assert ev.main([*args, "--out", str(held)]) == 0
    (row,) = json.loads((held / "groups.json").read_text())["variants"]
    _, suites = read_dataset(held / row["plant"])
    tags = [c.tags["edited_step"] for cs in suites.values() for c in cs]
    assert "yes" in tags and "no" in tags
    (sel,) = [r for r in ge.selections(held.parent, None, 2, 3, 0) if r["group"] == "edit_retime"]
    picked = [c.tags["edited_step"] for c in sel["cases"]]
    assert picked.count("yes") == min(3, tags.count("yes")) and picked.count("no") == min(2, tags.count("no"))


def test_confusable_steps_keep_a_few_teacher_cases_per_step_and_eval_reports_each_step(tmp_path, monkeypatch):
    cs = _script(ROOT / "scripts" / "confusable_steps.py")
    ge = _script(ROOT / "benchmarks" / "generalist_eval.py")
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    table = cs.confusable_steps(lab)
    # the storage station's C1 runs 13 s at the infeed, 8 s after the RFID check, 2 s at the outlet
    step, others, kind = table[("storage_station", "retrieval:0")]
    assert step.do == "conveyor_1_run('forward', 13)" and kind == "samefn"
    assert {o.do for o in others} == {"conveyor_1_run('forward', 8)", "conveyor_1_run('forward', 2)"}
    # BG51 at the holder: the inventory query when retrieving, the import check when storing
    step, others, kind = table[("storage_station", "retrieval:1")]
    assert kind == "samewhen" and [o.do for o in others] == ["import_verify('{{ task.workpiece }}')"]
    assert ("storage_station", "retrieval:5") not in table  # robot_arm_reset(): one call, nothing to confuse

    out = tmp_path / "conf" / "conf_lab"
    # given as a path relative to the checkout, as on the command line: the derived generator
    # spec goes to a scratch folder, never beside the plant files
    monkeypatch.chdir(ROOT)
    before = sorted(p.name for p in (ROOT / "plants").iterdir())
    args = ["plants/lab.yaml", "--scenarios", "6", "--per-step", "2", "--seed", "3", "--out", str(out)]
    assert cs.main([*args, "--split", "train"]) == 0
    assert sorted(p.name for p in (ROOT / "plants").iterdir()) == before
    manifest, suites = read_dataset(out / "lab")
    assert suites and all(split_of(name) == "train" for name in suites)
    cases = [c for cs_ in suites.values() for c in cs_]
    counts = json.loads((out / "steps.json").read_text())["plants"]["lab"]["steps"]
    assert len(cases) == sum(v["kept"] for v in counts.values())
    per: dict[str, int] = {}
    programs = {m: SopProgram(lab, m) for m in lab.plant.modules}
    for c in cases:
        mid = c.point.module
        per[c.tags["step"]] = per.get(c.tags["step"], 0) + 1
        assert c.tags["step"].startswith(f"{mid}/") and (mid, c.tags["step"].split("/", 1)[1]) in table
        # the teacher's call, of the tagged step, and not one of the calls it could be taken for
        ans = programs[mid].decide(c.point.events)
        assert ans.call == c.expected and " ".join(ans.step.do.split()) == c.tags["step_call"]
        assert c.expected not in c.tags["tempting"].split(" | ")
    assert max(per.values()) <= 2 and len(per) >= 10

    # the benchmark: each step's accuracy, their mean, the worst step
    (sel,) = [r for r in ge.selections(out.parent, None, 2, 3, 0) if r["group"] == "conf_lab"]
    first = sel["cases"][0]
    # every case of the first step wrong: one answered with a confusable step's call, the others not
    tempting = first.tags["tempting"].split(" | ")[0].replace("{{ task.workpiece }}", "x")
    report = {
        "cases": [
            {"id": c.id, "lenient": c.tags["step"] != first.tags["step"], "got": tempting if c is first else "z()"}
            for c in sel["cases"]
        ]
    }
    s = ge.per_step([report], [sel])
    n = per[first.tags["step"]]
    assert s["worst_step"] == {"step": first.tags["step"], "n": n, "lenient": 0.0, "tempting": 1}
    assert s["step_mean"] == (len(per) - 1) / len(per) and (s["wrong"], s["tempting"]) == (n, 1)
    assert ge._fills("robot_arm_pick('{{ data.position }}')", "robot_arm_pick('A_11')")
    assert not ge._fills("robot_arm_pick('{{ data.position }}')", "robot_arm_place('A_11')")
    assert ge.per_step([{"cases": []}], [{"dataset": "x", "cases": []}]) == {}
