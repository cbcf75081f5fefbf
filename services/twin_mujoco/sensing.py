"""The proximity sensors: what each sees after a tick, and the main-state changes it reports.

All sensors are evaluated at once against all free objects (numpy, one matrix per
tick); only sensors whose raw reading or seen object changed are updated. A sensor of an
unpowered module keeps its reading; faults (``sensor_dead``, ``sensor_chatter``) and
faults waiting for a sensor's next rising edge are applied here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from services.twin_mujoco.behaviours import SensorBehaviour

if TYPE_CHECKING:
    from services.twin_mujoco.core import Twin


class Sensing:
    """The plant's proximity sensors (see the module docstring)."""

    def __init__(self, twin: Twin, sensors: list[SensorBehaviour]) -> None:
        self.twin = twin
        self.sensors = sensors
        #: Sensors chattering now (a fault): they are updated every tick.
        self.chattering = 0
        self._raw = np.zeros(len(sensors), bool)
        # What a sensor reports when it cannot tell (an edge with no object seen): a carrier kind.
        objects = twin.plant.objects
        self.carrier_kind = next((n for n, k in objects.items() if k.carries), next(iter(objects)))

    def bind(self) -> None:
        """Precompute the sensors' geometry (their belts are set up by now)."""
        S = self.sensors
        self._s_start = np.array([s.conveyor.line.start for s in S]).reshape(-1, 2)
        self._s_dir = np.array([s.conveyor.line.dir for s in S]).reshape(-1, 2)
        self._s_nrm = np.array([s.conveyor.line.normal for s in S]).reshape(-1, 2)
        self._s_at = np.array([s.comp.at for s in S], float)
        self._s_rng = np.array([s.comp.range for s in S], float)
        self._s_lat = np.array([s.conveyor.line.width / 2 + 0.03 for s in S], float)
        self._s_top = np.array([s.conveyor.line.top for s in S], float)
        self._raw = np.zeros(len(S), bool)
        self._s_off = (self._s_start * self._s_dir).sum(axis=1)
        self._s_loff = (self._s_start * self._s_nrm).sum(axis=1)
        self._sense_key: tuple = ()
        self._sense_idx = None
        self._sense_half = np.zeros((0, 1))

    # --- faults -----------------------------------------------------------------------------
    def start_chatter(self, sensor: SensorBehaviour, now: float) -> None:
        sensor.chatter_next = now
        self.chattering += 1

    def stop_chatter(self, sensor: SensorBehaviour) -> None:
        sensor.chatter_next = None
        self.chattering -= 1

    def reread(self, module: str) -> None:
        """Powered again: every sensor of ``module`` reads afresh at the next tick."""
        for i, sn in enumerate(self.sensors):
            if sn.module == module:
                self._raw[i] = not self._raw[i]
                sn.raw = sn.occupied

    # --- each tick ----------------------------------------------------------------------------
    def sense(self) -> None:
        """Read every sensor against the free objects; update those whose reading changed."""
        if not self.sensors:
            return
        objs = self.twin.free_objects()
        n = len(self.sensors)
        key = tuple(o.qadr for o in objs)
        if key != self._sense_key:
            self._sense_key = key
            self._sense_idx = (np.array(key, dtype=int)[:, None] + np.arange(3)) if key else None
            self._sense_half = np.array([o.shape.half_xy for o in objs])[:, None]
        if objs:
            P = self.twin.d.qpos[self._sense_idx]
            xy = P[:, :2]
            s = xy @ self._s_dir.T - self._s_off  # (objects, sensors): distance along each belt
            lat = xy @ self._s_nrm.T - self._s_loff
            dz = P[:, 2:3] - self._s_top
            occ = (
                (np.abs(s - self._s_at) <= self._s_rng + self._sense_half)
                & (np.abs(lat) <= self._s_lat)
                & (dz > 0.0)
                & (dz < 0.15)
            )
            raw = occ.any(axis=0)
            occ = occ.T
        else:
            occ = None
            raw = np.zeros(n, bool)
        changed = np.nonzero(raw != self._raw)[0].tolist()
        occupied_now = np.nonzero(raw)[0].tolist()
        idx = set(changed)
        if self.chattering:
            idx.update(i for i, sn in enumerate(self.sensors) if sn.chatter_next is not None)
        kinds: dict[int, str] = {}
        if occupied_now and occ is not None:
            # What an occupied sensor sees: the kind of a load (an object that carries nothing, or
            # what rides on a carrier) in its zone, else the kind of the carrier there.
            rider = {id(o.riding): o.kind for o in objs if o.riding is not None and not o.carries}
            load = [rider.get(id(o)) if o.carries else o.kind for o in objs]
            is_load = np.array([k is not None for k in load])
            seen_load = occ & is_load[None, :]
            for i in occupied_now:
                j = int(np.argmax(seen_load[i])) if seen_load[i].any() else None
                kinds[i] = load[j] if j is not None else objs[int(np.argmax(occ[i]))].kind
                if self.sensors[i].object != kinds[i]:
                    idx.add(i)
        self._raw = raw
        for i in sorted(idx):
            self._update(self.sensors[i], bool(raw[i]), kinds.get(i, self.carrier_kind))

    def _update(self, sn: SensorBehaviour, raw: bool, kind: str) -> None:
        tw = self.twin
        if sn.module in tw.unpowered:
            return
        rising = raw and not sn.raw
        sn.raw = raw
        if rising:
            for p in tw.faults.due_by_sensor(sn.module, sn.id):
                tw.activate_fault(p.kind, p.module, p.component, p.duration, p.params)
            if sn.module in tw.unpowered:  # the fault it triggered took the power
                return
        value, obj = raw, (kind if raw else None)
        if tw.faults.active("sensor_dead", sn.module, sn.id):
            value = False
        elif tw.faults.active("sensor_chatter", sn.module, sn.id) and sn.chatter_next is not None:
            now = tw.now
            if now + 1e-9 >= sn.chatter_next:
                value = not sn.occupied
                obj = sn.object or kind
                sn.chatter_next = now + tw.rng.uniform(0.1, 0.5)
            else:
                return
        if value != sn.occupied:
            seen = obj if value else (sn.object or kind)
            sn.set_main("occupied", value, {"object": seen})
            sn.object = obj if value else None
        elif value and obj != sn.object:
            sn.object = obj
            sn.changed()
