"""Procedurally generated plants (shopfloor.dataset.procgen): every family draws plants that load,
whose default order completes with the SOP teacher on the real twin, whose SOP text states the
numbers and choices its calls make, with names of their own and none of the lab's."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from services.twin_mujoco import load_scenario
from shopfloor.cli import app
from shopfloor.dataset.generate import generate, load_spec
from shopfloor.dataset.procgen import FAMILIES, check_generated, generate_plant, write_generated
from shopfloor.orchestration.episode import Episode
from shopfloor.plant.faults import FAULTS
from shopfloor.plant.loader import load_plant
from shopfloor.teacher import SopTeacher

from .test_plant_contract import _names, _pattern, _prompts

ROOT = Path(__file__).resolve().parent.parent
SEEDS = (0, 1)


@pytest.fixture(scope="module")
def plants(tmp_path_factory):
    """(family, seed) → (generated plant, loaded plant, its directory)."""
    out = {}
    base = tmp_path_factory.mktemp("procgen")
    for family in FAMILIES:
        for seed in SEEDS:
            gp = generate_plant(family, seed)
            d = base / f"{family}_{seed}"
            write_generated(gp, d)
            out[family, seed] = (gp, load_plant(d / "plant.yaml"), d)
    return out


def test_there_are_at_least_three_families():
    assert {"line", "divert", "cell"} <= set(FAMILIES)


@pytest.mark.parametrize("family", sorted(FAMILIES))
@pytest.mark.parametrize("seed", SEEDS)
def test_every_family_draws_plants_that_load_with_a_complete_plant(plants, family, seed):
    gp, loaded, d = plants[family, seed]
    plant = loaded.plant
    assert gp.attempts[-1] == (gp.draw_seed, "ok")
    assert loaded.prompts_dir == (ROOT / "prompts").resolve()
    roles = [a.role for a in plant.agents.values()]
    assert roles.count("operator") == len(plant.modules) and "manager" in roles
    for m in plant.modules.values():
        effects = {f.effect.type for f in m.functions}
        assert {"alert", "no_action", "emergency_stop"} <= effects
        assert len(m.sop) == 1 and m.sop[0].done and all(s.when for s in m.sop[0].steps)
    if family == "cell":
        assert len(plant.modules) == 2 and list(plant.modules.values())[1].task_start == "with_previous"
    sc = load_scenario(d / "scenarios" / "default.yaml", plant=plant)
    assert sc.order in [ex.order for ex in plant.planning_examples]
    spec = load_spec(d / "generator.yaml")
    assert spec.plant == plant.name and spec.faults and len(spec.recipes) >= 3
    # every fault template names a fault of a kind the plant has
    kinds = {c.kind for m in plant.modules.values() for c in m.components}
    for f in spec.faults:
        want = FAULTS.get(f["fault"]).component_kind
        assert want is None or want in kinds, f


def test_the_draw_is_reproducible_and_names_differ_across_seeds(plants):
    again = generate_plant("line", 0, check=False)
    assert again.plant_yaml == plants["line", 0][0].plant_yaml
    for family in FAMILIES:
        a, b = (plants[family, s][1].plant for s in SEEDS)
        fa = {f.name for m in a.modules.values() for f in m.functions}
        fb = {f.name for m in b.modules.values() for f in m.functions}
        ca = {c.id for m in a.modules.values() for c in m.components}
        cb = {c.id for m in b.modules.values() for c in m.components}
        assert a.name != b.name
        assert len(fa & fb) < len(fa) / 2, (family, sorted(fa & fb))
        assert len(ca & cb) < len(ca) / 2, (family, sorted(ca & cb))


_VALUE = re.compile(r"'([^']*)'|(?<![\w.])(\d+(?:\.\d+)?)(?![\w.])")


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_sop_text_states_the_numbers_and_choices_of_its_calls(plants, family):
    checked = 0
    for seed in SEEDS:
        for m in plants[family, seed][1].plant.modules.values():
            for step in m.sop[0].steps:
                if not step.do or "{{" in step.do:
                    continue  # a value from the event (a free place): the text says where it comes from
                args = step.do[step.do.index("(") + 1 : -1]
                for quoted, number in _VALUE.findall(args):
                    value = quoted or number
                    assert re.search(rf"(?<![\w.]){re.escape(value)}(?!\w|\.\d)", step.text), (step.do, step.text)
                    checked += 1
    assert checked >= 2


def test_generated_prompts_name_nothing_of_the_lab(plants):
    lab = _names(load_plant(ROOT / "plants" / "lab.yaml"))
    problems = []
    for (family, seed), (_, loaded, _) in plants.items():
        own = set().union(*_names(loaded).values())
        foreign = [(kind, n) for kind, names in lab.items() for n in sorted(names - own)]
        for what, text in _prompts(loaded):
            for kind, name in foreign:
                if _pattern(kind, name).search(text):
                    problems.append(f"{family} {seed}: {what} names the lab's {kind} {name!r}")
        for kind, names in lab.items():
            assert not (names & _names(loaded)[kind]), (family, seed, kind, names & _names(loaded)[kind])
    assert not problems, "\n".join(problems[:20])


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_the_default_order_completes_with_the_sop_teacher_on_the_twin(plants, family):
    gp, loaded, d = plants[family, 0]
    sc = load_scenario(d / "scenarios" / "default.yaml", plant=loaded.plant)
    example = next(ex for ex in loaded.plant.planning_examples if ex.order == sc.order)
    teacher = SopTeacher(loaded, plans={sc.order: [t.model_dump() for t in example.tasks]})
    with Episode(loaded, lambda _m: teacher, scenario=sc, seed=0, record=False) as ep:
        result = ep.run(max_sim_s=600)
        twin = ep.twin
    assert result.state == "completed", result.message
    assert result.tasks_done == result.tasks_total == len(example.tasks)
    assert result.valid_decisions == result.decisions
    idle = {fn.name for m in loaded.plant.modules.values() for fn in m.functions if fn.effect.type == "no_action"}
    assert {d.call.split("(")[0] for d in ep.decisions if d.call and not d.executed} <= idle
    # physically: every machine's run left its stamp on the object it worked on
    first = twin.object(sc.arrivals[0].object.id)
    processes = {
        c.process
        for c in loaded.plant.modules[next(iter(loaded.plant.modules))].components
        if c.kind == "process_machine"
    }
    stamped = {p["process"] for p in first.data.get("processes", [])}
    runs = {
        c.process
        for m in loaded.plant.modules.values()
        for c in m.components
        if c.kind == "process_machine"
        and any(f.effect.component == c.id and f.effect.type == "machine_run" for f in m.functions)
    }
    assert runs <= stamped <= processes
    if family == "cell":
        storage = next(
            c for c in loaded.plant.modules[list(loaded.plant.modules)[1]].components if c.kind == "shelf_storage"
        )
        pallet = twin.behaviours[(list(loaded.plant.modules)[1], storage.id)]
        assert sum(o is not None for o in pallet.slots.values()) == 2
    if family == "divert":  # the second object fails the check: the switch sends it to the reject lane
        rules = [e.rule for e in ep.events]
        assert rules.count("check_ok") == rules.count("check_bad") == 1
        assert rules.count("at_exit") == rules.count("in_reject_lane") == 1
        assert rules.index("check_bad") < rules.index("in_reject_lane")
        mid = next(iter(loaded.plant.modules))
        switch = next(c for c in loaded.plant.modules[mid].components if c.kind == "switch")
        assert twin.behaviours[(mid, switch.id)].diverted  # still set for the rejected one
    if family == "sort":  # the second tag names the order's condition: that one goes to the reject lane
        rules = [e.rule for e in ep.events]
        assert rules.count("tag_read") == 2 and rules.count("at_exit") == rules.count("in_reject_lane") == 1
        sets = [d.call for d in ep.decisions if d.executed and d.call and "switch_set" in _effects(loaded, d.call)]
        divert_v, pass_v = next(
            (c.diverting[0], c.passing[0])
            for m in loaded.plant.modules.values()
            for c in m.components
            if c.kind == "switch"
        )
        assert [s.split("'")[1] for s in sets] == [pass_v, divert_v]


def _effects(loaded, call: str) -> set[str]:
    name = call.split("(")[0]
    return {f.effect.type for m in loaded.plant.modules.values() for f in m.functions if f.name == name}


def test_a_sort_plant_takes_its_reject_condition_from_the_job_not_from_the_tag_alone(plants, tmp_path):
    """The same tag is sent on or rejected depending on the condition the order names."""
    gp, loaded, d = plants["sort", 0]
    mid = next(iter(loaded.plant.modules))
    from shopfloor.sop import task_variables

    crit = yaml.safe_load(gp.generator_yaml)["variables"]["verdict"]
    assert all(v["criterion"] != v["other"] for v in crit) and {v["other"] for v in crit} - {"ok"}
    module = loaded.plant.modules[mid]
    example = loaded.plant.planning_examples[0]
    task = example.tasks[0].task
    assert task_variables(task, patterns=module)["criterion"] in example.order
    other = next(v["other"] for v in crit if v["other"] != "ok")
    assert task_variables(task.rsplit("'", 2)[0] + f"'{other}'", patterns=module)["criterion"] == other
    # the step's reason writes the job's condition and the tag side by side, then the verdict,
    # which names the value the call sets
    import jinja2

    env = jinja2.Environment(undefined=jinja2.StrictUndefined)
    step = next(st for proc in module.sop for st in proc.steps if "task.criterion" in (st.do or ""))
    assert step.reason
    calls = set()
    for tag in (f"unit 4 {other}", "unit 4 ok"):
        ctx = {"task": {"criterion": other}, "data": {"info": tag}}
        reason = env.from_string(step.reason).render(**ctx)
        call = env.from_string(step.do).render(**ctx)
        value = call.split("'")[1]
        assert reason.index(other) < reason.index(tag) < reason.rindex(value), (reason, call)
        calls.add(call)
    assert len(calls) == 2
    # the generator's recipes name the criterion in the order, the plan and the rejected tag
    spec = load_spec(d / "generator.yaml")
    bad = [r for r in spec.recipes if "one_bad" in r.name]
    assert bad and all("verdict.criterion" in r.order and "verdict.criterion" in r.scenario for r in bad)


def test_a_broken_draw_is_reported_and_generation_labels_a_generated_plant(plants, tmp_path):
    gp, loaded, d = plants["divert", 1]
    broken = type(gp)(**{**gp.__dict__, "plant_yaml": gp.plant_yaml.replace("done:", "don:", 1)})
    why = check_generated(broken)
    assert why is not None and "don" in why
    manifest, stats = generate(loaded, load_spec(d / "generator.yaml"), tmp_path / "ds", scenarios=4, seed=0)
    assert stats.scenarios == 4 and not stats.failures, stats.failures
    assert stats.kept > 0 and manifest.plant == loaded.plant.name


def test_cli_plant_generate_writes_checked_plants(tmp_path):
    runner = CliRunner()
    res = runner.invoke(
        app,
        ["plant", "generate", "--family", "divert", "--seed", "5", "--count", "2", "--out", str(tmp_path), "--check"],
    )
    assert res.exit_code == 0, res.output
    for seed in (5, 6):
        d = tmp_path / f"divert_{seed}"
        assert load_plant(d / "plant.yaml").plant.name == yaml.safe_load((d / "generator.yaml").read_text())["plant"]
    assert res.output.count("checked:") == 2
    bad = runner.invoke(app, ["plant", "generate", "--family", "devert", "--out", str(tmp_path / "x")])
    assert bad.exit_code == 1 and "Did you mean 'divert'" in bad.output


def test_prechecks_add_the_lab_chain_that_the_mutator_can_reorder(tmp_path):
    """With ``prechecks`` a machine is preceded by verify → status → run (the lab's chain);
    the plant still completes its order, the mutator's ``reorder`` finds the two queries to
    swap, and the swapped plant completes too. Without the option the draw is unchanged."""
    from shopfloor.dataset.variants import KINDS, check_variant, load_mutator, mutate

    assert (
        generate_plant("line", 2, check=False).plant_yaml
        == generate_plant("line", 2, check=False, prechecks=0.0).plant_yaml
    )
    gp = generate_plant("line", 2, prechecks=1.0)  # checked on the twin by the SOP teacher
    pf = write_generated(gp, tmp_path / "line")
    loaded = load_plant(pf)
    effects = {fn.effect.type for m in loaded.plant.modules.values() for fn in m.functions}
    assert {"machine_check", "machine_status", "machine_run"} <= effects
    mutator = load_mutator(ROOT / "plants" / "mutators" / "default.yaml")
    others = [k for k in KINDS if k != "reorder"]
    variants = [mutate(pf, tmp_path / "line" / "generator.yaml", mutator, s, exclude_kinds=others) for s in range(6)]
    swapped = [v for v in variants if v.ops]
    assert swapped, "no seed drew a reorder"
    assert all(op.kind == "reorder" and "swapped" in op.detail for v in swapped for op in v.ops)
    ok, why = check_variant(swapped[0])
    assert ok, why
