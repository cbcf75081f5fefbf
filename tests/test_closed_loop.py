"""The closed loop in one process (lockstep) with the scripted stand-in: the plumbing works
end to end through all five modules, and a holder fault ends in an alert."""

from __future__ import annotations

import json

import pytest

from services.twin_mujoco import load_scenario
from shopfloor.orchestration.episode import Episode
from shopfloor.testing import ScriptedBackend

from .conftest import LAB_PLAN as PLAN
from .conftest import ROOT


def _episode(lab, scenario: str, tmp_path, record=False):
    sc = load_scenario(ROOT / "plants" / "scenarios" / scenario, plant=lab.plant)
    backend = ScriptedBackend(lab, default_plan=PLAN)
    return Episode(lab, lambda model: backend, scenario=sc, seed=0, run_dir=tmp_path, record=record)


def test_default_order_completes_through_all_five_modules(lab, tmp_path):
    with _episode(lab, "lab_default.yaml", tmp_path, record=True) as ep:
        result = ep.run(max_sim_s=1500)
    assert result.state == "completed", result.message
    assert result.tasks_done == result.tasks_total == 6
    assert result.valid_decisions == result.decisions
    # The plant's interlocks agree with its SOPs: the SOP never trips the safety shield.
    assert not [d for d in ep.decisions if d.blocked_by], "an interlock refused an SOP step"
    scopes_acting = {e.scope for e in ep.events if "calls function:" in e.text}
    assert scopes_acting == {"Storage Station", "Inspection Station", "CNC Station", "Painting Station", "Robot"}
    texts = [e.text for e in ep.events]
    # Causes before effects: the painting happened before the machining, the delivery last.
    assert texts.index("Painting process is finished.") < texts.index("CNC processing is finished.")
    assert texts[-1] == "The workpiece is unloaded."
    # The run directory holds the log, the decisions, the recording and the outcome.
    for name in ("events.jsonl", "decisions.jsonl", "run.rrd", "summary.txt", "outcome.json"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert json.loads((tmp_path / "outcome.json").read_text())["state"] == "completed"
    assert "operator calls" in (tmp_path / "summary.txt").read_text()


def test_holder_fault_ends_in_alert_to_supervisor(lab, tmp_path):
    with _episode(lab, "lab_holder_fault.yaml", tmp_path) as ep:
        result = ep.run(max_sim_s=600)
    assert result.state == "stopped"
    alerts = [d for d in ep.decisions if d.call and d.call.startswith("alert_to_supervisor(")]
    assert alerts and alerts[-1].executed and "H2" in alerts[-1].call
    assert any(e.text == "Holder H2 fails to be released." for e in ep.events)


def test_same_seed_same_event_log(lab, tmp_path):
    logs = []
    for i in range(2):
        d = tmp_path / str(i)
        d.mkdir()
        with _episode(lab, "lab_holder_fault.yaml", d) as ep:
            ep.run(max_sim_s=600)
        logs.append([e.line() for e in ep.events])
    assert logs[0] == logs[1]


def test_a_used_run_directory_is_refused(lab, tmp_path):
    (tmp_path / "events.jsonl").write_text("")
    with pytest.raises(FileExistsError):
        _episode(lab, "lab_default.yaml", tmp_path)


def test_shield_refuses_a_call_while_its_interlock_is_engaged_and_the_order_goes_on(lab, tmp_path):
    """A model that places as soon as the arm *starts* picking (the fine-tuned model's common
    closed-loop mistake): the storage arm's interlock refuses the call before it reaches the
    twin, the decision is recorded as blocked, and the SOP goes on at the next event. Every
    event decides here (the arm's start is no SOP event: under sop_events it asks nothing)."""
    from shopfloor.llm.backend import ModelReply

    class PlacesEarly(ScriptedBackend):
        def complete(self, request):
            if request.response == "call" and request.events and request.events[-1].rule == "pick_started":
                return ModelReply(json.dumps({"reason": "place it", "command": "robot_arm_place('carrier')"}))
            return super().complete(request)

    sc = load_scenario(ROOT / "plants" / "scenarios" / "lab_default.yaml", plant=lab.plant)
    backend = PlacesEarly(lab, default_plan=PLAN)
    with Episode(
        lab, lambda model: backend, scenario=sc, seed=0, run_dir=tmp_path, record=False, decide_on="every_event"
    ) as ep:
        result = ep.run(max_sim_s=1500)
    assert result.state == "completed", result.message
    blocked = [d for d in ep.decisions if d.blocked_by]
    assert blocked and {d.blocked_by for d in blocked} == {"arm_moving"} and result.blocked == len(blocked)
    assert all(not d.executed and "arm is still moving" in d.error for d in blocked)
    texts = [e.text for e in ep.events]
    # The twin never saw the early call: no arm exception, and every place follows a finished pick.
    assert not any("encountered an exception" in t for t in texts)
    places = [i for i, t in enumerate(texts) if "calls function: robot_arm_place(" in t]
    picked = [i for i, t in enumerate(texts) if t.startswith("Robot arm has successfully completed picking")]
    assert places and all(any(p < i for p in picked) for i in places)
    saved = [json.loads(line) for line in (tmp_path / "decisions.jsonl").read_text().splitlines()]
    assert [d["blocked_by"] for d in saved if d.get("blocked_by")] == [d.blocked_by for d in blocked]


def test_outcome_data_is_what_the_effects_declare(lab, tmp_path):
    """Plant validation checks `{{ data.x }}` against the call's arguments and the effect's
    declared results (EffectSpec.results): every key the twin really reports must be one."""
    from shopfloor.plant.effects import EFFECTS

    with _episode(lab, "lab_default.yaml", tmp_path) as ep:
        assert ep.run(max_sim_s=1500).state == "completed"
    seen = 0
    for e in ep.events:
        d = e.data or {}
        if not d.get("outcome") or not d.get("function") or d.get("origin") not in lab.plant.modules:
            continue
        fn = lab.plant.modules[d["origin"]].function_map[d["function"]]
        declared = {p.name for p in fn.params} | set(fn.effect.args)
        declared |= set(EFFECTS.get(fn.effect.type).results.get(d["outcome"], ()))
        extra = set(d.get("data") or {}) - declared
        assert not extra, f"{fn.name} ({fn.effect.type}) {d['outcome']} reports {sorted(extra)} undeclared"
        seen += 1
    assert seen > 20
