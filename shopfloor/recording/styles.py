"""How a recording looks: colours, text lengths, the timelines and the default blueprint.

Generic: colour words of a workpiece's data, MuJoCo's rgba as 8-bit colours, and a
layout of views (3D plant, state plots per module, the event log, each agent's
decisions) that knows no plant.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

#: The primary timeline: simulated seconds since midnight.
SIM_TIME = "sim_time"
#: The wall-clock timeline (when the recorder was given the item).
WALL_TIME = "wall_time"
#: Longest text logged (longer ones are cut with an ellipsis).
MAX_TEXT = 4000

# Generic colour words → RGB, for workpieces whose data names a colour.
COLOURS: dict[str, tuple[int, int, int]] = {
    "red": (210, 40, 40),
    "green": (40, 170, 60),
    "blue": (40, 80, 210),
    "white": (240, 240, 240),
    "black": (30, 30, 30),
    "yellow": (235, 205, 40),
    "orange": (240, 140, 30),
    "grey": (140, 140, 140),
    "gray": (140, 140, 140),
    "silver": (190, 190, 200),
    "purple": (130, 60, 170),
    "violet": (140, 80, 200),
    "pink": (240, 140, 180),
    "brown": (130, 80, 40),
    "cyan": (40, 200, 210),
    "magenta": (210, 40, 190),
    "gold": (212, 175, 55),
    "beige": (225, 210, 170),
    "transparent": (200, 220, 235),
}
CARRIER_RGB = (90, 90, 100)
WORKPIECE_RGB = (200, 200, 200)


def workpiece_rgb(data: Mapping[str, Any], kind: str = "workpiece") -> tuple[int, int, int]:
    """The colour of a workpiece from its data (``colour``/``color``, else a colour word of
    its ``description``), or a neutral default."""
    for key in ("colour", "color"):
        value = data.get(key)
        if isinstance(value, str) and value.strip().lower() in COLOURS:
            return COLOURS[value.strip().lower()]
        if isinstance(value, (list, tuple)) and len(value) >= 3:
            vals = [float(x) for x in value[:3]]
            return tuple(int(round(v * 255)) if max(vals) <= 1.0 else int(v) for v in vals)  # type: ignore[return-value]
    for key in ("colour", "color", "description"):
        value = data.get(key)
        if isinstance(value, str):
            for word in value.lower().replace(",", " ").split():
                if word in COLOURS:
                    return COLOURS[word]
    return CARRIER_RGB if kind == "carrier" else WORKPIECE_RGB


def rgba8(rgba: Iterable[float]) -> list[int]:
    """MuJoCo's rgba (0..1) as 8-bit components."""
    return [max(0, min(255, int(round(float(c) * 255)))) for c in rgba]


def short(text: Any, limit: int = MAX_TEXT) -> str:
    """``text`` as a string of at most ``limit`` characters."""
    s = str(text)
    return s if len(s) <= limit else s[: limit - 1] + "…"


def default_blueprint(agents: Iterable[str] = (), modules: Mapping[str, str] | None = None):
    """3D view, state plots per module, the event log and each agent's decisions."""
    import rerun as rr
    import rerun.blueprint as rrb

    esc = rr.escape_entity_path_part
    modules = dict(modules or {})
    plots = [rrb.TimeSeriesView(origin=f"plant/{esc(mid)}", name=name or mid) for mid, name in modules.items()]
    if not plots:
        plots = [rrb.TimeSeriesView(origin="plant", name="Component states")]
    decisions = [rrb.TextLogView(origin="agents", name="All decisions")]
    decisions += [rrb.TextLogView(origin=f"agents/{esc(a)}", name=a) for a in agents]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(origin="world", name="Plant"),
                rrb.Tabs(*plots, name="States"),
                row_shares=[3, 2],
            ),
            rrb.Vertical(
                rrb.TextLogView(origin="events", name="Event log"),
                rrb.Tabs(*decisions, name="Decisions"),
                row_shares=[1, 1],
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=SIM_TIME),
        collapse_panels=False,
    )
