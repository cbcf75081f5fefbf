"""Act-or-wait contrasts: a step's decision, the same point just before its event, and the event
moved before the job's task (issue #17). Used to train (``scripts/wait_pairs.py``) and to
measure whether a model reads the event at all (``benchmarks/trigger_probe.py``).

- **act**: an SOP case whose expected call answers a plant event (source System, level
  control, no ``request_id``: a sensor, not the outcome of a call), the newest event of its log;
- **wait**: the same log cut just before that event, labelled by the plant's SOP program
  (:class:`shopfloor.sop.SopProgram`), kept only where the program waits (the module's idle
  call) and where the cut log does not end with a call line;
- **early**: where the event came right after the module's task (its planning events of one
  time), the event moved before the task, kept where the program gives the act case's call.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from shopfloor.dataset.model import TestCase, TestPoint, split_new_events
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Module
from shopfloor.sop import SopProgram


def trigger_index(case: TestCase) -> int | None:
    """Index in the case's log of the plant event its decision answers: the newest event, if it
    is a plant event (source System, level control, not the outcome of a call)."""
    events = case.point.events
    if not events:
        return None
    last = events[-1]
    if last.source != "System" or last.level != "control" or (last.data or {}).get("request_id"):
        return None
    return len(events) - 1


def twin_case(case: TestCase, events: list, module: Module, contrast: str, expected: str, reason: str) -> TestCase:
    """The case ``case`` paired with: ``events`` as a decision point, with its label, tagged
    ``contrast=<contrast>`` and ``pair=<case id>``."""
    history, new = split_new_events(events, module)
    point = TestPoint(module=case.point.module, agent=case.point.agent, history=history, new=new)
    tags = dict(case.tags, contrast=contrast, pair=case.id)
    return TestCase(
        id=f"{case.id}-{contrast}", point=point, expected=expected, reason=reason, type="sop", tags=tags, prompt=None
    )


def wait_twin(case: TestCase, program: SopProgram, module: Module) -> TestCase | None:
    """The point just before the case's trigger event, if the SOP program waits there."""
    i = trigger_index(case)
    if i is None or i < 1:
        return None
    cut = case.point.events[:i]
    if any(r.id == cut[-1].rule for r in module.call_rules()):
        return None
    answer = program.decide(cut)
    if answer.call is not None and answer.call != module.idle_call():
        return None
    return twin_case(case, cut, module, "wait", module.idle_call(), answer.reason)


def early_twin(case: TestCase, program: SopProgram, module: Module) -> TestCase | None:
    """The case with its trigger event moved before the task events it directly follows, if
    the SOP program answers it with the same call."""
    i = trigger_index(case)
    events = case.point.events
    if i is None or i < 1:
        return None
    # The task block the event follows: its planning events (assigned, received) share one time.
    j = i
    while j > 0 and events[j - 1].level == "planning" and events[j - 1].t == events[i - 1].t:
        j -= 1
    if j == i:
        return None
    trigger = events[i].model_copy(update={"t": events[j].t})
    moved = events[:j] + [trigger] + events[j:i]
    answer = program.decide(moved)
    if answer.call != case.expected:
        return None
    return twin_case(case, moved, module, "early", case.expected, answer.reason)


@dataclass(frozen=True)
class Contrast:
    """One act case with its wait twin, and its early twin where there is one."""

    act: TestCase
    wait: TestCase
    early: TestCase | None

    def cases(self, early: bool = True) -> list[TestCase]:
        return [self.act, self.wait] + ([self.early] if early and self.early is not None else [])


def contrasts(cases: Iterable[TestCase], loaded: LoadedPlant, counter: list[int] | None = None) -> Iterator[Contrast]:
    """Every act case of ``cases`` (SOP cases whose call, not the idle one, answers a plant
    event) that has a wait twin, in order. ``counter``, if given, gets the number of act
    candidates looked at appended."""
    programs: dict[str, SopProgram] = {}
    candidates = 0
    for c in cases:
        module = loaded.plant.modules[c.point.module]
        if c.type != "sop" or c.expected == module.idle_call() or trigger_index(c) is None:
            continue
        candidates += 1
        program = programs.setdefault(c.point.module, SopProgram(loaded, c.point.module))
        wait = wait_twin(c, program, module)
        if wait is None:
            continue
        act = c.model_copy(update={"tags": dict(c.tags, contrast="act", pair=c.id)})
        yield Contrast(act, wait, early_twin(c, program, module))
    if counter is not None:
        counter.append(candidates)
