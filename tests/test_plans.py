"""The manager's data: orders and plans drawn from an order spec, each plan checked against
the plant; manager training examples; plan scoring and the plan evaluation."""

from __future__ import annotations

import json

import pytest
import yaml

from services.agent_runner.manager import Manager
from shopfloor.dataset.plans import (
    PlanCase,
    check_plan,
    draw_plans,
    evaluate_plans,
    generate_plans,
    load_order_spec,
    load_plan_cases,
    plan_json,
    score_plan,
)
from shopfloor.finetune.data import IGNORE, ExampleBuilder, load_splits
from shopfloor.llm.capabilities import capability
from shopfloor.llm.shapes import plan_gbnf
from shopfloor.prompts import PromptRenderer
from shopfloor.testing import CannedBackend

from .conftest import LAB_PLAN, ROOT
from .test_finetune import CharTokenizer

SPEC = ROOT / "plants" / "generators" / "lab_orders.yaml"
DEMO_ORDER = (
    "take a white plastic cylinder out of storage, inspect it, drill it, paint it red with a triangle "
    "and bring it to me"
)


def _tasks(plan: list[dict]) -> list[tuple[str, str]]:
    return [(t["module"], t["task"]) for t in plan]


def _spec_with(tmp_path, **recipe_changes):
    data = yaml.safe_load(SPEC.read_text())
    data["recipes"] = [dict(data["recipes"][0], **recipe_changes)]
    path = tmp_path / "orders.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_order_spec(path)


def test_the_lab_spec_draws_distinct_checked_orders_with_test_phrasings_apart(lab):
    spec = load_order_spec(SPEC)
    cases = draw_plans(lab, spec, 120, seed=3)
    assert len({c.order for c in cases}) == 120
    assert {c.split for c in cases} == {"train", "validation", "test"}
    for c in cases:
        check_plan(lab, c.tasks)  # raises if the manager, the grammar or the routing disagree
        # The test split holds exactly the phrasings training never gets.
        assert c.tags["phrasing"].startswith("test-") == (c.split == "test")
    assert draw_plans(lab, spec, 120, seed=3)[7].order == cases[7].order  # reproducible from the seed


def test_the_demo_order_is_what_the_full_order_recipe_makes(lab):
    spec = load_order_spec(SPEC)
    full = next(c for c in draw_plans(lab, spec, 400, seed=0) if c.tags["recipe"] == "full_order")
    assert len(full.tasks) == len(LAB_PLAN)
    # The closed-loop tests' plan of the demo order passes the same checks.
    check_plan(lab, _tasks(LAB_PLAN))


def test_a_plan_the_plant_would_reroute_or_refuse_is_an_error_naming_the_recipe(lab, tmp_path):
    # Painting after the CNC: the MES would add a robot transfer (no conveyor links them).
    plan = yaml.safe_load(SPEC.read_text())["recipes"][0]["plan"]
    swapped = plan[:3] + [plan[4], plan[3]] + plan[5:]
    with pytest.raises(ValueError, match="full_order: the MES's routing changes this plan"):
        draw_plans(lab, _spec_with(tmp_path, plan=swapped), 5)
    bad_words = [dict(plan[0], task="fetch a '{{ wp }}' please")] + plan[1:]
    with pytest.raises(ValueError, match="not the wording of any of its capabilities"):
        draw_plans(lab, _spec_with(tmp_path, plan=bad_words), 5)
    unknown = [dict(plan[0], module="storage")] + plan[1:]
    with pytest.raises(ValueError, match="manager refuses the plan"):
        draw_plans(lab, _spec_with(tmp_path, plan=unknown), 5)
    with pytest.raises(ValueError, match="at most 80 characters"):
        draw_plans(lab, _spec_with(tmp_path, reason="x" * 81), 5)


def test_a_broken_order_spec_is_an_error_with_its_line(tmp_path):
    path = tmp_path / "orders.yaml"
    path.write_text("plant: lab\nkind: orders\nrecipes:\n  - name: x\n    orders: [a]\n    plann: []\n")
    with pytest.raises(ValueError, match=r"orders.yaml:\d+"):
        load_order_spec(path)


