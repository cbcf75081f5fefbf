"""What the twin does is declared by the plant: switch settings that divert, an arm's named
positions, what a machine's run stamps on the workpiece, object kinds, fault kinds checked at
load. The proof is plants/bottling.yaml, a plant in another domain written only in YAML: the
SOP program runs its order to completion on the real twin and the bad bottle is rejected."""

from __future__ import annotations

import re

import numpy as np
import pytest
from typer.testing import CliRunner

from services.twin_mujoco import ScenarioError, Twin, load_scenario, parse_scenario
from shopfloor.cli import app
from shopfloor.orchestration.episode import Episode
from shopfloor.plant.loader import PlantError, load_plant, parse_plant
from shopfloor.testing import ScriptedBackend

from .conftest import ROOT
from .twin_helpers import call, edge, outcome, twin_with, until

BOTTLING = ROOT / "plants" / "bottling.yaml"
TEXT = BOTTLING.read_text()
CELL = "bottling_cell"
PALLET = "palletizing_cell"


@pytest.fixture(scope="module")
def bottling():
    return load_plant(BOTTLING)


def _line_of(text: str, needle: str) -> int:
    assert text.count(needle) >= 1, needle
    return text[: text.index(needle)].count("\n") + 1


def _broken(old: str, new: str, count: int = 1) -> tuple[PlantError, int]:
    """Load the bottling plant with ``old`` replaced by ``new``; the error and the edited line."""
    assert TEXT.count(old) == count, old
    text = TEXT.replace(old, new)
    with pytest.raises(PlantError) as info:
        parse_plant(text, "plants/bottling.yaml", path=BOTTLING, check_files=False)
    return info.value, _line_of(text, new)


def test_the_bottling_plant_validates_and_names_only_its_own_things(bottling):
    plant = bottling.plant
    assert set(plant.modules) == {CELL, PALLET}
    assert set(plant.objects) == {"bottle"}
    idle = {m: [f.name for f in plant.modules[m].functions if f.effect.type == "no_action"] for m in plant.modules}
    assert idle == {CELL: ["stand_by"], PALLET: ["stand_by"]}
    switch = plant.modules[CELL].component_map["reject_gate"]
    assert (switch.diverting, switch.passing) == (["reject"], ["pass"])
    for lab_name in ("carrier", "divert", "continue", "alert_to_supervisor", "workpiece", "Storage Station"):
        assert not re.search(rf"\b{lab_name}\b", TEXT), f"the bottling plant names the lab's {lab_name!r}"


def test_sop_program_completes_the_order_and_the_bad_bottle_ends_in_the_reject_lane(bottling, tmp_path):
    sc = load_scenario(ROOT / "plants" / "scenarios" / "bottling_default.yaml", plant=bottling.plant)
    example = next(ex for ex in bottling.plant.planning_examples if ex.order == sc.order)
    backend = ScriptedBackend(bottling, plans={sc.order: [t.model_dump() for t in example.tasks]})
    with Episode(bottling, lambda model: backend, scenario=sc, seed=0, run_dir=tmp_path, record=False) as ep:
        result = ep.run(max_sim_s=300)
        twin = ep.twin
    assert result.state == "completed", result.message
    assert result.tasks_done == result.tasks_total == 4
    assert result.valid_decisions == result.decisions
    assert not [d for d in ep.decisions if d.blocked_by]
    idle = {d.call for d in ep.decisions if d.call and not d.executed}
    assert idle <= {"stand_by()"}, idle
    # The physical state of the twin, not the log: bottle 1 stands on pallet place P_1 ...
    good, bad = twin.object("bottle1"), twin.object("bottle2")
    pallet = twin.behaviours[(PALLET, "pallet")]
    assert pallet.slots["P_1"] is good and [s for s, o in pallet.slots.items() if o is bad] == []
    assert np.hypot(*(good.pos(twin.d)[:2] - pallet.slot_point("P_1")[:2])) < 0.01
    assert good.data["filled"] == {"volume_ml": 500} and good.data["capped"] == {"torque_ncm": 120}
    # ... and bottle 2, which the vision check failed, is on the reject lane, not palletized.
    lane = twin.behaviours[(CELL, "reject_lane")]
    assert bad.owner is lane
    s, lat = lane.line.project(*bad.pos(twin.d)[:2])
    assert 0.0 < s <= lane.line.length and abs(lat) < lane.line.width / 2
    assert twin.behaviours[(CELL, "reject_gate")].diverted
    assert twin.warnings() == {}


