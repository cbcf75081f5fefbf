"""The ways to create data: by hand (a scripted console session) and from the SOP at scale."""

from __future__ import annotations

import random

import pytest

from services.twin_mujoco import load_scenario
from shopfloor.dataset import read_dataset
from shopfloor.dataset.generate import draw, generate, load_spec
from shopfloor.dataset.record import Recorder

from .conftest import ROOT

SCRIPT = """\
describe inspect one workpiece by hand
task inspection_station inspect the workpiece and load the workpiece on transport robot
until BG56 detects
inspection_station conveyor_1_run('forward', 13)  # workpiece at the infeed
until BG51 detects
inspection_station RFID_read_workpiece_info()  # workpiece at the inspection point
inspection_station navigate_to('user')  # not this module's function: rejected, not recorded
wait 2
inspection_station alert_to_supervisor('test alert')  # !an unexpected case
quit
inspection_station conveyor_1_run('forward', 8)  # after quit: ignored
"""


def test_scripted_console_session_gives_the_expected_cases(lab):
    sc = load_scenario(ROOT / "plants" / "scenarios" / "lab_inspection.yaml", plant=lab.plant)
    out = []
    cases = Recorder(lab, sc, out=out.append).run_script(SCRIPT.splitlines())
    assert [(c.expected, c.type, c.reason) for c in cases] == [
        ("conveyor_1_run('forward', 13)", "sop", "workpiece at the infeed"),
        ("RFID_read_workpiece_info()", "sop", "workpiece at the inspection point"),
        ("alert_to_supervisor('test alert')", "unexpected", "an unexpected case"),
    ]
    assert cases[0].point.new[-1].text == "BG56 detects a workpiece at the infeed of conveyor C1."
    assert cases[1].point.new[-1].text == "BG51 detects a workpiece at the holder H2 on conveyor C1."
    assert any(e.text.startswith("task assigned:") for e in cases[0].point.history)
    assert all(c.tags["description"] == "inspect one workpiece by hand" for c in cases)
    assert any(line.startswith("rejected: unknown function 'navigate_to'") for line in out)


def test_console_completes_names_and_values(lab):
    rec = Recorder(lab, None, out=lambda *_: None)
    assert "conveyor_1_run(" in rec.completions("conv", "inspection_station conv")
    assert rec.completions("'f", "inspection_station conveyor_1_run('f") == ["'forward'"]
    assert "inspection_station" in rec.completions("insp", "insp")


@pytest.fixture(scope="module")
def spec():
    return load_spec(ROOT / "plants" / "generators" / "lab.yaml")


def test_draws_are_reproducible_by_seed(spec):
    a = [draw(spec, random.Random(5), i).name for i in range(10)]
    b = [draw(spec, random.Random(5), i).name for i in range(10)]
    c = [draw(spec, random.Random(6), i).name for i in range(10)]
    assert a == b and a != c


def test_generation_is_deterministic_and_labels_faults(lab, spec, tmp_path):
    small = spec.model_copy(update={"faults": [f for f in spec.faults if f["fault"] in ("holder_stuck", "rfid_fail")]})
    m1, _ = generate(lab, small, tmp_path / "a", scenarios=4, seed=3)
    m2, _ = generate(lab, small, tmp_path / "b", scenarios=4, seed=3)
    _, s1 = read_dataset(tmp_path / "a")
    _, s2 = read_dataset(tmp_path / "b")
    assert s1 == s2 and m1.counts == m2.counts
    cases = [c for cs in s1.values() for c in cs]
    unexpected = [c for c in cases if c.type == "unexpected"]
    assert unexpected and all(c.expected.startswith("alert_to_supervisor(") for c in unexpected)
    assert all(c.tags.get("fault") for c in unexpected)
    assert m1.generator == "sop-teacher-on-twin" and m1.seed == 3 and m1.plant_digest == lab.digest


def test_kept_runs_make_a_larger_draw_run_only_the_new_scenarios(lab, spec, tmp_path, monkeypatch):
    import shopfloor.dataset.generate as gen

    small = spec.model_copy(update={"faults": [f for f in spec.faults if f["fault"] in ("holder_stuck",)]})
    calls = []
    real = gen.run_draw
    monkeypatch.setattr(gen, "run_draw", lambda loaded, d, *a, **kw: calls.append(d.name) or real(loaded, d, *a, **kw))
    runs: dict = {}
    generate(lab, small, tmp_path / "a", scenarios=2, seed=4, runs=runs)
    m3, _ = generate(lab, small, tmp_path / "b", scenarios=3, seed=4, runs=runs)
    assert len(calls) == 3 and len(set(calls)) == 3, calls  # the first two were not run again
    scratch, _ = generate(lab, small, tmp_path / "c", scenarios=3, seed=4)
    _, kept = read_dataset(tmp_path / "b")
    _, fresh = read_dataset(tmp_path / "c")
    assert kept == fresh and m3.counts == scratch.counts


