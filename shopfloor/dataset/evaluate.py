"""Evaluate answerers (models, or the SOP program) on test cases, the way the paper does.

An *answerer* takes a test case and returns ``(reason, command, raw, latency_s)``; the
LLM answerer renders the prompt with the current plant and templates. Scores per case:
strict and lenient command correctness, reason similarity to the reference and, when a
judge is given, a 1-5 plausibility grade. Tables split all / sop / unexpected.
"""

from __future__ import annotations

import json
import re
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

from shopfloor.dataset import metrics
from shopfloor.dataset.model import TestCase
from shopfloor.llm.answer import answer_fields
from shopfloor.plant.loader import LoadedPlant
from shopfloor.progress import Progress
from shopfloor.prompts import PromptRenderer
from shopfloor.sop import SopProgram

Answer = tuple[str | None, str | None, str, float]  # reason, command, raw output, latency
Answerer = Callable[[TestCase], Answer]

JUDGE_RUBRIC = """You grade the reason an operator agent of an industrial automation module gave for its action.
Event log the agent saw (most recent last):
{events}

Reference action: {expected}
Reference reason: {reference}
Agent's action: {got}
Agent's reason: {reason}

Grade the plausibility of the agent's reason from 1 to 5:
5 = correct and complete: it names the event that triggers the action and why the action follows (SOP step or failure);
4 = correct with a minor omission; 3 = partly right or vague; 2 = mostly wrong; 1 = wrong, missing or unrelated.
Answer with the digit only."""


def sop_program_answerer(loaded: LoadedPlant) -> Answerer:
    programs: dict[str, SopProgram] = {}

    def answer(case: TestCase) -> Answer:
        prog = programs.get(case.point.module) or programs.setdefault(
            case.point.module, SopProgram(loaded, case.point.module)
        )
        t0 = time.perf_counter()
        a = prog.decide(case.point.events)
        return a.reason, a.call, a.call or "", time.perf_counter() - t0

    return answer


def model_answerer(
    loaded: LoadedPlant, backend, model: str, grammar: bool = True, renderer: PromptRenderer | None = None
) -> Answerer:
    """Ask ``backend`` (a :class:`~shopfloor.llm.backend.ModelBackend`) as an operator agent would."""
    from shopfloor.llm.backend import ModelRequest
    from shopfloor.plant.models import Decoding

    renderer = renderer or PromptRenderer(loaded)

    def answer(case: TestCase) -> Answer:
        mid = case.point.module
        module = loaded.plant.modules[mid]
        agent_id = case.point.agent or mid
        agent = loaded.plant.agents.get(agent_id)
        decoding = (agent.decoding if agent else Decoding()).model_copy(update={"grammar": grammar})
        events = loaded.plant.agent_window(agent_id, case.point.events)
        prefix, rest = renderer.operator_parts(agent_id, events, history=case.point.events)
        req = ModelRequest(
            model=model,
            prefix=prefix,
            rest=rest,
            functions=module.functions,
            decoding=decoding,
            module_id=mid,
            events=events,
        )
        t0 = time.perf_counter()
        reply = backend.complete(req)
        latency = reply.latency_s or time.perf_counter() - t0
        reason, command = answer_fields(reply.text)
        return reason, command, reply.text, latency

    return answer


@dataclass
class Judge:
    backend: object
    model: str

    def grade(self, case: TestCase, reason: str | None, got: str | None) -> int | None:
        from shopfloor.llm.backend import ModelRequest
        from shopfloor.plant.models import Decoding

        prompt = JUDGE_RUBRIC.format(
            events="\n".join(e.line() for e in case.point.events[-30:]),
            expected=case.expected,
            reference=case.reason,
            got=got,
            reason=reason,
        )
        req = ModelRequest(
            model=self.model,
            prefix=prompt,
            rest="",
            functions=None,
            decoding=Decoding(max_tokens=4),
            role="judge",
            response="text",
        )
        try:
            m = re.search(r"[1-5]", self.backend.complete(req).text)
        except Exception:
            return None
        return int(m.group()) if m else None


