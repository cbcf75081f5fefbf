"""Training examples from a dataset: prompt and completion token ids, with the prompt masked.

The prompt is rendered from the plant and the templates now, exactly as
:func:`shopfloor.dataset.export.render_case` does (the case's agent's template and
history window), and tokenized the way the embedded
runtime does (``shopfloor.llm.local``): the static prefix with BOS, then the event log
and the rest without, so the model trains on the token sequence it will see. The
completion is the answer in the layout of the runtime's answer grammar and of the
prompt's own example (``{"reason":"...", "command":"..."}``) followed by EOS; only its
tokens carry labels (:data:`IGNORE` elsewhere). A plan dataset (``shopfloor dataset
plans``) gives manager examples instead: the manager prompt for the order, and the plan
in the plan grammar's layout (:meth:`ExampleBuilder.build_plan`).

Too long examples (``max_tokens``) are re-rendered with fewer events of the history,
oldest first (the new events are always kept); one that does not fit even then is
skipped. Both are counted in :class:`BuildReport`.
"""

from __future__ import annotations

import hashlib
import json
import random
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from shopfloor.calls import CallError, canonical_text
from shopfloor.dataset.export import split_cases
from shopfloor.dataset.model import TestCase, dataset_plant_file, read_dataset, split_of
from shopfloor.dataset.plans import PlanCase, is_plan_dataset, load_plan_cases, plan_json
from shopfloor.llm.grammar import REASON_MAX  # the answer grammar's reason length: training cuts as it does
from shopfloor.plant.loader import LoadedPlant, load_plant
from shopfloor.prompts import PromptRenderer

IGNORE = -100  # label of a position without loss (PyTorch's cross-entropy ignore_index)
# Characters the answer grammar never lets a reason hold: quotes, backslashes, controls.
_REASON_FORBIDDEN = re.compile(r'["\\\x00-\x1f\x7f]+')


class Tokenizer(Protocol):
    """What training needs of a tokenizer (see :mod:`shopfloor.finetune.tokenization`)."""

    eos_id: int

    def encode(self, text: str, bos: bool = False) -> list[int]: ...

    def decode(self, ids: Sequence[int]) -> str: ...


def grammar_reason(reason: str, limit: int = REASON_MAX) -> str:
    """The reason as the answer grammar can write it: one line, no quotes, at most ``limit``."""
    text = _REASON_FORBIDDEN.sub(" ", reason.replace('"', "'")).strip()
    text = re.sub(r"\s{2,}", " ", text)
    if len(text) > limit:
        cut = text[:limit].rsplit(" ", 1)[0] if " " in text[:limit] else text[:limit]
        text = cut.rstrip(" ,;:")
    return text or "SOP step"


def completion_text(reason: str, command: str) -> str:
    """The answer in the runtime grammar's layout: ``{"reason":"...", "command":"..."}``."""
    return '{"reason":"' + grammar_reason(reason) + '", "command":"' + command + '"}'


@dataclass
class Example:
    """One case as token ids: ``input_ids = prompt_ids + completion_ids`` (EOS last)."""

    id: str
    module: str
    type: str
    expected: str
    prompt_ids: list[int]
    completion_ids: list[int]
    history_dropped: int = 0
    # The module's functions in the case's own plant (a mixture may hold several plants).
    functions: dict | None = field(default=None, repr=False, compare=False)

    @property
    def input_ids(self) -> list[int]:
        return self.prompt_ids + self.completion_ids

    @property
    def labels(self) -> list[int]:
        """:data:`IGNORE` on every prompt token, the token itself on every completion token."""
        return [IGNORE] * len(self.prompt_ids) + list(self.completion_ids)

    def __len__(self) -> int:
        return len(self.prompt_ids) + len(self.completion_ids)


@dataclass
class BuildReport:
    examples: int = 0
    shortened: int = 0  # re-rendered with fewer history events
    history_events_dropped: int = 0
    skipped: list[str] = field(default_factory=list)  # ids that do not fit even with no history
    max_len: int = 0
    mean_len: float = 0.0

    def as_dict(self) -> dict:
        return {
            "examples": self.examples,
            "shortened": self.shortened,
            "history_events_dropped": self.history_events_dropped,
            "skipped": len(self.skipped),
            "skipped_ids": self.skipped[:50],
            "max_tokens_seen": self.max_len,
            "mean_tokens": round(self.mean_len, 1),
        }


