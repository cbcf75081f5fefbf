"""The closed loop in one process (lockstep) with the scripted stand-in: the plumbing works
end to end through all five modules, and a holder fault ends in an alert."""
from __future__ import annotations

import json

import pytest

from services.agent_runner.episode import Episode
from services.twin_mujoco import load_scenario
from shopfloor.testing import ScriptedBackend

from .conftest import LAB_PLAN as PLAN, ROOT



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