def test_the_committed_dataset_meets_its_contract(lab):
    manifest, suites = read_dataset(ROOT / "datasets" / "lab")
    cases = [c for cs in suites.values() for c in cs]
    assert len(cases) >= 300
    assert set(manifest.counts["module"]) == set(lab.plant.modules)
    assert manifest.counts["type"]["unexpected"] >= len(cases) / 4
    from services.twin_mujoco import FAULTS

    assert set(FAULTS.names()) <= set(manifest.counts["fault"])
    for c in cases:  # every reference answer is a valid call of its module
        from shopfloor.calls import parse_and_bind

        parse_and_bind(c.expected, lab.plant.modules[c.point.module].function_map)


def test_balance_can_stratify_idle_cases_by_their_trigger():
    """One stratum for every 'nothing to do' keeps arbitrary ones; by trigger, each kind of
    idle moment (here: a task received, a conveyor starting) keeps its share."""
    import random

    from shopfloor.dataset import TestCase, TestPoint
    from shopfloor.dataset.generate import balance
    from shopfloor.events import Event

    def case(i, rule, expected="no_action()", kind="sop", idle=True):
        new = [Event(t=float(i), scope="Storage Station", source="System", text=f"e{i}.", rule=rule)]
        return TestCase(
            id=f"c{i}",
            point=TestPoint(module="storage_station", new=new),
            expected=expected,
            type=kind,
            tags={"idle": "true"} if idle else {},
        )

    cases = [case(i, "conveyor_started") for i in range(40)] + [case(100 + i, "task_received") for i in range(3)]
    cases += [case(200 + i, "fault", "alert_to_supervisor('x')", "unexpected", idle=False) for i in range(2)]
    suites = {"s": cases}
    by_fn = balance(suites, 0.5, random.Random(0))
    by_trigger = balance(suites, 0.5, random.Random(0), idle_by_trigger=True)
    rules = lambda out: sorted(c.point.new[-1].rule for c in out["s"] if c.type == "sop")  # noqa: E731
    assert len(rules(by_fn)) == len(rules(by_trigger)) == 2
    assert rules(by_trigger) == ["conveyor_started", "task_received"]


def test_balance_idle_turns_give_waiting_more_picks_per_round():
    """With idle_turns 3 the idle stratum takes three picks a round, cycling its triggers;
    an SOP step keeps one."""
    import random

    from shopfloor.dataset import TestCase, TestPoint
    from shopfloor.dataset.generate import balance
    from shopfloor.events import Event

    def case(i, rule, expected, kind="sop", idle=False):
        new = [Event(t=float(i), scope="Storage Station", source="System", text=f"e{i}.", rule=rule)]
        return TestCase(
            id=f"c{i}",
            point=TestPoint(module="storage_station", new=new),
            expected=expected,
            type=kind,
            tags={"idle": "true"} if idle else {},
        )

    cases = [case(i, "bg56_on", "conveyor_1_run('forward', 13)") for i in range(20)]
    cases += [
        case(100 + i, ["c1_started", "task_received", "bg51_off"][i % 3], "no_action()", idle=True) for i in range(30)
    ]
    cases += [case(200 + i, "fault", "alert_to_supervisor('x')", "unexpected") for i in range(4)]
    out = balance({"s": cases}, 0.5, random.Random(0), idle_by_trigger=True, idle_turns=3)
    sop = [c for c in out["s"] if c.type == "sop"]
    idle = [c for c in sop if c.expected == "no_action()"]
    assert len(sop) == 4 and len(idle) == 3
    assert sorted(c.point.new[-1].rule for c in idle) == ["bg51_off", "c1_started", "task_received"]


def test_balance_min_sop_keeps_steps_when_alerts_are_few():
    """With few unexpected cases the ratio alone keeps only a couple of SOP cases; ``min_sop``
    keeps at least that many (never more than there are); the unexpected ones stay whole."""
    import random

    from shopfloor.dataset import TestCase, TestPoint
    from shopfloor.dataset.generate import balance
    from shopfloor.events import Event

    def case(i, expected, kind="sop"):
        new = [Event(t=float(i), scope="Storage Station", source="System", text=f"e{i}.", rule="r")]
        return TestCase(id=f"c{i}", point=TestPoint(module="storage_station", new=new), expected=expected, type=kind)

    cases = [case(i, "conveyor_1_run('forward', 13)") for i in range(30)]
    cases += [case(100, "alert_to_supervisor('x')", "unexpected")]
    count = lambda out, kind: sum(c.type == kind for c in out["s"])  # noqa: E731
    assert count(balance({"s": cases}, 0.3, random.Random(0)), "sop") == 2
    out = balance({"s": cases}, 0.3, random.Random(0), min_sop=12)
    assert (count(out, "sop"), count(out, "unexpected")) == (12, 1)
    assert count(balance({"s": cases}, 0.3, random.Random(0), min_sop=99), "sop") == 30


