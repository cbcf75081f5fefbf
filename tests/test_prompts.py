"""Every agent's prompt renders for every plant; the operator prompt carries the reference's content."""

from __future__ import annotations

import re

import jinja2
import pytest

from shopfloor.events import Event, parse_event_log
from shopfloor.plant.loader import load_plant
from shopfloor.prompts import PromptRenderer

from .conftest import PLANTS, ROOT, SHARED


@pytest.mark.parametrize("path", PLANTS, ids=lambda p: p.stem)
def test_each_agent_prompt_renders(path):
    lp = load_plant(path)
    r = PromptRenderer(lp)
    scope = next(iter(lp.plant.modules.values())).name
    events = [Event(t=100, scope=scope, source="System", text="something happened.")]
    for aid, agent in lp.plant.agents.items():
        text = r.for_agent(aid, events, order="do the thing")
        assert len(text) > 200, aid
        if agent.role == "operator":
            module = lp.plant.modules[agent.module]
            assert module.name in text
            for fn in module.functions:
                assert fn.signature() in text
            assert text.rstrip().endswith("Output:")
            assert "something happened." in text


@pytest.mark.parametrize("path", PLANTS, ids=lambda p: p.stem)
def test_static_prefix_does_not_depend_on_events(path):
    lp = load_plant(path)
    r = PromptRenderer(lp)
    mid = next(iter(lp.plant.modules))
    p1, rest1 = r.operator_parts(mid, "[X][System][00:00:01] a")
    p2, rest2 = r.operator_parts(mid, "[X][System][00:00:02] b")
    assert p1 == p2 and rest1 != rest2
    assert "[X][System][00:00:01] a" not in p1


def test_strict_undefined(tmp_path, lab):
    (tmp_path / "operator.j2").write_text("{{ module.name }} {{ no_such_variable }} {{ events_text }}")
    r = PromptRenderer(lab, prompts_dir=tmp_path)
    with pytest.raises(jinja2.UndefinedError):
        r.operator("inspection_station", "")


def test_retry_error_appears_in_prompt(lab):
    text = PromptRenderer(lab).operator("inspection_station", "", retry_error="unknown function 'x'")
    assert "unknown function 'x'" in text


REFERENCE = SHARED / "reference" / "llm4ias" / "inspection_station_prompt.txt"


def _ours(lab):
    return PromptRenderer(lab).operator("inspection_station", "")


def test_inspection_prompt_carries_every_piece_of_the_reference(lab):
    if not REFERENCE.is_file():
        pytest.skip(f"{REFERENCE} not present")
    ref = REFERENCE.read_text()
    ours = _ours(lab)
    # Section headings, in the same order.
    headings = [h for h in re.findall(r"^# (.+?):?$", ref, re.M)]
    positions = [ours.find(h.rstrip(":")) for h in headings]
    assert all(p >= 0 for p in positions), list(zip(headings, positions))
    assert positions == sorted(positions)
    # Every component, function and parameter the reference names.
    ref_body = ref.split("# Auxiliary Instruction:")[0]
    tokens = set(re.findall(r"\b(?:BG\d\d|TF\d\d|[CHS][1-4])\b", ref_body))
    tokens |= set(re.findall(r"^([A-Za-z_0-9]+)\(", ref_body, re.M))
    tokens |= {"forward", "reverse", "divert", "continue", "3 seconds", "2, 8, and 13"}
    missing = sorted(t for t in tokens if t not in ours)
    assert not missing, f"missing from our prompt: {missing}"
    # Every SOP step: its sensor/action words appear in our SOP in the same order.
    ref_sop = ref.split("# Standard operation procedure:")[1].split("# Auxiliary")[0]
    our_sop = ours.split("# Standard operation procedure:")[1].split("# Auxiliary")[0]
    ref_steps = [s for s in ref_sop.splitlines() if s.startswith("- ")]
    our_steps = [s for s in our_sop.splitlines() if s.startswith("- ")]
    assert len(our_steps) == len(ref_steps)
    for a, b in zip(ref_steps, our_steps):
        keys = set(re.findall(r"\b(?:BG\d\d|H\d|\d+ seconds)\b", a))
        assert keys <= set(re.findall(r"\b(?:BG\d\d|H\d|\d+ seconds)\b", b)), (a, b)
    # The auxiliary instruction, line for line.
    aux = ref.split("# Auxiliary Instruction:")[1].split("Input:\n[")[0]
    for line in aux.strip().splitlines():
        if line.strip():
            assert line.strip() in ours, line


