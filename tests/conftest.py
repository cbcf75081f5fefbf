from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

ROOT = Path(__file__).resolve().parents[1]
PLANTS = sorted((ROOT / "plants").glob("*.yaml"))
SHARED = Path(os.environ.get("SHOPFLOOR_SHARED", ROOT.parent / "shared"))
PAPER_DEV = SHARED / "benchmarks" / "paper_dev.jsonl"

pytest_plugins = ["shopfloor.testing.fixtures"]


@pytest.fixture(scope="session")
def lab():
    from shopfloor.plant import load_plant

    return load_plant(ROOT / "plants" / "lab.yaml")


@pytest.fixture(scope="session")
def paper_dev() -> list[dict]:
    import json

    if not PAPER_DEV.is_file():
        pytest.skip(f"{PAPER_DEV} not present (set SHOPFLOOR_SHARED to the shared folder)")
    return [json.loads(line) for line in PAPER_DEV.read_text().splitlines() if line.strip()]