class ExampleBuilder:
    """Renders and tokenizes cases of one plant (prefix tokens cached per module)."""

    def __init__(self, loaded: LoadedPlant, tokenizer: Tokenizer, max_tokens: int | None = None) -> None:
        self.loaded = loaded
        self.tokenizer = tokenizer
        self.max_tokens = max_tokens
        self.renderer = PromptRenderer(loaded)
        self._prefix_ids: dict[str, list[int]] = {}

    def window(self, case: TestCase) -> tuple[list, list]:
        """(history, new) events the case's agent is shown: its last ``history`` events, as
        :func:`shopfloor.dataset.export.render_case` and the live agent show them."""
        point = case.point
        events = self.loaded.plant.agent_window(point.agent or "", point.events)
        n_new = min(len(point.new), len(events))
        return events[: len(events) - n_new], events[len(events) - n_new :]

    def prompt_ids(self, case: TestCase, history_keep: int | None = None) -> list[int]:
        """Token ids of the case's prompt, showing only the last ``history_keep`` history events."""
        point = case.point
        history, new = self.window(case)
        if history_keep is not None:
            history = history[len(history) - history_keep :]
        prefix, rest = self.renderer.operator_parts(point.agent or point.module, history + new, history=point.events)
        ids = self._prefix_ids.get(prefix)
        if ids is None:
            ids = self._prefix_ids.setdefault(prefix, self.tokenizer.encode(prefix, bos=True))
        return ids + self.tokenizer.encode(rest)

    def completion_ids(self, case: TestCase) -> list[int]:
        functions = self.loaded.plant.modules[case.point.module].function_map
        try:
            command = canonical_text(case.expected, functions)
        except CallError as exc:
            raise ValueError(f"case {case.id}: expected call {case.expected!r} is not a call: {exc}") from None
        return self.tokenizer.encode(completion_text(case.reason, command)) + [self.tokenizer.eos_id]

    def build_plan(self, case: PlanCase) -> Example | None:
        """A manager case: the manager prompt for the order (its static prefix with BOS, the
        order part without, as the runtime tokenizes them), the plan in the plan grammar's
        layout + EOS as the completion; None if longer than ``max_tokens``."""
        prefix, rest = self.renderer.manager_parts(case.order)
        ids = self._prefix_ids.get(prefix)
        if ids is None:
            ids = self._prefix_ids.setdefault(prefix, self.tokenizer.encode(prefix, bos=True))
        prompt = ids + self.tokenizer.encode(rest)
        text = plan_json(case.reason, case.tasks)
        completion = self.tokenizer.encode(text) + [self.tokenizer.eos_id]
        if self.max_tokens is not None and len(prompt) + len(completion) > self.max_tokens:
            return None
        return Example(case.id, "manager", "plan", text, prompt, completion)

    def build(self, case: TestCase | PlanCase) -> Example | None:
        """The case as an :class:`Example`, shortened to ``max_tokens``; None if it cannot fit."""
        if isinstance(case, PlanCase):
            return self.build_plan(case)
        completion = self.completion_ids(case)
        prompt = self.prompt_ids(case)
        n_history = len(self.window(case)[0])
        keep = n_history
        limit = self.max_tokens
        if limit is not None and len(prompt) + len(completion) > limit:
            # The longest suffix of the history that fits (binary search on the count kept).
            lo, hi, best = 0, n_history - 1, None
            while lo <= hi:
                mid = (lo + hi) // 2
                ids = self.prompt_ids(case, mid)
                if len(ids) + len(completion) <= limit:
                    best, lo = (mid, ids), mid + 1
                else:
                    hi = mid - 1
            if best is None:
                return None
            keep, prompt = best
        return Example(
            case.id,
            case.point.module,
            case.type,
            case.expected,
            prompt,
            completion,
            history_dropped=n_history - keep,
            functions=self.loaded.plant.modules[case.point.module].function_map,
        )

    def build_all(self, cases: Sequence[TestCase]) -> tuple[list[Example], BuildReport]:
        return build_examples(cases, lambda case: self)


def build_examples(cases: Sequence, builder_of) -> tuple[list[Example], BuildReport]:
    """Every case as an :class:`Example` by its own builder (``builder_of(case)``: one per
    plant in a mixture of plants), with what was shortened or skipped."""
    report = BuildReport()
    out: list[Example] = []
    for case in cases:
        ex = builder_of(case).build(case)
        if ex is None:
            report.skipped.append(case.id)
            continue
        if ex.history_dropped:
            report.shortened += 1
            report.history_events_dropped += ex.history_dropped
        out.append(ex)
    report.examples = len(out)
    if out:
        report.max_len = max(len(e) for e in out)
        report.mean_len = sum(len(e) for e in out) / len(out)
    return out, report


