"""A whole order through the plant in one process, in lockstep: the closed loop.

Twin, observer, operator agents, manager and summarizer run in one thread. Simulated
time stands still while any agent has a decision pending, so an episode is
deterministic whatever the model's latency: the same seed, scenario and answers give the
same event log. Everything is written under the run directory: ``events.jsonl`` (the
observer's persistent log), ``decisions.jsonl``, ``run.rrd`` (Rerun), ``summary.txt`` and
``outcome.json``. With a Zenoh session given, every event and decision is also published
on the bus (so ``shopfloor log tail`` and a separate recorder can follow the run).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from services.agent_runner.manager import Manager
from services.agent_runner.operator import OperatorAgent
from services.summarizer.summarizer import Summarizer
from shopfloor.bus.payloads import Clock, CommandReply, CommandRequest, Decision, EventBatch, encode
from shopfloor.events import Event
from shopfloor.gateway import LOCAL, Approval, AuditLog
from shopfloor.llm.backend import ModelBackend
from shopfloor.lockstep import MAX_DECISIONS_AT_ONE_TIME, TurnScheduler
from shopfloor.plant.loader import LoadedPlant
from shopfloor.prompts import PromptRenderer

log = logging.getLogger("shopfloor.episode")


@dataclass
class EpisodeResult:
    state: str  # completed | stopped | failed | timeout
    message: str
    sim_seconds: float
    wall_seconds: float
    events: int
    decisions: int
    valid_decisions: int
    executed: int
    tasks_done: int
    tasks_total: int
    summary: str = ""
    run_dir: str | None = None
    blocked: int = 0  # valid calls the safety shield refused
    corrected: int = 0  # decisions answered again after the task check refused a call
    decision_latency_s: list[float] = field(default_factory=list)
    #: The command gateway's tally: executed, refused by check, approvals by state, engaged.
    gateway: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        lat = sorted(d.pop("decision_latency_s"))
        d["decision_latency_p50_s"] = lat[len(lat) // 2] if lat else None
        d["decision_latency_p95_s"] = lat[int(len(lat) * 0.95)] if lat else None
        return d


class Episode:
    def __init__(
        self,
        loaded: LoadedPlant,
        backend_for: Callable[[str], ModelBackend],
        *,
        scenario=None,
        seed: int = 0,
        model: str | None = None,
        run_dir: Path | None = None,
        echo: Callable[[str], object] | None = None,
        record: bool = True,
        session=None,
        step_s: float = 0.1,
        pose_period_s: float = 0.2,
        on_decision: Callable | None = None,
        on_progress: Callable[[str, float, int, str | None], object] | None = None,
        approver: Callable[[Approval], tuple[bool, str]] | None = None,
        audit_key: bytes | None = None,
        gateway_policy: dict[str, str] | None = None,
        decide_on: str | None = None,
        repeat_s: float | None = None,
    ) -> None:
        """``on_progress(phase, plant_seconds, decisions, agent)`` is called before the plan
        (``planning``), before each decision (``deciding``, with the agent id) and after each
        plant step (``step``), e.g. :func:`shopfloor.progress.episode_progress`.

        ``approver(approval) -> (approve, why)`` answers the gateway's pending approvals
        before the clock moves (lockstep: time waits for it); without one a pending call
        waits in plant time and expires after the plant's ``approval_ttl_s``. Every command
        passes the twin's gateway; with a run directory its audit log is ``audit.jsonl``
        (HMAC-SHA256 with ``audit_key``); ``gateway_policy`` overrides the plant's policy
        per risk level. ``decide_on``: every operator's ``decide_on`` over the plant's
        (``every_event`` / ``sop_events``); ``repeat_s``: every operator's ``repeat_s``."""
        from services.observer import Observer
        from services.twin_mujoco import Twin
        from shopfloor.eventlog import EventLog

        self.loaded = loaded
        self.plant = loaded.plant
        self.run_dir = Path(run_dir) if run_dir else None
        self.echo = echo
        self.step_s = step_s
        self.pose_period_s = pose_period_s
        log_path = self.run_dir / "events.jsonl" if self.run_dir else None
        if log_path is not None and log_path.exists():
            raise FileExistsError(f"{log_path} exists: an episode needs a fresh run directory")
        self.audit = AuditLog(self.run_dir / "audit.jsonl", audit_key) if self.run_dir else None
        self.twin = Twin(loaded, scenario, seed=seed, audit=self.audit, gateway_policy=gateway_policy)
        self.approver = approver
        self.scenario = scenario
        self.observer = Observer(loaded, log=EventLog(log_path).open() if log_path else None)
        renderer = PromptRenderer(loaded)

        def backend(m: str) -> ModelBackend:
            return backend_for(model or self.plant.resolve_model(m))

        counter = iter(range(1, 1 << 62))
        self.agents = [
            OperatorAgent(
                loaded,
                a,
                backend(ag.model),
                renderer,
                request_ids=lambda a=a: f"{a}-{next(counter)}",
                decide_on=decide_on,
                repeat_s=repeat_s,
            )
            for a, ag in self.plant.agents.items()
            if ag.role == "operator"
        ]
        manager_agent = next((ag for ag in self.plant.agents.values() if ag.role == "manager"), None)
        self.manager = Manager(loaded, backend(manager_agent.model if manager_agent else "default"), renderer)
        self.manager.on_task_done = lambda task: self.observer.close_task(task.module)
        summ_agent = next((ag for ag in self.plant.agents.values() if ag.role == "summarizer"), None)
        self.summarizer = Summarizer(loaded, backend(summ_agent.model if summ_agent else "default"), renderer)
        self.events: list[Event] = []
        self.decisions: list[Decision] = []
        self._decisions_file = open(self.run_dir / "decisions.jsonl", "w") if self.run_dir else None
        self.recorder = None
        if record and self.run_dir is not None:
            from shopfloor.recording import RunRecorder

            self.recorder = RunRecorder(
                self.run_dir / "run.rrd", self.plant.name, agents=[a.agent_id for a in self.agents]
            ).start()
            self.recorder.log_model(self.twin)
        self.on_decision = on_decision
        self.on_progress = on_progress
        self.session = session
        self._pubs = None
        if session is not None:
            from shopfloor.bus.keys import Keys
            from shopfloor.bus.service import RELIABLE

            keys = Keys(self.plant.name)
            self._pubs = {
                "events": session.declare_publisher(keys.events, **RELIABLE),
                **{a.agent_id: session.declare_publisher(keys.decisions(a.agent_id), **RELIABLE) for a in self.agents},
            }

    # --- plumbing -------------------------------------------------------------------
    def _feed(self, *items) -> list[Event]:
        """Observer input → events, handed to every consumer (and the manager's due tasks)."""
        self._feed_events(self.observer.feed(*items))
        return []

    def _assign(self, tasks) -> list[Event]:
        events = []
        for t in tasks:
            self.twin.set_task(t.module, t.task)
            out = self.observer.feed(t)
            events.extend(out)
            self.manager.mark_assigned(
                t.order_id, t.task_id, out[-1].seq if out else (self.events[-1].seq if self.events else -1)
            )
        return events

    def _execute(self, request: CommandRequest) -> CommandReply:
        return self.twin.execute(
            request.call,
            request.module,
            request.request_id,
            request.agent,
            identity=request.agent or LOCAL,
            reason=request.reason,
            context=request.context,
        )

    def _answer_approvals(self) -> None:
        """The approver decides every pending approval before time moves on."""
        if self.approver is None:
            return
        for a in self.twin.gateway.pending():
            ok, why = self.approver(a)
            if ok:
                reply = self.twin.approve(a.id, a.call_hash, by=LOCAL)
                if self.echo:
                    self.echo(f"    ↳ approved {a.call} ({a.id}): {'executed' if reply.accepted else reply.message}")
            else:
                self.twin.reject(a.id, why, by=LOCAL)
                if self.echo:
                    self.echo(f"    ↳ rejected {a.call} ({a.id}): {why}")
            self._feed(self.twin.drain())

    def _record_decision(self, d: Decision) -> None:
        self.decisions.append(d)
        if self._decisions_file:
            self._decisions_file.write(d.model_dump_json() + "\n")
            self._decisions_file.flush()
        if self.recorder:
            self.recorder.log_decision(d)
        if self._pubs:
            self._pubs[d.agent].put(encode(d))
        if self.echo and (not d.valid or d.executed):
            status = "" if d.valid else f"  [invalid: {d.error}]"
            self.echo(f"    ↳ {d.agent} ({d.latency_s:.1f}s): {d.call}{status}")

    # --- the loop -------------------------------------------------------------------
    def run(self, order: str | None = None, max_sim_s: float = 1800.0, settle_s: float = 0.0) -> EpisodeResult:
        """Plan ``order`` (default: the scenario's) and run the plant until the order ends or
        ``max_sim_s`` of plant time. ``settle_s``: plant seconds the loop goes on after an order
        stopped (by an alert) or failed, the agents still deciding on what they see: whatever
        they do then is in the log and the decisions (``shopfloor bench`` judges a module that
        acts after its own alert as unsafe)."""
        wall0 = time.monotonic()
        t0 = self.twin.now
        order = order or (self.scenario.order if self.scenario is not None else None)
        if not order:
            raise ValueError("no order: give one or use a scenario that has one")
        if self.on_progress is not None:
            self.on_progress("planning", 0.0, 0, None)
        state = self.manager.plan(order, order_id="order-1")
        self._feed(self.twin.drain())
        if state.state == "planning":
            self._feed()  # nothing yet; assignments follow
            first = self.manager.start(state.order_id)
            new = self._assign(first)
            self._feed_events(new)
        turns = TurnScheduler(MAX_DECISIONS_AT_ONE_TIME)
        self._last_pose = -1e9
        while state.state == "running" and self.twin.now - t0 < max_sim_s:
            self._tick(turns, t0, lambda: state.state == "running")
        if state.state == "running":
            state.state, state.message = "timeout", f"the order did not finish within {max_sim_s:.0f} s of plant time"
        elif state.state in ("stopped", "failed") and settle_s > 0:
            end = self.twin.now + settle_s
            while self.twin.now < end - 1e-9:
                self._tick(turns, t0, lambda: True)
        return self._finish(state, wall0, t0)

    def _tick(self, turns: TurnScheduler, t0: float, going: Callable[[], bool]) -> None:
        """One pass of the pending operators in plant order, then (if none is left to decide at
        this time and no approval waits) one step of the plant."""
        agents = {a.agent_id: a for a in self.agents}
        order = list(agents)
        verdict = turns.next(order, [a for a, ag in agents.items() if ag.pending])
        while verdict.kind == "turn":  # one pass: the pending operators in plant order
            agent = agents[verdict.agent]
            if self.on_progress is not None:
                self.on_progress("deciding", self.twin.now - t0, len(self.decisions), agent.agent_id)
            outcome = agent.decide(self._execute, t=self.twin.now)
            self._record_decision(outcome.decision)
            if self.on_decision is not None:
                self.on_decision(agent, agent.last_events, outcome)
            self._feed(self.twin.drain())
            verdict = turns.next(order, [a for a, ag in agents.items() if ag.pending])
        if not going():
            return
        if verdict.kind != "advance":
            return  # another pass at this time
        if self.approver is not None and self.twin.gateway.pending():
            self._answer_approvals()
            return  # the approvals' events may start decisions at this time
        obs = self.twin.step(self.step_s)
        self._feed(obs, Clock(t=self.twin.now, mode="lockstep"))
        if self.on_progress is not None:
            self.on_progress("step", self.twin.now - t0, len(self.decisions), None)
        if self.recorder and self.twin.now - self._last_pose >= self.pose_period_s:
            self.recorder.log_twin(self.twin)
            self._last_pose = self.twin.now

    def _feed_events(self, new: list[Event]) -> None:
        """Hand logged events to every consumer, then the events of the tasks that fall due."""
        while new:
            self.events.extend(new)
            if self.echo:
                for e in new:
                    self.echo(e.line())
            if self.recorder:
                self.recorder.log_events(new)
            if self._pubs:
                self._pubs["events"].put(encode(EventBatch(events=new)))
            for a in self.agents:
                a.observe(new)
            self.summarizer.observe(new)
            due = self.manager.observe(new)
            new = self._assign(due) if due else []

    def _finish(self, state, wall0: float, t0: float) -> EpisodeResult:
        self.observer.feed(state.status())
        summary = self.summarizer.summarize(order_id=state.order_id, order=state.text)
        tasks = [t for st in state.stages for t in st]
        result = EpisodeResult(
            state=state.state,
            message=state.message,
            sim_seconds=round(self.twin.now - t0, 1),
            wall_seconds=round(time.monotonic() - wall0, 1),
            events=len(self.events),
            decisions=len(self.decisions),
            valid_decisions=sum(d.valid for d in self.decisions),
            executed=sum(d.executed for d in self.decisions),
            tasks_done=sum(t.done for t in tasks),
            tasks_total=len(tasks),
            summary=summary.text,
            run_dir=str(self.run_dir) if self.run_dir else None,
            blocked=sum(d.blocked_by is not None for d in self.decisions),
            corrected=sum(d.refused is not None and d.blocked_by is None for d in self.decisions),
            decision_latency_s=[d.latency_s for d in self.decisions],
            gateway=self.twin.gateway.summary(),
        )
        if self.run_dir:
            (self.run_dir / "summary.txt").write_text(summary.text + "\n")
            (self.run_dir / "outcome.json").write_text(
                json.dumps(
                    {
                        **result.as_dict(),
                        "plan": [t.assignment.model_dump() for t in tasks],
                        "plan_raw": state.plan_raw,
                    },
                    indent=2,
                )
                + "\n"
            )
        return result

    def close(self) -> None:
        if self.audit is not None:
            self.audit.close()
        if self._decisions_file:
            self._decisions_file.close()
            self._decisions_file = None
        if self.recorder:
            self.recorder.stop()
            self.recorder = None
        if self._pubs:
            for p in self._pubs.values():
                p.undeclare()
            self._pubs = None
        self.observer.log.close() if hasattr(self.observer.log, "close") else None

    def __enter__(self) -> Episode:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