def test_balance_by_branch_keeps_a_steps_branches_in_equal_shares():
    """A step that chooses by what it reads: 20 'continue' to 4 'divert'. By function, the
    sample keeps the drawn ratio; by branch, each branch gets its share (numbers are no branch)."""
    import random

    from shopfloor.dataset import TestCase, TestPoint
    from shopfloor.dataset.generate import balance
    from shopfloor.events import Event
    from shopfloor.finetune.adapt import branch_recall

    def case(i, expected, kind="sop"):
        new = [Event(t=float(i), scope="Sorting Cell", source="System", text=f"e{i}.", rule="r")]
        return TestCase(id=f"c{i}", point=TestPoint(module="sorting_cell", new=new), expected=expected, type=kind)

    cases = [case(300, "alert_supervisor('x')", "unexpected")]
    cases += [case(i, "set_diverter('continue')") for i in range(20)]
    cases += [case(100 + i, "set_diverter('divert')") for i in range(4)]
    cases += [case(200 + i, f"run_belts('forward', {5 + i % 3})") for i in range(12)]

    def kept(**kw):
        out = balance({"s": cases}, 0.3, random.Random(0), min_sop=12, **kw)["s"]
        return [sum(c.expected == f"set_diverter('{b}')" for c in out) for b in ("divert", "continue")]

    divert, cont = kept()
    assert divert + cont == 6 and divert < 3  # two strata (set_diverter, run_belts): the drawn ratio
    assert kept(by_branch=True) == [4, 4]  # three: divert, continue, run_belts('forward', #)
    report = [{"type": c.type, "expected": c.expected, "lenient": "continue" in c.expected} for c in cases]
    recall = branch_recall(report)  # always 'continue': 100 % on one branch, 0 % on the other
    assert recall["set_diverter('divert')"]["recall"] == 0.0 and recall["set_diverter('continue')"]["recall"] == 1.0
    assert "run_belts('forward', #)" not in recall  # one branch only


def test_on_policy_draw_labels_the_learners_states_with_the_teacher(lab, spec):
    """DAgger plumbing: a stand-in learner that always waits acts on the twin; the teacher
    labels the states it reaches, and where the learner was wrong the case keeps the
    teacher's command, tagged so."""
    import json

    from shopfloor.dataset.generate import run_draw
    from shopfloor.llm.backend import ModelReply

    class Waits:
        def __init__(self):
            self.models = []

        def complete(self, request):
            self.models.append(request.model)
            return ModelReply(json.dumps({"reason": "waiting", "command": "no_action()"}))

    learner = Waits()
    calm, rng = spec.model_copy(update={"fault_rate": 0.0}), random.Random(1)
    d = next(d for i in range(40) if (d := draw(calm, rng, i)).recipe.name == "import")
    cases, _ = run_draw(
        lab, d, 1, idle_rate=0.0, rng=random.Random(0), max_sim_s=120, learner="stand-in/waits", learner_backend=learner
    )
    assert learner.models and set(learner.models) == {"stand-in/waits"}
    assert cases and all(c.tags["on_policy"] == "true" for c in cases)
    wrong = [c for c in cases if c.tags["learner"] == "wrong"]
    assert wrong and all(c.expected != "no_action()" for c in wrong)
    # The learner never moved the carrier: the teacher's call is the infeed run, and after that
    # first mistake the module's points are no longer labelled.
    assert len(wrong) == 1 and wrong[0].expected.startswith("conveyor_1_run(")
    assert cases[-1] is wrong[0]


def test_on_policy_with_intervention_labels_every_mistake_and_keeps_the_episode_on_the_sop(lab, spec):
    """With intervention, the teacher's command replaces each wrong answer of the learner: a
    learner that always waits is corrected at every SOP step, the order still completes,
    and each of those steps is a labelled mistake (not only the first)."""
    import json

    from shopfloor.dataset.generate import run_draw
    from shopfloor.llm.backend import ModelReply

    class Waits:
        def complete(self, request):
            return ModelReply(json.dumps({"reason": "waiting", "command": "no_action()"}))

    calm, rng = spec.model_copy(update={"fault_rate": 0.0}), random.Random(1)
    d = next(d for i in range(40) if (d := draw(calm, rng, i)).recipe.name == "import")
    cases, state = run_draw(
        lab,
        d,
        1,
        idle_rate=0.0,
        rng=random.Random(0),
        max_sim_s=300,
        learner="stand-in/waits",
        learner_backend=Waits(),
        intervene=True,
    )
    wrong = [c for c in cases if c.tags["learner"] == "wrong"]
    assert state == "completed", state
    assert len(wrong) >= 5 and all(c.expected != "no_action()" for c in wrong)
    right = [c for c in cases if c.tags["learner"] == "right"]
    assert all(c.expected == "no_action()" for c in right)
    assert wrong[0].expected.startswith("conveyor_1_run(")
