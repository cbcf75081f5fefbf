"""The current task in the operator prompt, and the shield's task check (the recipe check)."""

from __future__ import annotations

from services.agent_runner.operator import OperatorAgent
from services.agent_runner.shield import TASK_CHECK, TaskCheck
from shopfloor.bus.payloads import CommandReply
from shopfloor.calls import parse_and_bind
from shopfloor.events import Event, parse_event_log
from shopfloor.prompts import PromptRenderer, current_task
from shopfloor.testing import CannedBackend

DRILL_TASK = (
    "process the workpiece with the parameter {'material': 'Plastic', 'processing': 'Drilling', "
    "'spindle_rpm': 1200, 'cutting_depth': 1.0, 'cutting_length': 12}"
)
CNC_LOG = f"""\
[CNC Station][Manager][12:07:55] task assigned: «« {DRILL_TASK} »».
[CNC Station][System][12:07:55] task received: «« {DRILL_TASK} »».
[CNC Station][System][12:08:06] BG21 detects a workpiece at the Holder H1 on conveyor C2.
[CNC Station][Operator][12:08:06] CNC Station calls function: load_workpiece().
[CNC Station][System][12:08:08] The workpiece is loaded into CNC machine."""


def _events(text: str) -> list[Event]:
    return [e.model_copy(update={"seq": i}) for i, e in enumerate(parse_event_log(text))]


def _answer(call: str) -> str:
    return '{"reason": "loaded", "command": "%s"}' % call


DRILL = "run_CNC(tool='drill', spindle_rpm=1200, cutting_depth=1, cutting_length=12)"
MILL = "run_CNC(tool='mill', spindle_rpm=1200, cutting_depth=1, cutting_length=12)"


class Recorder:
    def __init__(self):
        self.calls = []

    def __call__(self, request):
        self.calls.append(request.call)
        return CommandReply(request_id=request.request_id, accepted=True, canonical=request.call)


def test_current_task_is_the_newest_task_event_of_the_module(lab):
    events = _events(CNC_LOG)
    assert current_task(lab, "cnc_station", events) == DRILL_TASK
    assert current_task(lab, "cnc_station", CNC_LOG) == DRILL_TASK  # parsed log lines
    assert current_task(lab, "cnc_station", events[2:]) is None
    # Structured events are recognised by their rule, another scope's task is not this one's.
    other = Event(
        seq=9,
        t=1.0,
        scope="Painting Station",
        source="Manager",
        text="task assigned: «« paint »».",
        rule="task_assigned",
        module="painting_station",
    )
    assert current_task(lab, "cnc_station", events + [other]) == DRILL_TASK
    newer = events[0].model_copy(update={"seq": 10, "text": "task assigned: «« process again »»."})
    assert current_task(lab, "cnc_station", events + [newer]) == "process again"
    # A log without data marks (the reference work's): the task is what the rule reads.
    plain = "[CNC Station][Manager][12:07:55] task assigned: drill it."
    assert current_task(lab, "cnc_station", plain) == "drill it"


def test_compact_prompt_names_the_task_after_the_events_even_out_of_the_window(lab):
    r = PromptRenderer(lab)
    events = _events(CNC_LOG)
    _, rest = r.operator_parts("cnc_operator", events[2:], history=events)
    assert rest.rstrip().endswith(f"Current task: «« {DRILL_TASK} »»\nOutput:")
    assert "task assigned" not in rest  # the window itself no longer shows it
    _, rest = r.operator_parts("cnc_operator", events[2:])
    assert "Current task" not in rest  # no task in what it was given: no line


