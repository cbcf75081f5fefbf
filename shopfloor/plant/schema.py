"""JSON Schema of plant files, generated from the pydantic models."""

from __future__ import annotations

from typing import Any

from shopfloor.plant.models import Plant


def plant_json_schema() -> dict[str, Any]:
    schema = Plant.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "Shopfloor plant"
    return schema
