"""The SOP program: reading event lines back into rules, answering from the SOP."""

from __future__ import annotations

from shopfloor.events import parse_event_log
from shopfloor.sop import RuleMatcher, SopProgram, task_variables

RETRIEVAL = """\
[Storage Station][Manager][12:04:23] task assigned: retrieve a 'white plastic cylinder' from the storage station.
[Storage Station][System][12:04:23] task received: retrieve a 'white plastic cylinder' from the storage station.
[Storage Station][System][12:04:23] BG56 detects a carrier at the infeed of conveyor C1."""


def _answer(lab, module, text):
    return SopProgram(lab, module).decide(parse_event_log(text))


def test_matcher_recovers_rule_and_variables(lab):
    m = RuleMatcher(lab, "storage_station")
    rule, v = m.match("The 'white plastic cylinder' is located at shelf 'A_13'.")
    assert rule.ref == "inventory_found" and v["data"] == {"description": "white plastic cylinder", "position": "A_13"}
    rule, v = m.match("BG56 detects a carrier at the infeed of conveyor C1.")
    assert rule.ref == "bg56_on" and v["object"] == "carrier"
    # Slips of real logs: case, a missing 'the', missing quotes.
    assert m.match("BG27 detects a workpiece at the outlet of conveyor C2.")[0].ref == "bg27_on"
    assert m.match("Inactivity Timeout.")[0].ref == "inactivity_timeout"
    assert (
        m.match("Robot arm has successfully completed placing the workpiece onto the position A_13.")[0].ref
        == "place_finished"
    )
    assert m.match("Something else entirely.") is None


def test_matcher_sees_other_modules_rules_logged_in_its_scope(lab):
    rule, v = RuleMatcher(lab, "painting_station").match("Robot has docked with Painting Station.")
    assert rule.ref == "robot.docked_station"


def test_sop_step_answers_with_filled_template(lab):
    a = _answer(lab, "storage_station", RETRIEVAL)
    assert a.call == "conveyor_1_run('forward', 13)" and a.kind == "sop"
    a = _answer(
        lab,
        "storage_station",
        RETRIEVAL
        + """
[Storage Station][Operator][12:04:45] Storage Station calls function: conveyor_1_run('forward', 13).
[Storage Station][Operator][12:04:45] Conveyor C1 starts running for 13 seconds.
[Storage Station][System][12:04:48] BG51 detects a carrier at the holder H2 on conveyor C1.""",
    )
    assert a.call == "query_inventory_workpiece_position('white plastic cylinder')"


def test_an_event_of_a_later_leg_does_not_jump_ahead(lab):
    # C1 starting for the first leg must not release H2 (that answers C1's start after verification).
    a = _answer(
        lab,
        "storage_station",
        RETRIEVAL
        + """
[Storage Station][Operator][12:04:45] Storage Station calls function: conveyor_1_run('forward', 13).
[Storage Station][Operator][12:04:45] Conveyor C1 starts running for 13 seconds.""",
    )
    assert a.call == "no_action()" and a.kind == "idle"


def test_declared_fault_reaction(lab):
    a = _answer(
        lab,
        "storage_station",
        RETRIEVAL
        + """
[Storage Station][Operator][12:04:45] Storage Station calls function: conveyor_1_run('forward', 13).
[Storage Station][System][12:04:45] Conveyor C1 fails to move forward.""",
    )
    assert a.call == "alert_to_supervisor('Conveyor C1 does not move')" and a.kind == "unexpected"
    a = _answer(
        lab,
        "storage_station",
        RETRIEVAL
        + """
[Storage Station][System][12:04:48] No 'white plastic cylinder' is available in the storage station.""",
    )
    assert a.call == "alert_to_supervisor('Requested workpiece white plastic cylinder is not in storage')"


def test_procedure_is_chosen_by_the_task(lab):
    text = """\
[Storage Station][Manager][12:04:23] task assigned: import a 'red plastic cylinder' into the storage station.
[Storage Station][System][12:04:23] BG56 detects a workpiece at the infeed of conveyor C1.
[Storage Station][Operator][12:04:45] Storage Station calls function: conveyor_1_run('forward', 13).
[Storage Station][System][12:04:48] BG51 detects a workpiece at the holder H2 on conveyor C1."""
    assert _answer(lab, "storage_station", text).call == "import_verify('red plastic cylinder')"