def _bottle_at(conveyor: str, at: str, module: str = CELL, bad: bool = False) -> str:
    data = ", data: {reject: [vision_check]}" if bad else ""
    return (
        f"arrivals:\n  - {{t: 0, module: {module}, conveyor: {conveyor}, at: {at}, "
        f"object: {{id: b1, kind: bottle, description: PET bottle{data}}}}}\n"
    )


@pytest.mark.parametrize("setting, diverted, seen_by", [("reject", True, "PX4"), ("pass", False, "PX5")])
def test_a_switch_with_enum_reject_pass_diverts_on_reject(bottling, setting, diverted, seen_by):
    twin = twin_with(bottling, _bottle_at("infeed", "PX3"))
    until(twin, edge(CELL, "PX3"), 2)
    call(twin, f"set_reject_gate('{setting}')", CELL)
    assert until(twin, outcome(CELL, "set_reject_gate", "set"), 0.1).data == {"action": setting}
    assert twin.behaviours[(CELL, "reject_gate")].diverted is diverted
    call(twin, "open_cap_stop()", CELL)
    until(twin, edge(CELL, seen_by), 8)
    other = "PX5" if seen_by == "PX4" else "PX4"
    assert not [o for o in twin.history if edge(CELL, other)(o)], f"{other} saw the bottle as well"
    lane = twin.behaviours[(CELL, "reject_lane")]
    assert (twin.object("b1").owner is lane) is diverted


def test_a_setting_the_twin_does_not_understand_is_a_load_error():
    err, line = _broken("enum: [reject, pass]", "enum: [reject, pass, hold]")
    assert err.stage == "references"
    assert f"plants/bottling.yaml:{line}:" in str(err)
    assert "'reject_gate' does not know whether 'hold' diverts" in str(err)
    err, _ = _broken("diverting: [reject]", "diverting: [rejct]")
    assert "'reject'" in str(err) and "Did you mean 'rejct'?" in str(err)


def test_a_conveyor_direction_the_twin_does_not_know_is_a_load_error():
    text = (ROOT / "plants" / "sorter.yaml").read_text()
    assert text.count("enum: [forward, reverse]") == 1
    with pytest.raises(PlantError) as info:
        parse_plant(
            text.replace("enum: [forward, reverse]", "enum: [forwards, reverse]"),
            "plants/sorter.yaml",
            path=ROOT / "plants" / "sorter.yaml",
            check_files=False,
        )
    line = _line_of(text, "enum: [forward, reverse]")
    assert f"plants/sorter.yaml:{line}:" in str(info.value)
    assert "not 'forwards'. Did you mean 'forward'?" in str(info.value)


def test_a_switch_setting_without_enum_is_a_load_error():
    err, line = _broken("{name: action, type: string, enum: [reject, pass], ", "{name: action, type: string, ")
    assert f"plants/bottling.yaml:{line}:" in str(err) and "needs `enum:`" in str(err)


def test_an_arm_picks_from_a_declared_named_position(bottling):
    twin = twin_with(bottling, _bottle_at("pick_belt", "PX6", module=PALLET))
    assert until(twin, edge(PALLET, "PX6"), 2).data == {"object": "bottle"}, "sensors name the plant's kind"
    call(twin, "pick_bottle('pick_point')", PALLET)
    until(twin, outcome(PALLET, "pick_bottle", "finished"), 5)
    arm = twin.behaviours[(PALLET, "palletizer")]
    assert arm.holding is twin.object("b1")
    call(twin, "place_bottle('P_3')", PALLET)
    until(twin, outcome(PALLET, "place_bottle", "finished"), 5)
    assert twin.behaviours[(PALLET, "pallet")].slots["P_3"] is twin.object("b1")


def test_the_position_name_is_the_plants_own():
    """Renamed in the YAML alone, the position works the same: no name is built into the twin."""
    text = TEXT.replace("pick_point", "outfeed_grip")
    loaded = parse_plant(text, "plants/bottling.yaml", path=BOTTLING)
    twin = twin_with(loaded, _bottle_at("pick_belt", "PX6", module=PALLET))
    until(twin, edge(PALLET, "PX6"), 2)
    call(twin, "pick_bottle('outfeed_grip')", PALLET)
    until(twin, outcome(PALLET, "pick_bottle", "finished"), 5)
    assert twin.behaviours[(PALLET, "palletizer")].holding is twin.object("b1")


def test_an_undeclared_arm_position_is_a_load_error():
    err, line = _broken("enum: [pick_point, P_1,", "enum: [pick_pont, P_1,")
    assert f"plants/bottling.yaml:{line}:" in str(err)
    assert "unknown position 'pick_pont' of arm 'palletizer'. Did you mean 'pick_point'?" in str(err)
    err, line = _broken("positions: {pick_point: {holder: pick_stop}}", "positions: {pick_point: {holder: PX6}}")
    assert f"plants/bottling.yaml:{line}:" in str(err) and "must name a holder; 'PX6' is a proximity_sensor" in str(err)


