"""Plant variants (shopfloor.dataset.variants): a declared mutator renames, retimes, rewords
and reorders a plant consistently in the plant, its generator spec and its scenarios; the
SOP teacher labels the variant on the twin under its new names."""

from __future__ import annotations

import re

import pytest
import yaml
from typer.testing import CliRunner

from shopfloor.cli import app
from shopfloor.dataset.generate import generate, load_spec
from shopfloor.dataset.model import read_dataset
from shopfloor.dataset.variants import (
    KINDS,
    MutatorSpec,
    check_variant,
    load_mutator,
    mutate,
    write_variant,
)
from shopfloor.plant.loader import load_plant
from shopfloor.prompts import PromptRenderer

from .conftest import ROOT

LAB = ROOT / "plants" / "lab.yaml"
LAB_SPEC = ROOT / "plants" / "generators" / "lab.yaml"
DEFAULT = ROOT / "plants" / "mutators" / "default.yaml"


@pytest.fixture(scope="module")
def default() -> MutatorSpec:
    return load_mutator(DEFAULT)


def only(spec: MutatorSpec, kind: str, **update) -> MutatorSpec:
    """``spec`` with one kind of edit, always applied (p = 1, share = 1 where it has one)."""
    part = getattr(spec, kind)
    fields = {"p": 1.0, **({"share": 1.0} if "share" in type(part).model_fields else {}), **update}
    return MutatorSpec(name=f"only-{kind}", **{kind: part.model_copy(update=fields)})


@pytest.fixture(scope="module")
def renamed(default, tmp_path_factory):
    v = mutate(LAB, LAB_SPEC, only(default, "rename"), seed=3)
    out = tmp_path_factory.mktemp("variant")
    path = write_variant(v, out)
    return v, load_plant(path), out


def _old_names_in(text: str, rename: dict[str, str]) -> list[str]:
    """Renamed identifiers still in ``text``: whole tokens, and calls of word-like names."""
    found = []
    for old in rename:
        if " " in old:
            if re.search(re.escape(old), text, flags=re.IGNORECASE):
                found.append(old)
        elif re.search(rf"(?<![A-Za-z0-9_]){re.escape(old)}(?![A-Za-z0-9_])", text) and (
            "_" in old or any(ch.isdigit() for ch in old) or re.search(rf"\b{re.escape(old)}\(", text)
        ):
            found.append(old)
    return found


def test_a_renamed_lab_variant_loads_and_its_prompts_name_only_the_new_names(renamed, lab):
    v, loaded, _ = renamed
    assert [op.kind for op in v.ops] == ["rename"]
    for old in ("BG56", "C1", "H2", "conveyor_1_run", "alert_to_supervisor", "no_action", "Storage Station"):
        assert old in v.rename, old
    assert loaded.plant.name == "lab_v3" and set(loaded.plant.modules) == set(lab.plant.modules)
    renderer = PromptRenderer(loaded)
    for agent in ("storage_operator", "painting_operator", "robot_operator"):  # the compact layout
        prompt = renderer.operator(agent, [])
        assert not _old_names_in(prompt, v.rename), (agent, _old_names_in(prompt, v.rename))
    for mid in loaded.plant.modules:  # the full layout: components, descriptions, examples
        prompt = renderer.operator(mid, [])
        assert not _old_names_in(prompt, v.rename), (mid, _old_names_in(prompt, v.rename))
    # The source's prompt does name them: the check above can fail.
    assert _old_names_in(PromptRenderer(lab).operator("storage_station", []), v.rename)


def test_the_teacher_labels_a_renamed_variant_with_the_new_names(renamed, tmp_path):
    v, loaded, out = renamed
    spec = load_spec(out / "generator.yaml")
    small = spec.model_copy(
        update={"faults": [f for f in spec.faults if f["fault"] in ("holder_stuck", "conveyor_stuck")]}
    )
    manifest, stats = generate(loaded, small, tmp_path / "ds", scenarios=2, seed=1)
    assert not stats.failures and stats.completed + stats.stopped == 2
    _, suites = read_dataset(tmp_path / "ds")
    cases = [c for cs in suites.values() for c in cs]
    assert cases and manifest.plant == "lab_v3"
    names = {f.name for m in loaded.plant.modules.values() for f in m.functions}
    for c in cases:
        assert c.expected.split("(", 1)[0] in names, c.expected
        assert not _old_names_in(c.expected, v.rename), c.expected
        assert not _old_names_in(" ".join(e.text for e in c.point.events), v.rename)
    # The injected fault of the templated entry (conveyor_{{ conveyor[1] }}_run) names the new function.
    conveyor = next(f for f in spec.faults if f["fault"] == "conveyor_stuck")
    assert v.rename["conveyor_1_run"] in conveyor["on_call"]["function"]


