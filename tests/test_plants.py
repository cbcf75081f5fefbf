"""Contract tests over every plant file, and the loader's error reporting."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from shopfloor.plant import COMPONENT_KINDS, EFFECTS
from shopfloor.plant.loader import PlantError, load_plant, parse_plant
from shopfloor.plant.schema import plant_json_schema

from .conftest import PLANTS, ROOT


def test_there_are_at_least_two_plants():
    assert {p.stem for p in PLANTS} >= {"lab", "sorter"}


@pytest.mark.parametrize("path", PLANTS, ids=lambda p: p.stem)
def test_every_plant_validates(path: Path):
    lp = load_plant(path)
    assert lp.plant.modules
    for mid, m in lp.plant.modules.items():
        assert m.functions, f"{mid} declares no functions"
        assert len({f.name for f in m.functions}) == len(m.functions)


def test_lab_has_the_datasheet_modules_and_functions(lab):
    names = {m.name for m in lab.plant.modules.values()}
    assert names == {"Storage Station", "Inspection Station", "CNC Station", "Painting Station", "Robot"}
    fns = lambda mid: set(lab.plant.modules[mid].function_map)  # noqa: E731
    line = {
        "conveyor_1_run",
        "conveyor_2_run",
        "conveyor_3_run",
        "conveyor_4_run",
        "release_holder_H1",
        "release_holder_H2",
        "release_holder_H3",
        "switch_actuate",
        "alert_to_supervisor",
        "emergency_stop",
    }
    for station in ("storage_station", "inspection_station", "cnc_station", "painting_station"):
        assert line <= fns(station)
    assert {
        "query_inventory_workpiece_position",
        "query_free_storage_shelf",
        "robot_arm_pick",
        "robot_arm_place",
        "robot_arm_reset",
        "RFID_verify_workpiece_info",
        "import_verify",
        "export_verify",
    } <= fns("storage_station")
    assert {"RFID_read_workpiece_info", "request_inspection_service", "transport_robot_request"} <= fns(
        "inspection_station"
    )
    assert {
        "workpiece_check_cnc",
        "CNC_status_check",
        "load_workpiece",
        "run_CNC",
        "unload_workpiece",
        "transport_robot_request",
    } <= fns("cnc_station")
    assert {
        "workpiece_check_painting",
        "painting_status_check",
        "load_workpiece",
        "run_painting",
        "unload_workpiece",
    } <= fns("painting_station")
    assert {"navigate_to", "load", "unload", "alert_to_supervisor"} <= fns("robot")


def test_the_transfer_line_is_declared_once(lab):
    """The four stations share one fragment; each station file part stays small."""
    text = (ROOT / "plants" / "lab.yaml").read_text()
    assert text.count("name: release_holder_H1") == 1
    for station in ("storage_station", "inspection_station", "cnc_station", "painting_station"):
        assert "transfer_line" in lab.plant.modules[station].use


def test_committed_json_schema_is_current():
    committed = json.loads((ROOT / "schemas" / "plant.schema.json").read_text())
    assert committed == json.loads(json.dumps(plant_json_schema())), (
        "schemas/plant.schema.json is stale: run `make schema` and commit it"
    )


def test_code_names_no_reference_plant_component():
    """The code is generic: only plant files (and tests) may name reference components."""
    banned = re.compile(
        r"\b(BG5[167]|BG2[167]|BG4[12]|TF81|conveyor_[1-4]_run|Storage Station|"
        r"Inspection Station|Painting Station|CNC Station|release_holder_H[123])\b"
    )
    offenders = []
    for folder in ("shopfloor", "services"):
        for path in (ROOT / folder).rglob("*.py"):
            for i, line in enumerate(path.read_text().splitlines(), 1):
                if banned.search(line):
                    offenders.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()}")
    assert not offenders, "code names reference-plant parts:\n" + "\n".join(offenders)


def test_registries_cover_every_kind_used():
    assert set(COMPONENT_KINDS.names()) >= {
        "conveyor",
        "proximity_sensor",
        "holder",
        "switch",
        "rfid_reader",
        "robot_arm",
        "shelf_storage",
        "process_machine",
        "mobile_robot",
    }
    assert "conveyor_run" in EFFECTS


GOOD = """\
plant:
  name: tiny
