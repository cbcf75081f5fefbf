"""Scene geometry as Rerun archetypes, and the quaternion maths it needs (MuJoCo's own).

Quaternions are MuJoCo's ``(w, x, y, z)``; Rerun takes ``(x, y, z, w)`` (:func:`xyzw`).
Rotations, rotation matrices and the angle between two orientations come from
``mujoco.mju_*``, not hand-written formulas.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import mujoco
import numpy as np

from shopfloor.recording.scene import SceneGeom
from shopfloor.recording.styles import rgba8


def xyzw(q: Iterable[float]) -> list[float]:
    """MuJoCo's ``(w, x, y, z)`` in Rerun's order ``(x, y, z, w)``."""
    w, x, y, z = (float(v) for v in q)
    return [x, y, z, w]


def rotate(q: Iterable[float], v: Iterable[float]) -> np.ndarray:
    """Vector ``v`` rotated by the unit quaternion ``q``."""
    out = np.empty(3)
    mujoco.mju_rotVecQuat(out, np.asarray(list(v), dtype=np.float64), np.asarray(list(q), dtype=np.float64))
    return out


def rotation_matrix(q: Iterable[float]) -> np.ndarray:
    """The 3x3 rotation matrix of the unit quaternion ``q``."""
    out = np.empty(9)
    mujoco.mju_quat2Mat(out, np.asarray(list(q), dtype=np.float64))
    return out.reshape(3, 3)


def quat_angle(a: Iterable[float], b: Iterable[float]) -> float:
    """The angle (radians, 0..pi) of the rotation from orientation ``b`` to ``a``."""
    out = np.empty(3)
    mujoco.mju_subQuat(out, np.asarray(list(a), dtype=np.float64), np.asarray(list(b), dtype=np.float64))
    return float(np.linalg.norm(out))


def workpiece_archetype(kind: str, shape: str, rgb: tuple[int, int, int], label: str):
    """How a workpiece (or carrier) is drawn: a box or a cylinder in its colour, standing on its origin."""
    import rerun as rr

    solid = rr.components.FillMode.Solid
    colour = [*rgb, 255]
    if kind == "carrier":
        return rr.Boxes3D(
            half_sizes=[[0.04, 0.04, 0.01]],
            centers=[[0, 0, 0.01]],
            colors=[colour],
            fill_mode=solid,
            labels=[label],
            show_labels=False,
        )
    if shape in ("box", "cube"):
        return rr.Boxes3D(
            half_sizes=[[0.02, 0.02, 0.02]],
            centers=[[0, 0, 0.02]],
            colors=[colour],
            fill_mode=solid,
            labels=[label],
            show_labels=False,
        )
    return rr.Cylinders3D(
        lengths=[0.03],
        radii=[0.02],
        centers=[[0, 0, 0.015]],
        colors=[colour],
        fill_mode=solid,
        labels=[label],
        show_labels=False,
    )


def geom_archetypes(geoms: list[SceneGeom]):
    """(child entity name, archetype) for one body's geoms, batched by shape."""
    import rerun as rr

    solid = rr.components.FillMode.Solid
    groups: dict[str, list[SceneGeom]] = {}
    for g in geoms:
        groups.setdefault(g.kind, []).append(g)
    for kind, gs in groups.items():
        colors = [rgba8(g.rgba) for g in gs]
        # What every solid shape archetype takes the same way.
        common: dict[str, Any] = {
            "quaternions": [rr.Quaternion(xyzw=xyzw(g.quat)) for g in gs],
            "colors": colors,
            "fill_mode": solid,
            "labels": [g.name for g in gs],
            "show_labels": False,
        }
        if kind == "box":
            yield "boxes", rr.Boxes3D(half_sizes=[g.size for g in gs], centers=[g.pos for g in gs], **common)
        elif kind == "plane":
            half = [(g.size[0] or 5.0, g.size[1] or 5.0, 0.0005) for g in gs]
            centers = [(rotate(g.quat, (0, 0, -0.0005)) + np.asarray(g.pos)).tolist() for g in gs]
            yield "planes", rr.Boxes3D(half_sizes=half, centers=centers, **common)
        elif kind in ("sphere", "ellipsoid"):
            half = [(g.size[0],) * 3 if kind == "sphere" else g.size for g in gs]
            name = "spheres" if kind == "sphere" else "ellipsoids"
            yield name, rr.Ellipsoids3D(half_sizes=half, centers=[g.pos for g in gs], **common)
        elif kind == "cylinder":
            lengths, radii = [2 * g.size[1] for g in gs], [g.size[0] for g in gs]
            yield "cylinders", rr.Cylinders3D(lengths=lengths, radii=radii, centers=[g.pos for g in gs], **common)
        elif kind == "capsule":
            # Rerun's capsule runs from its origin along +z; MuJoCo's is centred.
            starts = [(np.asarray(g.pos) + rotate(g.quat, (0, 0, -g.size[1]))).tolist() for g in gs]
            lengths, radii = [2 * g.size[1] for g in gs], [g.size[0] for g in gs]
            yield "capsules", rr.Capsules3D(lengths=lengths, radii=radii, translations=starts, **common)
        elif kind == "mesh":
            for i, g in enumerate(gs):
                if g.vertices is None or g.faces is None:
                    continue
                r = rotation_matrix(g.quat)
                verts = (np.asarray(g.vertices, dtype=np.float64) @ r.T + np.asarray(g.pos)).astype(np.float32)
                yield (
                    f"mesh_{i}",
                    rr.Mesh3D(vertex_positions=verts, triangle_indices=np.asarray(g.faces), albedo_factor=colors[i]),
                )