def test_capability_wording_follows_the_plan_grammar(lab):
    cnc = lab.plant.modules["cnc_station"].capabilities[0]
    cap = capability(cnc)
    assert cap.matches(LAB_PLAN[4]["task"])
    assert cap.match(LAB_PLAN[4]["task"]) == ("Plastic", "Drilling")
    assert not cap.matches(LAB_PLAN[4]["task"].replace("Plastic", "Glass"))
    assert not capability("retrieve a '<workpiece>' from the storage station").matches(
        "retrieve a 'it's' from the storage station"
    )  # a quote cannot fill a free slot


def test_plan_json_is_the_layout_the_grammar_and_the_prompt_examples_write(lab):
    text = plan_json("plan for the order", _tasks(LAB_PLAN))
    assert json.loads(text)["tasks"] == LAB_PLAN
    prompt = PromptRenderer(lab).manager("x")
    ex = lab.plant.planning_examples[0]
    assert plan_json("plan for the order", [(t.module, t.task) for t in ex.tasks]) in prompt
    # The grammar's fixed text around the tasks, character for character.
    grammar = plan_gbnf({mid: list(m.capabilities) for mid, m in lab.plant.modules.items() if m.sop})
    assert r'"{\"reason\": \""' in grammar and r'"\", \"tasks\": ["' in grammar
    assert text.startswith('{"reason": "') and '", "tasks": [{"module": "' in text and text.endswith('"}]}')


def test_generated_dataset_reads_back_and_splits_for_training(lab, tmp_path):
    manifest = generate_plans(lab, load_order_spec(SPEC), tmp_path / "plans", 60, seed=1, spec_path=SPEC)
    assert (
        manifest["kind"] == "plans" and manifest["plant"] == "lab" and sum(manifest["counts"]["split"].values()) == 60
    )
    _, cases = load_plan_cases(tmp_path / "plans", lab)
    splits = load_splits(tmp_path / "plans", lab)
    assert len(splits.train) + len(splits.validation) + len(splits.test) == 60
    assert all(c.split == "test" for c in splits.test) and {c.id for c in splits.train} <= {c.id for c in cases}


def test_a_tampered_plan_file_is_refused_with_the_case(lab, tmp_path):
    generate_plans(lab, load_order_spec(SPEC), tmp_path / "plans", 5, seed=1)
    path = tmp_path / "plans" / "plans.jsonl"
    lines = path.read_text().splitlines()
    obj = json.loads(lines[2])
    obj["tasks"][0]["module"] = "warehouse"
    lines[2] = json.dumps(obj)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"case {obj['id']}: the manager refuses the plan: .*unknown module"):
        load_plan_cases(tmp_path / "plans", lab)
    path.write_text("{not json\n")
    with pytest.raises(ValueError, match=r"plans.jsonl:1: not JSON"):
        load_plan_cases(tmp_path / "plans", lab)


def test_manager_examples_mask_the_prompt_and_match_the_runtime_split(lab):
    case = PlanCase("p0", DEMO_ORDER, _tasks(LAB_PLAN), "retrieve, inspect, paint, machine, deliver")
    tok = CharTokenizer()
    ex = ExampleBuilder(lab, tok).build(case)
    prefix, rest = PromptRenderer(lab).manager_parts(DEMO_ORDER)
    assert rest.startswith("Order: «« " + DEMO_ORDER) and "# Planning rules" in prefix
    assert prefix + rest == PromptRenderer(lab).manager(DEMO_ORDER)
    assert ex.prompt_ids == tok.encode(prefix, bos=True) + tok.encode(rest)
    assert tok.decode(ex.completion_ids) == plan_json(case.reason, case.tasks) and ex.completion_ids[-1] == tok.eos_id
    labels = ex.labels
    assert all(x == IGNORE for x in labels[: len(ex.prompt_ids)]) and labels[len(ex.prompt_ids) :] == ex.completion_ids
    assert ex.type == "plan"
    assert ExampleBuilder(lab, tok, max_tokens=len(ex) - 1).build(case) is None  # too long: skipped