models: {default: local/x}
modules:
  cell:
    name: Cell
    role: responsible for a belt
    components:
      - {kind: conveyor, id: B1, start: [0, 0], end: [1, 0], description: a belt}
      - {kind: proximity_sensor, id: S1, conveyor: B1, at: 0.1, description: a sensor}
    functions:
      - name: belt_run
        description: run the belt
        params:
          - {name: direction, type: string, enum: [forward, reverse]}
          - {name: time, type: float, min: 0, max: 30}
        effect: {type: conveyor_run, component: B1}
    events:
      - {id: s1_on, trigger: {kind: rising, component: S1}, text: "S1 sees a {{ object }}."}
    sop:
      - name: main
        steps:
          - {when: s1_on, do: "belt_run('forward', 3)", text: "When S1 sees something, run the belt."}
"""


def _error(text: str) -> PlantError:
    with pytest.raises(PlantError) as info:
        parse_plant(text, "plants/tiny.yaml", check_files=False)
    return info.value


def test_good_fixture_loads():
    lp = parse_plant(GOOD, "plants/tiny.yaml", check_files=False)
    assert lp.plant.modules["cell"].function_map["belt_run"].params[1].max == 30


@pytest.mark.parametrize(
    "old,new,where,message",
    [
        # wrong type of a parameter's type: schema error with file:line:col and field path
        (
            "{name: time, type: float, min: 0, max: 30}",
            "{name: time, type: floatt, min: 0, max: 30}",
            "plants/tiny.yaml:16:",
            "modules.cell.functions[0].params[1].type",
        ),
        # unknown field gets "Did you mean"
        (
            "        effect: {type: conveyor_run, component: B1}",
            "        effekt: {type: conveyor_run, component: B1}",
            "plants/tiny.yaml:17:9",
            "Did you mean 'effect'?",
        ),
        # unknown component kind
        (
            "{kind: proximity_sensor, id: S1",
            "{kind: proximity_sensr, id: S1",
            "plants/tiny.yaml:10:",
            "Did you mean 'proximity_sensor'?",
        ),
        # an effect naming an undeclared component
        (
            "{type: conveyor_run, component: B1}",
            "{type: conveyor_run, component: B2}",
            "plants/tiny.yaml:17:",
            "unknown component 'B2'. Did you mean 'B1'?",
        ),
        # a sensor on an undeclared conveyor
        (
            "conveyor: B1, at: 0.1,",
            "conveyor: Bl, at: 0.1,",
            "plants/tiny.yaml:10:",
            "modules.cell.components[1].conveyor: unknown component 'Bl'",
        ),
        # a rule that names an undeclared component
        (
            "trigger: {kind: rising, component: S1}",
            "trigger: {kind: rising, component: S2}",
            "plants/tiny.yaml:19:",
            "modules.cell.events[0].trigger.component: unknown component 'S2'. Did you mean 'S1'?",
        ),
        # an unknown trigger kind
        ("trigger: {kind: rising,", "trigger: {kind: risng,", "plants/tiny.yaml:19:", "Did you mean 'rising'?"),
        # an SOP step naming an undeclared rule
        (
            "{when: s1_on, do:",
            "{when: s1_onn, do:",
            "plants/tiny.yaml:23:",
            "modules.cell.sop[0].steps[0].when: unknown event rule 's1_onn'. Did you mean 's1_on'?",
        ),
        # an SOP step whose call is invalid for the module
        (
            "do: \"belt_run('forward', 3)\"",
            "do: \"belt_run('sideways', 3)\"",
            "plants/tiny.yaml:23:",
            "acceptable values: 'forward', 'reverse'",
        ),
        (
            "do: \"belt_run('forward', 3)\"",
            "do: \"belt_runn('forward', 3)\"",
            "plants/tiny.yaml:23:",
            "Did you mean 'belt_run'?",
        ),
        # an interlock naming an undeclared function, an undeclared release rule, nothing engaging it
        (
            "    sop:\n",
            "    interlocks:\n      - {id: busy, text: t, blocks: [belt_runn], on_calls: [belt_run], "
            "until: [s1_on]}\n    sop:\n",
            "plants/tiny.yaml:",
            "modules.cell.interlocks[0].blocks[0]: unknown function 'belt_runn'. Did you mean 'belt_run'?",
        ),
        (
            "    sop:\n",
            "    interlocks:\n      - {id: busy, text: t, blocks: [belt_run], on_calls: [belt_run], "
            "until: [s1_of]}\n    sop:\n",
            "plants/tiny.yaml:",
            "unknown event rule 's1_of'",
        ),
        (
            "    sop:\n",
            "    interlocks:\n      - {id: busy, text: t, blocks: [belt_run], until: [s1_on]}\n    sop:\n",
            "plants/tiny.yaml:",
            "needs `on_calls:` or `on_events:`",
        ),
        # YAML syntax error keeps its position
        (
            "    role: responsible for a belt",
            "    role: [responsible for a belt",
            "plants/tiny.yaml:",
            "YAML syntax error",
        ),
        # duplicate keys are refused
        (
            "    role: responsible for a belt",
            "    role: responsible for a belt\n    role: twice",
            "plants/tiny.yaml:8:5",
            "duplicate key 'role'",
        ),
    ],
)
def test_broken_fixture_reports_file_line_and_hint(old, new, where, message):
    assert old in GOOD
    err = _error(GOOD.replace(old, new, 1))
    text = str(err)
    assert where in text, text
    assert message in text, text
    assert re.match(r"^plants/tiny\.yaml:\d+(:\d+)?: ", text), text


def test_unknown_fragment_and_agent_module_are_reported():
    text = GOOD.replace("    role: responsible for a belt", "    role: responsible for a belt\n    use: [lin]")
    text += "agents:\n  op: {role: operator, module: cel}\n"
    err = _error(text)
    assert "unknown fragment 'lin'" in str(err)


def test_agent_naming_unknown_module_gets_did_you_mean():
    err = _error(GOOD + "agents:\n  op: {role: operator, module: cel}\n")
    assert "agents.op.module: unknown module 'cel'. Did you mean 'cell'?" in str(err)
    assert "plants/tiny.yaml:25:" in str(err), str(err)


def test_missing_template_is_a_files_stage_error(tmp_path):
    plant = tmp_path / "plants" / "p.yaml"
    plant.parent.mkdir()
    (tmp_path / "prompts").mkdir()
    plant.write_text(GOOD + "agents:\n  op: {role: operator, module: cell}\n")
    with pytest.raises(PlantError) as info:
        load_plant(plant)
    assert info.value.stage == "files"
    assert "prompt template 'operator.j2' not found" in str(info.value)


def test_fragment_parts_are_included_and_overridable():
    text = GOOD.replace(
        "modules:\n",
        """fragments:
  extra:
    functions:
      - {name: stop_all, description: stop, effect: {type: emergency_stop}}
      - {name: belt_run, description: shadowed, effect: {type: no_action}}
