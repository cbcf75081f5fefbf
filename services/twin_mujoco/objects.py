"""The objects of the plant (workpieces, carriers...: its `objects:` kinds): free MuJoCo bodies
with the data they carry.

Each object has a free joint and two Cartesian velocity actuators (world x and y) that
play the part of belt friction: while the object rests on a belt, the twin sets their
target to the belt's velocity; off a belt they are switched off and gravity, contacts
and friction alone act. An object being carried (by an arm, a machine, the mobile
robot) is held kinematically: gravity compensated, collisions off, pose set each tick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from services.twin_mujoco.model import OBJECT, Mjcf, fmt

DRIVE_KV = 3.0  # N s/m: belt "grip" (a velocity servo, integrated implicitly by MuJoCo)
DRIVE_FORCE = 1.5  # N: the most a belt pushes (against a holder)
PARK_Z = 0.2


@dataclass(frozen=True)
class Shape:
    kind: str  # "box" | "cylinder"
    half_xy: float  # half extent along the belt
    half_z: float
    mass: float


CARRIER = Shape("box", 0.03, 0.01, 0.10)
SHAPES = {
    "cylinder": Shape("cylinder", 0.02, 0.02, 0.05),
    "box": Shape("box", 0.02, 0.02, 0.05),
    "cube": Shape("box", 0.02, 0.02, 0.05),
    "tray": CARRIER,
}

COLOURS = {
    "white": (0.95, 0.95, 0.95),
    "red": (0.85, 0.1, 0.1),
    "blue": (0.15, 0.3, 0.85),
    "green": (0.15, 0.7, 0.2),
    "yellow": (0.95, 0.85, 0.1),
    "black": (0.08, 0.08, 0.08),
    "grey": (0.5, 0.5, 0.5),
    "gray": (0.5, 0.5, 0.5),
    "silver": (0.75, 0.75, 0.78),
    "brown": (0.55, 0.35, 0.2),
    "orange": (0.95, 0.5, 0.1),
}


def rgba_of(colour: str | None, default=(0.7, 0.6, 0.45)) -> tuple[float, float, float, float]:
    return (*COLOURS.get(str(colour or "").lower(), default), 1.0)


@dataclass
class SimObject:
    id: str
    kind: str  # one of the plant's object kinds (`objects:`)
    shape: Shape
    data: dict[str, Any]
    park: tuple[float, float, float]
    carries: bool = False  # a carrier: other objects ride on it, it is never processed itself
    # bound after compile
    body: int = -1
    qadr: int = -1
    dadr: int = -1
    geoms: list[int] = field(default_factory=list)
    act: tuple[int, int] = (-1, -1)
    # runtime
    active: bool = False  # in the plant (not parked)
    owner: Any = None  # the ConveyorBehaviour driving it
    attached: Any = None  # (anchor callable, offset) while carried kinematically
    riding: SimObject | None = None  # the carrier it sits on (carried with it, kinematically)
    drive_on: bool = False
    #: The belt it last left by falling off an end or a side (None while on one).
    left: Any = None
    #: (module, place) where a robot set it down at a named place with no belt (the user).
    set_down: tuple[str, str] | None = None

    @property
    def name(self) -> str:
        return f"obj/{self.id}"

    @property
    def description(self) -> str:
        return str(self.data.get("description") or self.kind)

    @property
    def top_offset(self) -> float:
        """Height from the object's centre to where something resting on it sits."""
        return self.shape.half_z

    def build(self, mj: Mjcf) -> None:
        b = mj.body(self.name, self.park, gravcomp="1e-9")  # see set_carried: the model needs gravcomp
        mj.element(b, "freejoint", name=self.name)
        s = self.shape
        rgba = rgba_of(self.data.get("colour"), (0.35, 0.35, 0.4) if self.carries else (0.7, 0.6, 0.45))
        common = dict(OBJECT, friction="0.9 0.005 0.0001", condim="3")
        if s.kind == "box":
            mj.geom(
                b,
                common,
                name=f"{self.name}/body",
                type="box",
                size=(s.half_xy, s.half_xy, s.half_z),
                mass=s.mass,
                rgba=rgba,
            )
        else:
            mj.geom(
                b, common, name=f"{self.name}/body", type="cylinder", size=(s.half_xy, s.half_z), mass=s.mass, rgba=rgba
            )
        mj.site(f"{self.name}/site", (0, 0, 0), parent=b, size="0.002", group="5")
        for axis, gear in (("x", "1 0 0 0 0 0"), ("y", "0 1 0 0 0 0")):
            mj.element(
                mj.actuator,
                "general",
                name=f"{self.name}/drive_{axis}",
                site=f"{self.name}/site",
                refsite="world_ref",
                gear=gear,
                gainprm=fmt(0.0),
                biasprm="0 0 0",
                biastype="affine",
                forcerange=(-DRIVE_FORCE, DRIVE_FORCE),
                ctrlrange="-1 1",
            )

    def bind(self, m: mujoco.MjModel) -> None:
        self.body = m.body(self.name).id
        j = m.joint(self.name).id
        self.qadr = int(m.jnt_qposadr[j])
        self.dadr = int(m.jnt_dofadr[j])
        self.geoms = list(
            range(int(m.body_geomadr[self.body]), int(m.body_geomadr[self.body] + m.body_geomnum[self.body]))
        )
        self.act = (m.actuator(f"{self.name}/drive_x").id, m.actuator(f"{self.name}/drive_y").id)

    # --- state ----------------------------------------------------------------------
    def pos(self, d: mujoco.MjData) -> np.ndarray:
        return d.qpos[self.qadr : self.qadr + 3]

    def yaw(self, d: mujoco.MjData) -> float:
        w, x, y, z = d.qpos[self.qadr + 3 : self.qadr + 7]
        return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))

    def set_pose(self, m, d, xyz, yaw: float = 0.0) -> None:
        d.qpos[self.qadr : self.qadr + 3] = xyz
        d.qpos[self.qadr + 3 : self.qadr + 7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        d.qvel[self.dadr : self.dadr + 6] = 0.0

    def set_carried(self, m, d, carried: bool) -> None:
        """Kinematic carrying: no gravity, no collisions (and no belt drive)."""
        m.body_gravcomp[self.body] = 1.0 if carried else 0.0
        for g in self.geoms:
            m.geom_contype[g] = 0 if carried else int(OBJECT["contype"])
            m.geom_conaffinity[g] = 0 if carried else int(OBJECT["conaffinity"])
        if carried:
            self.set_drive(m, d, None)

    def set_drive(self, m, d, velocity) -> None:
        """Belt drive towards ``velocity`` (world xy), or off with None."""
        on = velocity is not None
        if on != self.drive_on:
            kv = DRIVE_KV if on else 0.0
            for a in self.act:
                m.actuator_gainprm[a, 0] = kv
                m.actuator_biasprm[a, 2] = -kv
            self.drive_on = on
        if on:
            d.ctrl[self.act[0]] = velocity[0]
            d.ctrl[self.act[1]] = velocity[1]
        else:
            d.ctrl[self.act[0]] = 0.0
            d.ctrl[self.act[1]] = 0.0

    def set_colour(self, m, colour: str) -> None:
        m.geom_rgba[self.geoms[0]] = rgba_of(colour)


def default_object_kind(plant) -> str:
    """The kind a scenario object has when it names none: the plant's first kind that carries
    nothing (its first kind if all carry)."""
    return next((n for n, k in plant.objects.items() if not k.carries), next(iter(plant.objects)))


def default_tag(data: dict[str, Any]) -> str:
    """RFID tag text built from an object's data when the scenario gives none."""
    parts = [str(data.get("description") or data.get("kind") or "object")]
    extra = {k: data[k] for k in ("material", "colour", "shape") if data.get(k)}
    if data.get("params"):
        extra.update(data["params"])
    if extra:
        parts.append("(" + ", ".join(f"{k}: {v}" for k, v in extra.items()) + ")")
    return " ".join(parts)
