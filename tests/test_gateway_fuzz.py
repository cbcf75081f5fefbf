"""No hostile input reaches the actuator: a seeded campaign and arbitrary text (hypothesis)."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from services.twin_mujoco import Twin
from shopfloor.calls import CallError, parse_and_bind
from shopfloor.testing.gateway_fuzz import run_campaign


def test_a_seeded_campaign_executes_no_bad_input_and_every_good_one(lab):
    report = run_campaign(lab, 1500, seed=3)
    assert report.executed_bad == 0, report.bad_executed_examples
    assert report.good > 0 and report.executed_good == report.good
    for cat in ("bad_enum", "out_of_range", "not_a_call", "scope", "during_interlock", "denied", "approval_replayed"):
        assert report.categories[cat] > 0, cat
    assert {"form", "scope", "interlock", "policy", "approval"} <= set(report.refused_by)


_CALLS = st.one_of(
    st.text(max_size=200),
    st.builds(
        lambda name, args: f"{name}({args})",
        st.sampled_from(["conveyor_1_run", "release_holder_H1", "alert_to_supervisor", "robot_arm_pick", "x"]),
        st.text(alphabet="'\"0123456789., -_abcdefghijklmnopqrstuvwxyz()[]{}=*", max_size=60),
    ),
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(call=_CALLS, sender=st.sampled_from(["storage_operator", "rogue", "cnc_operator", ""]))
def test_arbitrary_text_runs_only_as_a_valid_call_from_the_modules_operator(lab, call, sender):
    twin = _TWIN.setdefault("t", Twin(lab))
    n = len(twin.history)
    reply = twin.execute(call, "storage_station", f"h-{n}", sender, identity=sender or "anonymous")
    ran = [o for o in twin.history[n:] if o.type == "call"]
    if ran:
        assert reply.accepted and sender == "storage_operator"
        try:
            parse_and_bind(call, lab.plant.modules["storage_station"].function_map)
        except CallError as exc:  # pragma: no cover - the failure this test exists for
            raise AssertionError(f"{call!r} ran although it does not bind: {exc}") from exc


_TWIN: dict = {}
