"""The twin runs the reference SOPs with plain function calls (no model), with real MuJoCo."""

from __future__ import annotations

import pytest

from services.twin_mujoco import Twin, load_scenario

from .conftest import ROOT
from .twin_helpers import call, carrier_at, edge, observed, outcome, twin_with, until

INSP = "inspection_station"
STORE = "storage_station"


def test_inspection_station_sop_delivers_the_workpiece_onto_c4(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP))
    until(twin, edge(INSP, "BG56"), 1)
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    at_h2 = until(twin, edge(INSP, "BG51"), 6)
    call(twin, "RFID_read_workpiece_info()", INSP)
    info = until(twin, outcome(INSP, "RFID_read_workpiece_info", "read"), 2).data["info"]
    assert info == "white plastic cylinder, material: plastic"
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
    request = until(twin, lambda o: o.type == "request", 0.5)
    assert request.module == "robot" and request.data == {"station": "Inspection Station"}
    call(twin, "navigate_to('Inspection Station')", "robot")
    docked = until(twin, outcome("robot", "navigate_to", "docked"), 120)
    assert docked.data == {"destination": "Inspection Station", "loaded": False}
    assert 45 <= docked.t - request.t <= 75, "the robot takes about a minute from its base"
    call(twin, "switch_actuate('divert')", INSP)
    call(twin, "conveyor_2_run('forward', 8)", INSP)
    call(twin, "release_holder_H1()", INSP)
    until(twin, edge(INSP, "BG21", new=False), 8)
    call(twin, "conveyor_4_run('forward', 8)", INSP)
    arrived = until(twin, edge(INSP, "BG42"), 8)
    assert arrived.data == {"object": "workpiece"}
    assert 2.5 <= at_h2.t - twin.t0 <= 5.5

    sensors = [
        (o.component, o.new)
        for o in observed(twin, lambda o: o.type == "state" and o.module == INSP and o.field == "occupied")
    ]
    assert sensors == [
        ("BG56", True),
        ("BG56", False),
        ("BG51", True),
        ("BG51", False),
        ("BG57", True),
        ("BG57", False),
        ("BG26", True),
        ("BG26", False),
        ("BG21", True),
        ("BG21", False),
        ("BG42", True),
    ]
    wp = twin.object("wp1")
    assert wp.data["inspected"] is True
    c4 = twin.behaviours[(INSP, "C4")]
    s, _ = c4.line.project(*wp.pos(twin.d)[:2])
    assert 0.1 < s <= c4.line.length, "the workpiece is on C4"
    assert twin.warnings() == {}


