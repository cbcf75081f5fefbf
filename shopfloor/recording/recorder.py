"""One Rerun recording per run, written by one logger thread.

Rerun's time is thread-local, so every write happens on the recorder's own thread: the
public ``log_*`` methods are thread-safe and only enqueue (with the wall-clock time of
the call). The thread owns a dedicated :class:`rerun.RecordingStream` saved to a file
(never the global recording).

Entities:

- ``world`` (Z up), ``world/<body>`` (``Transform3D`` over time, only when the body
  moved), ``world/<body>/<shape>`` (static geometry), ``world/workpieces/<id>``.
- ``events/<scope>``: the event log as ``TextLog`` with a level (faults WARN/ERROR).
- ``agents/<agent>``: every decision (call, reason, validation, latency) as ``TextLog``
  plus ``AnyValues``; ``agents/<agent>/latency_s`` as a scalar.
- ``plant/<module>/<component>/<field>``: component states (bool/number → ``Scalars``,
  other values → ``TextLog`` at DEBUG), logged when they change.

Timelines: ``sim_time`` (simulated seconds since midnight, the primary one) and
``wall_time``. Poses are downsampled to ``pose_rate_hz`` of simulated time.

Several processes can write parts of one run: recorders given the same run directory
share a recording id, so ``rerun runs/<ts>/*.rrd`` shows them as one recording.
"""
from __future__ import annotations

import atexit
import logging
import math
import queue
import threading
import time
import uuid
from collections import Counter
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from shopfloor.events import Event
from shopfloor.recording.levels import INFO, WARN, event_level
from shopfloor.recording.scene import Pose, SceneGeom

log = logging.getLogger("shopfloor.recording")

RRD_FILE = "run.rrd"
SIM_TIME = "sim_time"
WALL_TIME = "wall_time"

_STOP = object()
_MAX_TEXT = 4000

# Generic colour words → RGB, for workpieces whose data names a colour.
COLOURS: dict[str, tuple[int, int, int]] = {
    "red": (210, 40, 40), "green": (40, 170, 60), "blue": (40, 80, 210), "white": (240, 240, 240),
    "black": (30, 30, 30), "yellow": (235, 205, 40), "orange": (240, 140, 30), "grey": (140, 140, 140),
    "gray": (140, 140, 140), "silver": (190, 190, 200), "purple": (130, 60, 170), "violet": (140, 80, 200),
    "pink": (240, 140, 180), "brown": (130, 80, 40), "cyan": (40, 200, 210), "magenta": (210, 40, 190),
    "gold": (212, 175, 55), "beige": (225, 210, 170), "transparent": (200, 220, 235),
}
_CARRIER_RGB = (90, 90, 100)
_WORKPIECE_RGB = (200, 200, 200)


def recording_path(path: str | Path) -> Path:
    """The ``.rrd`` file for ``path``: itself if it names a file, else ``<dir>/run.rrd``."""
    p = Path(path)
    if p.suffix == ".rrd":
        return p
    return p / RRD_FILE


def run_recording_id(run_dir: str | Path) -> uuid.UUID:
    """The recording id every part of the run in ``run_dir`` shares."""
    return uuid.uuid5(uuid.NAMESPACE_URL, f"shopfloor-run:{Path(run_dir).resolve()}")


def workpiece_rgb(data: Mapping[str, Any], kind: str = "workpiece") -> tuple[int, int, int]:
    """The colour of a workpiece from its data (``colour``/``color``, else a colour word of
    its ``description``), or a neutral default."""
    for key in ("colour", "color"):
        value = data.get(key)
        if isinstance(value, str) and value.strip().lower() in COLOURS:
            return COLOURS[value.strip().lower()]
        if isinstance(value, (list, tuple)) and len(value) >= 3:
            vals = [float(x) for x in value[:3]]
            return tuple(int(round(v * 255)) if max(vals) <= 1.0 else int(v) for v in vals)  # type: ignore[return-value]
    for key in ("colour", "color", "description"):
        value = data.get(key)
        if isinstance(value, str):
            for word in value.lower().replace(",", " ").split():
                if word in COLOURS:
                    return COLOURS[word]
    return _CARRIER_RGB if kind == "carrier" else _WORKPIECE_RGB