def manifest_digest(dataset: Path) -> str | None:
    """sha256 of the dataset's ``manifest.json`` (what the card records), None without one."""
    path = Path(dataset) / "manifest.json"
    if not path.is_file():
        return None
    return hashlib.sha256(path.read_bytes()).hexdigest()


@dataclass
class DatasetSplits:
    train: list[TestCase]
    validation: list[TestCase]
    test: list[TestCase]
    suites: dict[str, str]  # suite → split
    manifest: dict | None
    # Cases made on another plant than the one training was given (a dataset whose manifest
    # names its own plant file, e.g. a generated variant): id(case) → that plant.
    case_plants: dict[int, LoadedPlant] = field(default_factory=dict, repr=False)

    def plant_for(self, case, default: LoadedPlant) -> LoadedPlant:
        return self.case_plants.get(id(case), default)

    @property
    def plants(self) -> list[LoadedPlant]:
        """The plants of the cases made on another plant (each once)."""
        seen: dict[int, LoadedPlant] = {}
        for lp in self.case_plants.values():
            seen.setdefault(id(lp), lp)
        return list(seen.values())

    def counts(self) -> dict[str, int]:
        return {"train": len(self.train), "validation": len(self.validation), "test": len(self.test)}


def plant_of_dataset(dataset: Path, default: LoadedPlant, cache: dict[Path, LoadedPlant] | None = None) -> LoadedPlant:
    """The plant a dataset's cases are rendered with: the plant file its manifest names
    (``plant_file``, a generated variant's own) when that is another plant than
    ``default``, else ``default``."""
    path = dataset_plant_file(Path(dataset))
    if path is None or (default.path is not None and default.path.resolve() == path):
        return default
    cache = {} if cache is None else cache
    if path not in cache:
        cache[path] = load_plant(path)
    return cache[path]


def load_splits(
    dataset: Path, loaded: LoadedPlant, split_seed: int = 0, holdout_fault: str | None = None
) -> DatasetSplits:
    """The suites of ``dataset`` split by suite (:func:`shopfloor.dataset.export.split_cases`).

    ``split_seed`` 0 is the split ``shopfloor dataset export`` and ``shopfloor eval
    --split`` use, so the validation and test suites are the same ones there.

    Checks that the dataset was made for this plant (by name) and that its cases name
    modules of the plant."""
    dataset = Path(dataset)
    if not dataset.is_dir():
        raise FileNotFoundError(
            f"{dataset}: no such dataset directory (expected suites *.jsonl and "
            "manifest.json, as `shopfloor dataset` writes them)"
        )
    if is_plan_dataset(dataset):
        # Orders and plans for the manager: each case carries its split (test phrasings apart).
        plan_manifest, cases = load_plan_cases(dataset, loaded)
        by = {name: [c for c in cases if c.split == name] for name in ("train", "validation", "test")}
        return DatasetSplits(by["train"], by["validation"], by["test"], {}, plan_manifest)
    manifest, suites = read_dataset(dataset)
    if not suites:
        raise ValueError(f"{dataset}: no suites (*.jsonl) in this directory")
    plant = loaded.plant
    if manifest is not None and manifest.plant != plant.name:
        raise ValueError(
            f"{dataset}: made for plant {manifest.plant!r}, not {plant.name!r}; "
            f"pass --plant plants/{manifest.plant}.yaml"
        )
    for name, cases in suites.items():
        for c in cases:
            if c.point.module not in plant.modules:
                raise ValueError(
                    f"{dataset}/{name}.jsonl: case {c.id} names module {c.point.module!r}, "
                    f"which plant {plant.name!r} does not have"
                )
    split = split_cases(suites, split_seed)
    owner = {name: split_of(name, split_seed) for name in suites}
    if holdout_fault:
        # The overfitting check: no scenario with this fault reaches training at all.
        split["train"] = [c for c in split["train"] if c.tags.get("scenario_fault") != holdout_fault]
    return DatasetSplits(
        split["train"],
        split["validation"],
        split["test"],
        owner,
        json.loads(manifest.model_dump_json()) if manifest else None,
    )


