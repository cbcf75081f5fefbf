"""The SOP program, the teacher and the dataset split know no plant's wording: branches told
apart by `where:`, the idle function whatever its name, calls found by the call rule."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from shopfloor.dataset.model import split_new_events
from shopfloor.events import Event, parse_event_log
from shopfloor.llm.backend import ModelRequest
from shopfloor.plant.loader import load_plant
from shopfloor.plant.models import Decoding
from shopfloor.sop import SopProgram
from shopfloor.teacher import SopTeacher

ROOT = Path(__file__).resolve().parent.parent
SORTER = (ROOT / "plants/sorter.yaml").read_text(encoding="utf-8")


def _plant(tmp_path: Path, text: str):
    path = tmp_path / "plant.yaml"
    path.write_text(text, encoding="utf-8")
    return load_plant(path, check_files=False)


def _branching_sorter(tmp_path: Path):
    text = SORTER.replace(
        '      - {id: tag_read, trigger: {kind: outcome, component: tag_reader, outcome: read}, text: "Tag of the parcel: {{ data.info }}"}\n',
        '      - {id: tag_reject, trigger: {kind: outcome, component: tag_reader, outcome: read, where: {info: reject}}, text: "The tag says reject."}\n'
        '      - {id: tag_pass, trigger: {kind: outcome, component: tag_reader, outcome: read, where: {info: pass}}, text: "The tag says pass."}\n',
    )
    text = re.sub(
        r"          - \{when: tag_read, .*?\}\n(?=          - \{when: diverter_set)",
        lambda _: (
            '          - {when: tag_reject, do: "set_diverter(\'divert\')", text: "When the tag says reject, divert."}\n'
            '          - {when: tag_pass, do: "set_diverter(\'continue\')", text: "When the tag says pass, continue."}\n'
        ),
        text,
        flags=re.S,
    )
    assert "tag_pass" in text and "when: tag_pass" in text
    return _plant(tmp_path, text)


LOG = """\
[Sorting Cell][Manager][08:00:00] order: sort the parcels.
[Sorting Cell][System][08:00:01] PE1 sees a parcel at the infeed.
[Sorting Cell][Operator][08:00:02] Sorting Cell calls function: run_belts('forward', 6).
[Sorting Cell][System][08:00:05] PE3 sees a parcel at the gate.
[Sorting Cell][Operator][08:00:06] Sorting Cell calls function: read_tag().
"""


@pytest.mark.parametrize("tag, call", [("pass", "set_diverter('continue')"), ("reject", "set_diverter('divert')")])
def test_two_rules_on_one_outcome_told_apart_by_where_are_branches(tmp_path, tag, call):
    loaded = _branching_sorter(tmp_path)
    events = parse_event_log(LOG + f"[Sorting Cell][System][08:00:07] The tag says {tag}.\n")
    answer = SopProgram(loaded, "sorting_cell").decide(events)
    assert answer.call == call and answer.kind == "sop"
    # and the procedure goes on after the branch
    events = parse_event_log(
        LOG + f"[Sorting Cell][System][08:00:07] The tag says {tag}.\n"
        f"[Sorting Cell][Operator][08:00:08] Sorting Cell calls function: {call}.\n"
        "[Sorting Cell][System][08:00:09] The diverter is set to x.\n"
    )
    assert SopProgram(loaded, "sorting_cell").decide(events).call == "open_gate()"


# While the tag is read, another parcel at the infeed: the next step waits for the tag, so no
# step answers (the module's idle function does).
IDLE_EVENT = "[Sorting Cell][System][08:00:07] PE1 sees a parcel at the infeed.\n"


def _request(module_id: str, events: list[Event]) -> ModelRequest:
    return ModelRequest(
        model="sop-program", prefix="", rest="", functions=None, decoding=Decoding(), module_id=module_id, events=events
    )


def test_the_teacher_answers_the_module_s_idle_function_whatever_its_name(tmp_path):
    loaded = _plant(tmp_path, SORTER.replace("      - name: wait\n", "      - name: stand_by\n"))
    events = parse_event_log(LOG + IDLE_EVENT)
    reply = SopTeacher(loaded).complete(_request("sorting_cell", events))
    assert json.loads(reply.text)["command"] == "stand_by()"  # no SOP step answers the event


def test_a_module_without_an_idle_function_is_a_clear_error(tmp_path):
    text = SORTER.replace(
        "      - name: wait\n        description: Nothing to do now.\n        effect: {type: no_action}\n", ""
    )
    assert "name: wait" not in text
    loaded = _plant(tmp_path, text)
    events = parse_event_log(LOG + IDLE_EVENT)
    with pytest.raises(ValueError, match="has no function of effect 'no_action'.*declare one"):
        SopTeacher(loaded).complete(_request("sorting_cell", events))


def test_new_events_are_split_at_the_plant_s_own_call_sentence(tmp_path):
    loaded = _plant(
        tmp_path,
        SORTER.replace('text: "{{ module }} calls function: {{ call }}."', 'text: "{{ module }} executes {{ call }}."'),
    )
    module = loaded.plant.modules["sorting_cell"]
    events = parse_event_log(
        "[Sorting Cell][System][08:00:01] PE1 sees a parcel at the infeed.\n"
        "[Sorting Cell][Operator][08:00:02] Sorting Cell executes run_belts('forward', 6).\n"
        "[Sorting Cell][System][08:00:05] PE3 sees a parcel at the gate.\n"
        "[Sorting Cell][Operator][08:00:06] An operator is called: «« x »».\n"
    )
    history, new = split_new_events(events, module)
    assert len(history) == 2 and [e.text for e in new] == [
        "PE3 sees a parcel at the gate.",
        "An operator is called: «« x »».",
    ]
    # events that carry their rule are recognised by it, whatever their text
    tagged = [e.model_copy(update={"rule": "call" if i == 1 else "parcel_arrived"}) for i, e in enumerate(events[:2])]
    tagged[1] = tagged[1].model_copy(update={"text": "reworded"})
    assert split_new_events(tagged + events[2:], module)[0] == tagged
