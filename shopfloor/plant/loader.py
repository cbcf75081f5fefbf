"""The one way to load a plant file: parse, validate in stages, resolve fragments.

Stages, each reported with ``file:line:col: path: message``:
1. schema (pydantic, ``extra="forbid"``);
2. cross references (every rule, SOP step, effect, agent and subscription names
   something declared; "Did you mean ...?" for near misses);
3. files (prompt templates exist and parse).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from pydantic import ValidationError

from shopfloor.hashing import digest
from shopfloor.plant import checks
from shopfloor.plant.components import COMPONENT_KINDS
from shopfloor.plant.effects import check_functions
from shopfloor.plant.models import Module, Plant
from shopfloor.registry import did_you_mean
from shopfloor.yamlpos import Loc, Positions, YamlSyntaxError, load_yaml


@dataclass(frozen=True)
class Problem:
    where: str  # file:line:col
    path: str  # modules.x.functions[3].params[0].type
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.path}: {self.message}" if self.path else f"{self.where}: {self.message}"


class PlantError(ValueError):
    """A plant file is broken. ``problems`` lists every finding of the failing stage."""

    def __init__(self, stage: str, problems: list[Problem]):
        self.stage = stage
        self.problems = problems
        super().__init__("\n".join(str(p) for p in problems))


def format_loc(loc: Loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _clean_loc(loc: Loc, positions: Positions) -> Loc:
    """Drop pydantic's internal loc parts (union tags, validator names) that are not data keys."""
    kept: tuple = ()
    for i, part in enumerate(loc):
        candidate = kept + (part,)
        if candidate in positions.marks or i == len(loc) - 1:
            if (
                i == len(loc) - 1
                and candidate not in positions.marks
                and isinstance(part, str)
                and ("[" in part or part in _UNION_TAGS)
            ):
                continue
            kept = candidate
    return kept


_UNION_TAGS: set[str] = set()


@dataclass
class LoadedPlant:
    """A validated plant with where it came from."""

    plant: Plant
    path: Path | None
    positions: Positions
    digest: str
    # For every resolved module part, the YAML location it was declared at.
    origins: dict[Loc, Loc] = field(default_factory=dict)

    @property
    def prompts_dir(self) -> Path:
        base = self.path.parent if self.path else Path.cwd()
        return (base / self.plant.plant.prompts).resolve()

    def where(self, loc: Loc) -> str:
        """file:line:col of a resolved-plant location (fragment parts point into the fragment)."""
        loc = tuple(loc)
        for n in range(len(loc), 0, -1):
            if loc[:n] in self.origins:
                return str(self.positions.find(self.origins[loc[:n]] + loc[n:]))
        return str(self.positions.find(loc))


def _resolve_fragments(plant: Plant) -> tuple[Plant, dict[Loc, Loc], list[tuple[Loc, str]]]:
    """Include each module's fragments: fragment parts first, own parts replace same ids; a
    module that declares no ``task_patterns`` takes the plant's."""
    origins: dict[Loc, Loc] = {}
    errors: list[tuple[Loc, str]] = []
    modules: dict[str, Module] = {}
    keys = {"components": "id", "functions": "name", "events": "id"}
    for mid, module in plant.modules.items():
        update = {}
        for section, key in keys.items():
            before: dict[str, tuple[object, Loc]] = {}
            after: dict[str, tuple[object, Loc]] = {}
            for u, frag_name in enumerate(module.use):
                frag = plant.fragments.get(frag_name)
                if frag is None:
                    if section == "components":
                        errors.append(
                            (
                                ("modules", mid, "use", u),
                                f"unknown fragment {frag_name!r}.{did_you_mean(frag_name, list(plant.fragments))}",
                            )
                        )
                    continue
                target = before if frag.placement == "before" else after
                for i, item in enumerate(getattr(frag, section)):
                    target[getattr(item, key)] = (item, ("fragments", frag_name, section, i))
            own = {
                getattr(item, key): (item, ("modules", mid, section, i))
                for i, item in enumerate(getattr(module, section))
            }
            # An own part replaces a fragment part of the same id in place.
            for part in (before, after):
                for k in list(part):
                    if k in own:
                        part[k] = own.pop(k)
            merged = list(before.values()) + list(own.values()) + list(after.values())
            update[section] = [item for item, _ in merged]
            for i, (_, origin) in enumerate(merged):
                origins[("modules", mid, section, i)] = origin
        reactions: dict[str, str] = {}
        for frag_name in module.use:
            frag = plant.fragments.get(frag_name)
            if frag is not None:
                reactions.update(frag.expected_reactions)
        reactions.update(module.expected_reactions)
        update["expected_reactions"] = reactions
        if module.task_patterns is None:
            update["task_patterns"] = list(plant.task_patterns)
        modules[mid] = module.model_copy(update=update)
    return plant.model_copy(update={"modules": modules}), origins, errors