modules:
""",
    ).replace("    role: responsible for a belt", "    role: responsible for a belt\n    use: [extra]")
    lp = parse_plant(text, "plants/tiny.yaml", check_files=False)
    fm = lp.plant.modules["cell"].function_map
    assert "stop_all" in fm
    assert fm["belt_run"].description == "run the belt"  # the module's own part wins


def test_error_in_a_fragment_points_into_the_fragment():
    text = GOOD.replace(
        "modules:\n",
        """fragments:
  extra:
    functions:
      - {name: stop_all, description: stop, effect: {type: conveyor_run, component: nope}}
modules:
""",
    ).replace("    role: responsible for a belt", "    role: responsible for a belt\n    use: [extra]")
    err = _error(text)
    assert "plants/tiny.yaml:7:" in str(err), str(err)


@pytest.mark.parametrize("path", PLANTS, ids=lambda p: p.stem)
def test_every_trained_model_an_agent_names_is_committed(path):
    """A fresh clone runs the plant's agents as configured: each ``local/BASE+NAME`` an agent
    resolves to has its adapter under models/ and was trained on that base."""
    from shopfloor.finetune import adapter_path, split_model_name
    from shopfloor.llm.catalog import read_card
    from shopfloor.plant.loader import load_plant

    plant = load_plant(path).plant
    for agent_id, agent in plant.agents.items():
        model = plant.resolve_model(agent.model)
        if model.startswith("local/") and "+" in model:
            base, name = split_model_name(model)
            assert adapter_path(name).is_file(), f"{agent_id}: {model}"
            assert read_card(name).get("base") == base, f"{agent_id}: {model}"