def test_task_variables(lab):
    robot = lab.plant.modules["robot"]  # the lab's declared task_patterns
    v = task_variables(
        "load the workpiece from Inspection Station and transport it to Painting Station", patterns=robot
    )
    assert v["origin"] == "Inspection Station" and v["destination"] == "Painting Station"
    v = task_variables(
        "process the workpiece with the parameter {'material': 'Plastic', 'processing': 'Drilling', "
        "'spindle_rpm': 1200, 'cutting_depth': 1.0}"
    )
    assert v["processing"] == "Drilling" and v["spindle_rpm"] == 1200 and v["cutting_depth"] == 1.0
    assert (
        task_variables("retrieve a 'black metal cube' from the storage station", patterns=robot)["workpiece"]
        == "black metal cube"
    )
    # No English is read without the plant's patterns: only the text and its key: value pairs.
    assert task_variables("load it from A and transport it to B") == {"text": "load it from A and transport it to B"}


def test_keyword_call_of_the_cnc_step(lab):
    text = """\
[CNC Station][Manager][12:08:00] task assigned: process the workpiece with the parameter {'material': 'Plastic', 'processing': 'Drilling', 'spindle_rpm': 1200, 'cutting_depth': 1.0, 'cutting_length': 12}.
[CNC Station][Operator][12:08:30] CNC Station calls function: load_workpiece().
[CNC Station][System][12:08:32] The workpiece is loaded into CNC machine."""
    a = _answer(lab, "cnc_station", text)
    assert a.call == "run_CNC(tool='drill', spindle_rpm=1200, cutting_depth=1.0, cutting_length=12)"


def test_a_step_s_reason_template_names_the_task_value_its_call_comes_from(lab):
    """The CNC step's reason says what the task asks for and the tool it takes (the teacher's
    reason, a model's chain to the right argument); its text in the prompt stays generic."""
    from shopfloor.dataset.evaluate import sop_program_answerer
    from shopfloor.dataset.model import read_dataset

    from .conftest import ROOT

    _, suites = read_dataset(ROOT / "datasets" / "lab")
    cases = [c for cs in suites.values() for c in cs if c.expected.startswith("run_CNC(")]
    assert cases
    answer = sop_program_answerer(lab)
    for c in cases:
        reason, command = answer(c)[:2]
        tool = "drill" if "tool='drill'" in c.expected else "mill"
        assert f"tool='{tool}'" in command
        assert f"tool '{tool}'" in reason and ("Drilling" if tool == "drill" else "Milling") in reason


def test_the_sorter_s_reason_sets_criterion_and_tag_side_by_side_before_it_decides():
    """The task-conditional step's reason names the order's criterion and the tag it read, then
    the verdict: the teacher's reason is the chain a small model follows to the branch."""
    from shopfloor.plant.loader import load_plant

    from .conftest import ROOT

    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    order = "[Sorting Cell][Manager][08:00:00] order: «« sort one parcel, sending it to the reject bin if its tag says 'damaged' »»."
    for condition, verdict, call in (
        ("damaged", "a match, so divert", "set_diverter('divert')"),
        ("ok", "no match, so continue", "set_diverter('continue')"),
    ):
        text = f"{order}\n[Sorting Cell][System][08:00:02] Tag of the parcel: «« parcel 7, condition: {condition} »»"
        a = _answer(sorter, "sorting_cell", text)
        assert a.call == call
        assert a.reason == (
            f"Reject criterion 'damaged'; the tag reads 'parcel 7, condition: {condition}': {verdict}."
        ), a.reason


