"""The latest-event hint of the operator prompt: derived from the plant's rules and SOP only."""

from __future__ import annotations

import pytest

from shopfloor.events import parse_event_log
from shopfloor.prompts import PromptRenderer, latest_event_hint

LOG = """[Storage Station][Manager][12:04:23] task assigned: retrieve a 'white plastic cylinder' from the storage station.
[Storage Station][System][12:04:23] BG56 detects a carrier at the infeed of conveyor C1.
[Storage Station][Operator][12:04:45] Storage Station calls function: conveyor_1_run('forward', 13).
[Storage Station][Operator][12:04:45] Conveyor C1 starts running for 13 seconds.
[Storage Station][System][12:04:48] BG51 detects a carrier at the holder H2 on conveyor C1."""


def test_hint_names_task_latest_event_and_its_step(lab):
    h = latest_event_hint(lab, "storage_station", parse_event_log(LOG))
    assert h.task == "retrieve a 'white plastic cylinder' from the storage station"
    assert h.event == "BG51 detects a carrier at the holder H2 on conveyor C1."
    assert h.steps == (
        "When the sensor BG51 detects the carrier at the holder H2, query the position of "
        "the requested workpiece in the inventory.",
    )
    assert h.calls == ("query_inventory_workpiece_position('...')",)  # template variables hidden


def test_the_task_picks_the_procedure(lab):
    log = LOG.replace("retrieve a", "import a").splitlines()
    h = latest_event_hint(lab, "storage_station", parse_event_log("\n".join(log)))
    assert h.calls == ("import_verify('...')",)


def test_call_lines_are_skipped_and_uncovered_events_have_no_step(lab):
    log = LOG + "\n[Storage Station][System][12:04:50] Holder H2 fails to be released."
    h = latest_event_hint(
        lab,
        "storage_station",
        log + "\n[Storage Station][Operator][12:04:51] Storage Station calls function: no_action().",
    )
    assert h.event == "Holder H2 fails to be released." and h.steps == () and h.calls == ()


def test_progress_chooses_between_steps_of_the_same_event(lab):
    log = """[Painting Station][Manager][12:00:00] task assigned: paint it.
[Painting Station][Operator][12:00:01] Conveyor C2 starts running for 13 seconds.
[Painting Station][Operator][12:00:01] Painting Station calls function: release_holder_H3().
[Painting Station][System][12:00:09] This workpiece is verified for further processing.
[Painting Station][Operator][12:00:10] Painting Station calls function: painting_status_check().
[Painting Station][Operator][12:00:12] Painting Station calls function: conveyor_2_run('forward', 8).
[Painting Station][Operator][12:00:12] Conveyor C2 starts running for 8 seconds."""
    h = latest_event_hint(lab, "painting_station", log)
    assert h.calls == ("release_holder_H1()",)


def test_hint_goes_after_the_log_in_the_dynamic_part(lab):
    r = PromptRenderer(lab)
    plain_prefix, plain_rest = r.operator_parts("storage_station", LOG)
    prefix, rest = r.operator_parts("storage_station", LOG, hint="call")
    assert prefix == plain_prefix  # the static part, and so the KV cache, does not change
    assert rest.startswith(LOG) and rest.rstrip().endswith("Output:")
    assert "Latest event: BG51 detects" in rest and "Latest event" not in plain_rest
    assert (
        'The SOP answer for it: {"reason":"When the sensor BG51 detects the carrier at the holder H2, '
        'query the position of the requested workpiece in the inventory.", "command":'
        "\"query_inventory_workpiece_position('...')\"}"
    ) in rest
    assert "The SOP answer" not in r.operator_parts("storage_station", LOG, hint=True)[1]
    with pytest.raises(ValueError, match="hint must be one of"):
        r.operator_parts("storage_station", LOG, hint="everything")


def test_an_empty_log_has_no_hint(lab):
    rest = PromptRenderer(lab).operator_parts("robot", "", hint="step")[1]
    assert "Latest event" not in rest
