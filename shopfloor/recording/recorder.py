"""One Rerun recording per run, written by one logger thread.

Rerun's time is thread-local, so every write happens on the recorder's own thread: the
public ``log_*`` methods are thread-safe and only enqueue (with the wall-clock time of
the call). The thread owns a :class:`~shopfloor.recording.writer.RecordingWriter`, a dedicated
:class:`rerun.RecordingStream` saved to a file (never the global recording). How things
look is :mod:`~shopfloor.recording.styles`; geometry as archetypes is
:mod:`~shopfloor.recording.geometry`.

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

from shopfloor.events import Event
from shopfloor.recording.levels import INFO
from shopfloor.recording.scene import Pose, SceneGeom, body_poses, moving_bodies, mujoco_scene, twin_model
from shopfloor.recording.styles import SIM_TIME, WALL_TIME, default_blueprint
from shopfloor.recording.writer import RecordingWriter

__all__ = ["RRD_FILE", "SIM_TIME", "WALL_TIME", "RunRecorder", "recording_path", "run_recording_id"]

log = logging.getLogger("shopfloor.recording")

RRD_FILE = "run.rrd"

_STOP = object()


def recording_path(path: str | Path) -> Path:
    """The ``.rrd`` file for ``path``: itself if it names a file, else ``<dir>/run.rrd``."""
    p = Path(path)
    if p.suffix == ".rrd":
        return p
    return p / RRD_FILE


def run_recording_id(run_dir: str | Path) -> uuid.UUID:
    """The recording id every part of the run in ``run_dir`` shares."""
    return uuid.uuid5(uuid.NAMESPACE_URL, f"shopfloor-run:{Path(run_dir).resolve()}")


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

    def __init__(
        self,
        path: str | Path,
        plant_name: str,
        *,
        agents: Iterable[str] = (),
        modules: Mapping[str, str] | None = None,
        rule_levels: dict[tuple[str | None, str], str] | None = None,
        pose_rate_hz: float = 10.0,
        pos_eps: float = 1e-4,
        angle_eps: float = 1e-3,
        recording_id: str | uuid.UUID | None = None,
        application_id: str | None = None,
        blueprint: bool | Any = True,
        queue_size: int = 100_000,
        flush_tick_s: float = 5.0,
        flush_bytes: int = 8 * 1024 * 1024,
        column_chunk_s: float = 30.0,
    ) -> None:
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

    # --- lifecycle ------------------------------------------------------------------
    def start(self) -> RunRecorder:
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

    def __enter__(self) -> RunRecorder:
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
        copied = {
            name: ((float(p[0]), float(p[1]), float(p[2])), (float(q[0]), float(q[1]), float(q[2]), float(q[3])))
            for name, (p, q) in poses.items()
        }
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
        ids = self._moving_cache.get(id(model))
        if ids is None:
            ids = self._moving_cache[id(model)] = moving_bodies(model)
        self.log_poses(t, body_poses(model, data, bodies=ids))

    def log_twin(self, twin: Any, t: float | None = None) -> None:
        """The body poses of a twin-like object holding an ``mjModel``/``mjData`` (see
        :func:`shopfloor.recording.scene.twin_model`) at ``t`` or its ``now`` (simulated
        seconds since midnight). Log its geometry once with :meth:`log_model` (``twin``)."""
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
    # --- the logger thread -------------------------------------------------------------
    def _run(self) -> None:
        writer = RecordingWriter(
            self.path,
            application_id=self.application_id,
            recording_id=self.recording_id,
            recording_name=f"{self.plant_name} {self.path.parent.name}",
            rule_levels=self.rule_levels,
            pos_eps=self.pos_eps,
            angle_eps=self.angle_eps,
            flush_tick_s=self.flush_tick_s,
            flush_bytes=self.flush_bytes,
            column_chunk_s=self.column_chunk_s,
            stats=self.stats,
        )
        try:
            bp = None
            if self.blueprint is True:
                bp = default_blueprint(self.agents, self.modules)
            elif self.blueprint not in (False, None):
                bp = self.blueprint
            writer.open(bp, wall=time.time())
        except BaseException as exc:  # noqa: BLE001 - reported by start()
            self._open_error = exc
            self._opened.set()
            return
        self._opened.set()
        try:
            while True:
                item = self._queue.get()
                if item is _STOP:
                    break
                kind, wall, payload = item
                if kind == "flush":
                    try:
                        writer.flush(timeout=30)
                    finally:
                        payload.set()
                    continue
                try:
                    writer.write(kind, wall, payload)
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
                writer.flush(timeout=60)
            except Exception as exc:  # noqa: BLE001
                log.warning("recorder: flush failed: %s", exc)
            writer.close()
            # Anyone waiting on a flush after stop is released.
            while True:
                try:
                    item = self._queue.get_nowait()
                except queue.Empty:
                    break
                if isinstance(item, tuple) and item[0] == "flush":
                    item[2].set()
