"""The real twin's observations of the Inspection Station SOP, through the observer."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from services.observer import Observer  # noqa: E402
from shopfloor.bus.payloads import TaskAssignment  # noqa: E402
from shopfloor.eventlog import unquote  # noqa: E402

from .test_observer_rules import INSPECTION_LOG, INSPECTION_TASK, TAG  # noqa: E402
from .twin_helpers import call, carrier_at, edge, outcome, twin_with, until  # noqa: E402

INSP = "inspection_station"


def test_twin_run_of_the_inspection_sop_logs_the_reference_sentences_in_order(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP))
    until(twin, edge(INSP, "BG56"), 1)
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    until(twin, edge(INSP, "BG51"), 6)
    call(twin, "RFID_read_workpiece_info()", INSP)
    info = until(twin, outcome(INSP, "RFID_read_workpiece_info", "read"), 2).data["info"]
    call(twin, f"request_inspection_service({info!r})", INSP)
    until(twin, outcome(INSP, "request_inspection_service", "finished"), 10)
    call(twin, "conveyor_1_run('forward', 8)", INSP)
    call(twin, "release_holder_H2()", INSP)
    until(twin, edge(INSP, "BG57"), 8)
    call(twin, "conveyor_1_run('forward', 2)", INSP)
    until(twin, edge(INSP, "BG26"), 2)
    call(twin, "conveyor_2_run('forward', 13)", INSP)
    until(twin, edge(INSP, "BG21"), 13)
    call(twin, "transport_robot_request()", INSP)
    until(twin, lambda o: o.type == "request", 0.5)
    call(twin, "navigate_to('Inspection Station')", "robot")
    until(twin, outcome("robot", "navigate_to", "docked"), 120)
    call(twin, "switch_actuate('divert')", INSP)
    call(twin, "conveyor_2_run('forward', 8)", INSP)
    call(twin, "release_holder_H1()", INSP)
    until(twin, edge(INSP, "BG21", new=False), 8)
    call(twin, "conveyor_4_run('forward', 8)", INSP)
    until(twin, edge(INSP, "BG42"), 8)

    obs = Observer(lab)
    obs.now = twin.t0
    events = obs.feed(
        TaskAssignment(order_id="o1", task_id="t1", module=INSP, task=INSPECTION_TASK), list(twin.history)
    )
    got = [(e.scope, e.source, unquote(e.text)) for e in events]
    want = []
    for line in INSPECTION_LOG.splitlines():
        head, text = line.split("] ", 1)
        scope, source, _ = head[1:].split("][")
        want.append((scope, source, unquote(text).replace(TAG, info)))
    assert got == want
    assert not obs.problems, list(obs.problems)
    assert [e.seq for e in events] == list(range(len(events)))
    assert all(a.t <= b.t for a, b in zip(events, events[1:]))
