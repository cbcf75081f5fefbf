"""Evaluation asks the embedded model cases grouped by agent (shared prompt prefix) and by event
log within a group, and reports them in their own order."""

from __future__ import annotations

from shopfloor.dataset.evaluate import evaluate, prefix_order
from shopfloor.dataset.model import TestCase, TestPoint
from shopfloor.events import Event
from shopfloor.plant.loader import load_plant

from .conftest import ROOT


def _case(cid: str, module: str, texts: list[str]) -> TestCase:
    events = [Event(t=43200 + i, scope=module, source="Operator", text=t) for i, t in enumerate(texts)]
    return TestCase(
        id=cid,
        point=TestPoint(module=module, history=events[:-1], new=events[-1:]),
        expected="no_action()",
        type="sop",
    )


CASES = [
    _case("s1", "storage_station", ["b", "c"]),
    _case("r1", "robot", ["x"]),
    _case("s2", "storage_station", ["a"]),
    _case("r2", "robot", ["x", "y"]),
    _case("s3", "storage_station", ["b"]),
    _case("s4", "storage_station", ["b", "c", "d"]),
]


def test_prefix_order_groups_by_agent_then_event_log():
    order = [CASES[i].id for i in prefix_order(CASES)]
    # storage first (it appears first); within it "a" < "b" < "b c" < "b c d": each log right after its prefix
    assert order == ["s2", "s3", "s1", "s4", "r1", "r2"]


def test_evaluate_asks_in_prefix_order_and_reports_in_file_order():
    lab = load_plant(ROOT / "plants" / "lab.yaml")
    asked: list[str] = []

    def answerer(case):
        asked.append(case.id)
        return "r", "no_action()", "", 0.0

    report = evaluate(lab, CASES, answerer, "m", "d", progress=False)
    assert asked == ["s2", "s3", "s1", "s4", "r1", "r2"]
    assert [c["id"] for c in report["cases"]] == [c.id for c in CASES]
    asked.clear()
    evaluate(lab, CASES, answerer, "m", "d", progress=False, group=False)
    assert asked == [c.id for c in CASES]
