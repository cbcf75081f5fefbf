"""Read a recording back (Rerun's chunk reader, no viewer): entities, timelines, texts.

For tests and quick checks (``read_recording(path).texts_at("events")``).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from shopfloor.recording.recorder import recording_path


@dataclass
class RecordingContents:
    path: Path
    application_id: str
    recording_id: str
    blueprints: int
    entities: set[str] = field(default_factory=set)
    static_entities: set[str] = field(default_factory=set)
    timelines: set[str] = field(default_factory=set)
    components: dict[str, set[str]] = field(default_factory=lambda: defaultdict(set))
    rows: dict[str, int] = field(default_factory=lambda: defaultdict(int))
    # entity → [(sim time in s or None, level, text)], in file order
    texts: dict[str, list[tuple[float | None, str | None, str]]] = field(default_factory=lambda: defaultdict(list))
    # entity → [(sim time in s, value)]
    scalars: dict[str, list[tuple[float | None, float]]] = field(default_factory=lambda: defaultdict(list))
    # entity → [(sim time in s, translation)]
    translations: dict[str, list[tuple[float | None, tuple[float, ...]]]] = field(
        default_factory=lambda: defaultdict(list)
    )
    values: dict[str, list[dict[str, Any]]] = field(default_factory=lambda: defaultdict(list))
    # the blueprint's views: (kind such as "3D"/"TextLog"/"TimeSeries", name, origin)
    views: list[tuple[str, str | None, str | None]] = field(default_factory=list)

    def under(self, prefix: str) -> set[str]:
        prefix = "/" + prefix.strip("/")
        return {e for e in self.entities if e == prefix or e.startswith(prefix + "/")}

    def texts_at(self, prefix: str) -> list[str]:
        out = []
        for e in sorted(self.under(prefix)):
            out.extend(t for _, _, t in self.texts.get(e, []))
        return out


def _ns_to_s(v: Any) -> float | None:
    if v is None:
        return None
    if hasattr(v, "total_seconds"):
        return v.total_seconds()
    return int(v) / 1e9


def _pylist(column) -> list:
    """Python values of an Arrow column; times as integer nanoseconds (converting them to
    datetimes would need pandas for nanosecond resolution)."""
    import pyarrow as pa

    if pa.types.is_timestamp(column.type) or pa.types.is_duration(column.type):
        column = column.cast(pa.int64())
    return column.to_pylist()


def read_recording(path: str | Path) -> RecordingContents:
    """Everything of a recording (``.rrd`` file or run directory) in plain Python values."""
    from rerun.chunk import RrdReader

    p = recording_path(path) if Path(path).is_dir() or Path(path).suffix != ".rrd" else Path(path)
    reader = RrdReader(p)
    recs = reader.recordings()
    if not recs:
        raise ValueError(f"{p} holds no recording")
    out = RecordingContents(
        path=p,
        application_id=recs[0].application_id,
        recording_id=recs[0].recording_id,
        blueprints=len(reader.blueprints()),
    )
    for bp in reader.blueprints()[:1]:
        for chunk in reader.stream(store=bp).to_chunks():
            if not chunk.entity_path.startswith("/view/"):
                continue
            rb = chunk.to_record_batch()
            names = rb.schema.names
            if "ViewBlueprint:class_identifier" not in names:
                continue

            def first(col: str, i: int) -> Any:  # noqa: B023 (called in this iteration only)
                if col not in names:  # noqa: B023
                    return None
                v = rb.column(col)[i].as_py()  # noqa: B023
                return v[0] if isinstance(v, list) and v else v

            for i in range(rb.num_rows):
                out.views.append(
                    (
                        first("ViewBlueprint:class_identifier", i),
                        first("ViewBlueprint:display_name", i),
                        first("ViewBlueprint:space_origin", i),
                    )
                )
    for chunk in reader.stream().to_chunks():
        ent = chunk.entity_path
        if ent.startswith("/__"):
            continue
        out.entities.add(ent)
        if chunk.is_static:
            out.static_entities.add(ent)
        out.timelines.update(chunk.timeline_names)
        rb = chunk.to_record_batch()
        names = rb.schema.names
        cols = {n: _pylist(rb.column(n)) for n in names}
        comps = [n for n in names if not n.startswith("rerun.controls") and n not in chunk.timeline_names]
        out.components[ent].update(comps)
        out.rows[ent] += rb.num_rows
        sim = cols.get("sim_time")
        for i in range(rb.num_rows):
            t = _ns_to_s(sim[i]) if sim is not None else None
            if "TextLog:text" in cols and cols["TextLog:text"][i]:
                level = cols.get("TextLog:level", [None] * rb.num_rows)[i]
                out.texts[ent].append((t, level[0] if level else None, cols["TextLog:text"][i][0]))
            if "Scalars:scalars" in cols and cols["Scalars:scalars"][i]:
                out.scalars[ent].append((t, float(cols["Scalars:scalars"][i][0])))
            if "Transform3D:translation" in cols and cols["Transform3D:translation"][i]:
                out.translations[ent].append((t, tuple(cols["Transform3D:translation"][i][0])))
            extra = {n: cols[n][i] for n in comps if ":" not in n and cols[n][i] is not None}
            if extra:
                out.values[ent].append(
                    {k: (v[0] if isinstance(v, list) and len(v) == 1 else v) for k, v in extra.items()}
                )
    return out
