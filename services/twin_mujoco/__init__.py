"""The MuJoCo digital twin of a plant (service ``twin``).

- :class:`Twin` (``core``): the simulation in-process, no bus: ``step(dt)``, ``run_until(t)``,
  ``execute(call, module, request_id)``, ``drain()`` / ``history`` of observations. It is
  composed of one part per concern: ``clock`` (simulated time, timers), ``ownership``
  (objects, who holds them, hand-over), ``sensing`` (proximity sensors), ``injection``
  (faults starting and ending), ``commands`` (calls) and ``reporting`` (observations,
  states, snapshots).
- :class:`TwinService` (``service``): the twin on the Zenoh bus (lockstep by
  :mod:`shopfloor.lockstep`).
- :func:`build_twin_service`: what ``shopfloor up ... --service twin`` calls.
- Scenarios (``scenario``): :func:`load_scenario`; faults (``faults``): :data:`FAULTS`.
- Registries: :data:`BEHAVIOURS` (component kind → behaviour), :data:`EFFECT_IMPLS`
  (effect type → implementation).
"""

from __future__ import annotations

from pathlib import Path

from services.twin_mujoco.behaviours import BEHAVIOURS
from services.twin_mujoco.core import Twin
from services.twin_mujoco.effects import EFFECT_IMPLS
from services.twin_mujoco.faults import FAULTS
from services.twin_mujoco.scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from services.twin_mujoco.service import CLOCK_MODES, TwinService
from shopfloor.gateway import AuditLog

__all__ = [
    "BEHAVIOURS",
    "CLOCK_MODES",
    "EFFECT_IMPLS",
    "FAULTS",
    "Scenario",
    "ScenarioError",
    "Twin",
    "TwinService",
    "build_twin_service",
    "load_scenario",
    "parse_scenario",
]


def build_twin_service(
    loaded,
    session,
    keys,
    scenario_path: str | Path | None = None,
    clock: str = "fast",
    seed: int = 0,
    *,
    audit_path: str | Path | None = None,
    audit_key: bytes | None = None,
    gateway_policy: dict[str, str] | None = None,
    **options,
) -> TwinService:
    """A :class:`TwinService` for ``loaded`` (a LoadedPlant) on ``session``; not started.

    ``scenario_path``: a scenario file (checked against the plant; ScenarioError names
    file:line); None: an empty plant. ``clock``: realtime | fast | lockstep. ``options``
    go to TwinService (realtime_factor, snapshot_period, lockstep_start, lockstep_timeout,
    lockstep_max_decisions, name). ``audit_path``: the command gateway's audit log (appended,
    its chain continued; HMAC with ``audit_key``); ``gateway_policy``: risk level → auto |
    approve | deny over the plant's.
    """
    scenario = load_scenario(scenario_path, plant=loaded.plant) if scenario_path is not None else None
    audit = AuditLog(audit_path, audit_key) if audit_path is not None else None
    twin = Twin(loaded, scenario, seed=seed, keep_history=False, audit=audit, gateway_policy=gateway_policy)
    return TwinService(session, keys, twin, clock=clock, **options)
