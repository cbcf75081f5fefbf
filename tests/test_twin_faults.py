"""Every fault kind: its physical effect and its failure outcome (real MuJoCo, simulated time)."""

from __future__ import annotations

import pytest

from services.twin_mujoco import FAULTS, ScenarioError, load_scenario, parse_scenario
from services.twin_mujoco.core import Twin
from shopfloor.bus.payloads import FaultInjection

from .conftest import ROOT
from .twin_helpers import call, carrier_at, edge, observed, outcome, twin_with, until

INSP = "inspection_station"
STORE = "storage_station"


def _fault(module: str, fault: str, component: str | None = None, extra: str = "") -> str:
    comp = f", component: {component}" if component else ""
    return f"  - {{fault: {fault}, module: {module}{comp}{extra}}}\n"


def conveyor_stuck(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP) + "faults:\n" + _fault(INSP, "conveyor_stuck", "C1"))
    twin.run_for(0.5)
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    failed = until(twin, outcome(INSP, "C1", "failed"), 0.1)
    assert failed.data["direction"] == "forward"
    twin.run_for(5)
    assert twin.behaviours[(INSP, "BG56")].occupied and not twin.behaviours[(INSP, "BG51")].occupied


def holder_stuck(lab):
    twin = Twin(lab, load_scenario(ROOT / "plants" / "scenarios" / "lab_holder_fault.yaml", plant=lab.plant))
    until(twin, edge(STORE, "BG56"), 30)
    call(twin, "conveyor_1_run('forward', 13)", STORE)
    until(twin, edge(STORE, "BG51"), 6)
    call(twin, "conveyor_1_run('forward', 8)", STORE)
    call(twin, "release_holder_H2()", STORE)
    until(twin, outcome(STORE, "H2", "failed"), 0.1)
    twin.run_for(8)
    assert twin.behaviours[(STORE, "BG51")].occupied, "the carrier stays at the stuck holder"
    assert not observed(twin, edge(STORE, "BG57"))


def switch_stuck(lab):
    twin = twin_with(lab, "faults:\n" + _fault(INSP, "switch_stuck", "S1"))
    twin.run_for(0.2)
    call(twin, "switch_actuate('divert')", INSP)
    until(twin, outcome(INSP, "S1", "failed"), 0.1)
    assert twin.behaviours[(INSP, "S1")].diverted is False


def sensor_dead(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP) + "faults:\n" + _fault(INSP, "sensor_dead", "BG51"))
    twin.run_for(0.5)
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    twin.run_for(8)
    assert not observed(twin, edge(INSP, "BG51")), "a dead sensor does not see the carrier"
    h2 = twin.behaviours[(INSP, "H2")]
    assert twin.at_holder(h2), "the carrier is at H2 all the same"


def sensor_chatter(lab):
    twin = twin_with(lab, "faults:\n" + _fault(INSP, "sensor_chatter", "BG26", ", t: 1, duration: 3"), seed=3)
    twin.run_for(6)
    edges = observed(twin, lambda o: o.type == "state" and o.component == "BG26" and o.module == INSP)
    assert len(edges) >= 4, "it toggles with nothing there"
    assert all(twin.t0 + 1 <= e.t <= twin.t0 + 4.01 for e in edges)
    assert twin.behaviours[(INSP, "BG26")].occupied is False or len(edges) % 2 == 1
    again = twin_with(lab, "faults:\n" + _fault(INSP, "sensor_chatter", "BG26", ", t: 1, duration: 3"), seed=3)
    again.run_for(6)
    assert [e.t for e in observed(again, lambda o: o.type == "state" and o.component == "BG26")] == [
        e.t for e in edges
    ], "the seed fixes the chatter"


def rfid_fail(lab):
    twin = twin_with(lab, "arrivals:\n" + carrier_at(INSP, at="BG51") + "faults:\n" + _fault(INSP, "rfid_fail", "TF81"))
    twin.run_for(0.5)
    call(twin, "RFID_read_workpiece_info()", INSP)
    until(twin, outcome(INSP, "RFID_read_workpiece_info", "failed"), 2)


def arm_pick_fail(lab):
    inv = (
        "inventory:\n  - {module: storage_station, position: A_13, workpiece: {description: white plastic cylinder}}\n"
    )
    twin = twin_with(lab, inv + "faults:\n" + _fault(STORE, "arm_pick_fail", "arm"))
    call(twin, "robot_arm_pick('A_13')", STORE)
    until(twin, outcome(STORE, "robot_arm_pick", "started"), 3)
    failed = until(twin, outcome(STORE, "robot_arm_pick", "failed"), 3)
    assert failed.data == {"position": "A_13"}
    assert twin.behaviours[(STORE, "shelves")].slots["A_13"] is not None, "the workpiece stays on its shelf"


def machine_fail(lab):
    twin = twin_with(
        lab, "arrivals:\n" + carrier_at(INSP, at="BG51") + "faults:\n" + _fault(INSP, "machine_fail", "inspector")
    )
    twin.run_for(0.5)
    call(twin, "request_inspection_service('check it')", INSP)
    until(twin, outcome(INSP, "request_inspection_service", "started"), 0.1)
    until(twin, outcome(INSP, "request_inspection_service", "failed"), 5)
    assert "inspected" not in twin.object("wp1").data