def test_retrieval_timing_matches_the_storage_sop(lab):
    """13 s brings the carrier to H2 in 3-5 s and H2 holds it; 8 s + release reach BG57; 2 s hand over."""
    twin = Twin(lab, load_scenario(ROOT / "plants" / "scenarios" / "lab_default.yaml", plant=lab.plant), seed=0)
    arrive = until(twin, edge(STORE, "BG56"), 30)
    assert arrive.data == {"object": "carrier"} and arrive.t == pytest.approx(twin.t0 + 23, abs=0.2)
    start = call(twin, "conveyor_1_run('forward', 13)", STORE).t
    at_h2 = until(twin, edge(STORE, "BG51"), 6)
    assert 3.0 <= at_h2.t - start <= 5.0
    until(twin, outcome(STORE, "C1", "stopped"), 13)
    assert twin.behaviours[(STORE, "BG51")].occupied, "H2 holds the carrier while C1 runs"
    call(twin, "query_inventory_workpiece_position('white plastic cylinder')", STORE)
    found = until(twin, outcome(STORE, "query_inventory_workpiece_position", "found"), 0.1)
    assert found.data == {"description": "white plastic cylinder", "position": "A_13"}
    call(twin, "robot_arm_pick('A_13')", STORE)
    until(twin, outcome(STORE, "robot_arm_pick", "finished"), 5)
    call(twin, "robot_arm_place('carrier')", STORE)
    until(twin, outcome(STORE, "robot_arm_place", "finished"), 3)
    call(twin, "robot_arm_reset()", STORE)
    until(twin, outcome(STORE, "robot_arm_reset", "finished"), 3)
    twin.set_task(STORE, "retrieve a 'white plastic cylinder' from the storage station")
    call(twin, "RFID_verify_workpiece_info()", STORE)
    until(twin, outcome(STORE, "TF81", "verified"), 2)
    call(twin, "conveyor_1_run('forward', 8)", STORE)
    call(twin, "release_holder_H2()", STORE)
    bg57 = until(twin, edge(STORE, "BG57"), 8)
    assert bg57.data == {"object": "workpiece"}, "the carrier now carries the workpiece"
    call(twin, "conveyor_1_run('forward', 2)", STORE)
    until(twin, edge(STORE, "BG26"), 2)
    call(twin, "conveyor_2_run('forward', 13)", STORE)
    until(twin, edge(STORE, "BG21"), 13)
    call(twin, "export_verify()", STORE)
    until(twin, outcome(STORE, "export_verify", "verified"), 0.1)
    call(twin, "conveyor_2_run('forward', 8)", STORE)
    call(twin, "release_holder_H1()", STORE)
    until(twin, edge(STORE, "BG27"), 8)
    call(twin, "conveyor_2_run('forward', 2)", STORE)
    handed = until(twin, edge(INSP, "BG56"), 3)
    assert handed.data == {"object": "workpiece"}, "the storage's C2 feeds the next station's C1"
    assert twin.behaviours[(STORE, "shelves")].slots["A_13"] is None


def test_invalid_calls_are_rejected_and_change_nothing(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP))
    twin.run_for(1)
    before = twin.snapshot()
    n = len(twin.history)
    for text, code in [
        ("conveyor_1_run('sideways', 13)", "enum"),
        ("conveyor_1_run('forward', 99)", "range"),
        ("conveyor_9_run('forward', 1)", "unknown_function"),
        ("conveyor_1_run('forward')", "arity"),
        ("__import__('os').system('x')", "syntax"),
        ("release_holder_H2(1)", "arity"),
    ]:
        reply = twin.execute(text, INSP, f"bad-{code}")
        assert not reply.accepted and reply.error_code == code, (text, reply)
    reply = twin.execute("conveyor_1_run('forward', 1)", "no_such_module", "bad-module")
    assert not reply.accepted and reply.error_code == "unknown_module"
    assert len(twin.history) == n, "a rejected call is not observed"
    assert twin.snapshot() == before


def test_a_repeated_request_id_executes_once(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP))
    first = twin.execute("conveyor_1_run('forward', 13)", INSP, "req-1")
    twin.run_for(1)
    again = twin.execute("conveyor_1_run('forward', 13)", INSP, "req-1")
    assert first == again and first.accepted
    calls = observed(twin, lambda o: o.type == "call")
    assert [c.request_id for c in calls] == ["req-1"]
    assert len(observed(twin, outcome(INSP, "C1", "started"))) == 1


def test_causal_order_call_first_then_outcomes_then_state(lab):
    twin = twin_with(lab)
    call(twin, "conveyor_3_run('forward', 2)", INSP, "r7")
    obs = twin.drain()
    assert [o.type for o in obs] == ["call", "outcome", "state"]
    assert obs[1].data == {"direction": "forward", "time": 2} and obs[1].request_id == "r7"
    assert [o.tseq for o in obs] == sorted(o.tseq for o in obs)
    twin.run_for(3)
    later = twin.drain()
    assert [o.outcome for o in later if o.type == "outcome"] == ["stopped"]
    assert all(a.tseq < b.tseq for a, b in zip(obs + later, (obs + later)[1:]))


def test_no_action_is_accepted_and_changes_nothing(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP))
    twin.run_for(1)
    before = twin.snapshot()
    reply = call(twin, "no_action()", INSP)
    assert reply.canonical == "no_action()"
    assert [o.type for o in twin.drain()][-1:] == ["call"]
    assert twin.snapshot() == before


