"""One way for a benchmark or probe to write its ``--json`` report: the caller's fields, then
the machine's load average, the wall time and the date, so every report says how loaded the
(shared, noisy) machine was when its figures were taken."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any


def write_report(path: Path, fields: dict[str, Any], *, started: float | None = None) -> dict[str, Any]:
    """Write ``fields`` plus ``load_avg``, ``wall_s`` (seconds since ``started``, a
    ``time.perf_counter()`` value, when given) and ``when`` as indented JSON; return what was written."""
    report = dict(fields)
    report["load_avg"] = list(os.getloadavg())
    if started is not None:
        report["wall_s"] = round(time.perf_counter() - started, 1)
    report["when"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    path.write_text(json.dumps(report, indent=2) + "\n")
    return report
