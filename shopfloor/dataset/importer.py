"""Import the reference work's JSON Lines test points (agent, id, type, events,
expected_command, reference_reason) as test cases of a plant."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from shopfloor.calls import CallError, canonical_text, parse_and_bind
from shopfloor.dataset.model import TestCase, TestPoint, split_new_events
from shopfloor.events import EventParseError, parse_event_log
from shopfloor.plant.loader import LoadedPlant


@dataclass
class ImportReport:
    cases: list[TestCase] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


REQUIRED = ("agent", "id", "type", "events", "expected_command")


def import_reference_jsonl(path: Path, loaded: LoadedPlant) -> ImportReport:
    """Read ``path``; unknown agents, functions and malformed lines are reported, never guessed."""
    report = ImportReport()
    plant = loaded.plant
    for n, line in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip():
            continue
        where = f"{path}:{n}"
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            report.problems.append(f"{where}: not JSON: {exc.msg}")
            continue
        missing = [k for k in REQUIRED if k not in obj]
        if missing:
            report.problems.append(f"{where}: missing {', '.join(missing)}")
            continue
        found = plant.module_by_name(str(obj["agent"]))
        if found is None:
            from shopfloor.registry import did_you_mean

            names = [m.name for m in plant.modules.values()]
            report.problems.append(f"{where}: unknown agent {obj['agent']!r}.{did_you_mean(obj['agent'], names)}")
            continue
        mid, module = found
        if obj["type"] not in ("sop", "unexpected"):
            report.problems.append(f"{where}: type must be sop or unexpected, not {obj['type']!r}")
            continue
        try:
            events = parse_event_log(obj["events"])
        except EventParseError as exc:
            report.problems.append(f"{where}: {exc}")
            continue
        if not events:
            report.problems.append(f"{where}: no events")
            continue
        try:
            parse_and_bind(obj["expected_command"], module.function_map)
        except CallError as exc:
            report.problems.append(f"{where}: expected_command {obj['expected_command']!r}: {exc}")
            continue
        history, new = split_new_events(events, module)
        agent = next((a for a, ag in plant.agents.items() if ag.module == mid and ag.role == "operator"), None)
        report.cases.append(
            TestCase(
                id=str(obj["id"]),
                point=TestPoint(module=mid, agent=agent, history=history, new=new),
                expected=canonical_text(obj["expected_command"], module.function_map),
                reason=str(obj.get("reference_reason", "")),
                type=obj["type"],
                tags={"station": module.name, "source": Path(path).name},
            )
        )
    return report


def export_reference_jsonl(cases: list[TestCase], loaded: LoadedPlant) -> str:
    """The reference format back (for round trips and sharing)."""
    lines = []
    for c in cases:
        lines.append(
            json.dumps(
                {
                    "agent": loaded.plant.modules[c.point.module].name,
                    "id": c.id,
                    "type": c.type,
                    "events": "\n".join(e.line() for e in c.point.events),
                    "expected_command": c.expected,
                    "reference_reason": c.reason,
                },
                ensure_ascii=False,
            )
        )
    return "\n".join(lines) + ("\n" if lines else "")
