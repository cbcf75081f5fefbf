"""The command gateway in front of the real twin: every check, in order, on the twin's own
observations; select-before-operate approvals; the events the agents see."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from services.agent_runner.shield import Shield
from services.observer import Observer
from services.twin_mujoco import Twin
from shopfloor.events import Event
from shopfloor.gateway import LOCAL, AuditLog, GatewayError, call_hash, read_records, verify
from shopfloor.plant.loader import load_plant

from .conftest import ROOT
from .test_task_check import DRILL, DRILL_TASK, MILL

BOTTLING = ROOT / "plants" / "bottling.yaml"


def _edited(tmp_path: Path, source: Path, edit) -> Path:
    """A copy of a plant with ``edit(data)`` applied to its parsed YAML (prompts kept)."""
    data = yaml.safe_load(source.read_text())
    edit(data)
    data["plant"]["prompts"] = str((source.parent / data["plant"].get("prompts", "../prompts")).resolve())
    out = tmp_path / source.name
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def _fn(data: dict, module: str, name: str) -> dict:
    mod = data["modules"][module]
    return next(f for f in mod["functions"] if f["name"] == name)


def _calls(twin: Twin) -> list[str]:
    return [o.call for o in twin.history if o.type == "call"]


def test_interlocks_engage_on_the_twins_own_calls_whatever_the_call_rule_is_named():
    """Bottling logs its calls with rule ``call_line``, not ``call``: the arm interlock still
    engages, at the gateway (from the twin's CallAccepted) and in the agent-side shield
    (the bug where only a rule literally named ``call`` engaged ``on_calls``)."""
    loaded = load_plant(BOTTLING)
    twin = Twin(loaded)
    assert twin.execute("pick_bottle('pick_point')", "palletizing_cell", identity="palletizing_operator").accepted
    reply = twin.execute("place_bottle('P_1')", "palletizing_cell", identity="palletizing_operator")
    assert not reply.accepted and reply.check == "interlock" and "arm_moving" in reply.message
    assert _calls(twin) == ["pick_bottle('pick_point')"]  # the refused call never reached the twin
    assert twin.gateway.refused["interlock"] == 1

    module = loaded.plant.modules["palletizing_cell"]
    assert next(r for r in module.events if r.trigger.kind == "call").id == "call_line"
    shield = Shield("palletizing_cell", module)
    shield.observe(
        Event(
            seq=1, t=10.0, scope="Palletizing Cell", source="Operator", rule="call_line", module="palletizing_cell",
            text="Palletizing Cell issues pick_bottle('pick_point').", data={"call": "pick_bottle('pick_point')"},
        )
    )  # fmt: skip
    blocked = shield.check("place_bottle", 11.0)
    assert blocked is not None and blocked[0] == "arm_moving"


def test_form_and_scope_refuse_before_anything_is_executed(lab):
    twin = Twin(lab)
    for call, code in (
        ("conveyor_1_run('forward', 999)", "range"),
        ("conveyor_1_run('sideways', 3)", "enum"),
        ("launch_missiles()", "unknown_function"),
        ("__import__('os').system('x')", "syntax"),
    ):
        reply = twin.execute(call, "storage_station", identity="storage_operator")
        assert not reply.accepted and reply.check == "form" and reply.error_code == code, (call, reply)
    # another module's operator, an unknown sender, the manager: refused by scope
    for identity in ("cnc_operator", "rogue", "manager"):
        reply = twin.execute("conveyor_1_run('forward', 3)", "storage_station", identity=identity)
        assert not reply.accepted and reply.check == "scope", (identity, reply)
    assert "unknown identity 'rogue'" in twin.execute("no_action()", "storage_station", identity="rogue").message
    assert _calls(twin) == []
    assert twin.execute("conveyor_1_run('forward', 3)", "storage_station", identity="storage_operator").accepted


def test_identities_declared_in_the_plant_command_their_modules(tmp_path):
    def edit(d):
        d["gateway"] = {"identities": {"hmi": {"modules": ["bottling_cell"], "description": "line HMI"}}}

    twin = Twin(load_plant(_edited(tmp_path, BOTTLING, edit)))
    assert twin.execute("stand_by()", "bottling_cell", identity="hmi").accepted
    reply = twin.execute("home_arm()", "palletizing_cell", identity="hmi")
    assert not reply.accepted and reply.check == "scope" and "may not command 'palletizing_cell'" in reply.message


def test_the_task_check_runs_at_the_gateway_from_the_twins_task(lab):
    twin = Twin(lab)
    twin.set_task("cnc_station", DRILL_TASK)
    reply = twin.execute(MILL, "cnc_station", identity="cnc_operator")
    assert not reply.accepted and reply.check == "task" and "tool='drill'" in reply.message
    reply = twin.execute(DRILL, "cnc_station", identity="cnc_operator")
    assert reply.check != "task"  # whatever the machine says, the recipe is the task's


def test_cooldown_and_deny_policy(tmp_path):
    def edit(d):
        _fn(d, "bottling_cell", "open_entry_stop")["cooldown_s"] = 5
        _fn(d, "palletizing_cell", "home_arm")["risk"] = "high"
        d["gateway"] = {"policy": {"high": "deny"}}

    twin = Twin(load_plant(_edited(tmp_path, BOTTLING, edit)))
    ident = "bottling_operator"
    assert twin.execute("open_entry_stop()", "bottling_cell", identity=ident).accepted
    reply = twin.execute("open_entry_stop()", "bottling_cell", identity=ident)
    assert not reply.accepted and reply.check == "rate" and "cooldown is 5 s" in reply.message
    twin.run_for(5.5)
    assert twin.execute("open_entry_stop()", "bottling_cell", identity=ident).accepted
    reply = twin.execute("home_arm()", "palletizing_cell", identity="palletizing_operator")
    assert not reply.accepted and reply.check == "policy" and "deny" in reply.message


def _approval_twin(tmp_path, ttl: float = 30.0) -> Twin:
    def edit(d):
        _fn(d, "palletizing_cell", "home_arm")["risk"] = "high"
        d["gateway"] = {
            "approval_ttl_s": ttl,
            "identities": {"shift_lead": {"approve": True}, "viewer": {"modules": ["*"]}},
        }

    loaded = load_plant(_edited(tmp_path, BOTTLING, edit))
    return Twin(loaded, audit=AuditLog(tmp_path / "audit.jsonl"))


def _log(twin: Twin) -> list[str]:
    obs = Observer(twin.loaded)
    return [e.text for e in obs.feed(*twin.history)]


def test_a_high_risk_call_waits_for_an_approval_of_its_exact_hash(tmp_path):
    twin = _approval_twin(tmp_path)
    reply = twin.execute("home_arm()", "palletizing_cell", identity="palletizing_operator", reason="arm out of place")
    assert not reply.accepted and reply.error_code == "approval_pending" and reply.approval_id
    assert _calls(twin) == []
    [pending] = twin.gateway.pending()
    assert pending.call == "home_arm()" and pending.reason == "arm out of place" and pending.risk == "high"
    with pytest.raises(GatewayError, match="may not approve"):
        twin.approve(pending.id, pending.call_hash, by="viewer")
    with pytest.raises(GatewayError, match="hash"):
        twin.approve(pending.id, call_hash("palletizing_cell", "home_arm(1)"), by="shift_lead")
    reply = twin.approve(pending.id, call_hash("palletizing_cell", "home_arm()"), by="shift_lead")
    assert reply.accepted and _calls(twin) == ["home_arm()"]
    assert twin.gateway.approvals[pending.id].state == "executed"
    with pytest.raises(GatewayError, match="executed"):  # single use
        twin.approve(pending.id, pending.call_hash, by="shift_lead")
    text = _log(twin)
    assert any("home_arm() waits for approval" in t for t in text)
    assert any("home_arm() approved by shift_lead" in t for t in text)
    kinds = [r["kind"] for r in read_records(tmp_path / "audit.jsonl")]
    assert kinds[:3] == ["gate", "approved", "gate"] and "executed" in kinds
    assert verify(tmp_path / "audit.jsonl").ok


def test_expired_and_rejected_approvals_never_run_and_the_agent_sees_why(tmp_path):
    twin = _approval_twin(tmp_path, ttl=2.0)
    first = twin.execute("home_arm()", "palletizing_cell", identity="palletizing_operator")
    twin.run_for(3.0)
    with pytest.raises(GatewayError, match="expired"):
        twin.approve(first.approval_id, call_hash("palletizing_cell", "home_arm()"), by="shift_lead")
    second = twin.execute("home_arm()", "palletizing_cell", identity="palletizing_operator")
    twin.reject(second.approval_id, "the arm is being serviced", by="shift_lead")
    assert _calls(twin) == []
    text = _log(twin)
    assert any(f"approval {first.approval_id} for home_arm() expired" in t for t in text)
    assert any("rejected by shift_lead: the arm is being serviced" in t for t in text)


def test_an_approved_call_is_checked_again_when_it_runs(tmp_path):
    """State changed between the request and the approval (the arm started moving): the
    approved call is refused by the interlock then, and the refusal is an event."""
    twin = _approval_twin(tmp_path)
    pending = twin.execute("home_arm()", "palletizing_cell", identity="palletizing_operator")
    assert twin.execute("pick_bottle('pick_point')", "palletizing_cell", identity="palletizing_operator").accepted
    reply = twin.approve(pending.approval_id, call_hash("palletizing_cell", "home_arm()"), by="shift_lead")
    assert not reply.accepted and reply.check == "interlock"
    assert twin.gateway.approvals[pending.approval_id].state == "refused"
    assert _calls(twin) == ["pick_bottle('pick_point')"]
    assert any("approved home_arm() refused now" in t for t in _log(twin))


def test_an_expired_watchdog_keeps_the_interlock_engaged_until_a_release_or_a_human(tmp_path):
    def edit(d):
        for lock in d["modules"]["palletizing_cell"]["interlocks"]:
            lock["timeout_s"] = 0.5
        d["gateway"] = {"identities": {"shift_lead": {"approve": True}}}

    twin = Twin(load_plant(_edited(tmp_path, BOTTLING, edit)))
    ident = "palletizing_operator"
    assert twin.execute("pick_bottle('pick_point')", "palletizing_cell", identity=ident).accepted
    twin.run_for(1.0)
    assert [n.kind for n in twin.history if n.type == "gateway"] == ["interlock_expired"]
    reply = twin.execute("place_bottle('P_1')", "palletizing_cell", identity=ident)
    assert not reply.accepted and reply.check == "interlock" and "a human must clear it" in reply.message
    assert any("stays engaged" in t for t in _log(twin))
    with pytest.raises(GatewayError):
        twin.gateway.clear("palletizing_cell", "arm_moving", "palletizing_operator", twin.now)
    twin.gateway.clear("palletizing_cell", "arm_moving", "shift_lead", twin.now)
    assert twin.gateway.locks == {}
    # ... and a release the plant reports releases it too
    assert twin.execute("home_arm()", "palletizing_cell", identity=ident).accepted
    assert ("palletizing_cell", "arm_moving") in twin.gateway.locks
    twin.run_for(20.0)
    assert ("palletizing_cell", "arm_moving") not in twin.gateway.locks


def test_emergency_stop_is_always_allowed(tmp_path):
    def edit(d):
        d["gateway"] = {"policy": {"low": "deny", "medium": "deny", "high": "deny"}}

    twin = Twin(load_plant(_edited(tmp_path, BOTTLING, edit)))
    assert twin.execute("pick_bottle('pick_point')", "palletizing_cell", identity=LOCAL).check == "policy"
    stop = next(f.name for f in twin.plant.modules["palletizing_cell"].functions if f.effect.type == "emergency_stop")
    assert twin.execute(f"{stop}()", "palletizing_cell", identity="palletizing_operator").accepted


def test_a_command_whose_audit_record_cannot_be_made_durable_is_refused(tmp_path):
    audit = AuditLog(tmp_path / "audit.jsonl")
    twin = Twin(load_plant(BOTTLING), audit=audit)
    assert twin.execute("stand_by()", "bottling_cell", identity="bottling_operator").accepted
    audit.close()  # the disk is gone, say
    reply = twin.execute("open_entry_stop()", "bottling_cell", identity="bottling_operator")
    assert not reply.accepted and reply.check == "audit" and "fail closed" in reply.message
    assert _calls(twin) == ["stand_by()"]


@pytest.mark.parametrize(
    "edit, message",
    [
        (
            lambda d: d.update(gateway={"identities": {"hmi": {"modules": ["paint_shop"]}}}),
            "unknown module 'paint_shop'",
        ),
        (lambda d: d.update(gateway={"identities": {"bottling_operator": {}}}), "also an agent's id"),
        (lambda d: d.update(gateway={"policy": {"extreme": "auto"}}), "extreme"),
        (lambda d: _fn(d, "bottling_cell", "open_entry_stop").update(risk="none"), "risk"),
        (
            lambda d: d["modules"]["palletizing_cell"]["interlocks"][0].update(until=["pallet_full", "no_progress"]),
            "trigger kind 'timeout'",
        ),
    ],
)
def test_a_broken_gateway_section_is_a_clear_load_error(tmp_path, edit, message):
    from shopfloor.plant.loader import PlantError

    with pytest.raises(PlantError, match=message):
        load_plant(_edited(tmp_path, BOTTLING, edit))


def test_an_episode_with_every_actuator_call_approved_completes_and_its_audit_verifies(tmp_path):
    """Every command of a whole order through the gateway, each medium-risk call approved by
    a scripted approver before the clock moves (the SOP teacher plays the operators)."""
    from services.twin_mujoco import load_scenario
    from shopfloor.gateway import approve_from
    from shopfloor.orchestration.episode import Episode
    from shopfloor.teacher import SopTeacher

    loaded = load_plant(BOTTLING)
    sc = load_scenario(ROOT / "plants" / "scenarios" / "bottling_default.yaml", plant=loaded.plant)
    example = next(ex for ex in loaded.plant.planning_examples if ex.order == sc.order)
    teacher = SopTeacher(loaded, plans={sc.order: [t.model_dump() for t in example.tasks]})
    asked = []

    def approver(a):
        asked.append(a.call)
        return True, ""

    run = tmp_path / "run"
    with Episode(
        loaded, lambda _m: teacher, scenario=sc, seed=0, record=False, run_dir=run,
        gateway_policy=approve_from("medium"), approver=approver,
    ) as ep:  # fmt: skip
        result = ep.run(max_sim_s=900)
    assert result.state == "completed", result.message
    assert asked and result.gateway["approvals"] == {"executed": len(asked)}
    assert verify(run / "audit.jsonl").ok
    kinds = [r["kind"] for r in read_records(run / "audit.jsonl")]
    assert kinds.count("approved") == len(asked) and "outcome" in kinds
    text = (run / "events.jsonl").read_text()
    assert "waits for approval" in text and "approved by local" in text


def test_a_humans_approvals_and_rejections_become_labelled_cases(tmp_path):
    """Approvals are training data: the approved calls as cases with the log the operator saw,
    the rejected ones apart, as negatives (shopfloor dataset approvals)."""
    from typer.testing import CliRunner

    from services.twin_mujoco import load_scenario
    from shopfloor.cli import app
    from shopfloor.dataset.model import read_dataset
    from shopfloor.orchestration.episode import Episode
    from shopfloor.teacher import SopTeacher

    def edit(d):
        _fn(d, "bottling_cell", "fill_bottle")["risk"] = "high"
        _fn(d, "bottling_cell", "open_entry_stop")["risk"] = "high"

    plant_file = _edited(tmp_path, BOTTLING, edit)
    loaded = load_plant(plant_file)
    sc = load_scenario(ROOT / "plants" / "scenarios" / "bottling_default.yaml", plant=loaded.plant)
    example = next(ex for ex in loaded.plant.planning_examples if ex.order == sc.order)
    teacher = SopTeacher(loaded, plans={sc.order: [t.model_dump() for t in example.tasks]})
    decided = []

    def approver(a):  # approves the fills, rejects the first entry and approves it when asked again
        ok = a.call.startswith("fill_bottle") or any(d[0] == a.call for d in decided)
        decided.append((a.call, ok))
        return ok, "" if ok else "not yet"

    run = tmp_path / "run"
    with Episode(loaded, lambda _m: teacher, scenario=sc, seed=0, record=False, run_dir=run, approver=approver) as ep:
        ep.run(max_sim_s=300)
    assert any(ok for _, ok in decided) and any(not ok for _, ok in decided)
    out = tmp_path / "cases"
    result = CliRunner().invoke(app, ["dataset", "approvals", str(run), "--plant", str(plant_file), "--out", str(out)])
    assert result.exit_code == 0, result.output
    _, approved = read_dataset(out / "approved")
    _, rejected = read_dataset(out / "rejected")
    approved_cases = [c for cs in approved.values() for c in cs]
    rejected_cases = [c for cs in rejected.values() for c in cs]
    assert [c.expected for c in approved_cases] == [call for call, ok in decided if ok]
    assert [c.expected for c in rejected_cases] == [call for call, ok in decided if not ok]
    assert all(c.tags["verdict"] == "approved" and c.point.new for c in approved_cases)
    assert all(c.tags["verdict"] == "rejected" and c.tags["why"] == "not yet" for c in rejected_cases)
    # the fill was asked when the bottle reached the fill stop: that is the case's newest event
    fill = next(c for c in approved_cases if c.expected.startswith("fill_bottle"))
    assert "fill stop" in fill.point.new[-1].text