def test_manager_prompt_lists_modules_and_quotes_the_order(lab):
    text = PromptRenderer(lab).manager("paint it red")
    for m in lab.plant.modules.values():
        assert m.name in text
    assert "«« paint it red »»" in text


def test_summarizer_prompt_holds_the_log(lab):
    events = parse_event_log("[Robot][System][12:00:00] The workpiece is unloaded.")
    assert "[Robot][System][12:00:00] The workpiece is unloaded." in PromptRenderer(lab).summarizer(events)


def test_a_template_can_show_a_steps_reason_template_with_its_values_and_choices_named():
    """The ``reason_form`` filter shows a step's ``reason:`` as a reader sees it: the values the
    SOP program fills in as ``<name>``, each choice as its alternatives. The default operator
    templates do not show it: on that prompt the sorter's adapter fell from 97.4% to 87.2% on the
    held-out sorter cases (it copied the alternatives), and no generalist gained (session 15)."""
    from shopfloor.prompts import reason_form

    assert reason_form("crit '{{ task.criterion }}', tag '{{ data.info }}': {{ 'yes' if a in b else 'no' }}.") == (
        "crit '<criterion>', tag '<info>': yes / no."
    )
    assert reason_form("{{ data['value'] | upper }} {{ x }}") == "<value> <x>"
    assert reason_form("{% if a %}b{% endif %}") == "{% if a %}b{% endif %}"  # statements: as written
    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    renderer = PromptRenderer(sorter)
    step = next(s for st in sorter.plant.modules["sorting_cell"].sop for s in st.steps if s.reason)
    shown = renderer.env.from_string("{{ step.reason | reason_form }}").render(step=step)
    assert shown.startswith("Reject criterion '<criterion>'; the tag reads '<info>': a match, so divert / no match")
    assert "Reason as" not in renderer.operator("sorting_cell", [])


def test_sop_calls_shows_each_steps_call_after_its_text_and_is_off_by_default():
    """An operator with ``sop_calls: true`` sees each step's ``do:`` after the step's text (what the
    SOP program fills in as ``...``); without it the prompt is the reference layout, unchanged."""
    sorter = load_plant(ROOT / "plants" / "sorter.yaml")
    aid = next(a for a, ag in sorter.plant.agents.items() if ag.role == "operator")
    plain = PromptRenderer(sorter).operator(aid, [])
    assert " -> " not in plain
    sorter.plant.set_operator_options(sop_calls=True)
    shown = PromptRenderer(sorter).operator(aid, [])
    steps = [s for proc in sorter.plant.modules[sorter.plant.agents[aid].module].sop for s in proc.steps]
    assert f"- {steps[0].text} -> {steps[0].do}\n" in shown
    assert "the order's reject criterion, otherwise to continue. -> set_diverter('...')\n" in shown
    assert re.sub(r" -> .*$", "", shown, flags=re.M) == plain  # only the SOP lines change
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    lab.plant.set_operator_options(sop_calls=True, template="operator_compact.j2")
    aid = next(a for a, ag in lab.plant.agents.items() if ag.role == "operator")
    first = lab.plant.modules[lab.plant.agents[aid].module].sop[0].steps[0]
    assert f"- {first.text} -> {first.do}\n" in PromptRenderer(lab).operator(aid, [])


LAB_LOG = """[Storage Station][Manager][12:04:23] task assigned: retrieve a 'white plastic cylinder' from the storage station.
[Storage Station][System][12:04:23] BG56 detects a carrier at the infeed of conveyor C1.
[Storage Station][Operator][12:04:45] Storage Station calls function: conveyor_1_run('forward', 13).
[Storage Station][Operator][12:04:45] Conveyor C1 starts running for 13 seconds.
[Storage Station][System][12:04:46] A carrier passes BG56.
[Storage Station][Operator][12:04:47] Storage Station calls function: no_action()."""