def prefix_order(cases: list[TestCase]) -> list[int]:
    """The order to ask the cases in: grouped by agent (module, agent; groups in order of first
    appearance), so consecutive cases share the prompt's static prefix, which the embedded model
    keeps in its live KV cache; within a group sorted by event log (lines compared in order, then
    the case's own position), so a case whose log extends another's comes right after it and the
    events both logs share are reused too."""
    first: dict[tuple[str, str], int] = {}
    for i, case in enumerate(cases):
        first.setdefault((case.point.module, case.point.agent or case.point.module), i)

    def key(i: int) -> tuple[int, list[str], int]:
        point = cases[i].point
        return first[(point.module, point.agent or point.module)], [e.line() for e in point.events], i

    return sorted(range(len(cases)), key=key)


def evaluate(
    loaded: LoadedPlant,
    cases: list[TestCase],
    answerer: Answerer,
    model: str,
    dataset: str,
    judge: Judge | None = None,
    concurrency: int = 1,
    progress: Progress | bool = True,
    group: bool = True,
) -> dict:
    """Score ``answerer`` on ``cases``; return the report (see the module docstring).

    ``progress``: True reports each case on stderr (n/N, the running strict and lenient
    accuracy; a live bar on a terminal, a line every few seconds elsewhere), a
    :class:`~shopfloor.progress.Progress` reports there (its ``total`` set to the cases),
    False is silent. Cases are asked in :func:`prefix_order` (in their own order when ``group`` is
    False); the report lists them in their own order."""
    results: list[dict | None] = [None] * len(cases)
    if isinstance(progress, Progress):
        bar, own = progress, False
        bar.total = len(cases)
    else:
        bar, own = Progress(f"eval {model}", len(cases), enabled=bool(progress)), True

    def one(i: int) -> None:
        case = cases[i]
        fm = loaded.plant.modules[case.point.module].function_map
        try:
            reason, got, _raw, latency = answerer(case)
            error = None
        except Exception as exc:  # a model error scores as a miss, and is reported
            reason, got, latency, error = None, None, 0.0, str(exc)[:300]
        row = {
            "id": case.id,
            "type": case.type,
            "module": case.point.module,
            "expected": case.expected,
            "got": got,
            "strict": metrics.strict(got, case.expected, fm),
            "lenient": metrics.lenient(got, case.expected, fm),
            "reason": reason,
            "reason_similarity": metrics.reason_similarity(reason, case.reason),
            "plausibility": judge.grade(case, reason, got) if judge else None,
            "latency_s": round(latency, 4),
        }
        if error:
            row["error"] = error
        results[i] = row

    done = strict = lenient = 0
    order = prefix_order(cases) if group else list(range(len(cases)))
    with ThreadPoolExecutor(max_workers=max(1, concurrency)) as pool:
        for i, _ in zip(order, pool.map(one, order), strict=True):
            row = results[i]
            done += 1
            strict += bool(row and row["strict"])
            lenient += bool(row and row["lenient"])
            bar.update(done, f"strict {strict / done:.1%} lenient {lenient / done:.1%}")
    if own:
        bar.close()
    rows = [r for r in results if r is not None]
    return {"model": model, "dataset": dataset, **metrics.summarize(rows), "cases": rows}


def table(reports: list[dict]) -> str:
    """The paper's Table II layout: rows all / sop / unexpected, one column per model."""
    head = f"{'':<12}" + "".join(f"{r['model'][:26]:>28}" for r in reports)
    lines = [head, f"{'':<12}" + "".join(f"{'strict / lenient (n)':>28}" for _ in reports)]
    for part in ("overall", "sop", "unexpected"):
        cells = []
        for r in reports:
            b = r[part]
            if not b["n"]:
                cells.append(f"{'-':>28}")
                continue
            cell = f"{b['strict'] * 100:5.1f}% / {b['lenient'] * 100:5.1f}% ({b['n']})"
            cells.append(f"{cell:>28}")
        lines.append(f"{part:<12}" + "".join(cells))
    return "\n".join(lines)


def failed_model(report: dict) -> str | None:
    """The error of a model that answered no case at all (it did not load, say), else None:
    such a report is no measurement, and must not read as a score of 0 %."""
    cases = report["cases"]
    if cases and all(c.get("error") for c in cases):
        return cases[0]["error"]
    return None


def misses(report: dict) -> str:
    out = [f"misses of {report['model']}:"]
    for c in report["cases"]:
        if not c["lenient"]:
            got = f"error: {c['error']}" if c.get("error") else f"got {c['got']}"
            out.append(f"  {c['id']} [{c['type']}] expected {c['expected']}  {got}")
    return "\n".join(out)


def dump(report: dict) -> str:
    return json.dumps(report, indent=2, ensure_ascii=False)