def _rgba8(rgba: Iterable[float]) -> list[int]:
    return [max(0, min(255, int(round(float(c) * 255)))) for c in rgba]


def _xyzw(q: Iterable[float]) -> list[float]:
    w, x, y, z = (float(v) for v in q)
    return [x, y, z, w]


def _rotate(q: Iterable[float], v: Iterable[float]) -> np.ndarray:
    """Rotate vector ``v`` by the unit quaternion ``q`` (w, x, y, z)."""
    w, x, y, z = (float(c) for c in q)
    u = np.array([x, y, z])
    v = np.asarray(list(v), dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def _quat_angle(a: Iterable[float], b: Iterable[float]) -> float:
    d = abs(sum(float(x) * float(y) for x, y in zip(a, b)))
    return 2.0 * math.acos(min(1.0, d))


def _short(text: Any, limit: int = _MAX_TEXT) -> str:
    s = str(text)
    return s if len(s) <= limit else s[: limit - 1] + "…"


def default_blueprint(agents: Iterable[str] = (), modules: Mapping[str, str] | None = None):
    """3D view, state plots per module, the event log and each agent's decisions."""
    import rerun as rr
    import rerun.blueprint as rrb

    esc = rr.escape_entity_path_part
    modules = dict(modules or {})
    plots = [rrb.TimeSeriesView(origin=f"plant/{esc(mid)}", name=name or mid) for mid, name in modules.items()]
    if not plots:
        plots = [rrb.TimeSeriesView(origin="plant", name="Component states")]
    decisions = [rrb.TextLogView(origin="agents", name="All decisions")]
    decisions += [rrb.TextLogView(origin=f"agents/{esc(a)}", name=a) for a in agents]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(origin="world", name="Plant"),
                rrb.Tabs(*plots, name="States"),
                row_shares=[3, 2],
            ),
            rrb.Vertical(
                rrb.TextLogView(origin="events", name="Event log"),
                rrb.Tabs(*decisions, name="Decisions"),
                row_shares=[1, 1],
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=SIM_TIME),
        collapse_panels=False,
    )


