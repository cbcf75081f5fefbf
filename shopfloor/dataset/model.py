"""Test points, test cases, test suites and datasets (the paper's evaluation data).

A test point is what an agent had seen (``history``) and the ``new`` events it must
answer; the prompt is rendered from the plant and the templates at use time, not stored.
A test case adds the reference answer and its type (``sop`` or ``unexpected``). A suite
holds the cases of one operational scenario. A dataset is a directory of suites in JSON
Lines with a ``manifest.json``.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from shopfloor.events import Event
from shopfloor.plant.models import Module
from shopfloor.sop import compile_rule

CaseType = Literal["sop", "unexpected"]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


#: Events a test point keeps before its decision: more than one prompt shows (an agent's
#: ``history``), so that agents with a longer window can be evaluated on the same cases, and so
#: that what a prompt takes from beyond its window (the module's current task) is still there.
POINT_HISTORY = 60


class TestPoint(_Model):
    __test__ = False  # not a pytest class
    module: str = Field(description="Module id of the agent that answers.")
    agent: str | None = Field(None, description="Agent id, when known.")
    history: list[Event] = Field(default_factory=list, description="Events seen before.")
    new: list[Event] = Field(min_length=1, description="The new events to answer.")

    @property
    def events(self) -> list[Event]:
        return self.history + self.new


class TestCase(_Model):
    __test__ = False
    v: Literal[1] = 1
    id: str
    point: TestPoint
    expected: str = Field(description="Reference call, canonical text.")
    reason: str = ""
    type: CaseType
    tags: dict[str, str] = Field(default_factory=dict)
    prompt: str | None = Field(None, description="A rendered copy, for export only.")


class Manifest(_Model):
    v: Literal[1] = 1
    plant: str
    plant_digest: str
    plant_file: str | None = Field(
        None,
        description="The plant file the cases were made on, relative to the dataset directory "
        "(a generated variant's own file; training and evaluation render its prompts with it).",
    )
    generator: str
    seed: int | None = None
    params: dict[str, Any] = Field(default_factory=dict)
    suites: dict[str, int] = Field(default_factory=dict, description="Suite name → number of cases.")
    counts: dict[str, dict[str, int]] = Field(default_factory=dict)


def split_new_events(events: list[Event], module: Module | str) -> tuple[list[Event], list[Event]]:
    """Split a log into (history, new): new = the events after the module's last call.

    A call is an event of the module's scope made by one of its call rules
    (:meth:`Module.call_rules`): by the rule id it carries, or, for a log read back from
    text, by that rule's sentence. A display name instead of a module means a module with
    the built-in call rule."""
    if isinstance(module, str):
        name, rules = module, Module(name=module, role="").call_rules()
    else:
        name, rules = module.name, module.call_rules()
    ids = {r.id for r in rules}
    compiled = [(compile_rule(r.id, r), r.source) for r in rules]

    def is_call(e: Event) -> bool:
        if e.scope != name:
            return False
        if e.rule is not None:
            return e.rule in ids
        for rule, source in compiled:
            got = rule.match(e.text.strip())
            if got is not None and e.source == source and got.get("module", name) == name:
                return True
        return False

    last_call = -1
    for i, e in enumerate(events):
        if is_call(e):
            last_call = i
    if last_call == -1 or last_call == len(events) - 1:
        return events[:-1], events[-1:]
    return events[: last_call + 1], events[last_call + 1 :]


def counts(cases: list[TestCase]) -> dict[str, dict[str, int]]:
    return {
        "type": dict(Counter(c.type for c in cases)),
        "module": dict(Counter(c.point.module for c in cases)),
        "fault": dict(Counter(c.tags["fault"] for c in cases if "fault" in c.tags)),
        "total": {"cases": len(cases)},
    }


def write_suite(directory: Path, name: str, cases: list[TestCase]) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{name}.jsonl"
    with path.open("w", encoding="utf-8") as f:
        for c in cases:
            f.write(c.model_dump_json(exclude_none=True) + "\n")
    return path


def write_dataset(directory: Path, suites: dict[str, list[TestCase]], manifest: Manifest) -> Manifest:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    for old in directory.glob("*.jsonl"):
        old.unlink()
    for name, cases in suites.items():
        write_suite(directory, name, cases)
    all_cases = [c for cs in suites.values() for c in cs]
    manifest = manifest.model_copy(
        update={"suites": {n: len(c) for n, c in suites.items()}, "counts": counts(all_cases)}
    )
    (directory / "manifest.json").write_text(manifest.model_dump_json(indent=2) + "\n", encoding="utf-8")
    return manifest


def dataset_plant_file(directory: Path, manifest: Manifest | None = None) -> Path | None:
    """The plant file a dataset directory names in its manifest (``plant_file``), or None.

    Raises ``ValueError`` when the manifest names a file that is not there."""
    directory = Path(directory)
    if manifest is None:
        mpath = directory / "manifest.json"
        if not mpath.is_file():
            return None
        manifest = Manifest.model_validate_json(mpath.read_text(encoding="utf-8"))
    if not manifest.plant_file:
        return None
    path = (directory / manifest.plant_file).resolve()
    if not path.is_file():
        raise ValueError(f"{directory}/manifest.json: plant_file {manifest.plant_file!r} does not exist ({path})")
    return path


def read_dataset(directory: Path) -> tuple[Manifest | None, dict[str, list[TestCase]]]:
    directory = Path(directory)
    manifest = None
    mpath = directory / "manifest.json"
    if mpath.is_file():
        manifest = Manifest.model_validate_json(mpath.read_text(encoding="utf-8"))
    suites = {}
    for path in sorted(directory.glob("*.jsonl")):
        cases = []
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if line.strip():
                try:
                    cases.append(TestCase.model_validate_json(line))
                except ValueError as exc:
                    raise ValueError(f"{path}:{i}: not a test case: {str(exc)[:300]}") from None
        suites[path.stem] = cases
    return manifest, suites


def split_of(suite: str, seed: int = 0, ratios: tuple[float, float, float] = (0.8, 0.1, 0.1)) -> str:
    """train / validation / test for a whole suite (so no scenario leaks across splits)."""
    h = int(hashlib.sha256(f"{seed}:{suite}".encode()).hexdigest()[:8], 16) / 0xFFFFFFFF
    if h < ratios[0]:
        return "train"
    if h < ratios[0] + ratios[1]:
        return "validation"
    return "test"


def answer_json(reason: str, command: str) -> str:
    return json.dumps({"reason": reason, "command": command}, ensure_ascii=False)
