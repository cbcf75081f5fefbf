"""What a MuJoCo model looks like, as plain data the recorder can log.

:func:`mujoco_scene` lists the visible geoms of an ``mjModel`` (shape, size, colour, the
body that carries them and where they sit in that body's frame); :func:`body_poses`
gives every body's world pose from an ``mjData``. Nothing here knows any plant: it works
for any model. Quaternions are MuJoCo's ``(w, x, y, z)`` throughout.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

GeomKind = Literal["plane", "sphere", "capsule", "ellipsoid", "cylinder", "box", "mesh"]

# mjtGeom values (stable across MuJoCo versions; hfield and sdf are not drawn).
_KINDS: dict[int, GeomKind] = {
    0: "plane",
    2: "sphere",
    3: "capsule",
    4: "ellipsoid",
    5: "cylinder",
    6: "box",
    7: "mesh",
}
_DEFAULT_RGBA = (0.5, 0.5, 0.5, 1.0)

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]


@dataclass(frozen=True, eq=False)
class SceneGeom:
    """One static geom: a shape fixed in the frame of the body that carries it.

    ``size`` is MuJoCo's: box half-extents; sphere ``(r, -, -)``; capsule and cylinder
    ``(r, half_length, -)``; ellipsoid semi-axes; plane ``(half_x, half_y, spacing)``
    (0 means infinite). ``pos``/``quat`` place it in its body's frame. ``body_fixed``
    says the body is welded to the world (its pose never changes) and
    ``body_pos``/``body_quat`` are the body's world pose in the model's reference
    configuration. ``vertices``/``faces`` hold a mesh in the geom's own frame.
    """

    name: str
    kind: GeomKind
    body: str
    body_id: int
    size: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    body_fixed: bool = False
    body_pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    body_quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    vertices: np.ndarray | None = field(default=None, repr=False)
    faces: np.ndarray | None = field(default=None, repr=False)


def _t3(v: Iterable[float]) -> tuple[float, float, float]:
    a, b, c = (float(x) for x in v)
    return (a, b, c)


def _t4(v: Iterable[float]) -> tuple[float, float, float, float]:
    a, b, c, d = (float(x) for x in v)
    return (a, b, c, d)


def body_names(model: Any) -> list[str]:
    """Every body's name (``body<i>`` for unnamed ones; body 0 is the world)."""
    names = []
    for i in range(model.nbody):
        name = model.body(i).name
        names.append(name or ("world" if i == 0 else f"body{i}"))
    return names


def _geom_rgba(model: Any, g: int) -> tuple[float, float, float, float]:
    rgba = _t4(model.geom_rgba[g])
    mat = int(model.geom_matid[g]) if hasattr(model, "geom_matid") else -1
    # MuJoCo draws a geom in its material's colour when the geom keeps the default rgba.
    if mat >= 0 and np.allclose(rgba, _DEFAULT_RGBA):
        rgba = _t4(model.mat_rgba[mat])
    return rgba


def mujoco_scene(
    model: Any, *, groups: Iterable[int] | None = (0, 1, 2), include_invisible: bool = False
) -> list[SceneGeom]:
    """The visible geoms of a MuJoCo ``mjModel`` as :class:`SceneGeom`.

    ``groups``: geom groups to keep (MuJoCo's viewer shows 0-2 by default; collision-only
    geoms usually sit in 3+); None keeps all. Fully transparent geoms are left out unless
    ``include_invisible``. Height fields and SDFs are not drawn.
    """
    import mujoco

    keep = None if groups is None else set(int(x) for x in groups)
    names = body_names(model)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    out: list[SceneGeom] = []
    for g in range(model.ngeom):
        kind = _KINDS.get(int(model.geom_type[g]))
        if kind is None:
            continue
        if keep is not None and int(model.geom_group[g]) not in keep:
            continue
        rgba = _geom_rgba(model, g)
        if rgba[3] <= 0.0 and not include_invisible:
            continue
        b = int(model.geom_bodyid[g])
        fixed = int(model.body_weldid[b]) == 0 and int(model.body_mocapid[b]) < 0
        vertices = faces = None
        if kind == "mesh":
            m = int(model.geom_dataid[g])
            if m < 0:
                continue
            va, vn = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
            fa, fn = int(model.mesh_faceadr[m]), int(model.mesh_facenum[m])
            vertices = np.array(model.mesh_vert[va : va + vn], dtype=np.float32)
            faces = np.array(model.mesh_face[fa : fa + fn], dtype=np.uint32)
        out.append(
            SceneGeom(
                name=model.geom(g).name or f"{names[b]}_geom{g}",
                kind=kind,
                body=names[b],
                body_id=b,
                size=_t3(model.geom_size[g]),
                rgba=rgba,
                pos=_t3(model.geom_pos[g]),
                quat=_t4(model.geom_quat[g]),
                body_fixed=fixed,
                body_pos=_t3(data.xpos[b]),
                body_quat=_t4(data.xquat[b]),
                vertices=vertices,
                faces=faces,
            )
        )
    return out


def body_poses(
    model: Any, data: Any, *, include_world: bool = False, bodies: Iterable[int] | None = None
) -> dict[str, Pose]:
    """``{body name: ((x, y, z), (w, x, y, z))}``: world poses after the last step/forward.

    Copies the values (``data`` keeps changing). Body 0 (the world) is left out unless
    ``include_world``; ``bodies`` restricts to some body ids.
    """
    names = body_names(model)
    ids = range(0 if include_world else 1, model.nbody) if bodies is None else bodies
    xpos, xquat = data.xpos, data.xquat
    return {names[i]: (_t3(xpos[i]), _t4(xquat[i])) for i in ids}


def moving_bodies(model: Any) -> list[int]:
    """Ids of the bodies that can move (not welded to the world, or mocap)."""
    return [b for b in range(1, model.nbody) if int(model.body_weldid[b]) != 0 or int(model.body_mocapid[b]) >= 0]


_MODEL_ATTRS = ("model", "mj_model", "mjmodel", "_model", "_mj_model")
_DATA_ATTRS = ("data", "mj_data", "mjdata", "_data", "_mj_data")


def twin_model(twin: Any) -> tuple[Any, Any | None]:
    """``(mjModel, mjData or None)`` of a twin-like object (or ``(model, data)`` passed through).

    Looks for an ``mjModel``/``mjData`` attribute under the usual names, so that it works
    with whatever object holds the simulation, without depending on its class.
    """
    import mujoco

    if isinstance(twin, mujoco.MjModel):
        return twin, None
    if isinstance(twin, tuple) and twin and isinstance(twin[0], mujoco.MjModel):
        return twin[0], (twin[1] if len(twin) > 1 else None)
    model = data = None
    for holder in (twin, getattr(twin, "sim", None), getattr(twin, "physics", None)):
        if holder is None:
            continue
        for attr in _MODEL_ATTRS:
            value = getattr(holder, attr, None)
            if isinstance(value, mujoco.MjModel):
                model = value
                break
        for attr in _DATA_ATTRS:
            value = getattr(holder, attr, None)
            if isinstance(value, mujoco.MjData):
                data = value
                break
        if model is not None:
            return model, data
    raise TypeError(f"{type(twin).__name__} holds no mujoco.MjModel (looked for {', '.join(_MODEL_ATTRS)})")
