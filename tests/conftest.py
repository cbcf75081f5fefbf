from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PLANTS = sorted((ROOT / "plants").glob("*.yaml"))
SHARED = Path(os.environ.get("SHOPFLOOR_SHARED", ROOT.parent / "shared"))
PAPER_DEV = SHARED / "benchmarks" / "paper_dev.jsonl"
# The default order of plants/scenarios/lab_default.yaml as the manager plans it (the
# scripted stand-in's plan in the closed-loop tests).
LAB_PLAN = [
    {"module": "storage_station", "task": "retrieve a 'white plastic cylinder' from the storage station"},
    {"module": "inspection_station", "task": "inspect the workpiece and load the workpiece on transport robot"},
    {"module": "robot", "task": "load the workpiece from Inspection Station and transport it to Painting Station"},
    {
        "module": "painting_station",
        "task": "paint the workpiece with the parameter {'color': 'red', 'mode': 'triangle'}",
    },
    {
        "module": "cnc_station",
        "task": "process the workpiece with the parameter {'material': 'Plastic', "
        "'processing': 'Drilling', 'spindle_rpm': 1200, 'cutting_depth': 1.0, "
        "'cutting_length': 12}",
    },
    {"module": "robot", "task": "load the workpiece from CNC Station and transport it to user"},
]

pytest_plugins = ["shopfloor.testing.fixtures"]


@pytest.fixture(scope="session")
def lab():
    from shopfloor.plant.loader import load_plant

    return load_plant(ROOT / "plants" / "lab.yaml")


@pytest.fixture(scope="session")
def paper_dev() -> list[dict]:
    import json

    if not PAPER_DEV.is_file():
        pytest.skip(f"{PAPER_DEV} not present (set SHOPFLOOR_SHARED to the shared folder)")
    return [json.loads(line) for line in PAPER_DEV.read_text().splitlines() if line.strip()]
