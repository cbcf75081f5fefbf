"""Rerun recordings: a short run written and read back, the bus recorder, viewing."""

from __future__ import annotations

import mujoco
import pytest

from shopfloor.bus import Keys, encode
from shopfloor.bus.payloads import ComponentState, Decision, EventBatch, Snapshot, WorkpieceState
from shopfloor.events import Event
from shopfloor.recording import (
    ERROR,
    INFO,
    WARN,
    RunRecorder,
    body_poses,
    build_recorder_service,
    event_level,
    moving_bodies,
    mujoco_scene,
    read_recording,
    rule_levels,
    twin_model,
    view_run,
    workpiece_rgb,
)
from shopfloor.recording import view as view_mod
from shopfloor.testing import wait_until

T0 = 12 * 3600.0

MJCF = """
<mujoco model="tiny">
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.8 0.8 0.8 1"/>
    <body name="table" pos="0 0 0.2">
      <geom name="top" type="box" size="0.3 0.3 0.02" rgba="0.6 0.4 0.2 1"/>
    </body>
    <body name="crate" pos="0.05 0 1.0">
      <freejoint/>
      <geom name="crate_box" type="box" size="0.05 0.05 0.05" rgba="1 0 0 1"/>
      <geom name="handle" type="capsule" size="0.01 0.04" pos="0 0 0.06" euler="0 90 0"/>
      <geom name="knob" type="cylinder" size="0.01 0.02" pos="0.06 0 0"/>
      <geom name="ball" type="sphere" size="0.02" pos="-0.06 0 0"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture
def tiny():
    model = mujoco.MjModel.from_xml_string(MJCF)
    return model, mujoco.MjData(model)


def _event(seq, dt, text, scope="Cell", rule=None, module="cell", source="System"):
    return Event(seq=seq, t=T0 + dt, scope=scope, source=source, text=text, rule=rule, module=module)


def _decision(agent, dt, call, valid=True, error=None, latency=0.4, seq=0):
    return Decision(
        agent=agent,
        model="local/test",
        prompt_digest="abc",
        answers_seq=seq,
        raw_output=f'{{"command": "{call}"}}',
        reason="the sensor saw a workpiece",
        call=call,
        valid=valid,
        error=error,
        executed=valid,
        latency_s=latency,
        t=T0 + dt,
    )


def test_mujoco_scene_lists_geoms_and_fixed_bodies(tiny):
    model, data = tiny
    geoms = {g.name: g for g in mujoco_scene(model)}
    assert {g.kind for g in geoms.values()} == {"plane", "box", "capsule", "cylinder", "sphere"}
    assert geoms["top"].body == "table" and geoms["top"].body_fixed
    assert geoms["top"].size == pytest.approx((0.3, 0.3, 0.02))
    assert geoms["top"].body_pos == pytest.approx((0, 0, 0.2))
    assert geoms["crate_box"].rgba == pytest.approx((1, 0, 0, 1)) and not geoms["crate_box"].body_fixed
    assert geoms["floor"].body_id == 0
    mujoco.mj_forward(model, data)
    poses = body_poses(model, data)
    assert set(poses) == {"table", "crate"}
    pos, quat = poses["crate"]
    assert pos == pytest.approx((0.05, 0, 1.0)) and quat == pytest.approx((1, 0, 0, 0))
    assert [model.body(b).name for b in moving_bodies(model)] == ["crate"]
    assert twin_model(model) == (model, None)
    holder = type("Twin", (), {"model": model, "data": data})()
    assert twin_model(holder) == (model, data)
    with pytest.raises(TypeError):
        twin_model(object())


def test_event_levels_are_generic(lab):
    assert event_level(_event(0, 0, "The sensor sees a carrier.")) == INFO
    assert event_level(_event(0, 0, "Conveyor run failed.")) == WARN
    assert event_level(_event(0, 0, "The workpiece is not verified.")) == WARN
    assert event_level(_event(0, 0, "No event for 60 s: timeout.")) == WARN
    assert event_level(_event(0, 0, "Emergency stop: all activity is halted.")) == ERROR
    assert event_level(_event(0, 0, "Exception in the controller.")) == ERROR
    levels = rule_levels(lab)
    assert levels and set(levels.values()) <= {WARN, ERROR}
    (mid, rid), level = next(((k, v) for k, v in levels.items() if k[0] is not None and v == ERROR))
    assert event_level(_event(0, 0, "Something happened.", rule=rid, module=mid), levels) == ERROR
    assert event_level(_event(0, 0, "Something happened.", rule=rid, module=mid)) == INFO


def test_a_short_run_is_recorded_and_read_back(tmp_path, tiny):
    model, data = tiny
    run_dir = tmp_path / "runs" / "20250101-120000"
    with RunRecorder(run_dir, "tiny", agents=["cell_op"], modules={"cell": "Cell"}, pose_rate_hz=10) as rec:
        rec.log_model(model)
        steps = 0
        while data.time < 1.0 - 1e-9:
            mujoco.mj_step(model, data)
            steps += 1
            rec.log_mujoco(T0 + data.time, model, data)
            if steps % 50 == 0:  # every 0.1 s: the sensor and the belt toggle
                on = steps % 100 == 0
                rec.log_component_state(
                    ComponentState(
                        t=T0 + data.time,
                        module="cell",
                        component="S1",
                        kind="proximity_sensor",
                        state={"occupied": on, "object": "workpiece" if on else None},
                    )
                )
                rec.log_component_state(
                    ComponentState(
                        t=T0 + data.time,
                        module="cell",
                        component="B1",
                        kind="conveyor",
                        state={"running": not on, "speed": 0.1},
                    )
                )
        rec.log_event(_event(0, 0.2, "S1 sees a workpiece.", rule="s1_on"))
        rec.log_event(_event(1, 0.5, "Cell calls function: belt_run('forward', 2).", source="Operator"))
        rec.log_event(_event(2, 0.8, "Belt run failed: the belt is blocked."))
        rec.log_event(_event(3, 0.9, "Order received.", scope="MES", module=None, source="Manager"))
        rec.log_decision(_decision("cell_op", 0.45, "belt_run('forward', 2)"))
        rec.log_decision(_decision("cell_op", 0.85, "belt_fly()", valid=False, error="unknown_function", seq=2))
        rec.log_workpieces(
            T0 + 0.5, [WorkpieceState(id="wp1", kind="workpiece", position=(0, 0, 0.25), data={"colour": "blue"})]
        )
        assert rec.flush()
    assert steps == 500
    assert rec.errors == [] and rec.stats["errors"] == 0

    path = run_dir / "run.rrd"
    assert path.is_file()
    c = read_recording(run_dir)
    assert {"sim_time", "wall_time"} <= c.timelines
    assert c.blueprints == 1
    views = {(kind, origin) for kind, _, origin in c.views}
    assert {
        ("3D", "world"),
        ("TextLog", "events"),
        ("TextLog", "agents"),
        ("TextLog", "agents/cell_op"),
        ("TimeSeries", "plant/cell"),
    } <= views
    # 3D: static geometry per body, the falling body's poses downsampled, the fixed one static.
    for entity in (
        "/world",
        "/world/world/planes",
        "/world/table/boxes",
        "/world/crate/boxes",
        "/world/crate/capsules",
        "/world/crate/cylinders",
        "/world/crate/spheres",
        "/world/workpieces/wp1",
        "/world/workpieces/wp1/shape",
    ):
        assert entity in c.entities, entity
    assert "/world/table" in c.static_entities
    crate = c.translations["/world/crate"]
    assert 5 <= len(crate) <= 12, len(crate)  # 500 steps at 10 Hz of sim time, plus the start pose
    times = [t for t, _ in crate]
    assert T0 <= min(times) and max(times) <= T0 + 1.0 + 1e-6 and times == sorted(times)
    first_z, last_z = crate[0][1][2], crate[-1][1][2]
    assert first_z == pytest.approx(1.0, abs=1e-3) and last_z < 0.5  # it fell onto the table
    # Events per scope, with levels.
    assert c.under("events") == {"/events/Cell", "/events/MES"}
    texts = {text: level for _, level, text in c.texts["/events/Cell"]}
    assert texts["[Cell][System][12:00:00] S1 sees a workpiece."] == INFO
    assert texts["[Cell][System][12:00:00] Belt run failed: the belt is blocked."] in (WARN, ERROR)
    assert any("Order received." in t for t in c.texts_at("events/MES"))
    assert {v["seq"] for v in c.values["/events/Cell"]} == {0, 1, 2}
    # Decisions on the agent's entity.
    decisions = c.texts["/agents/cell_op"]
    assert len(decisions) == 2
    by_text = {text: level for _, level, text in decisions}
    ok = next(t for t in by_text if t.startswith("belt_run('forward', 2)"))
    assert by_text[ok] == INFO and "valid" in ok and "0.40 s" in ok and "reason: the sensor saw" in ok
    bad = next(t for t in by_text if t.startswith("belt_fly()"))
    assert by_text[bad] == WARN and "unknown_function" in bad
    assert {v["valid"] for v in c.values["/agents/cell_op"]} == {True, False}
    assert c.scalars["/agents/cell_op/latency_s"]
    # Component states as scalars, only when they change.
    occupied = c.scalars["/plant/cell/S1/occupied"]
    assert sorted(v for _, v in occupied) == [0.0] * 5 + [1.0] * 5
    assert len(c.scalars["/plant/cell/B1/speed"]) == 1
    assert "/plant/cell/S1/object" in c.entities


def test_poses_only_for_moved_bodies_and_at_a_fixed_rate(tmp_path):
    with RunRecorder(tmp_path, "tiny", pose_rate_hz=5) as rec:
        for i in range(101):  # 100 Hz for 1 s
            t = T0 + i / 100
            rec.log_poses(t, {"still": ((1, 2, 3), (1, 0, 0, 0)), "mover": ((t - T0, 0, 0), (1, 0, 0, 0))})
    c = read_recording(tmp_path / "run.rrd")
    assert len(c.translations["/world/still"]) == 1
    mover = c.translations["/world/mover"]
    assert 5 <= len(mover) <= 7
    assert mover[-1][1][0] == pytest.approx(1.0)  # the last pending pose is written at stop


def test_workpieces_get_their_colour_and_are_cleared(tmp_path):
    assert workpiece_rgb({"colour": "Red"}) == workpiece_rgb({"description": "red plastic cylinder"})
    assert workpiece_rgb({}, "carrier") != workpiece_rgb({})
    with RunRecorder(tmp_path, "tiny") as rec:
        wp = WorkpieceState(id="wp1", kind="workpiece", position=(0, 0, 0), data={"colour": "black"})
        rec.log_snapshot(Snapshot(t=T0, components=[], workpieces=[wp]))
        rec.log_snapshot(Snapshot(t=T0 + 1, components=[], workpieces=[]))
    c = read_recording(tmp_path)
    assert "/world/workpieces/wp1/shape" in c.entities
    assert any("Clear" in comp for comp in c.components["/world/workpieces/wp1"])


def test_recorder_service_records_from_the_bus(zenoh_pair, tmp_path, lab):
    a, b = zenoh_pair
    keys = Keys("reclab")
    service = build_recorder_service(lab, a, keys, tmp_path / "run1")
    agent = next(iter(lab.plant.agents))
    scope = next(iter(lab.plant.modules.values())).name
    with service:
        pubs = [
            b.declare_publisher(k) for k in (keys.events, keys.decisions(agent), keys.state("m1", "c1"), keys.snapshot)
        ]
        try:
            for pub in pubs:
                wait_until(
                    lambda pub=pub: pub.matching_status.matching, timeout=10, message="the recorder to subscribe"
                )
            events = [
                _event(0, 1, "The sensor sees a workpiece.", scope=scope),
                _event(1, 2, "The arm reports a failure while picking.", scope=scope),
            ]
            pubs[0].put(encode(EventBatch(events=events)))
            pubs[1].put(encode(_decision(agent, 1.5, "no_action()")))
            pubs[2].put(
                encode(ComponentState(t=T0 + 2, module="m1", component="c1", kind="conveyor", state={"running": True}))
            )
            pubs[3].put(
                encode(
                    Snapshot(
                        t=T0 + 3,
                        components=[],
                        workpieces=[WorkpieceState(id="wp9", kind="carrier", position=(1, 0, 0))],
                    )
                )
            )
            pubs[2].put(b"not json")
            wait_until(
                lambda: (
                    service.stats["events"] == 2
                    and service.stats["decisions"] == 1
                    and service.stats["states"] == 1
                    and service.stats["snapshots"] == 1
                    and service.stats["malformed"] == 1
                ),
                timeout=10,
                message="the recorder to get everything",
            )
        finally:
            for pub in pubs:
                pub.undeclare()
    assert not service.recorder.running
    c = read_recording(tmp_path / "run1" / "run.rrd")
    texts = c.texts_at("events")
    assert any("The sensor sees a workpiece." in t for t in texts)
    assert any(level == WARN and "failure" in text for e in c.under("events") for _, level, text in c.texts[e])
    assert any(text.startswith("no_action()") for _, _, text in c.texts[f"/agents/{agent}"])
    assert c.scalars["/plant/m1/c1/running"] == [(pytest.approx(T0 + 2), 1.0)]
    assert "/world/workpieces/wp9/shape" in c.entities
    assert service.errors == []


def test_view_run_without_a_display_says_how(tmp_path, monkeypatch):
    with RunRecorder(tmp_path, "tiny") as rec:
        rec.log_event(_event(0, 0, "hello"))
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(view_mod.sys, "platform", "linux")
    msg = view_run(tmp_path)
    assert "rerun " in msg and "run.rrd" in msg and "display" in msg
    with pytest.raises(FileNotFoundError):
        view_run(tmp_path / "missing")


def test_view_run_opens_the_viewer_where_there_is_a_display(tmp_path, monkeypatch):
    with RunRecorder(tmp_path, "tiny") as rec:
        rec.log_event(_event(0, 0, "hello"))
    started = []
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.setattr(view_mod, "viewer_executable", lambda: "/opt/rerun")
    monkeypatch.setattr(view_mod.subprocess, "Popen", lambda args, **kw: started.append(args))
    msg = view_run(tmp_path / "run.rrd")
    assert started == [["/opt/rerun", str(tmp_path / "run.rrd")]]
    assert msg.startswith("Opened")


def test_two_parts_of_one_run_share_the_recording_id(tmp_path):
    with RunRecorder(tmp_path, "tiny") as main, RunRecorder(tmp_path / "twin.rrd", "tiny", blueprint=False) as part:
        main.log_event(_event(0, 0, "from the main recorder"))
        part.log_poses(T0, {"b": ((0, 0, 0), (1, 0, 0, 0))})
    a, b = read_recording(tmp_path / "run.rrd"), read_recording(tmp_path / "twin.rrd")
    assert a.recording_id == b.recording_id and b.blueprints == 0
    assert view_mod.run_recordings(tmp_path)[0].name == "run.rrd"


def test_the_twin_can_be_recorded_when_it_builds(tmp_path, lab):
    """Optional: the MuJoCo twin (services/twin_mujoco) is worked on in parallel."""
    try:
        from services.twin_mujoco.core import Twin

        twin = Twin(lab)
        twin_model(twin)
    except Exception as exc:  # noqa: BLE001 - its API is not final
        pytest.skip(f"the twin does not build here: {exc!r}")
    with RunRecorder(tmp_path, lab.plant.plant.name) as rec:
        rec.log_model(twin)
        for _ in range(5):
            twin.step()
            rec.log_twin(twin)
    assert rec.errors == []
    c = read_recording(tmp_path)
    assert len(c.under("world")) > 3 and c.static_entities
