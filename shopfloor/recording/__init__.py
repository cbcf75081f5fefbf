"""Rerun recordings: the timeline of every run, for review.

- :class:`RunRecorder`: one ``runs/<ts>/run.rrd`` per run, written by one logger thread
  fed through a queue (``log_event``, ``log_decision``, ``log_component_state``,
  ``log_poses``, ``log_mujoco``, ``log_twin``, ``log_model``, ``log_workpieces``,
  ``log_snapshot``).
- :class:`RecorderService` / :func:`build_recorder_service`: the same from the bus.
- :func:`mujoco_scene`, :func:`body_poses`: any MuJoCo model's geometry and body poses.
- Inside: ``writer`` (the one thread that writes the stream), ``styles`` (colours,
  timelines, the default blueprint), ``geometry`` (scene geometry as Rerun archetypes,
  with MuJoCo's quaternion functions).
- :func:`view_run`: open a recording in the viewer, or say how.
- :func:`read_recording`: what a recording holds (entities, timelines, texts), for tests.
"""

from shopfloor.plant.effects import is_failure_outcome
from shopfloor.recording.levels import ERROR, INFO, WARN, event_level, rule_levels
from shopfloor.recording.read import RecordingContents, read_recording
from shopfloor.recording.recorder import RRD_FILE, RunRecorder, recording_path, run_recording_id
from shopfloor.recording.scene import SceneGeom, body_names, body_poses, moving_bodies, mujoco_scene, twin_model
from shopfloor.recording.service import RecorderService, build_recorder, build_recorder_service
from shopfloor.recording.styles import SIM_TIME, WALL_TIME, default_blueprint, workpiece_rgb
from shopfloor.recording.view import run_recordings, view_run

__all__ = [
    "ERROR",
    "INFO",
    "RRD_FILE",
    "RecorderService",
    "RecordingContents",
    "RunRecorder",
    "SIM_TIME",
    "SceneGeom",
    "WALL_TIME",
    "WARN",
    "body_names",
    "body_poses",
    "build_recorder",
    "build_recorder_service",
    "default_blueprint",
    "event_level",
    "is_failure_outcome",
    "moving_bodies",
    "mujoco_scene",
    "read_recording",
    "recording_path",
    "rule_levels",
    "run_recording_id",
    "run_recordings",
    "twin_model",
    "view_run",
    "workpiece_rgb",
]