def communication(lab):
    twin = twin_with(
        lab, "faults:\n" + _fault(INSP, "communication") + _fault("robot", "communication", extra=", t: 2")
    )
    twin.run_for(0.5)
    assert [o.fault for o in observed(twin, lambda o: o.type == "fault")] == ["communication"]
    call(twin, "transport_robot_request()", INSP)
    until(twin, outcome(INSP, "transport_robot_request", "failed"), 0.1)
    assert not observed(twin, lambda o: o.type == "request")
    twin.run_for(2)
    call(twin, "navigate_to('Inspection Station')", "robot")
    failed = until(twin, outcome("robot", "navigate_to", "failed"), 0.1)
    assert failed.data["destination"] == "Inspection Station"
    assert twin.behaviours[("robot", "robotino")].motion is None, "the robot does not move"


def electrical(lab):
    twin = twin_with(
        lab,
        "arrivals:\n"
        + carrier_at(INSP)
        + "faults:\n"
        + "  - {fault: electrical, module: inspection_station, on_sensor: BG51, duration: 20}\n",
    )
    twin.run_for(0.5)
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    fault = until(twin, lambda o: o.type == "fault", 6)
    assert fault.module == INSP and fault.fault == "electrical"
    assert not observed(twin, edge(INSP, "BG51")), "the module lost power before its sensor fired"
    until(twin, edge(INSP, "C1", new=False), 0.1)
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    until(twin, outcome(INSP, "C1", "failed"), 0.1)
    call(twin, "alert_to_supervisor('Electrical failure')", INSP)
    until(twin, outcome(INSP, "alert_to_supervisor", "sent"), 0.1)
    twin.run_for(21)
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    until(twin, outcome(INSP, "C1", "started"), 0.1)


def robot_load_fail(lab):
    twin = twin_with(lab, "faults:\n" + _fault("robot", "robot_load_fail", "robotino"))
    call(twin, "navigate_to('Inspection Station')", "robot")
    until(twin, outcome("robot", "navigate_to", "docked"), 120)
    call(twin, "load()", "robot")
    until(twin, outcome("robot", "load", "failed"), 3)


CASES = {
    f.__name__: f
    for f in (
        conveyor_stuck,
        holder_stuck,
        switch_stuck,
        sensor_dead,
        sensor_chatter,
        rfid_fail,
        arm_pick_fail,
        machine_fail,
        communication,
        electrical,
        robot_load_fail,
    )
}


def test_every_fault_kind_has_a_test():
    assert set(CASES) == set(FAULTS.names())


@pytest.mark.parametrize("kind", sorted(CASES))
def test_fault(lab, kind):
    CASES[kind](lab)


def test_fault_on_the_nth_call(lab):
    twin = twin_with(
        lab, "faults:\n" + _fault(INSP, "conveyor_stuck", "C3", ", on_call: {function: conveyor_3_run, n: 2}")
    )
    call(twin, "conveyor_3_run('forward', 1)", INSP)
    until(twin, outcome(INSP, "C3", "started"), 0.1)
    twin.run_for(2)
    call(twin, "conveyor_3_run('forward', 1)", INSP)
    until(twin, outcome(INSP, "C3", "failed"), 0.1)


def test_fault_injected_at_runtime(lab):
    twin = twin_with(lab)
    twin.inject(FaultInjection(module=INSP, component="H1", fault="holder_stuck", params={"duration": 5}))
    call(twin, "release_holder_H1()", INSP)
    until(twin, outcome(INSP, "H1", "failed"), 0.1)
    twin.run_for(5.5)
    call(twin, "release_holder_H1()", INSP)
    until(twin, outcome(INSP, "H1", "released"), 0.1)
    until(twin, outcome(INSP, "H1", "raised"), 4)
    with pytest.raises(KeyError, match="Did you mean 'holder_stuck'"):
        twin.inject(FaultInjection(module=INSP, component="H1", fault="holder_stuk"))


def test_scenario_errors_name_file_and_line(lab):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(
            "plant: lab\nfaults:\n  - {fault: holder_stuk, module: inspection_station, component: H1}\n",
            "bad.yaml",
            plant=lab.plant,
        )
    assert "bad.yaml:3:" in str(info.value) and "Did you mean 'holder_stuck'?" in str(info.value)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(
            "plant: lab\narrivals:\n  - {module: inspection_station, conveyor: C9, object: {kind: carrier}}\n",
            "bad.yaml",
            plant=lab.plant,
        )
    assert "bad.yaml:3:" in str(info.value) and "unknown conveyor 'C9'" in str(info.value)
    with pytest.raises(ScenarioError) as info:
        parse_scenario("plant: lab\narivals: []\n", "bad.yaml")
    assert "bad.yaml:2:1" in str(info.value) and "Did you mean 'arrivals'?" in str(info.value)


def test_sensors_read_again_when_power_returns(lab):
    twin = twin_with(
        lab,
        "arrivals:\n"
        + carrier_at(INSP)
        + "faults:\n"
        + "  - {fault: electrical, module: inspection_station, on_sensor: BG51, duration: 5}\n",
    )
    twin.run_for(0.5)
    call(twin, "conveyor_1_run('forward', 13)", INSP)
    until(twin, lambda o: o.type == "fault", 6)
    seen = until(twin, edge(INSP, "BG51"), 6)
    assert seen.data == {"object": "workpiece"}


def test_a_bad_injection_names_what_is_wrong(lab):
    twin = twin_with(lab)
    with pytest.raises(KeyError, match="needs a holder of 'inspection_station'.*H1"):
        twin.inject(FaultInjection(module=INSP, component="C1", fault="holder_stuck"))
    with pytest.raises(KeyError, match="Did you mean 'inspection_station'"):
        twin.inject(FaultInjection(module="inspection_statoin", fault="electrical"))
