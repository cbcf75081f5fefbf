"""Contract of the twin over every plant file: registries complete, compiles, steps a simulated
minute with zero MuJoCo warnings, and one seed gives one state stream."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.twin_mujoco import BEHAVIOURS, EFFECT_IMPLS, FAULTS, Twin, load_scenario
from services.twin_mujoco.scenario import Arrival, InventoryItem, ObjectSpec, Scenario
from shopfloor.plant.components import COMPONENT_KINDS
from shopfloor.plant.effects import EFFECTS
from shopfloor.plant.loader import load_plant

from .conftest import PLANTS, ROOT

SCENARIOS = sorted((ROOT / "plants" / "scenarios").glob("*.yaml"))


@pytest.fixture(scope="module")
def plants():
    return {p.stem: load_plant(p) for p in PLANTS}


def test_every_component_kind_has_a_behaviour():
    missing = set(COMPONENT_KINDS.names()) - set(BEHAVIOURS.names())
    assert not missing, f"add a behaviour in services/twin_mujoco/behaviours.py for: {sorted(missing)}"


def test_every_effect_has_an_implementation():
    missing = set(EFFECTS.names()) - set(EFFECT_IMPLS.names())
    assert not missing, f"add an @effect implementation in services/twin_mujoco/effects.py for: {sorted(missing)}"
    assert set(EFFECT_IMPLS.names()) <= set(EFFECTS.names())


def test_fault_kinds_name_known_component_kinds():
    for name, spec in FAULTS.items():
        assert spec.component_kind is None or spec.component_kind in COMPONENT_KINDS, name


def busy_scenario(plant) -> Scenario:
    """A loaded carrier (or, in a plant without carriers, an object of its default kind) at the
    start of every belt, an object on every shelf storage."""
    arrivals, inventory = [], []
    carrier = next((n for n, k in plant.objects.items() if k.carries), None)
    for mid, m in plant.modules.items():
        for c in m.components:
            if c.kind == "conveyor":
                load = ObjectSpec(description="white plastic cylinder")
                arrivals.append(
                    Arrival(
                        t=0.2,
                        module=mid,
                        conveyor=c.id,
                        at=0.04,
                        object=ObjectSpec(kind=carrier, carrying=load) if carrier else load,
                    )
                )
            elif c.kind == "shelf_storage":
                inventory.append(
                    InventoryItem(
                        module=mid,
                        storage=c.id,
                        position=c.shelf_ids()[0],
                        workpiece=ObjectSpec(description="red plastic cylinder"),
                    )
                )
    return Scenario(plant=plant.name, arrivals=arrivals, inventory=inventory)


def _switch_value(module, fn, divert: bool) -> str:
    switch = module.component_map[fn.effect.component]
    return (switch.diverting if divert else switch.passing)[0]


def exercise(twin: Twin, seconds: float = 60.0) -> list:
    """Every few seconds run every belt forward, open every holder, flip every switch."""
    k = 0
    while twin.elapsed < seconds:
        for mid, m in twin.plant.modules.items():
            for fn in m.functions:
                t = fn.effect.type
                text = {
                    "conveyor_run": f"{fn.name}('forward', 5)" if fn.params else None,
                    "holder_release": f"{fn.name}()",
                    "switch_set": f"{fn.name}('{_switch_value(m, fn, k % 2 == 1)}')" if t == "switch_set" else None,
                }.get(t)
                if text is not None and (t != "conveyor_run" or len(fn.params) == 2):
                    twin.execute(text, mid, f"x{k}-{mid}-{fn.name}")
        k += 1
        twin.run_for(6)
    return twin.drain()


@pytest.mark.parametrize("path", PLANTS, ids=lambda p: p.stem)
def test_plant_compiles_and_steps_a_minute_without_warnings(plants, path: Path):
    loaded = plants[path.stem]
    twin = Twin(loaded, busy_scenario(loaded.plant), seed=0)
    assert twin.m.nbody > 1 and twin.m.nu == 2 * len(twin.objects)
    exercise(twin, 60)
    assert twin.elapsed >= 60
    assert twin.warnings() == {}, f"MuJoCo warnings in {path.name}: {twin.warnings()}"
    moved = [o for o in twin.objects if o.carries] or twin.objects
    assert any(o.pos(twin.d)[0] != 0 for o in moved)
    assert len(twin.history) > 10


@pytest.mark.parametrize("path", PLANTS, ids=lambda p: p.stem)
def test_one_seed_gives_one_state_stream(plants, path: Path):
    loaded = plants[path.stem]

    def run(seed: int):
        twin = Twin(loaded, busy_scenario(loaded.plant), seed=seed)
        exercise(twin, 30)
        return [o.model_dump() for o in twin.history], twin.snapshot().model_dump()

    first, second = run(7), run(7)
    assert first[0] == second[0]
    assert first[1] == second[1]


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_scenario_files_load_and_run(plants, path: Path):
    scenario = load_scenario(path)
    loaded = plants[scenario.plant]
    scenario = load_scenario(path, plant=loaded.plant)
    twin = Twin(loaded, scenario, seed=scenario.seed or 0)
    twin.run_for(60)
    assert twin.warnings() == {}
    assert any(o.active for o in twin.objects)


def test_lab_default_scenario_is_the_reference_episode(plants):
    s = load_scenario(ROOT / "plants" / "scenarios" / "lab_default.yaml", plant=plants["lab"].plant)
    item = next(i for i in s.inventory if i.position == "A_13")
    assert item.workpiece.description == "white plastic cylinder"
    assert s.arrivals[0].module == "storage_station" and s.arrivals[0].at == "BG56"
    assert s.arrivals[0].object.kind == "carrier" and s.arrivals[0].object.carrying is None
    assert s.order.startswith("take a white plastic cylinder out of storage")


def test_sorter_parcels_are_sorted_by_the_diverter(plants):
    from .twin_helpers import call, edge, outcome, until

    loaded = plants["sorter"]
    twin = Twin(loaded, load_scenario(ROOT / "plants" / "scenarios" / "sorter_default.yaml", plant=loaded.plant))
    m = "sorting_cell"
    for parcel, action in (("parcel1", "continue"), ("parcel2", "divert")):
        until(twin, edge(m, "PE1"), 25)
        call(twin, "run_belts('forward', 6)", m)
        until(twin, edge(m, "PE3"), 6)
        call(twin, "read_tag()", m)
        tag = until(twin, outcome(m, "tag_reader", "read"), 2)
        assert ("damaged" in tag.data["info"]) == (action == "divert")
        call(twin, f"set_diverter('{action}')", m)
        call(twin, "open_gate()", m)
        twin.run_for(8)
    assert twin.object("parcel1").pos(twin.d)[0] > 1.9 or twin.object("parcel1").pos(twin.d)[2] < 0.05
    shipped = twin.object("parcel1").pos(twin.d)
    rejected = twin.object("parcel2").pos(twin.d)
    assert shipped[0] > 1.5, "the accepted parcel went on along the accept belt"
    assert rejected[1] < -0.3, "the rejected parcel went down the reject chute"