def test_task_check_refuses_another_recipe_than_the_task(lab):
    module = lab.plant.modules["cnc_station"]
    check = TaskCheck(module)
    assert set(check.templates) == {"run_CNC"}
    fm = module.function_map
    assert check.check(parse_and_bind(DRILL, fm), DRILL_TASK) is None
    assert check.check(parse_and_bind(DRILL.replace("=1,", "=1.0,"), fm), DRILL_TASK) is None  # same value
    msg = check.check(parse_and_bind(MILL, fm), DRILL_TASK)
    assert msg is not None and "the task sets tool='drill'" in msg and "spindle_rpm" not in msg.split("sets")[1]
    deeper = DRILL.replace("cutting_depth=1", "cutting_depth=2")
    assert "cutting_depth=1" in check.check(parse_and_bind(deeper, fm), DRILL_TASK).split("sets")[1]
    assert check.check(parse_and_bind(MILL, fm), None) is None  # no task: the gateway checks nothing
    no_task = check.check(parse_and_bind(MILL, fm), None, require_task=True)  # an agent's model: refused
    assert no_task is not None and "no task is assigned to CNC Station" in no_task
    assert check.check(parse_and_bind("unload_workpiece()", fm), None, require_task=True) is None
    assert check.check(parse_and_bind("unload_workpiece()", fm), DRILL_TASK) is None  # not task-taking
    # A task whose text does not fill the template checks nothing.
    assert check.check(parse_and_bind(MILL, fm), "process the workpiece") is None


def test_a_refused_recipe_is_asked_again_and_never_executed(lab):
    backend = CannedBackend([_answer(MILL), _answer(DRILL)])
    agent = OperatorAgent(lab, "cnc_operator", backend)
    agent.observe(_events(CNC_LOG))
    rec = Recorder()
    out = agent.decide(rec)
    assert backend.calls == 2 and rec.calls == [DRILL]
    d = out.decision
    assert d.valid and d.executed and d.call == DRILL and d.blocked_by is None
    assert d.refused is not None and "tool='drill'" in d.refused


def test_a_recipe_still_wrong_after_the_retry_is_blocked(lab):
    backend = CannedBackend([_answer(MILL), _answer(MILL)])
    agent = OperatorAgent(lab, "cnc_operator", backend)
    agent.observe(_events(CNC_LOG))
    rec = Recorder()
    d = agent.decide(rec).decision
    assert rec.calls == []  # nothing reached the plant
    assert d.valid and not d.executed and d.blocked_by == TASK_CHECK and d.call == MILL
    assert "does not carry out the current task" in d.error


def test_an_operator_runs_no_recipe_without_a_task(lab):
    """A workpiece reached the CNC station whose task had not come (closed-loop fault episode
    0017: the painting station's outlet sensor was dead, so the CNC task never fell due), and the
    model milled it with the parameters it knew: asked again, and never executed."""
    untasked = _events(CNC_LOG)[2:]
    backend = CannedBackend([_answer(DRILL), _answer(DRILL)])
    agent = OperatorAgent(lab, "cnc_operator", backend)
    agent.observe(untasked)
    rec = Recorder()
    d = agent.decide(rec).decision
    assert backend.calls == 2 and rec.calls == []
    assert not d.executed and d.blocked_by == TASK_CHECK and "no task is assigned" in d.error
    backend = CannedBackend([_answer(DRILL), _answer("no_action()")])  # it waits once told
    agent = OperatorAgent(lab, "cnc_operator", backend)
    agent.observe(untasked)
    d = agent.decide(rec).decision
    assert rec.calls == [] and d.call == "no_action()" and d.refused is not None and d.blocked_by is None


def test_the_right_recipe_passes_at_the_first_answer(lab):
    backend = CannedBackend([_answer(DRILL)])
    agent = OperatorAgent(lab, "cnc_operator", backend)
    agent.observe(_events(CNC_LOG))
    rec = Recorder()
    d = agent.decide(rec).decision
    assert backend.calls == 1 and rec.calls == [DRILL] and d.refused is None


def test_only_functions_the_task_alone_fixes_are_checked(lab):
    checked = {mid: set(TaskCheck(m).templates) for mid, m in lab.plant.modules.items()}
    assert checked["cnc_station"] == {"run_CNC"}
    assert checked["painting_station"] == {"run_painting"}
    # The robot also navigates to the requesting station (from the event): never checked.
    assert "navigate_to" not in checked["robot"]
