"""Geometry (module frames, belt lines) and the MJCF document the twin compiles.

Every body, geom and actuator of the MuJoCo model is added here by the component
behaviours and the objects; nothing is written by hand per plant.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

# Collision classes: structure never collides with structure, objects collide with both.
STRUCT = {"contype": "1", "conaffinity": "2"}
OBJECT = {"contype": "2", "conaffinity": "3"}
VISUAL = {"contype": "0", "conaffinity": "0", "group": "1"}

BELT_THICKNESS = 0.02
FLOOR_Z = 0.0


def fmt(v) -> str:
    if isinstance(v, (list, tuple, np.ndarray)):
        return " ".join(fmt(x) for x in v)
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


@dataclass(frozen=True)
class Frame:
    """A module's placement: local (x, y) → world, rotated by yaw about z."""

    origin: tuple[float, float]
    yaw_deg: float = 0.0

    @property
    def yaw(self) -> float:
        return math.radians(self.yaw_deg)

    def vec(self, v) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])

    def point(self, p) -> np.ndarray:
        return np.array(self.origin, dtype=float) + self.vec(p)


class BeltLine:
    """A conveyor's centre line in world coordinates."""

    def __init__(self, frame: Frame, start, end, top: float, width: float) -> None:
        self.start = frame.point(start)
        self.end = frame.point(end)
        d = self.end - self.start
        self.length = float(np.hypot(*d))
        if self.length <= 1e-6:
            raise ValueError("a conveyor needs distinct start and end points")
        self.dir = d / self.length
        self.normal = np.array([-self.dir[1], self.dir[0]])
        self.top = top
        self.width = width
        self.yaw = math.atan2(self.dir[1], self.dir[0])

    def project(self, x: float, y: float) -> tuple[float, float]:
        dx, dy = x - self.start[0], y - self.start[1]
        return dx * self.dir[0] + dy * self.dir[1], dx * self.normal[0] + dy * self.normal[1]

    def at(self, s: float) -> np.ndarray:
        return self.start + self.dir * s


def quat_z(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


class Mjcf:
    """A small builder of the MJCF document."""

    def __init__(self, name: str, timestep: float) -> None:
        self.root = ET.Element("mujoco", model=name)
        ET.SubElement(self.root, "compiler", angle="radian", autolimits="true")
        opt = ET.SubElement(
            self.root,
            "option",
            timestep=fmt(timestep),
            integrator="implicitfast",
            cone="pyramidal",
            gravity="0 0 -9.81",
        )
        ET.SubElement(opt, "flag", energy="disable")
        ET.SubElement(self.root, "size", memory="16M")
        vis = ET.SubElement(self.root, "visual")
        ET.SubElement(vis, "global", offwidth="1280", offheight="720")
        self.worldbody = ET.SubElement(self.root, "worldbody")
        self.actuator = ET.SubElement(self.root, "actuator")
        ET.SubElement(self.worldbody, "site", name="world_ref", pos="0 0 0", size="0.001", group="5")
        ET.SubElement(self.worldbody, "light", pos="0 0 4", dir="0 0 -1", directional="true")
        ET.SubElement(
            self.worldbody,
            "geom",
            name="floor",
            type="plane",
            size="20 20 0.1",
            pos=f"0 0 {FLOOR_Z}",
            rgba="0.85 0.85 0.82 1",
            friction="0.8 0.005 0.0001",
            **STRUCT,
        )

    def element(self, parent, tag: str, **attrs) -> ET.Element:
        return ET.SubElement(parent, tag, {k: fmt(v) for k, v in attrs.items() if v is not None})

    def geom(self, parent=None, cls: dict | None = None, **attrs) -> ET.Element:
        a = dict(cls or VISUAL)
        a.update({k: fmt(v) for k, v in attrs.items() if v is not None})
        return ET.SubElement(self.worldbody if parent is None else parent, "geom", a)

    def body(self, name: str, pos, parent=None, **attrs) -> ET.Element:
        return self.element(self.worldbody if parent is None else parent, "body", name=name, pos=pos, **attrs)

    def site(self, name: str, pos, parent=None, **attrs) -> ET.Element:
        return self.element(self.worldbody if parent is None else parent, "site", name=name, pos=pos, **attrs)

    def xml(self) -> str:
        return ET.tostring(self.root, encoding="unicode")