class RunRecorder:
    """Writes one run's recording from a single logger thread (see the module docstring).

    ``path``: the ``.rrd`` file, or the run directory (then ``<dir>/run.rrd``).
    ``agents``/``modules`` (id → display name) shape the default blueprint;
    ``rule_levels`` (from :func:`shopfloor.recording.levels.rule_levels`) lets fault and
    failure rules set the event level. ``pose_rate_hz`` caps pose samples per simulated
    second; a body is logged only when it moved by ``pos_eps`` metres or ``angle_eps``
    radians since its last logged pose. ``blueprint=False`` writes no blueprint (for a
    second part of the same run).
    """

    def __init__(self, path: str | Path, plant_name: str, *, agents: Iterable[str] = (),
                 modules: Mapping[str, str] | None = None,
                 rule_levels: dict[tuple[str | None, str], str] | None = None,
                 pose_rate_hz: float = 10.0, pos_eps: float = 1e-4, angle_eps: float = 1e-3,
                 recording_id: str | uuid.UUID | None = None, application_id: str | None = None,
                 blueprint: bool | Any = True, queue_size: int = 100_000,
                 flush_tick_s: float = 5.0, flush_bytes: int = 8 * 1024 * 1024,
                 column_chunk_s: float = 30.0) -> None:
        if pose_rate_hz <= 0:
            raise ValueError("pose_rate_hz must be positive")
        self.path = recording_path(path)
        self.plant_name = plant_name
        self.agents = list(agents)
        self.modules = dict(modules or {})
        self.rule_levels = rule_levels or {}
        self.pose_rate_hz = float(pose_rate_hz)
        self.pos_eps = float(pos_eps)
        self.angle_eps = float(angle_eps)
        self.recording_id = str(recording_id or run_recording_id(self.path.parent))
        self.application_id = application_id or f"shopfloor-{plant_name}"
        self.blueprint = blueprint
        self.flush_tick_s = float(flush_tick_s)
        self.flush_bytes = int(flush_bytes)
        self.column_chunk_s = float(column_chunk_s)
        self.stats: Counter[str] = Counter()
        self.errors: list[str] = []
        self._queue: queue.Queue = queue.Queue(maxsize=queue_size)
        self._thread: threading.Thread | None = None
        self._opened = threading.Event()
        self._open_error: BaseException | None = None
        self._running = False
        self._lock = threading.Lock()
        # Pose downsampling (caller side, under _pose_lock): last accepted slot, pending merge.
        self._pose_lock = threading.Lock()
        self._pose_slot: int | None = None
        self._pending_poses: tuple[float, float, dict[str, Pose]] | None = None
        self._moving_cache: dict[int, list[int]] = {}
        # Writer-thread state.
        self._rec = None
        self._sim_t: float | None = None
        self._wall = time.time()
        self._last_pose: dict[str, Pose] = {}
        # Poses and component states are buffered per entity and written as one column
        # chunk per `column_chunk_s` of simulated time: the per-chunk overhead would
        # otherwise dominate a long run's file (many entities, few rows each).
        self._cols: dict[tuple[str, str], tuple[list, list, list]] = {}
        self._cols_t0: float | None = None
        self._cols_wall0 = 0.0
        self._cols_rows = 0
        self._fixed: set[str] = set()
        self._deferred_poses: dict[str, Pose] = {}
        self._last_state: dict[tuple[str, ...], Any] = {}
        self._series_styled: set[tuple[str, ...]] = set()
        self._workpieces: dict[str, tuple[Any, ...]] = {}
        self._workpiece_pos: dict[str, tuple[float, float, float]] = {}

    # --- lifecycle ------------------------------------------------------------------
    def start(self) -> "RunRecorder":
        if self._running:
            return self
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._opened.clear()
        self._open_error = None
        self._thread = threading.Thread(target=self._run, name=f"recorder-{self.plant_name}", daemon=True)
        self._running = True
        self._thread.start()
        self._opened.wait(timeout=30)
        if self._open_error is not None:
            self._running = False
            self._thread.join(timeout=5)
            raise RuntimeError(f"cannot write the recording {self.path}: {self._open_error}") from self._open_error
        atexit.register(self.stop)  # a process that forgets stop() still gets a complete file
        return self

    def stop(self, timeout: float = 60.0) -> None:
        """Write what is queued (the last pending poses included), close the file."""
        if not self._running:
            return
        atexit.unregister(self.stop)
        with self._pose_lock:
            pending, self._pending_poses = self._pending_poses, None
        if pending is not None:
            self._put(("poses", pending[1], (pending[0], pending[2])))
        self._running = False
        self._queue.put(_STOP)
        if self._thread is not None:
            self._thread.join(timeout=timeout)
            if self._thread.is_alive():
                log.error("recorder thread did not finish within %ss; %s may be incomplete", timeout, self.path)
            self._thread = None

    def flush(self, timeout: float = 30.0) -> bool:
        """Wait until everything enqueued so far is written to the file."""
        if not self._running:
            return True
        done = threading.Event()
        self._put(("flush", time.time(), done))
        return done.wait(timeout)

    @property
    def running(self) -> bool:
        return self._running

    def __enter__(self) -> "RunRecorder":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # --- thread-safe inputs -----------------------------------------------------------
    def log_event(self, event: Event) -> None:
        self._put(("event", time.time(), event))

    def log_events(self, events: Iterable[Event]) -> None:
        wall = time.time()
        for e in events:
            self._put(("event", wall, e))

    def log_decision(self, decision: Any) -> None:
        """A :class:`shopfloor.bus.payloads.Decision` (or any object with its fields)."""
        self._put(("decision", time.time(), decision))

    def log_component_state(self, state: Any) -> None:
        """A :class:`shopfloor.bus.payloads.ComponentState`: numbers and bools become scalars."""
        self._put(("state", time.time(), state))

    def log_workpieces(self, t: float, workpieces: Iterable[Any]) -> None:
        """The workpieces present at ``t`` (:class:`WorkpieceState`); missing ones are cleared."""
        self._put(("workpieces", time.time(), (float(t), list(workpieces))))

    def log_snapshot(self, snapshot: Any) -> None:
        """A :class:`shopfloor.bus.payloads.Snapshot`: its component states and workpieces."""
        for cs in snapshot.components:
            self.log_component_state(cs)
        self.log_workpieces(snapshot.t, snapshot.workpieces)

    def log_poses(self, t: float, poses: Mapping[str, Pose]) -> None:
        """Body poses ``{name: ((x, y, z), (w, x, y, z))}`` at simulated time ``t``.

        Calls faster than ``pose_rate_hz`` (of simulated time) are merged into the next
        accepted sample; the writer then logs only the bodies that moved.
        """
        t = float(t)
        copied = {name: ((float(p[0]), float(p[1]), float(p[2])),
                         (float(q[0]), float(q[1]), float(q[2]), float(q[3])))
                  for name, (p, q) in poses.items()}
        slot = math.floor(t * self.pose_rate_hz + 1e-9)
        with self._pose_lock:
            if self._pose_slot is not None and self._pose_slot - 1 <= slot <= self._pose_slot:
                prev = self._pending_poses[2] if self._pending_poses else {}
                prev.update(copied)
                self._pending_poses = (t, time.time(), prev)
                self.stats["poses_merged"] += 1
                return
            # A new slot (or time went back: a new episode): accept.
            if self._pending_poses is not None:
                merged = self._pending_poses[2]
                merged.update(copied)
                copied = merged
                self._pending_poses = None
            self._pose_slot = slot
        self._put(("poses", time.time(), (t, copied)))

    def log_mujoco(self, t: float, model: Any, data: Any) -> None:
        """The poses of ``model``'s moving bodies in ``data`` at simulated time ``t``."""
        from shopfloor.recording.scene import body_poses, moving_bodies

        ids = self._moving_cache.get(id(model))
        if ids is None:
            ids = self._moving_cache[id(model)] = moving_bodies(model)
        self.log_poses(t, body_poses(model, data, bodies=ids))

    def log_twin(self, twin: Any, t: float | None = None) -> None:
        """The body poses of a twin-like object holding an ``mjModel``/``mjData`` (see
        :func:`shopfloor.recording.scene.twin_model`) at ``t`` or its ``now`` (simulated
        seconds since midnight). Log its geometry once with :meth:`log_model` (``twin``)."""
        from shopfloor.recording.scene import twin_model

        model, data = twin_model(twin)
        if data is None:
            raise TypeError(f"{type(twin).__name__} holds no mujoco.MjData")
        if t is None:
            t = getattr(twin, "now", None)
            if t is None:
                raise TypeError(f"{type(twin).__name__} has no simulated time `now`; pass t")
        self.log_mujoco(float(t), model, data)

    def log_model(self, model: Any, t: float | None = None) -> None:
        """Static geometry: a list of :class:`SceneGeom`, an ``mjModel``, or a twin holding one.

        Bodies welded to the world get a static pose; the others start at their
        reference pose (at ``t``, or the first simulated time seen) until poses come.
        """
        if isinstance(model, (list, tuple)) and all(isinstance(g, SceneGeom) for g in model):
            geoms = list(model)
        else:
            from shopfloor.recording.scene import mujoco_scene, twin_model

            mj_model, _ = twin_model(model)
            geoms = mujoco_scene(mj_model)
        self._put(("model", time.time(), (t, geoms)))

    def log_text(self, entity: str | list[str], text: str, level: str = INFO, t: float | None = None) -> None:
        """Any further note (``entity`` as a path string or a list of unescaped parts)."""
        self._put(("text", time.time(), (entity, text, level, t)))

    def _put(self, item: tuple) -> None:
        if not self._running and item[0] != "flush":
            self.stats["dropped_not_running"] += 1
            return
        try:
            self._queue.put_nowait(item)
            return
        except queue.Full:
            self.stats["backpressure"] += 1
        while self._running and self._thread is not None and self._thread.is_alive():
            try:
                self._queue.put(item, timeout=0.5)
                return
            except queue.Full:
                continue
        self.stats["dropped"] += 1

    # --- the logger thread -------------------------------------------------------------
    def _run(self) -> None:
        import rerun as rr

        try:
            # Bigger chunks than Rerun's default (200 ms): each body's poses of ~10 s go into
            # one chunk, which keeps a long run's file small.
            batcher = rr.ChunkBatcherConfig(flush_tick=self.flush_tick_s, flush_num_bytes=self.flush_bytes)
            rec = rr.RecordingStream(application_id=self.application_id, recording_id=self.recording_id,
                                     batcher_config=batcher)
            bp = None
            if self.blueprint is True:
                bp = default_blueprint(self.agents, self.modules)
            elif self.blueprint not in (False, None):
                bp = self.blueprint
            rec.save(self.path, default_blueprint=bp)
            rec.set_log_time_enabled(False)
            rec.set_log_tick_enabled(False)
            rec.send_recording_name(f"{self.plant_name} {self.path.parent.name}")
            rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            self._rec = rec
        except BaseException as exc:  # noqa: BLE001 - reported by start()
            self._open_error = exc
            self._opened.set()
            return
        self._opened.set()
        handlers = {"event": self._w_event, "decision": self._w_decision, "state": self._w_state,
                    "poses": self._w_poses, "model": self._w_model, "workpieces": self._w_workpieces,
                    "text": self._w_text}
        try:
            while True:
                item = self._queue.get()
                if item is _STOP:
                    break
                kind, wall, payload = item
                if kind == "flush":
                    try:
                        self._flush_columns()
                        rec.flush(timeout_sec=30)
                    finally:
                        payload.set()
                    continue
                try:
                    handlers[kind](wall, payload)
                    self.stats[kind] += 1
                except Exception as exc:  # noqa: BLE001 - one bad item must not end the recording
                    msg = f"recorder: cannot log {kind}: {exc!r}"
                    log.warning(msg)
                    self.stats["errors"] += 1
                    with self._lock:
                        if len(self.errors) < 100:
                            self.errors.append(msg)
        finally:
            try:
                self._flush_columns()
                rec.flush(timeout_sec=60)
            except Exception as exc:  # noqa: BLE001
                log.warning("recorder: flush failed: %s", exc)
            rec.disconnect()
            self._rec = None
            # Anyone waiting on a flush after stop is released.
            while True:
                try:
                    item = self._queue.get_nowait()
                except queue.Empty:
                    break
                if isinstance(item, tuple) and item[0] == "flush":
                    item[2].set()

    def _at(self, t: float | None, wall: float) -> None:
        """Set both timelines for the next writes (this thread only)."""
        rec = self._rec
        if t is not None:
            t = float(t)
            self._sim_t = t
        if self._sim_t is not None:
            rec.set_time(SIM_TIME, duration=self._sim_t)
        else:
            rec.disable_timeline(SIM_TIME)
        rec.set_time(WALL_TIME, timestamp=wall)
        self._wall = wall
        if self._deferred_poses and self._sim_t is not None:
            deferred, self._deferred_poses = self._deferred_poses, {}
            self._write_poses(deferred)

    # events ----------------------------------------------------------------------------
    def _w_event(self, wall: float, e: Event) -> None:
        import rerun as rr

        self._at(e.t, wall)
        level = event_level(e, self.rule_levels)
        extra = {"seq": e.seq, "source": e.source, "plant_level": e.level}
        if e.rule:
            extra["rule"] = e.rule
        if e.module:
            extra["module"] = e.module
        self._rec.log(["events", e.scope or "unscoped"], rr.TextLog(_short(e.line()), level=level),
                      rr.AnyValues(**extra))

    # decisions -------------------------------------------------------------------------
    def _w_decision(self, wall: float, d: Any) -> None:
        import rerun as rr

        self._at(getattr(d, "t", None), wall)
        valid = bool(getattr(d, "valid", False))
        executed = bool(getattr(d, "executed", False))
        call = getattr(d, "call", None)
        error = getattr(d, "error", None)
        reason = getattr(d, "reason", None)
        latency = float(getattr(d, "latency_s", 0.0) or 0.0)
        blocked_by = getattr(d, "blocked_by", None)
        refused = getattr(d, "refused", None)
        blocked = {None: "", "task": "BLOCKED by the task check"}.get(blocked_by, f"BLOCKED by interlock {blocked_by}")
        status = (blocked or ("valid after a task check refusal" if refused else "valid")) if valid else (
            f"INVALID ({error})" if error else "INVALID")
        text = (f"{call or '(no call)'}  [{status}, {'executed' if executed else 'not executed'}, "
                f"{latency:.2f} s, answers #{getattr(d, 'answers_seq', '?')}]")
        if reason:
            text += f"  reason: {reason}"
        level = INFO if valid and not blocked_by and not refused else WARN
        values: dict[str, Any] = {"valid": valid, "executed": executed, "latency_s": latency,
                                  "answers_seq": int(getattr(d, "answers_seq", -1)),
                                  "model": str(getattr(d, "model", "")),
                                  "raw_output": _short(getattr(d, "raw_output", ""), 2000)}
        for key in ("call", "reason", "error", "blocked_by", "refused", "prompt_digest"):
            v = getattr(d, key, None)
            if v is not None:
                values[key] = _short(v, 2000)
        for key in ("prompt_tokens", "completion_tokens"):
            v = getattr(d, key, None)
            if v is not None:
                values[key] = int(v)
        agent = str(getattr(d, "agent", "agent"))
        self._rec.log(["agents", agent], rr.TextLog(_short(text), level=level), rr.AnyValues(**values))
        self._rec.log(["agents", agent, "latency_s"], rr.Scalars(latency))

    # component states ------------------------------------------------------------------
    def _w_state(self, wall: float, cs: Any) -> None:
        import rerun as rr

        self._at(cs.t, wall)
        for path, value in _flatten(cs.state):
            key = (cs.module, cs.component, *path)
            if key in self._last_state and self._last_state[key] == value:
                continue
            self._last_state[key] = value
            entity = ["plant", *key]
            if isinstance(value, bool) or (isinstance(value, (int, float)) and math.isfinite(value)):
                if key not in self._series_styled:
                    self._series_styled.add(key)
                    self._rec.log(entity, rr.SeriesLines(
                        names=[".".join(path)],
                        interpolation_mode=rr.components.InterpolationMode.StepAfter), static=True)
                self._column(tuple(entity), "scalar", float(value))
            else:
                self._column(tuple(entity), "text", (_short(f"{'.'.join(path)} = {value}", 500), "DEBUG"))

    # 3D --------------------------------------------------------------------------------
    def _w_model(self, wall: float, payload: tuple[float | None, list[SceneGeom]]) -> None:
        import rerun as rr

        t, geoms = payload
        self._at(t, wall)
        rec = self._rec
        by_body: dict[str, list[SceneGeom]] = {}
        for g in geoms:
            by_body.setdefault(g.body, []).append(g)
        initial: dict[str, Pose] = {}
        for body, gs in by_body.items():
            first = gs[0]
            if first.body_id != 0:
                if first.body_fixed:
                    self._fixed.add(body)
                    rec.log(["world", body], rr.Transform3D(translation=list(first.body_pos),
                                                            quaternion=rr.Quaternion(xyzw=_xyzw(first.body_quat))),
                            static=True)
                elif body not in self._last_pose:
                    initial[body] = (first.body_pos, first.body_quat)
            for kind, archetype in _archetypes(gs):
                rec.log(["world", body, kind], archetype, static=True)
        if initial:
            if self._sim_t is None:
                self._deferred_poses.update(initial)
            else:
                self._write_poses(initial)

    def _w_poses(self, wall: float, payload: tuple[float, dict[str, Pose]]) -> None:
        t, poses = payload
        self._at(t, wall)
        self._write_poses(poses)

    def _write_poses(self, poses: Mapping[str, Pose]) -> None:
        t = self._sim_t
        if t is None:
            self._deferred_poses.update(poses)
            return
        for name, (pos, quat) in poses.items():
            if name in self._fixed:
                continue
            last = self._last_pose.get(name)
            if last is not None:
                dp = math.dist(last[0], pos)
                if dp < self.pos_eps and _quat_angle(last[1], quat) < self.angle_eps:
                    continue
            self._last_pose[name] = (pos, quat)
            self._column(("world", name), "transform", (pos, _xyzw(quat)))
            self.stats["transforms"] += 1

    def _column(self, parts: tuple[str, ...], kind: str, value: Any) -> None:
        """Buffer one row of ``kind`` (transform, scalar, text) for ``parts`` at the current times."""
        t = self._sim_t
        if self._cols_t0 is not None and (t is None or t < self._cols_t0 - self.column_chunk_s  # a new episode
                                          or t - self._cols_t0 >= self.column_chunk_s
                                          or self._wall - self._cols_wall0 >= 2 * self.column_chunk_s
                                          or self._cols_rows >= 200_000):
            self._flush_columns()
        if t is None:  # no simulated time yet: write it at once, on the wall-clock timeline only
            self._cols[(_entity(parts), kind)] = ([None], [self._wall], [value])
            self._flush_columns()
            return
        buf = self._cols.get((_entity(parts), kind))
        if buf is None:
            buf = self._cols[(_entity(parts), kind)] = ([], [], [])
        buf[0].append(t)
        buf[1].append(self._wall)
        buf[2].append(value)
        self._cols_rows += 1
        if self._cols_t0 is None:
            self._cols_t0, self._cols_wall0 = t, self._wall

    def _flush_columns(self) -> None:
        import rerun as rr

        rec = self._rec
        for (entity, kind), (ts, walls, values) in self._cols.items():
            indexes = [rr.TimeColumn(WALL_TIME, timestamp=np.asarray(walls, dtype=np.float64))]
            if ts[0] is not None:
                indexes.insert(0, rr.TimeColumn(SIM_TIME, duration=np.asarray(ts, dtype=np.float64)))
            if kind == "transform":
                columns = rr.Transform3D.columns(translation=np.asarray([v[0] for v in values], dtype=np.float32),
                                                 quaternion=np.asarray([v[1] for v in values], dtype=np.float32))
            elif kind == "scalar":
                columns = rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64))
            else:
                columns = rr.TextLog.columns(text=[v[0] for v in values], level=[v[1] for v in values])
            rec.send_columns(entity, indexes=indexes, columns=columns)
        self._cols.clear()
        self._cols_t0 = None
        self._cols_rows = 0

    def _w_workpieces(self, wall: float, payload: tuple[float, list[Any]]) -> None:
        import rerun as rr

        t, items = payload
        self._at(t, wall)
        rec = self._rec
        seen = set()
        for wp in items:
            wid = str(wp.id)
            seen.add(wid)
            data = dict(getattr(wp, "data", {}) or {})
            kind = getattr(wp, "kind", "workpiece")
            rgb = workpiece_rgb(data, kind)
            shape = str(data.get("shape", "cylinder" if kind == "workpiece" else "box")).lower()
            look = (kind, rgb, shape)
            entity = ["world", "workpieces", wid]
            if self._workpieces.get(wid) != look:
                self._workpieces[wid] = look
                rec.log([*entity, "shape"], _workpiece_archetype(kind, shape, rgb, wid))
            pos = tuple(float(v) for v in wp.position)
            last = self._workpiece_pos.get(wid)
            if last is None or math.dist(last, pos) >= self.pos_eps:
                self._workpiece_pos[wid] = pos  # type: ignore[assignment]
                rec.log(entity, rr.Transform3D(translation=list(pos)))
        for wid in [w for w in self._workpieces if w not in seen]:
            rec.log(["world", "workpieces", wid], rr.Clear(recursive=True))
            del self._workpieces[wid]
            self._workpiece_pos.pop(wid, None)

    def _w_text(self, wall: float, payload: tuple) -> None:
        import rerun as rr

        entity, text, level, t = payload
        self._at(t, wall)
        self._rec.log(entity, rr.TextLog(_short(text), level=level))