def test_the_manager_sends_the_plant_part_as_a_prefix_shared_by_every_order(lab):
    seen = []

    class Spy(CannedBackend):
        def complete(self, request):
            seen.append((request.prefix, request.rest))
            return super().complete(request)

    m = Manager(lab, Spy([plan_json("p", _tasks(LAB_PLAN))] * 2))
    a = m.plan(DEMO_ORDER)
    m.plan("put the red plastic cube into storage")
    assert a.state == "planning" and len(a.stages) == 4  # each robot task joins the stage before it
    assert seen[0][0] == seen[1][0] and "put the red plastic cube" in seen[1][1]


def test_score_plan_takes_the_plan_as_the_manager_would(lab):
    want = _tasks(LAB_PLAN)
    assert score_plan(lab, plan_json("x", want), want)["exact"]
    # Transfers are the MES's: a plan without the first robot task is routed to the same tasks.
    assert score_plan(lab, plan_json("x", want[:2] + want[3:]), want)["exact"]
    wrong_colour = [*want[:3], (want[3][0], want[3][1].replace("red", "blue")), *want[4:]]
    s = score_plan(lab, plan_json("x", wrong_colour), want)
    assert s["valid"] and not s["exact"] and s["modules"]
    short = score_plan(lab, plan_json("x", want[:2] + [want[-1]]), want)
    assert short["valid"] and not short["exact"] and not short["modules"]
    bad = score_plan(lab, '{"reason": "x"}', want)
    assert not bad["valid"] and "tasks" in bad["error"]


def test_evaluate_plans_runs_the_manager_and_counts(lab):
    cases = [
        PlanCase("a", DEMO_ORDER, _tasks(LAB_PLAN), split="test", tags={"recipe": "full_order"}),
        PlanCase(
            "b",
            "put the red plastic cube into storage",
            [("storage_station", "import a 'red plastic cube' into the storage station")],
            split="test",
            tags={"recipe": "import"},
        ),
    ]
    backend = CannedBackend([plan_json("x", _tasks(LAB_PLAN)), "no plan at all"])
    report = evaluate_plans(lab, cases, backend, "canned/x")
    assert report["overall"] == {"n": 2, "exact": 0.5, "valid": 0.5, "modules": 0.5}
    assert report["groups"]["recipe=import"]["exact"] == 0.0 and report["rows"][1]["error"]
    assert "expected a JSON object" in report["rows"][1]["error"] and '"tasks"' in report["rows"][1]["error"]


def test_asking_for_more_orders_than_the_spec_can_word_is_an_error(lab, tmp_path):
    data = yaml.safe_load(SPEC.read_text())
    data["variables"] = {k: v[:1] for k, v in data["variables"].items()}
    data["recipes"] = [dict(data["recipes"][-1], orders=data["recipes"][-1]["orders"][:1], test_orders=[])]
    path = tmp_path / "orders.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(ValueError, match="too few variables or phrasings for --n 3"):
        draw_plans(lab, load_order_spec(path), 3)


@pytest.mark.parametrize("grammar", [True, False])
def test_a_local_manager_plans_in_process_with_or_without_the_grammar(lab, monkeypatch, grammar):
    """Free-form planning on the embedded model stays in process (it once went to litellm,
    which knows no 'local/' provider): the grammar or stop at the first JSON object."""
    from types import SimpleNamespace

    import shopfloor.llm.providers as providers
    from shopfloor.llm.backends import LlmBackend

    seen = {}

    class Fake:
        def complete(self, prefix, rest, **kw):
            seen.update(kw, prefix=prefix, rest=rest)
            return SimpleNamespace(
                text=plan_json("p", _tasks(LAB_PLAN)),
                prompt_tokens=1,
                completion_tokens=1,
                cached_tokens=0,
                latency_s=0.0,
                finish_reason="stop",
            )

    monkeypatch.setattr(providers, "local_model", lambda name: Fake())
    m = Manager(lab, LlmBackend("local/gemma3-270m"))
    m.model = "local/gemma3-270m"
    m.decoding = m.decoding.model_copy(update={"grammar": grammar})
    state = m.plan(DEMO_ORDER)
    assert state.state == "planning", state.message
    assert (seen["grammar"] is not None) == grammar and seen["stop_on_json"] == (not grammar)
    assert seen["rest"].startswith("Order: ««")
