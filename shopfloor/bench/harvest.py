"""Dataset growth from failures: every decision of a campaign's non-success episodes, relabelled
by the SOP program on exactly the events the agent had seen, as on-policy test cases (the DAgger
loop of ``shopfloor dataset generate --learner``, fed by campaigns)."""

from __future__ import annotations

import json
import os
from pathlib import Path

from shopfloor.bus.payloads import Decision
from shopfloor.dataset.model import POINT_HISTORY, Manifest, TestCase, TestPoint, split_new_events, write_dataset
from shopfloor.eventlog import EventLog
from shopfloor.events import subscribed
from shopfloor.plant.loader import LoadedPlant
from shopfloor.sop import SopProgram


def harvest_run(run_dir: Path, loaded: LoadedPlant, episode: str) -> list[TestCase]:
    """The cases of one run folder: one per operator decision, the SOP program's answer the label."""
    plant = loaded.plant
    events = EventLog.read(run_dir / "events.jsonl")
    decisions = [Decision.model_validate_json(x) for x in (run_dir / "decisions.jsonl").read_text().splitlines() if x]
    programs: dict[str, SopProgram] = {}
    cases: list[TestCase] = []
    for k, d in enumerate(decisions):
        agent = plant.agents.get(d.agent)
        if agent is None or agent.role != "operator" or not agent.module:
            continue
        module = plant.modules[agent.module]
        seen = [
            e for e in events if e.seq <= d.answers_seq and subscribed(agent.subscription, e, own_scope=module.name)
        ]
        # as the generator keeps them: the prompt shows the last agent.history of these, and the
        # module's current task comes from all of them (as the live agent's does)
        history, new = split_new_events(seen[-POINT_HISTORY:], module)
        if not new:
            continue
        prog = programs.get(agent.module) or programs.setdefault(agent.module, SopProgram(loaded, agent.module))
        answer = prog.decide(seen)
        label = answer.call or module.idle_call()
        cases.append(
            TestCase(
                id=f"{episode}-{k:03d}",
                point=TestPoint(module=agent.module, agent=d.agent, history=history, new=new),
                expected=label,
                reason=answer.reason[:300],
                type="unexpected" if answer.kind == "unexpected" else "sop",
                prompt=None,
                tags={
                    "source": "bench",
                    "episode": episode,
                    "station": module.name,
                    "on_policy": "true",
                    "learner": "right" if d.call == label else "wrong",
                },
            )
        )
    return cases


def harvest_failures(campaign, loaded: LoadedPlant, out: Path) -> int:
    """Write the cases of every non-success episode of ``campaign`` into ``out`` (one suite per
    model); the number of cases."""
    suites: dict[str, list[TestCase]] = {}
    for job in campaign.jobs():
        rec = campaign.done(job)
        run_dir = Path(job.run_dir)
        if rec is None or rec["verdict"] == "success" or not (run_dir / "decisions.jsonl").is_file():
            continue
        suites.setdefault(job.model.replace("/", "_"), []).extend(harvest_run(run_dir, loaded, job.id))
    manifest = Manifest(
        plant=loaded.plant.name,
        plant_digest=loaded.digest,
        plant_file=os.path.relpath(loaded.path, Path(out).resolve()) if loaded.path else None,
        generator="shopfloor bench --harvest",
        params={"campaign": str(campaign.folder)},
    )
    write_dataset(out, suites, manifest)
    (Path(out) / "harvest.json").write_text(json.dumps({m: len(c) for m, c in suites.items()}, indent=2) + "\n")
    return sum(len(c) for c in suites.values())