def test_retime_changes_the_call_and_the_text_that_states_it(default):
    v = mutate(LAB, LAB_SPEC, only(default, "retime"), seed=0)
    src = yaml.safe_load(LAB.read_text())
    new = yaml.safe_load(v.plant_text)
    changed = 0
    for mid, m in src["modules"].items():
        for p, proc in enumerate(m.get("sop") or []):
            for s, step in enumerate(proc["steps"]):
                after = new["modules"][mid]["sop"][p]["steps"][s]
                if after["do"] == step.get("do"):
                    assert after["text"] == step["text"]
                    continue
                changed += 1
                old_n = re.findall(r"[\d.]+", step["do"])[-1].rstrip(".")
                new_n = re.findall(r"[\d.]+", after["do"])[-1].rstrip(".")
                assert old_n != new_n
                assert re.search(rf"\b{re.escape(new_n)} seconds", after["text"]), after
                assert after["text"] == re.sub(rf"\b{re.escape(old_n)}\b", new_n, step["text"])
    assert changed >= 5 and v.kinds() == {"retime"}
    typical = new["fragments"]["transfer_line"]["functions"][0]["params"][1]["typical"]
    assert typical != [2, 8, 13]  # the prompt's typical values follow the SOP


def test_excluded_kinds_are_never_applied(default):
    always = MutatorSpec(
        name="all",
        **{k: getattr(default, k).model_copy(update={"p": 1.0}) for k in KINDS if k != "module"},
    )
    seen: set[str] = set()
    for seed in range(3):
        v = mutate(LAB, LAB_SPEC, always, seed, exclude_kinds=("retime", "reorder"))
        assert not v.kinds() & {"retime", "reorder"}, v.ops
        seen |= v.kinds()
    assert {"rename", "paraphrase", "params"} <= seen
    assert "retime" in mutate(LAB, LAB_SPEC, always, 0).kinds()
    with pytest.raises(ValueError, match="Did you mean 'retime'"):
        mutate(LAB, LAB_SPEC, always, 0, exclude_kinds=("retiem",))


def test_a_reordered_chain_still_completes_on_the_twin(default):
    v = mutate(LAB, LAB_SPEC, only(default, "reorder"), seed=1)
    assert v.kinds() == {"reorder"} and "swapped" in v.ops[0].detail
    ok, why = check_variant(v)
    assert ok, why


@pytest.mark.parametrize("name", ["sorter", "bottling"])
def test_variants_of_the_sorter_and_the_bottling_plant_load(default, name, tmp_path):
    always = MutatorSpec(
        name="all", **{k: getattr(default, k).model_copy(update={"p": 1.0}) for k in KINDS if k != "module"}
    )
    v = mutate(ROOT / "plants" / f"{name}.yaml", None, always, seed=2)
    assert "rename" in v.kinds() and v.scenarios
    loaded = load_plant(write_variant(v, tmp_path))
    assert loaded.plant.name == f"{name}_v2"
    scenario = yaml.safe_load((tmp_path / "scenarios" / f"{name}_default.yaml").read_text())
    assert scenario["plant"] == f"{name}_v2"
    from services.twin_mujoco import load_scenario

    load_scenario(tmp_path / "scenarios" / f"{name}_default.yaml", plant=loaded.plant)
    for mid in loaded.plant.modules:
        assert not _old_names_in(
            PromptRenderer(loaded).operator(mid, []), {k: x for k, x in v.rename.items() if " " not in k}
        )


def test_a_bad_mutator_spec_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nretime:\n  p: 0.5\n  factor: [2]\n")
    with pytest.raises(ValueError, match=r"bad\.yaml:4:\d+: retime\.factor: Extra inputs"):
        load_mutator(bad)
    result = CliRunner().invoke(
        app, ["plant", "mutate", str(LAB), "--seed", "0", "--mutator", str(bad), "--out", str(tmp_path / "o")]
    )
    assert result.exit_code == 1 and "bad.yaml:4" in result.output and "Traceback" not in result.output
    result = CliRunner().invoke(
        app, ["plant", "mutate", str(LAB), "--seed", "0", "--exclude", "renmae", "--out", str(tmp_path / "o")]
    )
    assert result.exit_code == 1 and "Did you mean 'rename'" in result.output


def test_the_cli_writes_variants_that_generate_takes(tmp_path):
    result = CliRunner().invoke(
        app,
        ["plant", "mutate", str(LAB), "--spec", str(LAB_SPEC), "--mutator", str(DEFAULT), "--seed", "5", "--count", "2"]
        + ["--exclude", "retime,reorder", "--out", str(tmp_path)],
    )
    assert result.exit_code == 0, result.output
    for seed in (5, 6):
        folder = tmp_path / f"lab_v{seed}"
        assert f"lab_v{seed}:" in result.output
        loaded = load_plant(folder / "plant.yaml")
        assert loaded.prompts_dir == (ROOT / "prompts").resolve()
        assert load_spec(folder / "generator.yaml").plant == f"lab_v{seed}"
        assert (folder / "variant.json").is_file()