def test_a_stamp_names_the_functions_parameters():
    err, line = _broken(
        "stamps: [{result: filled, params: [volume_ml]}]", "stamps: [{result: filled, params: [volume]}]"
    )
    assert f"plants/bottling.yaml:{line}:" in str(err)
    assert "'fill_bottle' has no parameter 'volume'. Did you mean 'volume_ml'?" in str(err)
    err, _ = _broken(
        "        effect: {type: holder_release, component: entry_stop}\n",
        "        effect: {type: holder_release, component: entry_stop}\n        stamps: [{result: opened}]\n",
    )
    assert "leaves nothing on a workpiece" in str(err)


def test_an_unknown_fault_in_a_plant_trigger_is_a_load_error():
    err, line = _broken("fault: electrical}", "fault: electrcal}")
    assert err.stage == "schema"
    assert f"plants/bottling.yaml:{line}:" in str(err)
    assert "unknown fault 'electrcal'. Did you mean 'electrical'?" in str(err)
    err, line = _broken("fault: electrical}", "fault: holder_stuck}")
    assert f"plants/bottling.yaml:{line}:" in str(err) and "'holder_stuck' is not announced" in str(err)


def test_an_unknown_fault_in_a_scenario_is_a_load_error(bottling):
    text = "plant: bottling\nfaults:\n  - {fault: holder_stuk, module: bottling_cell, component: entry_stop}\n"
    for plant in (None, bottling.plant):
        with pytest.raises(ScenarioError) as info:
            parse_scenario(text, "plants/scenarios/bottling_x.yaml", plant=plant)
        assert "plants/scenarios/bottling_x.yaml:3:" in str(info.value)
        assert "Did you mean 'holder_stuck'?" in str(info.value)


def test_scenario_objects_are_of_the_plants_kinds(bottling):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(
            "plant: bottling\n" + _bottle_at("infeed", "PX1").replace("kind: bottle", "kind: bottel"),
            "plants/scenarios/bottling_x.yaml",
            plant=bottling.plant,
        )
    assert "plants/scenarios/bottling_x.yaml:3:" in str(info.value)
    assert "unknown object kind 'bottel'. Did you mean 'bottle'?" in str(info.value)
    twin = twin_with(bottling, _bottle_at("infeed", "PX1").replace("kind: bottle, ", ""))
    assert twin.object("b1").kind == "bottle", "the plant's first kind is the default"


def test_the_vision_check_judges_the_bottle_at_its_stop_not_the_next_one(bottling):
    """Two bottles in the cell: the check reads the one at the cap stop (the bad one), not the
    good one waiting upstream at the entry."""
    twin = twin_with(
        bottling,
        "arrivals:\n"
        "  - {t: 0, module: bottling_cell, conveyor: infeed, at: PX3, "
        "object: {id: bad, description: PET bottle, data: {reject: [vision_check]}}}\n"
        "  - {t: 0, module: bottling_cell, conveyor: infeed, at: PX1, "
        "object: {id: good, description: PET bottle}}\n",
    )
    until(twin, edge(CELL, "PX3"), 2)
    call(twin, "check_bottle()", CELL)
    until(twin, outcome(CELL, "check_bottle", "not_verified"), 0.1)


def test_default_scenario_is_for_the_default_kinds_of_the_lab(lab):
    """The lab declares no `objects:`: its kinds are workpiece and carrier, as before."""
    assert {k: v.carries for k, v in lab.plant.objects.items()} == {"workpiece": False, "carrier": True}
    twin = Twin(lab, load_scenario(ROOT / "plants" / "scenarios" / "lab_inspection.yaml", plant=lab.plant))
    assert [(o.id, o.kind) for o in twin.objects] == [("carrier1", "carrier"), ("wp1", "workpiece")]


def test_demo_with_the_sop_program_completes_the_bottling_order(tmp_path):
    """`shopfloor demo --model sop-program` runs the SOP program for every agent (not the plant's model)."""
    result = CliRunner().invoke(
        app,
        [
            "demo",
            "--plant",
            str(BOTTLING),
            "--scenario",
            str(ROOT / "plants" / "scenarios" / "bottling_default.yaml"),
            "--model",
            "sop-program",
            "--max-sim-s",
            "300",
            "--run-dir",
            str(tmp_path / "run"),
            "--quiet",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "ORDER COMPLETED" in result.output and "tasks done 4/4" in result.output