def _entity(parts: Iterable[str]) -> str:
    import rerun as rr

    return "/".join(rr.escape_entity_path_part(str(p)) for p in parts)


def _flatten(state: Mapping[str, Any], prefix: tuple[str, ...] = (), depth: int = 0):
    for k, v in state.items():
        path = (*prefix, str(k))
        if isinstance(v, Mapping) and depth < 2:
            yield from _flatten(v, path, depth + 1)
        elif isinstance(v, (list, tuple)) and len(v) <= 4 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in v) and v:
            for i, x in enumerate(v):
                yield (*path, str(i)), x
        else:
            yield path, v


def _workpiece_archetype(kind: str, shape: str, rgb: tuple[int, int, int], label: str):
    import rerun as rr

    solid = rr.components.FillMode.Solid
    colour = [*rgb, 255]
    if kind == "carrier":
        return rr.Boxes3D(half_sizes=[[0.04, 0.04, 0.01]], centers=[[0, 0, 0.01]], colors=[colour],
                          fill_mode=solid, labels=[label], show_labels=False)
    if shape in ("box", "cube"):
        return rr.Boxes3D(half_sizes=[[0.02, 0.02, 0.02]], centers=[[0, 0, 0.02]], colors=[colour],
                          fill_mode=solid, labels=[label], show_labels=False)
    return rr.Cylinders3D(lengths=[0.03], radii=[0.02], centers=[[0, 0, 0.015]], colors=[colour],
                          fill_mode=solid, labels=[label], show_labels=False)


