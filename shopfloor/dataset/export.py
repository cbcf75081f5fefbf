"""Export a dataset for fine-tuning: OpenAI chat JSONL, TRL prompt/completion JSONL, a
Hugging Face ``datasets`` folder. Splits are by suite, so no scenario leaks across them.

The completion is the answer only (``{"reason", "command"}``); the prompt is rendered
from the plant and the templates now. In the TRL format the loss falls on the completion
only (TRL's default for prompt/completion data); the paper keeps prompt tokens out of the
loss too.
"""

from __future__ import annotations

import json
from pathlib import Path

from shopfloor.dataset.model import TestCase, answer_json, split_of
from shopfloor.plant.loader import LoadedPlant
from shopfloor.prompts import PromptRenderer

FORMATS = ("openai", "trl", "hf")


def render_case(renderer: PromptRenderer, case: TestCase) -> tuple[str, str]:
    """The prompt the case's agent would get now (its template, its history window) and the answer."""
    events = renderer.plant.agent_window(case.point.agent or "", case.point.events)
    prompt = renderer.operator(case.point.agent or case.point.module, events, history=case.point.events)
    return prompt, answer_json(case.reason, case.expected)


def split_cases(suites: dict[str, list[TestCase]], seed: int = 0) -> dict[str, list[TestCase]]:
    out: dict[str, list[TestCase]] = {"train": [], "validation": [], "test": []}
    for name, cases in sorted(suites.items()):
        out[split_of(name, seed)].extend(cases)
    return out


def rows(loaded: LoadedPlant, cases: list[TestCase], fmt: str) -> list[dict]:
    renderer = PromptRenderer(loaded)
    out = []
    for c in cases:
        prompt, completion = render_case(renderer, c)
        meta = {"id": c.id, "type": c.type, "module": c.point.module}
        if fmt == "openai":
            out.append(
                {"messages": [{"role": "user", "content": prompt}, {"role": "assistant", "content": completion}]}
            )
        else:
            out.append({"prompt": prompt, "completion": completion, **meta})
    return out


def export(
    loaded: LoadedPlant, suites: dict[str, list[TestCase]], fmt: str, out: Path, seed: int = 0
) -> dict[str, int]:
    """Write ``out/<split>.jsonl`` (openai, trl) or a DatasetDict folder (hf); return counts."""
    if fmt not in FORMATS:
        raise ValueError(f"unknown export format {fmt!r}; choose one of {', '.join(FORMATS)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    splits = split_cases(suites, seed)
    counts = {}
    if fmt == "hf":
        try:
            import datasets
        except ImportError:
            datasets = None
        if datasets is None or not hasattr(datasets, "DatasetDict"):  # not the library (e.g. a datasets/ folder)
            raise RuntimeError("the hf format needs the `datasets` package: pip install -e '.[train]'")
        columns = ("prompt", "completion", "id", "type", "module")

        def table(cs: list[TestCase]):
            data = rows(loaded, cs, "trl")
            return datasets.Dataset.from_dict({c: [r[c] for r in data] for c in columns})

        # An empty split does not load back in datasets 5.x: leave it out.
        dd = datasets.DatasetDict({name: table(cs) for name, cs in splits.items() if cs})
        dd.save_to_disk(str(out))
        return {k: len(v) for k, v in splits.items()}
    for name, cs in splits.items():
        with (out / f"{name}.jsonl").open("w", encoding="utf-8") as f:
            for row in rows(loaded, cs, fmt):
                f.write(json.dumps(row, ensure_ascii=False) + "\n")
        counts[name] = len(cs)
    return counts
