"""The writing side of a recording: one Rerun stream, used from one thread only.

Rerun's time is thread-local, so a :class:`RecordingWriter` is created, used and closed
by the recorder's logger thread (:class:`~shopfloor.recording.recorder.RunRecorder`).
It keeps what it needs to write little: poses of bodies that moved, state fields that
changed, and poses and states buffered per entity as one column chunk per
``column_chunk_s`` of simulated time.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from shopfloor.events import Event
from shopfloor.recording.geometry import geom_archetypes, quat_angle, workpiece_archetype, xyzw
from shopfloor.recording.levels import INFO, WARN, event_level
from shopfloor.recording.scene import Pose, SceneGeom
from shopfloor.recording.styles import SIM_TIME, WALL_TIME, short, workpiece_rgb


class RecordingWriter:
    """Writes recorder items (``event``, ``decision``, ``state``, ``poses``, ``model``,
    ``workpieces``, ``text``) to one ``.rrd`` file; every call on one thread.

    :meth:`open` creates the stream (saved to ``path``, with ``blueprint``), :meth:`write`
    takes one item, :meth:`flush` writes what is buffered, :meth:`close` ends the stream.
    ``stats`` counts the transforms written.
    """

    def __init__(
        self,
        path: Path,
        *,
        application_id: str,
        recording_id: str,
        recording_name: str,
        rule_levels: dict[tuple[str | None, str], str] | None = None,
        pos_eps: float = 1e-4,
        angle_eps: float = 1e-3,
        flush_tick_s: float = 5.0,
        flush_bytes: int = 8 * 1024 * 1024,
        column_chunk_s: float = 30.0,
        stats: Counter | None = None,
    ) -> None:
        self.path = path
        self.application_id = application_id
        self.recording_id = recording_id
        self.recording_name = recording_name
        self.rule_levels = rule_levels or {}
        self.pos_eps = pos_eps
        self.angle_eps = angle_eps
        self.flush_tick_s = flush_tick_s
        self.flush_bytes = flush_bytes
        self.column_chunk_s = column_chunk_s
        self.stats: Counter[str] = stats if stats is not None else Counter()
        self._rec = None
        self._sim_t: float | None = None
        self._wall = 0.0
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
        self._handlers = {
            "event": self._w_event,
            "decision": self._w_decision,
            "state": self._w_state,
            "poses": self._w_poses,
            "model": self._w_model,
            "workpieces": self._w_workpieces,
            "text": self._w_text,
        }

    # --- the stream -------------------------------------------------------------------
    def open(self, blueprint: Any = None, wall: float = 0.0) -> None:
        """Create the stream and save it to ``path`` (raises if it cannot)."""
        import rerun as rr

        # Bigger chunks than Rerun's default (200 ms): each body's poses of ~10 s go into
        # one chunk, which keeps a long run's file small.
        batcher = rr.ChunkBatcherConfig(flush_tick=self.flush_tick_s, flush_num_bytes=self.flush_bytes)
        rec = rr.RecordingStream(
            application_id=self.application_id, recording_id=self.recording_id, batcher_config=batcher
        )
        rec.save(self.path, default_blueprint=blueprint)
        rec.set_log_time_enabled(False)
        rec.set_log_tick_enabled(False)
        rec.send_recording_name(self.recording_name)
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self._rec = rec
        self._wall = wall

    def write(self, kind: str, wall: float, payload: Any) -> None:
        """Write one item given at wall-clock time ``wall`` (KeyError: an unknown kind)."""
        self._handlers[kind](wall, payload)

    def flush(self, timeout: float = 30.0) -> None:
        """Write the buffered columns and wait until the stream has written them."""
        self._flush_columns()
        self._rec.flush(timeout_sec=timeout)

    def close(self) -> None:
        """End the stream (after :meth:`flush`)."""
        if self._rec is not None:
            self._rec.disconnect()
            self._rec = None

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
        self._rec.log(
            ["events", e.scope or "unscoped"], rr.TextLog(short(e.line()), level=level), rr.AnyValues(**extra)
        )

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
        status = (
            (blocked or ("valid after a task check refusal" if refused else "valid"))
            if valid
            else (f"INVALID ({error})" if error else "INVALID")
        )
        text = (
            f"{call or '(no call)'}  [{status}, {'executed' if executed else 'not executed'}, "
            f"{latency:.2f} s, answers #{getattr(d, 'answers_seq', '?')}]"
        )
        if reason:
            text += f"  reason: {reason}"
        level = INFO if valid and not blocked_by and not refused else WARN
        values: dict[str, Any] = {
            "valid": valid,
            "executed": executed,
            "latency_s": latency,
            "answers_seq": int(getattr(d, "answers_seq", -1)),
            "model": str(getattr(d, "model", "")),
            "raw_output": short(getattr(d, "raw_output", ""), 2000),
        }
        for key in ("call", "reason", "error", "blocked_by", "refused", "prompt_digest"):
            v = getattr(d, key, None)
            if v is not None:
                values[key] = short(v, 2000)
        for key in ("prompt_tokens", "completion_tokens"):
            v = getattr(d, key, None)
            if v is not None:
                values[key] = int(v)
        agent = str(getattr(d, "agent", "agent"))
        self._rec.log(["agents", agent], rr.TextLog(short(text), level=level), rr.AnyValues(**values))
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
                    self._rec.log(
                        entity,
                        rr.SeriesLines(
                            names=[".".join(path)], interpolation_mode=rr.components.InterpolationMode.StepAfter
                        ),
                        static=True,
                    )
                self._column(tuple(entity), "scalar", float(value))
            else:
                self._column(tuple(entity), "text", (short(f"{'.'.join(path)} = {value}", 500), "DEBUG"))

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
                    rec.log(
                        ["world", body],
                        rr.Transform3D(
                            translation=list(first.body_pos), quaternion=rr.Quaternion(xyzw=xyzw(first.body_quat))
                        ),
                        static=True,
                    )
                elif body not in self._last_pose:
                    initial[body] = (first.body_pos, first.body_quat)
            for kind, archetype in geom_archetypes(gs):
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
                if dp < self.pos_eps and quat_angle(last[1], quat) < self.angle_eps:
                    continue
            self._last_pose[name] = (pos, quat)
            self._column(("world", name), "transform", (pos, xyzw(quat)))
            self.stats["transforms"] += 1

    def _column(self, parts: tuple[str, ...], kind: str, value: Any) -> None:
        """Buffer one row of ``kind`` (transform, scalar, text) for ``parts`` at the current times."""
        t = self._sim_t
        if self._cols_t0 is not None and (
            t is None
            or t < self._cols_t0 - self.column_chunk_s  # a new episode
            or t - self._cols_t0 >= self.column_chunk_s
            or self._wall - self._cols_wall0 >= 2 * self.column_chunk_s
            or self._cols_rows >= 200_000
        ):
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
                columns = rr.Transform3D.columns(
                    translation=np.asarray([v[0] for v in values], dtype=np.float32),
                    quaternion=np.asarray([v[1] for v in values], dtype=np.float32),
                )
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
                rec.log([*entity, "shape"], workpiece_archetype(kind, shape, rgb, wid))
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
        self._rec.log(entity, rr.TextLog(short(text), level=level))


def _entity(parts: Iterable[str]) -> str:
    import rerun as rr

    return "/".join(rr.escape_entity_path_part(str(p)) for p in parts)


def _flatten(state: Mapping[str, Any], prefix: tuple[str, ...] = (), depth: int = 0):
    for k, v in state.items():
        path = (*prefix, str(k))
        if isinstance(v, Mapping) and depth < 2:
            yield from _flatten(v, path, depth + 1)
        elif (
            isinstance(v, (list, tuple))
            and len(v) <= 4
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
            and v
        ):
            for i, x in enumerate(v):
                yield (*path, str(i)), x
        else:
            yield path, v
