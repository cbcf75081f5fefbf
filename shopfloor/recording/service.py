"""The recorder on the bus: events, decisions, states and snapshots into a run's recording.

Inputs (subscribers): ``keys.events`` (EventBatch), ``keys.decisions_all`` (Decision),
``keys.state_all`` (ComponentState), ``keys.snapshot`` (Snapshot: component states and
workpieces). Zenoh callbacks decode and hand the payloads to a :class:`RunRecorder`,
whose own thread writes the file, so this can run in any process of the plant.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import zenoh

from shopfloor.bus.keys import Keys
from shopfloor.bus.payloads import ComponentState, Decision, EventBatch, PayloadError, Snapshot, decode
from shopfloor.bus.service import Service
from shopfloor.recording.levels import rule_levels
from shopfloor.recording.recorder import RunRecorder

log = logging.getLogger("shopfloor.recording")


class RecorderService(Service):
    """Feeds a :class:`RunRecorder` from the bus (see the module docstring).

    The service starts the recorder if it is not running and, when ``own_recorder``
    (default), stops it (closing the file) when the service stops. ``workpieces=False``
    ignores the snapshots' workpieces (when another part of the run logs them as bodies).
    """

    kind = "recorder"

    def __init__(
        self,
        session: zenoh.Session,
        keys: Keys,
        recorder: RunRecorder,
        *,
        name: str | None = None,
        own_recorder: bool = True,
        workpieces: bool = True,
    ) -> None:
        super().__init__(session, keys, name)
        self.recorder = recorder
        self.own_recorder = own_recorder
        self.workpieces = workpieces
        self.stats: Counter[str] = Counter()
        self._inputs: list[zenoh.Subscriber] = []

    def _on_start(self) -> None:
        if not self.recorder.running:
            self.recorder.start()
        for key, handler in (
            (self.keys.events, self._on_events),
            (self.keys.decisions_all, self._on_decision),
            (self.keys.state_all, self._on_state),
            (self.keys.snapshot, self._on_snapshot),
        ):
            self._inputs.append(self.declare_subscriber(key, self._decoding(handler)))

    def _on_stop(self) -> None:
        # Stop the inputs first, then let the recorder write what it has.
        for sub in self._inputs:
            try:
                sub.undeclare()
            except Exception as exc:  # noqa: BLE001 - a closed session already dropped it
                log.debug("undeclare failed: %s", exc)
            if sub in self._declared:
                self._declared.remove(sub)
        self._inputs.clear()
        if self.own_recorder:
            self.recorder.stop()

    def _decoding(self, handler: Callable[[bytes], Any]) -> Callable[[zenoh.Sample], Any]:
        def on_sample(sample: zenoh.Sample) -> None:
            try:
                handler(sample.payload.to_bytes())
            except PayloadError as exc:
                self.stats["malformed"] += 1
                log.warning("recorder: %s", exc)

        on_sample.__name__ = handler.__name__
        return on_sample

    def _on_events(self, data: bytes) -> None:
        batch = decode(EventBatch, data)
        self.recorder.log_events(batch.events)
        self.stats["events"] += len(batch.events)

    def _on_decision(self, data: bytes) -> None:
        self.recorder.log_decision(decode(Decision, data))
        self.stats["decisions"] += 1

    def _on_state(self, data: bytes) -> None:
        self.recorder.log_component_state(decode(ComponentState, data))
        self.stats["states"] += 1

    def _on_snapshot(self, data: bytes) -> None:
        snap = decode(Snapshot, data)
        for cs in snap.components:
            self.recorder.log_component_state(cs)
        if self.workpieces:
            self.recorder.log_workpieces(snap.t, snap.workpieces)
        self.stats["snapshots"] += 1


def build_recorder(loaded: Any, path: str | Path, plant_name: str | None = None, **options) -> RunRecorder:
    """A :class:`RunRecorder` for a loaded plant (agents, module names and fault rules from it)."""
    from shopfloor.plant.loader import LoadedPlant

    plant = loaded.plant if isinstance(loaded, LoadedPlant) else loaded
    options.setdefault("agents", list(plant.agents))
    options.setdefault("modules", {mid: m.name for mid, m in plant.modules.items()})
    options.setdefault("rule_levels", rule_levels(plant))
    return RunRecorder(path, plant_name or plant.plant.name, **options)


def build_recorder_service(
    loaded: Any, session: zenoh.Session, keys: Keys, path: str | Path, **options
) -> RecorderService:
    """The recorder service for ``loaded`` on ``session`` (not started).

    ``path`` is the run directory (the recording is ``run.rrd`` in it) or an ``.rrd``
    file. ``options`` go to :class:`RunRecorder`, except ``name``, ``workpieces`` and
    ``own_recorder`` which go to :class:`RecorderService`.
    """
    service_opts = {k: options.pop(k) for k in ("name", "workpieces", "own_recorder") if k in options}
    recorder = build_recorder(loaded, path, plant_name=keys.plant, **options)
    return RecorderService(session, keys, recorder, **service_opts)