def _archetypes(geoms: list[SceneGeom]):
    """(child entity name, archetype) for one body's geoms, batched by shape."""
    import rerun as rr

    solid = rr.components.FillMode.Solid
    groups: dict[str, list[SceneGeom]] = {}
    for g in geoms:
        groups.setdefault(g.kind, []).append(g)
    for kind, gs in groups.items():
        colors = [_rgba8(g.rgba) for g in gs]
        quats = [rr.Quaternion(xyzw=_xyzw(g.quat)) for g in gs]
        labels = [g.name for g in gs]
        if kind == "box":
            yield "boxes", rr.Boxes3D(half_sizes=[g.size for g in gs], centers=[g.pos for g in gs],
                                      quaternions=quats, colors=colors, fill_mode=solid, labels=labels,
                                      show_labels=False)
        elif kind == "plane":
            half = [(g.size[0] or 5.0, g.size[1] or 5.0, 0.0005) for g in gs]
            centers = [(_rotate(g.quat, (0, 0, -0.0005)) + np.asarray(g.pos)).tolist() for g in gs]
            yield "planes", rr.Boxes3D(half_sizes=half, centers=centers, quaternions=quats, colors=colors,
                                       fill_mode=solid, labels=labels, show_labels=False)
        elif kind in ("sphere", "ellipsoid"):
            half = [(g.size[0],) * 3 if kind == "sphere" else g.size for g in gs]
            yield ("spheres" if kind == "sphere" else "ellipsoids"), rr.Ellipsoids3D(
                half_sizes=half, centers=[g.pos for g in gs], quaternions=quats, colors=colors,
                fill_mode=solid, labels=labels, show_labels=False)
        elif kind == "cylinder":
            yield "cylinders", rr.Cylinders3D(lengths=[2 * g.size[1] for g in gs], radii=[g.size[0] for g in gs],
                                              centers=[g.pos for g in gs], quaternions=quats, colors=colors,
                                              fill_mode=solid, labels=labels, show_labels=False)
        elif kind == "capsule":
            # Rerun's capsule runs from its origin along +z; MuJoCo's is centred.
            starts = [(np.asarray(g.pos) + _rotate(g.quat, (0, 0, -g.size[1]))).tolist() for g in gs]
            yield "capsules", rr.Capsules3D(lengths=[2 * g.size[1] for g in gs], radii=[g.size[0] for g in gs],
                                            translations=starts, quaternions=quats, colors=colors,
                                            fill_mode=solid, labels=labels, show_labels=False)
        elif kind == "mesh":
            for i, g in enumerate(gs):
                if g.vertices is None or g.faces is None:
                    continue
                w, x, y, z = g.quat
                r = _rotation_matrix((w, x, y, z))
                verts = (np.asarray(g.vertices, dtype=np.float64) @ r.T + np.asarray(g.pos)).astype(np.float32)
                yield f"mesh_{i}", rr.Mesh3D(vertex_positions=verts, triangle_indices=np.asarray(g.faces),
                                             albedo_factor=colors[i])


def _rotation_matrix(q: tuple[float, float, float, float]) -> np.ndarray:
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
