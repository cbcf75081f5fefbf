"""The cross-reference stage refuses what a new user gets wrong, naming file:line and a fix.

Each test writes a broken copy of a committed plant to tmp_path and loads it."""

from __future__ import annotations

from pathlib import Path

import pytest

from shopfloor.plant.loader import PlantError, load_plant

ROOT = Path(__file__).resolve().parent.parent


def _broken(tmp_path: Path, plant: str, old: str, new: str) -> tuple[Path, int]:
    text = (ROOT / "plants" / plant).read_text(encoding="utf-8")
    assert text.count(old) == 1, f"the test's anchor {old!r} must occur once in {plant}"
    text = text.replace(old, new)
    path = tmp_path / plant
    path.write_text(text, encoding="utf-8")
    line = text[: text.index(new)].count("\n") + 1
    return path, line


def _error(path: Path) -> str:
    with pytest.raises(PlantError) as exc:
        load_plant(path, check_files=False)
    assert exc.value.stage == "references"
    return str(exc.value)


def test_a_data_field_the_outcome_does_not_carry(tmp_path):
    path, line = _broken(
        tmp_path,
        "sorter.yaml",
        "The belts run for {{ data.time }} seconds.",
        "The belts run for {{ data.tme }} seconds.",
    )
    msg = _error(path)
    assert f"{path}:{line}:" in msg and "modules.sorting_cell.events[8].text" in msg
    assert "unknown data field 'data.tme'. Did you mean 'data.time'?" in msg


def test_a_data_field_named_differently_from_the_parameter(tmp_path):
    # a function whose parameter is volume_ml, a rule that writes data.volume
    path, line = _broken(
        tmp_path,
        "sorter.yaml",
        "          - {name: time, type: float, min: 0.5, max: 30, typical: [3, 6]}",
        "          - {name: volume_ml, type: float, min: 0.5, max: 30, typical: [3, 6]}",
    )
    text = path.read_text().replace("run_belts('forward', 6)", "run_belts('forward', 6)")
    text = text.replace(
        "effect: {type: conveyor_run, component: infeed_belt}",
        "effect: {type: conveyor_run, component: infeed_belt, args: {time: 6}}",
        1,
    )
    text = text.replace("The belts run for {{ data.time }} seconds.", "The belts fill {{ data.volume }} ml.")
    path.write_text(text)
    line = text[: text.index("{{ data.volume }}")].count("\n") + 1
    msg = _error(path)
    assert f"{path}:{line}:" in msg and "unknown data field 'data.volume'. Did you mean 'data.volume_ml'?" in msg


def test_a_task_variable_the_task_does_not_give(tmp_path):
    path, line = _broken(
        tmp_path,
        "sorter.yaml",
        'do: "run_belts(\'forward\', 6)", text: "When PE1',
        'do: "run_belts(\'forward\', {{ task.torque }})", text: "When PE1',
    )
    msg = _error(path)
    assert f"{path}:{line}:" in msg and "modules.sorting_cell.sop[0].steps[0].do" in msg
    assert "unknown task variable 'task.torque'" in msg and "task_patterns" in msg


def test_a_misspelt_task_variable_gets_did_you_mean(tmp_path):
    path, line = _broken(
        tmp_path, "lab.yaml", "cutting_depth={{ task.cutting_depth }}", "cutting_depth={{ task.cutting_dept }}"
    )
    msg = _error(path)
    assert f"{path}:{line}:" in msg and "Did you mean 'task.cutting_depth'?" in msg


def test_a_typo_in_a_where_key(tmp_path):
    path, line = _broken(
        tmp_path, "lab.yaml", "outcome: docked, where: {loaded: false}", "outcome: docked, where: {laoded: false}"
    )
    msg = _error(path)
    assert f"{path}:{line}:" in msg and "trigger.where.laoded" in msg
    assert "unknown data field 'laoded'. Did you mean 'loaded'?" in msg


def test_where_on_a_trigger_that_has_no_data(tmp_path):
    path, line = _broken(
        tmp_path,
        "sorter.yaml",
        "trigger: {kind: rising, component: PE1}",
        "trigger: {kind: rising, component: PE1, where: {object: parcel}}",
    )
    msg = _error(path)
    assert f"{path}:{line}:" in msg and "`where:` filters an outcome's data" in msg


def test_rising_on_a_component_without_a_main_state(tmp_path):
    path, line = _broken(
        tmp_path,
        "sorter.yaml",
        "trigger: {kind: rising, component: PE2}",
        "trigger: {kind: rising, component: tag_reader}",
    )
    msg = _error(path)
    assert f"{path}:{line}:" in msg and "'tag_reader' is a rfid_reader, which has none" in msg
    assert "kind: outcome" in msg


def test_an_enum_value_the_effect_does_not_understand(tmp_path):
    path, line = _broken(
        tmp_path,
        "sorter.yaml",
        "{name: direction, type: string, enum: [forward, reverse]}",
        "{name: direction, type: string, enum: [forward, revers]}",
    )
    msg = _error(path)
    assert f"{path}:{line}:" in msg and "modules.sorting_cell.functions[0].params[0].enum[1]" in msg
    # The conveyor effect's own check (shopfloor.plant.effects) says what it understands.
    assert "a conveyor runs forward or reverse, not 'revers'. Did you mean 'reverse'?" in msg


def test_a_transfer_slot_the_template_lacks(tmp_path):
    path, line = _broken(
        tmp_path, "lab.yaml", "    transport: true\n", "    transport: true\n    transfer: {destination_slot: 2}\n"
    )
    msg = _error(path)
    assert "modules.robot.transfer.destination_slot" in msg and "has 2 <...> slots" in msg


def test_the_core_main_states_are_the_observer_s():
    """One table: what validation accepts for rising/falling is what the observer reads."""
    from services.observer.rules import MAIN_STATE
    from shopfloor.plant.triggers import MAIN_STATES

    assert MAIN_STATE is MAIN_STATES
    assert dict(MAIN_STATES.items()) == {
        "proximity_sensor": "occupied",
        "holder": "open",
        "conveyor": "running",
        "switch": "diverted",
    }
