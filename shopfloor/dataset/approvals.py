"""A human's approvals and rejections as test cases: every call a person approved (or
rejected) at the command gateway, with the log its operator saw when it asked.

``cases_from_run(loaded, run_dir)`` reads the run's ``audit.jsonl`` (the gateway's verdicts
and the human's decisions; its chain is verified first) and ``events.jsonl``. An approved
call is a case whose expected call is that call (``tags: source=approval, verdict=approved,
by=...``). A rejected call is kept apart, as a negative: its ``expected`` is the call the
person refused (``verdict=rejected``, ``why``); it must never be trained on as a right
answer (``shopfloor dataset approvals`` writes it to its own dataset, ``rejected/``).
"""

from __future__ import annotations

from pathlib import Path

from shopfloor.dataset.model import POINT_HISTORY, TestCase, TestPoint, split_new_events
from shopfloor.eventlog import EventLog
from shopfloor.events import Event, subscribed
from shopfloor.gateway.audit import read_records, verify
from shopfloor.plant.loader import LoadedPlant


class ApprovalsError(ValueError):
    """A run whose audit log is missing or does not verify."""


def cases_from_run(
    loaded: LoadedPlant, run_dir: Path, key: bytes | None = None
) -> tuple[list[TestCase], list[TestCase]]:
    """(approved cases, rejected cases) of one run (see the module docstring)."""
    audit, events_file = run_dir / "audit.jsonl", run_dir / "events.jsonl"
    if not audit.is_file() or not events_file.is_file():
        raise ApprovalsError(f"{run_dir}: needs audit.jsonl and events.jsonl (a run of shopfloor demo or up)")
    res = verify(audit, key)
    if not res.ok:
        raise ApprovalsError(res.summary(audit))
    records = read_records(audit)
    events = EventLog.read(events_file)
    asked = {r["approval"]: r for r in records if r.get("kind") == "gate" and r.get("status") == "pending"}
    plant = loaded.plant
    approved: list[TestCase] = []
    rejected: list[TestCase] = []
    for r in records:
        if r.get("kind") not in ("approved", "rejected") or r.get("approval") not in asked:
            continue
        gate = asked[r["approval"]]
        agent_id, module_id = gate["identity"], gate["module"]
        agent = plant.agents.get(agent_id)
        module = plant.modules.get(module_id)
        if module is None or agent is None or agent.role != "operator":
            continue  # asked by someone who is not a plant operator: nothing a model would learn
        seen = [e for e in _before_request(events, gate) if subscribed(agent.subscription, e, own_scope=module.name)]
        history, new = split_new_events(seen[-POINT_HISTORY:], module)
        if not new:
            continue
        verdict = r["kind"]
        case = TestCase(
            id=f"approval-{r['approval']}",
            point=TestPoint(module=module_id, agent=agent_id, history=history, new=new),
            expected=gate["canonical"],
            reason=gate.get("reason") or "",
            type="sop",
            prompt=None,
            tags={
                "source": "approval",
                "verdict": verdict,
                "by": str(r.get("by", "")),
                "station": module.name,
                **({"why": str(r["why"])} if r.get("why") else {}),
            },
        )
        (approved if verdict == "approved" else rejected).append(case)
    return approved, rejected


def _before_request(events: list[Event], gate: dict) -> list[Event]:
    """The events logged before the gateway answered the request (its pending notice)."""
    for i, e in enumerate(events):
        if e.data.get("gateway") == "approval_pending" and e.data.get("id") == gate["approval"]:
            return events[:i]
    return [e for e in events if e.t <= gate["t"]]
