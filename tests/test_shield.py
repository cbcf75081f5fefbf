"""The safety shield's interlock state, from the event log alone."""

from __future__ import annotations

from services.agent_runner.shield import Shield
from shopfloor.events import Event


def _event(seq: int, t: float, rule: str, text: str, call: str | None = None, module="storage_station") -> Event:
    data = {"call": call} if call else {}
    return Event(seq=seq, t=t, scope="Storage Station", source="System", text=text, rule=rule, module=module, data=data)


def test_engaged_by_a_logged_call_released_by_its_outcome_event(lab):
    shield = Shield("storage_station", lab.plant.modules["storage_station"])
    assert shield.check("robot_arm_place", 0.0) is None
    shield.observe(
        _event(
            1, 10.0, "call", "Storage Station calls function: robot_arm_pick('A_13').", call="robot_arm_pick('A_13')"
        )
    )
    blocked = shield.check("robot_arm_place", 11.0)
    assert blocked is not None and blocked[0] == "arm_moving"
    assert "robot_arm_pick('A_13')" in blocked[1] and "pick_finished" in blocked[1]
    assert shield.check("conveyor_1_run", 11.0) is None  # not one it blocks
    # Another module's events do not touch it.
    shield.observe(_event(2, 12.0, "pick_finished", "done", module="cnc_station"))
    assert shield.check("robot_arm_place", 12.0) is not None
    shield.observe(_event(3, 12.0, "pick_finished", "Robot arm has successfully completed picking ..."))
    assert shield.check("robot_arm_place", 12.0) is None


def test_watchdog_releases_an_interlock_whose_outcome_has_no_event(lab):
    shield = Shield("storage_station", lab.plant.modules["storage_station"])
    shield.observe(
        _event(1, 10.0, "call", "Storage Station calls function: robot_arm_reset().", call="robot_arm_reset()")
    )
    timeout = next(i for i in lab.plant.modules["storage_station"].interlocks if i.id == "arm_moving").timeout_s
    assert shield.check("robot_arm_pick", 10.0 + timeout - 1) is not None
    assert shield.check("robot_arm_pick", 10.0 + timeout + 1) is None
    assert "arm_moving" not in shield.engaged