def test_robot_request_outcome_and_request(lab):
    twin = twin_with(lab)
    call(twin, "transport_robot_request()", INSP, "rq")
    obs = twin.drain()
    assert [o.type for o in obs] == ["call", "outcome", "request"]
    assert obs[1].module == INSP and obs[1].outcome == "sent"
    assert obs[2].module == "robot" and obs[2].data == {"station": "Inspection Station"}


def test_a_workpiece_running_off_a_belt_end_falls(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP, conveyor="C4", at="BG42"))
    twin.run_for(0.5)
    call(twin, "conveyor_4_run('forward', 8)", INSP)
    twin.run_for(9)
    carrier = twin.object("carrier1")
    assert carrier.pos(twin.d)[2] < 0.05, "with no robot docked, C4's end drops it to the floor"
    assert carrier.owner is None


def test_painting_and_cnc_results_are_stored_on_the_workpiece(lab):
    twin = twin_with(
        lab,
        "arrivals:\n"
        + carrier_at("painting_station", at="BG51").replace("carrier1", "c1").replace("wp1", "w1")
        + carrier_at("cnc_station", conveyor="C2", at="BG21"),
    )
    twin.run_for(0.5)
    call(twin, "load_workpiece()", "painting_station")
    until(twin, outcome("painting_station", "load_workpiece", "loaded"), 3)
    call(twin, "run_painting(color='red', mode='triangle')", "painting_station")
    until(twin, outcome("painting_station", "run_painting", "finished"), 12)
    call(twin, "unload_workpiece()", "painting_station")
    until(twin, outcome("painting_station", "unload_workpiece", "unloaded"), 3)
    assert twin.object("w1").data["paint"] == {"color": "red", "mode": "triangle"}
    call(twin, "load_workpiece()", "cnc_station")
    until(twin, outcome("cnc_station", "load_workpiece", "loaded"), 3)
    call(twin, "run_CNC(tool='drill', spindle_rpm=1200, cutting_depth=1.0, cutting_length=12)", "cnc_station")
    until(twin, outcome("cnc_station", "run_CNC", "finished"), 14)
    call(twin, "unload_workpiece()", "cnc_station")
    until(twin, outcome("cnc_station", "unload_workpiece", "unloaded"), 3)
    wp = twin.object("wp1")
    assert wp.data["drilled"] is True
    carrier = twin.object("carrier1")
    assert twin.stack_on(carrier) == [wp], "the workpiece is back on its carrier"


def test_emergency_stop_halts_the_module(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP))
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    call(twin, "release_holder_H2()", INSP)
    twin.run_for(1)
    call(twin, "emergency_stop()", INSP)
    until(twin, outcome(INSP, "emergency_stop", "stopped"), 0.1)
    twin.run_for(1)
    assert not twin.behaviours[(INSP, "C1")].running and not twin.behaviours[(INSP, "H2")].open
    p = twin.object("carrier1").pos(twin.d).copy()
    twin.run_for(5)
    assert abs(twin.object("carrier1").pos(twin.d)[0] - p[0]) < 1e-3


def test_a_holder_closes_behind_a_waiting_carrier_but_not_onto_a_passing_one(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP, at="BG51"))
    twin.run_for(0.5)
    call(twin, "release_holder_H2()", INSP)
    raised = until(twin, outcome(INSP, "H2", "raised"), 4)
    assert raised.t == pytest.approx(twin.t0 + 3.5, abs=0.11), "a carrier that does not move does not block it"
    call(twin, "release_holder_H2()", INSP)
    call(twin, "conveyor_1_run('forward', 0.5)", INSP)
    twin.run_for(4)
    assert twin.behaviours[(INSP, "H2")].open, "it stays open while the carrier stands over the plate"
    call(twin, "conveyor_1_run('forward', 2)", INSP)
    later = until(twin, outcome(INSP, "H2", "raised"), 2)
    assert later.t > raised.t + 4
