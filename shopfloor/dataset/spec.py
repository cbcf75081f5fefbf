"""What the dataset specs share (generator specs, order specs): their YAML loading and templates.

Spec files are YAML validated by strict pydantic models; their strings are Jinja templates
rendered with the drawn variables, undefined variables being errors.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import jinja2
from pydantic import BaseModel, ConfigDict, ValidationError

from shopfloor.yamlpos import load_yaml_file

#: The templates of spec files: an undefined variable is an error, not an empty string.
SPEC_ENV = jinja2.Environment(undefined=jinja2.StrictUndefined)


class StrictModel(BaseModel):
    """A spec model: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid")


def load_yaml_model(path: Path, model: type[BaseModel]):
    """A YAML file validated as ``model``; a bad one is a ``ValueError`` naming file:line and field."""
    data, positions = load_yaml_file(path)
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(err["loc"])
        raise ValueError(f"{positions.find(loc)}: {'.'.join(map(str, loc))}: {err['msg']}") from None


def render_spec(value: Any, variables: dict) -> Any:
    """``value`` (a template string, or dicts / lists of them) rendered with ``variables``."""
    if isinstance(value, str):
        return SPEC_ENV.from_string(value).render(**variables) if "{" in value else value
    if isinstance(value, dict):
        return {k: render_spec(v, variables) for k, v in value.items()}
    if isinstance(value, list):
        return [render_spec(v, variables) for v in value]
    return value