@dataclass(frozen=True)
class DatasetPart:
    """One ``--dataset`` of a mixture: a dataset directory, and optionally how many of its
    train cases to take (a seeded sample; validation and test stay whole)."""

    path: Path
    train_sample: int | None = None

    @classmethod
    def parse(cls, text: str | Path) -> DatasetPart:
        """``PATH`` or ``PATH:N`` (N train cases sampled, e.g. ``datasets/lab_b:200`` as replay)."""
        text = str(text)
        m = re.fullmatch(r"(.+):(\d+)", text)
        if m and not Path(text).exists():
            n = int(m.group(2))
            if n <= 0:
                raise ValueError(f"--dataset {text}: the train sample size must be positive")
            return cls(Path(m.group(1)), n)
        return cls(Path(text))

    def __str__(self) -> str:
        return f"{self.path}:{self.train_sample}" if self.train_sample else str(self.path)


def load_mixture(
    parts: Sequence[DatasetPart],
    loaded: LoadedPlant,
    holdout_fault: str | None = None,
    sample_seed: int = 0,
    operator_options: dict | None = None,
) -> tuple[DatasetSplits, list[dict]]:
    """The splits of several datasets, concatenated in order (each split by suite as
    :func:`load_splits` does, so each one's test suites stay out of training), with a
    seeded sample of the train cases of the parts that ask for one. Returns the splits and,
    per part, what the card records (path, manifest digest, sample, counts).
    ``operator_options``: set on every operator of every part's plant (the prompt layout the
    model is trained for, e.g. ``sop_calls``; :meth:`Plant.set_operator_options`)."""
    if not parts:
        raise ValueError("no dataset given")
    train: list[TestCase] = []
    validation: list[TestCase] = []
    test: list[TestCase] = []
    suites: dict[str, str] = {}
    info: list[dict] = []
    manifest = None
    case_plants: dict[int, LoadedPlant] = {}
    plant_cache: dict[Path, LoadedPlant] = {}
    for i, part in enumerate(parts):
        part_plant = plant_of_dataset(part.path, loaded, plant_cache)
        if operator_options:
            part_plant.plant.set_operator_options(**operator_options)
        s = load_splits(part.path, part_plant, holdout_fault=holdout_fault)
        if part_plant is not loaded:
            for c in s.train + s.validation + s.test:
                case_plants[id(c)] = part_plant
        available = len(s.train)
        chosen = s.train
        if part.train_sample is not None and part.train_sample < available:
            chosen = sorted(s.train, key=lambda c: c.id)
            random.Random(sample_seed * 7919 + i).shuffle(chosen)
            chosen = sorted(chosen[: part.train_sample], key=lambda c: c.id)
        train += chosen
        validation += s.validation
        test += s.test
        suites.update({f"{part.path}/{name}": split for name, split in s.suites.items()})
        manifest = manifest or s.manifest
        info.append(
            {
                "dataset": str(part.path),
                "plant": part_plant.plant.name,
                "plant_digest": part_plant.digest,
                "manifest_sha256": manifest_digest(part.path),
                "train_sample": part.train_sample,
                "train_available": available,
                "cases": {"train": len(chosen), "validation": len(s.validation), "test": len(s.test)},
            }
        )
    return DatasetSplits(train, validation, test, suites, manifest, case_plants), info


def parse_oversample(text: str) -> tuple[str, str, int]:
    """``TAG=VALUE:K`` → (tag, value, K): train cases with that tag appear K times (e.g.
    ``learner=wrong:4``, the on-policy mistakes, few among many right answers)."""
    m = re.fullmatch(r"([A-Za-z_][\w.-]*)=([^:]+):(\d+)", text.strip())
    if not m or int(m.group(3)) < 2:
        raise ValueError(f"--oversample {text!r}: expected TAG=VALUE:K with K >= 2, e.g. learner=wrong:4")
    return m.group(1), m.group(2), int(m.group(3))


def reshape(
    splits: DatasetSplits,
    oversample: tuple[str, str, int] | None = None,
    validation_limit: int | None = None,
    seed: int = 0,
) -> dict:
    """Oversample tagged train cases (repeated; training shuffles every epoch) and cap the
    validation split at a seeded sample, in place; returns what the card records."""
    record: dict = {}
    if oversample is not None:
        key, value, times = oversample
        tagged = [c for c in splits.train if c.tags.get(key) == value]
        splits.train = splits.train + tagged * (times - 1)
        record["oversample"] = {
            "spec": f"{key}={value}:{times}",
            "cases": len(tagged),
            "extra_examples": len(tagged) * (times - 1),
        }
    available = len(splits.validation)
    if validation_limit is not None and validation_limit < available:
        chosen = list(splits.validation)
        random.Random(seed).shuffle(chosen)
        splits.validation = sorted(chosen[:validation_limit], key=lambda c: c.id)
        record["validation_sample"] = {"cases": validation_limit, "of": available}
    return record