@pytest.mark.parametrize("template", ["operator.j2", "operator_compact.j2"])
def test_latest_event_names_the_newest_event_after_the_log_and_is_off_by_default(template):
    """``latest_event: true`` names the newest event again after the log, the log lines of calls
    skipped; only the dynamic part changes (the KV-cached prefix stays), and without the option
    the prompt is as before."""
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    lab.plant.set_operator_options(template=template)
    aid = next(a for a, ag in lab.plant.agents.items() if ag.module == "storage_station")
    plain_prefix, plain_rest = PromptRenderer(lab).operator_parts(aid, LAB_LOG)
    assert "Latest event" not in plain_rest
    lab.plant.set_operator_options(latest_event=True)
    prefix, rest = PromptRenderer(lab).operator_parts(aid, LAB_LOG)
    assert prefix == plain_prefix
    assert rest.count("Latest event:") == 1
    assert "Latest event: A carrier passes BG56.\n" in rest  # not the no_action() call line after it
    assert rest.replace("Latest event: A carrier passes BG56.\n", "").replace("\n\n\n", "\n\n") == plain_rest
    # Events parsed by rule (the runner's Event objects) give the same line.
    assert PromptRenderer(lab).operator_parts(aid, parse_event_log(LAB_LOG))[1] == rest
    # A log with only call lines, or none, names no event.
    assert "Latest event" not in PromptRenderer(lab).operator_parts(aid, LAB_LOG.splitlines()[-1])[1]
    assert "Latest event" not in PromptRenderer(lab).operator_parts(aid, [])[1]


@pytest.mark.parametrize("template", ["operator.j2", "operator_compact.j2"])
def test_latest_plant_event_names_the_newest_event_since_the_last_call_skipping_tasks(template):
    """``latest_plant_event: true`` names, after the log, the newest event since the module's last
    call that is not a task event, or none: a sensor event that came just before the task is
    named, a task with no event yet says none (the two logs a job's first decision is told apart
    by). Only the dynamic part changes, and without the option the prompt is as before."""
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    lab.plant.set_operator_options(template=template)
    aid = next(a for a, ag in lab.plant.agents.items() if ag.module == "storage_station")
    task, sensor, call, outcome, passes, idle = LAB_LOG.splitlines()
    line = "Newest plant event since your last call: "
    early, wait = "\n".join([sensor, task]), task
    plain_prefix, plain_rest = PromptRenderer(lab).operator_parts(aid, early)
    assert line not in plain_rest
    lab.plant.set_operator_options(latest_plant_event=True)

    def named(log: str) -> str:
        prefix, rest = PromptRenderer(lab).operator_parts(aid, log)
        assert prefix == plain_prefix and rest.count(line) == 1
        # the same line for the runner's Event objects
        assert PromptRenderer(lab).operator_parts(aid, parse_event_log(log))[1] == rest
        return rest.split(line, 1)[1].split("\n", 1)[0]

    assert named(early) == "BG56 detects a carrier at the infeed of conveyor C1."
    assert named(wait) == named("") == "none"
    assert named("\n".join([task, sensor, call])) == "none"  # the call answered the sensor event
    assert named("\n".join([task, sensor, call, outcome])) == "Conveyor C1 starts running for 13 seconds."
    assert named("\n".join([task, sensor, call, outcome, passes, idle])) == "none"
    assert named("\n".join([task, sensor, call, outcome, passes, idle, task])) == "none"
    rest = PromptRenderer(lab).operator_parts(aid, early)[1]
    assert rest.replace(line + named(early) + "\n", "").replace("\n\n\n", "\n\n") == plain_rest


def test_operator_options_are_checked_by_name():
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    with pytest.raises(ValueError, match="unknown operator option.*sop_call\\b"):
        lab.plant.set_operator_options(sop_call=True)
    lab.plant.set_operator_options(history_from="task")
    assert {ag.history_from for ag in lab.plant.agents.values() if ag.role == "operator"} == {"task"}
    assert all(ag.history_from == "all" for ag in lab.plant.agents.values() if ag.role != "operator")