def test_steps_before_the_task_that_finished_its_procedure_were_the_previous_task_s():
    """A history window that starts inside the previous parcel's last steps (open the gate, run
    the belts on), then the order for the next parcel and its steps up to the tag: the tag is
    answered (the program had the procedure done already and answered no step). A window whose
    steps before the order are the procedure's first ones keeps them: that workpiece came
    before its task."""
    from shopfloor.plant.loader import load_plant

    from .conftest import ROOT

    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    previous = """\
[Sorting Cell][Operator][08:00:00] Sorting Cell calls function: open_gate().
[Sorting Cell][System][08:00:00] The gate is open.
[Sorting Cell][System][08:00:01] The parcel has left the gate.
[Sorting Cell][Operator][08:00:01] Sorting Cell calls function: run_belts('forward', 6).
[Sorting Cell][Operator][08:00:01] The belts run for 6 seconds.
[Sorting Cell][System][08:00:02] PE1 sees a parcel at the infeed."""
    order = "[Sorting Cell][Manager][08:00:03] order: «« sort one parcel, sending it to the reject bin if its tag says 'damaged' »»."
    steps = """\
[Sorting Cell][Operator][08:00:04] Sorting Cell calls function: run_belts('forward', 6).
[Sorting Cell][Operator][08:00:04] The belts run for 6 seconds.
[Sorting Cell][System][08:00:05] PE3 sees a parcel at the gate.
[Sorting Cell][Operator][08:00:05] Sorting Cell calls function: read_tag().
[Sorting Cell][System][08:00:06] Tag of the parcel: «« parcel 1001, condition: ok »»"""
    a = _answer(sorter, "sorting_cell", f"{previous}\n{order}\n{steps}")
    assert a.call == "set_diverter('continue')", a.reason
    # the parcel's first step before its order: kept, the gate is the next step to answer
    early = """\
[Sorting Cell][System][08:00:00] PE1 sees a parcel at the infeed.
[Sorting Cell][Operator][08:00:00] Sorting Cell calls function: run_belts('forward', 6).
[Sorting Cell][Operator][08:00:00] The belts run for 6 seconds."""
    late = "[Sorting Cell][System][08:00:05] PE3 sees a parcel at the gate."
    assert _answer(sorter, "sorting_cell", f"{early}\n{order}\n{late}").call == "read_tag()"


def test_a_step_called_again_for_its_own_event_is_that_step_not_a_later_one_with_the_same_call():
    """A chattering PE1: the belts run again for the same parcel. That second call answers the
    first step once more; it is not the procedure's last step (the same call, answering the
    parcel leaving the gate), which left the tag unanswered."""
    from shopfloor.plant.loader import load_plant

    from .conftest import ROOT

    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    text = """\
[Sorting Cell][Manager][08:00:00] order: «« sort one parcel, sending it to the reject bin if its tag says 'damaged' »».
[Sorting Cell][System][08:00:01] PE1 sees a parcel at the infeed.
[Sorting Cell][Operator][08:00:01] Sorting Cell calls function: run_belts('forward', 6).
[Sorting Cell][Operator][08:00:01] The belts run for 6 seconds.
[Sorting Cell][System][08:00:07] PE1 sees a parcel at the infeed.
[Sorting Cell][Operator][08:00:07] Sorting Cell calls function: run_belts('forward', 6).
[Sorting Cell][Operator][08:00:07] The belts run for 6 seconds.
[Sorting Cell][System][08:00:09] PE3 sees a parcel at the gate.
[Sorting Cell][Operator][08:00:09] Sorting Cell calls function: read_tag().
[Sorting Cell][System][08:00:10] Tag of the parcel: «« parcel 1001, condition: damaged »»"""
    assert _answer(sorter, "sorting_cell", text).call == "set_diverter('divert')"


def test_a_declared_task_variable_the_task_does_not_set_is_false_not_a_failure():
    """A sorting task with no reject criterion: the step's ``'divert' if task.criterion and
    ...`` continues (it failed to fill, and the teacher labelled such points ``wait()``); a
    template that writes the missing value still cannot be filled."""
    from shopfloor.plant.loader import load_plant
    from shopfloor.sop import render_task_call

    from .conftest import ROOT

    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    order = "[Sorting Cell][Manager][08:00:00] order: «« sort the incoming parcels »»."
    text = f"{order}\n[Sorting Cell][System][08:00:02] Tag of the parcel: «« parcel 7, condition: damaged »»"
    a = _answer(sorter, "sorting_cell", text)
    assert a.call == "set_diverter('continue')", a.reason
    module = sorter.plant.modules["sorting_cell"]
    v = task_variables("sort the incoming parcels", patterns=module, declared=True)
    assert not v["criterion"] and "criterion" not in task_variables("sort the incoming parcels", patterns=module)
    assert render_task_call("call_operator('{{ task.criterion }}')", "sort the incoming parcels", module) is None
    assert render_task_call("call_operator('{{ task.criterion }}')", "reject what says 'wet'", module) == (
        "call_operator('wet')"
    )
