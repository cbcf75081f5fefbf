"""Replay a recorded run with another model: the regression tool for a new adapter or prompt.

Open loop (default): every operator decision of the run is asked again of ``model`` on exactly
the prompt it had. The run's event log is fed again, in order, to a fresh operator agent per
agent (the same code that made the prompt live), and the rebuilt prompt is checked against the
decision's recorded ``prompt_digest``. The answer is compared with the recorded call: same or
different, and the first decision where the two runs would have diverged.

Closed loop (``closed=True``): the episode runs again, in the loop, from the run's scenario
(``scenario.yaml``, which ``shopfloor bench`` keeps in each episode) and seed, with ``model``;
the two event logs are compared line by line (the first line that differs) and both verdicts
are given.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from services.agent_runner.operator import OperatorAgent
from shopfloor.bus.payloads import Decision
from shopfloor.calls import calls_equal
from shopfloor.eventlog import EventLog
from shopfloor.hashing import digest
from shopfloor.llm.answer import AnswerError, parse_decision
from shopfloor.plant.loader import LoadedPlant
from shopfloor.prompts import PromptRenderer


class ReplayError(ValueError):
    """A run folder that cannot be replayed."""


@dataclass
class ReplayResult:
    model: str
    rows: list[dict[str, Any]] = field(default_factory=list)

    @property
    def same(self) -> int:
        return sum(r["same"] for r in self.rows)

    @property
    def first_divergence(self) -> dict[str, Any] | None:
        return next((r for r in self.rows if not r["same"]), None)

    def as_dict(self) -> dict[str, Any]:
        return {
            "model": self.model,
            "decisions": len(self.rows),
            "same": self.same,
            "different": len(self.rows) - self.same,
            "prompts_matched": sum(r["prompt_matched"] for r in self.rows),
            "first_divergence": self.first_divergence,
            "rows": self.rows,
        }


def _read_run(run_dir: Path) -> tuple[list, list[Decision]]:
    events_f, decisions_f = run_dir / "events.jsonl", run_dir / "decisions.jsonl"
    if not events_f.is_file() or not decisions_f.is_file():
        raise ReplayError(f"{run_dir}: needs events.jsonl and decisions.jsonl (a run of shopfloor demo, up or bench)")
    events = EventLog.read(events_f)
    decisions = [Decision.model_validate_json(x) for x in decisions_f.read_text(encoding="utf-8").splitlines() if x]
    return events, decisions


def replay_open(run_dir: Path, loaded: LoadedPlant, backend, model: str, limit: int | None = None) -> ReplayResult:
    """Ask ``backend`` every operator decision of the run again, on its own prompt."""
    events, decisions = _read_run(Path(run_dir))
    plant = loaded.plant
    renderer = PromptRenderer(loaded)
    agents: dict[str, OperatorAgent] = {}
    fed: dict[str, int] = {}
    out = ReplayResult(model)
    for k, d in enumerate(decisions):
        ag = plant.agents.get(d.agent)
        if ag is None or ag.role != "operator":
            continue
        if limit is not None and len(out.rows) >= limit:
            break
        agent = agents.get(d.agent)
        if agent is None:
            agent = agents[d.agent] = OperatorAgent(loaded, d.agent, backend, renderer)
            fed[d.agent] = 0
        i = fed[d.agent]
        while i < len(events) and events[i].seq <= d.answers_seq:
            i += 1
        agent.observe(events[fed[d.agent] : i])
        fed[d.agent] = i
        window = loaded.plant.agent_window(d.agent, agent.history)
        matched = digest(renderer.operator(d.agent, window, history=agent.history)) == d.prompt_digest
        raw, _, _, latency = agent.ask(window)
        fns = agent.module.function_map
        try:
            call = parse_decision(raw, fns).call.canonical()
        except AnswerError as exc:
            call = None
            raw = f"{raw[:200]} ({exc})"
        same = call is not None and d.call is not None and calls_equal(call, d.call, fns)
        out.rows.append(
            {
                "i": k,
                "agent": d.agent,
                "t": d.t,
                "recorded": d.call,
                "replayed": call,
                "same": bool(same) or (call is None and d.call is None),
                "prompt_matched": matched,
                "latency_s": round(latency, 3),
            }
        )
    return out


def replay_closed(run_dir: Path, loaded: LoadedPlant, model: str, out_dir: Path, planner: str = "model") -> dict:
    """Run the run's scenario again in the loop with ``model``; compare the event logs."""
    from shopfloor.bench.campaign import Job, run_job

    run_dir = Path(run_dir)
    scen = run_dir / "scenario.yaml"
    if not scen.is_file():
        raise ReplayError(f"{run_dir}: no scenario.yaml (a campaign episode keeps one; demo runs do not)")
    import yaml

    text = scen.read_text(encoding="utf-8")
    plan = yaml.safe_load(text).get("plan")
    old = json.loads((run_dir / "verdict.json").read_text()) if (run_dir / "verdict.json").is_file() else {}
    if loaded.path is None:
        raise ReplayError("the plant must come from a file")
    job = Job(run_dir.name, model, str(loaded.path), text, plan, planner, str(out_dir), record=False)
    new = run_job(job)
    a = [e.line() for e in EventLog.read(run_dir / "events.jsonl")]
    b = [e.line() for e in EventLog.read(Path(out_dir) / "events.jsonl")]
    first = next((i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), None)
    if first is None and len(a) != len(b):
        first = min(len(a), len(b))
    return {
        "model": model,
        "events": [len(a), len(b)],
        "identical": first is None,
        "first_difference": None
        if first is None
        else {
            "line": first,
            "recorded": a[first] if first < len(a) else None,
            "replayed": b[first] if first < len(b) else None,
        },
        "verdicts": [old.get("verdict"), new.get("verdict")],
        "replayed_run": str(out_dir),
    }