def parse_plant(text: str, file: str = "<string>", path: Path | None = None, check_files: bool = True) -> LoadedPlant:
    try:
        data, positions = load_yaml(text, file)
    except YamlSyntaxError as exc:
        raise PlantError("yaml", [Problem(exc.where, "", exc.message)]) from None
    if not isinstance(data, dict):
        raise PlantError(
            "schema", [Problem(f"{file}:1:1", "", "a plant file is a mapping with `plant:` and `modules:` at the top")]
        )
    # Stage 1: schema.
    try:
        plant = Plant.model_validate(data)
    except ValidationError as exc:
        problems = []
        for err in exc.errors():
            loc = _clean_loc(tuple(err["loc"]), positions)
            msg = err["msg"]
            if err["type"] == "extra_forbidden":
                parent = loc[:-1]
                allowed = _allowed_fields(plant_data=data, loc=parent)
                msg = f"unknown field {loc[-1]!r}.{did_you_mean(str(loc[-1]), allowed)}"
                if allowed:
                    msg += f" Allowed: {', '.join(allowed)}"
            elif err["type"] == "union_tag_invalid":
                tag = err.get("input", {}).get("kind") if isinstance(err.get("input"), dict) else None
                msg = (
                    f"unknown component kind {tag!r}.{did_you_mean(str(tag), COMPONENT_KINDS.names())}"
                    f" Known: {', '.join(COMPONENT_KINDS.names())}"
                )
                loc = loc + ("kind",) if (loc + ("kind",)) in positions.marks else loc
            problems.append(Problem(str(positions.find(loc)), format_loc(loc), msg))
        raise PlantError("schema", problems) from None

    plant_digest = digest(text)
    resolved, origins, frag_errors = _resolve_fragments(plant)
    loaded = LoadedPlant(resolved, path, positions, plant_digest, origins)
    if frag_errors:
        raise PlantError("references", [Problem(loaded.where(loc), format_loc(loc), m) for loc, m in frag_errors])
    # Stage 2: cross references.

    findings = checks.check_references(resolved) + check_functions(resolved)
    problems = [Problem(loaded.where(loc), format_loc(loc), m) for loc, m in findings]
    if problems:
        raise PlantError("references", problems)
    # Stage 3: files.
    if check_files:
        problems = [Problem(loaded.where(loc), format_loc(loc), m) for loc, m in checks.check_files(loaded)]
        if problems:
            raise PlantError("files", problems)
    return loaded


def _allowed_fields(plant_data: dict, loc: Loc) -> list[str]:
    """Field names the model at ``loc`` accepts (for unknown-field hints)."""
    import typing

    from pydantic import BaseModel

    def model_for(annotation, node):
        """The pydantic model an annotation gives for data ``node`` (None if not a model)."""
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            return annotation
        if typing.get_origin(annotation) is typing.Annotated:  # the component union
            kind = node.get("kind") if isinstance(node, dict) else None
            return COMPONENT_KINDS.get(kind) if kind in COMPONENT_KINDS else None
        for arg in typing.get_args(annotation):
            m = model_for(arg, node)
            if m is not None:
                return m
        return None

    annotation: object = Plant
    node: object = plant_data
    for part in loc:
        try:
            node = node[part]  # type: ignore[index]
        except (KeyError, IndexError, TypeError):
            return []
        if isinstance(part, int):
            continue  # list item: same annotation (list[M]) narrows below
        model = model_for(annotation, None)
        if model is None or part not in model.model_fields:
            # dict[str, M] values are addressed by their key
            args = typing.get_args(annotation)
            annotation = args[-1] if args else None
            if annotation is None:
                return []
            continue
        annotation = model.model_fields[part].annotation
    model = model_for(annotation, node)
    return sorted(model.model_fields) if model is not None else []


def load_plant(path: str | Path, check_files: bool = True) -> LoadedPlant:
    """Load and validate a plant file; raise :class:`PlantError` naming file:line:col."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise PlantError("yaml", [Problem(str(path), "", f"cannot read plant file: {exc.strerror}")]) from None
    return parse_plant(text, str(path), path=path, check_files=check_files)
