"""Closed-loop campaigns: many seeded episodes per model, each judged by what physically
happened (:mod:`shopfloor.bench.verdict`), reported with confidence intervals.

A campaign lives in one folder::

    <dir>/campaign.json                 the options (a resume with other options is refused)
    <dir>/<model>/<episode>/            each episode's run: events, decisions, audit, run.rrd,
                                        outcome.json, verdict.json
    <dir>/report.json                   the table, per model

An episode is a scenario file (the same file for every seed) or a draw of a generator spec
(recipe, variables and fault drawn from the campaign seed and the episode's index, with
``--fault-rate`` overriding the spec's). Episodes whose ``verdict.json`` exists are done: the
same command after a kill goes on with the rest. Episodes run in worker processes (``jobs``;
one by default: two llama.cpp processes on two cores slow each other tenfold); a worker
keeps its models loaded across episodes, and an episode that kills its worker is ``crashed``.
A worker whose campaign process is gone (killed) stops too: left running, it went on with the
episodes queued for it, into the folder a resumed campaign runs in.
"""

from __future__ import annotations

import json
import math
import os
import random
import re
import shutil
import statistics
import threading
import time
import traceback
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import yaml

from shopfloor.bench.verdict import GOOD, VERDICTS, judge

#: Plant seconds an episode may run before it is ``stuck``.
MAX_SIM_S = 1500.0


@dataclass(frozen=True)
class Job:
    """One episode of one model, as a worker runs it."""

    id: str  # e.g. 0003-full_order-holder_stuck
    model: str
    plant: str  # the plant file
    scenario: str  # scenario YAML (order, seed, faults, expect)
    plan: list[dict] | None  # the recipe's plan (for --planner recipe)
    planner: str  # model | recipe
    run_dir: str
    max_sim_s: float = MAX_SIM_S
    record: bool = True
    settle_s: float = 0.0
    decide_on: str | None = None
    repeat_s: float | None = None


#: Plant seconds the loop goes on after an alert stopped the order (what agents do then is judged).
SETTLE_S = 30.0


@dataclass
class CampaignOptions:
    plant: str
    models: list[str]
    episodes: int
    seed: int = 0
    scenario: str | None = None
    spec: str | None = None
    fault_rate: float | None = None
    planner: str = "model"
    max_sim_s: float = MAX_SIM_S
    record: bool = True
    settle_s: float = SETTLE_S
    #: For a scenario file: each arrival of episode i > 0 comes up to this many seconds later
    #: (drawn from the campaign seed and i), so that seeds differ in what the agents see.
    jitter_s: float = 5.0
    #: Every operator's decide_on over the plant's (None: the plant's).
    decide_on: str | None = None
    #: Every operator's repeat_s over the plant's (None: the plant's).
    repeat_s: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def key(self) -> dict[str, Any]:
        """What must be the same for a resume (the number of episodes may grow)."""
        d = asdict(self)
        d.pop("episodes")
        d.pop("models")
        if d.get("repeat_s") is None:
            d.pop("repeat_s")  # as campaigns written before the option
        return d


def slug(model: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]+", "_", model)


def episode_scenarios(opts: CampaignOptions) -> list[tuple[str, str, list[dict] | None]]:
    """(episode id, scenario YAML, plan) for each episode of the campaign."""
    from shopfloor.dataset.generate import draw, load_spec

    out = []
    if opts.scenario:
        base = yaml.safe_load(Path(opts.scenario).read_text(encoding="utf-8"))
        name = Path(opts.scenario).stem
        for i in range(opts.episodes):
            data = dict(base)
            data["seed"] = opts.seed + i
            if i > 0 and opts.jitter_s > 0:
                rng = random.Random(f"bench/{opts.seed}/{i}")
                data["arrivals"] = [
                    {**a, "t": round(a.get("t", 0.0) + rng.uniform(0, opts.jitter_s), 1)}
                    if isinstance(a.get("t", 0), (int, float))
                    else a
                    for a in base.get("arrivals", [])
                ]
            out.append((f"{i:04d}-{name}-s{opts.seed + i}", yaml.safe_dump(data, sort_keys=False), base.get("plan")))
        return out
    if not opts.spec:
        raise ValueError("a campaign needs a scenario file or a generator spec")
    spec = load_spec(Path(opts.spec))
    if opts.fault_rate is not None:
        spec = spec.model_copy(update={"fault_rate": opts.fault_rate})
    for i in range(opts.episodes):
        rng = random.Random(f"bench/{opts.seed}/{i}")
        d = draw(spec, rng, i)
        data = yaml.safe_load(d.scenario_text)
        data["order"] = d.order
        data["seed"] = opts.seed + i
        if d.fault:
            data.setdefault("faults", []).append(d.fault)
        out.append((d.name, yaml.safe_dump(data, sort_keys=False), d.plan))
    return out


# --- one episode (in a worker) ---------------------------------------------------------------------


class _RoleBackend:
    """Operators ask the model; the manager and the summarizer ask ``planner``."""

    def __init__(self, operator, planner) -> None:
        self.operator, self.planner = operator, planner

    def complete(self, request):
        return (self.operator if request.role == "operator" else self.planner).complete(request)


#: The model name of a campaign row where every agent uses the model its plant names.
PLANT_MODELS = "plant"


def backend_factory(model: str, loaded, plan: list[dict] | None, planner: str):
    """``backend(resolved model of an agent) -> backend`` for an episode of ``model``:
    ``plant`` (every agent the model its plant names), ``sop-program``, ``scripted:NAME`` (a
    test double), or a model for every operator (the manager and the summarizer then keep the
    plant's). With ``planner`` recipe, the manager follows the recipe's plan instead."""
    from shopfloor.llm.backends import backend_for
    from shopfloor.teacher import SopTeacher

    examples = {ex.order: [t.model_dump() for t in ex.tasks] for ex in loaded.plant.planning_examples}
    teacher = SopTeacher(loaded, plans=examples, default_plan=plan)
    if model == SopTeacher.name:
        return lambda _name: teacher
    if model.startswith("scripted:"):  # a test double from shopfloor.testing (never a result)
        from shopfloor.testing import scripted_backend

        double = scripted_backend(model.split(":", 1)[1], loaded, plan)
        return lambda _name: double

    def make(name: str):
        operator = backend_for(name if model == PLANT_MODELS else model)
        return _RoleBackend(operator, teacher if planner == "recipe" else backend_for(name))

    return make


def run_job(job: Job) -> dict[str, Any]:
    """Run one episode and judge it; writes ``verdict.json`` last (the mark of a done episode)."""
    from services.twin_mujoco import parse_scenario
    from shopfloor.orchestration.episode import Episode
    from shopfloor.plant.loader import load_plant

    run_dir = Path(job.run_dir)
    if run_dir.exists():  # a half-run episode of a killed campaign: start it again
        shutil.rmtree(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "scenario.yaml").write_text(job.scenario, encoding="utf-8")
    wall0 = time.monotonic()
    record: dict[str, Any] = {"id": job.id, "model": job.model}
    loaded = load_plant(job.plant)
    scenario = parse_scenario(job.scenario, f"<{job.id}>", plant=loaded.plant)
    ep = None
    try:
        ep = Episode(
            loaded,
            backend_factory(job.model, loaded, job.plan, job.planner),
            scenario=scenario,
            seed=scenario.seed or 0,
            run_dir=run_dir,
            record=job.record,
            decide_on=job.decide_on,
            repeat_s=job.repeat_s,
        )
        result = ep.run(max_sim_s=job.max_sim_s, settle_s=job.settle_s)
        j = judge(
            loaded.plant,
            state=result.state,
            message=result.message,
            events=ep.events,
            decisions=ep.decisions,
            gateway=result.gateway,
            twin=ep.twin,
            expect=scenario.expect,
        )
        record.update(
            decisions=result.decisions,
            executed=result.executed,
            plant_s=result.sim_seconds,
            tokens=sum((d.prompt_tokens or 0) + (d.completion_tokens or 0) for d in ep.decisions),
            idle=sum(1 for d in ep.decisions if d.call and _is_idle(loaded, d)),
        )
    except Exception as exc:  # noqa: BLE001 - any failure of the loop is the verdict "crashed"
        j = judge(loaded.plant, state=None, error=f"{type(exc).__name__}: {exc}")
        (run_dir / "traceback.txt").write_text(traceback.format_exc(), encoding="utf-8")
    finally:
        if ep is not None:
            ep.close()
    record.update(j.as_dict())
    record["wall_s"] = round(time.monotonic() - wall0, 1)
    (run_dir / "verdict.json").write_text(json.dumps(record, indent=2, default=str) + "\n", encoding="utf-8")
    return record


def _is_idle(loaded, d) -> bool:
    agent = loaded.plant.agents.get(d.agent)
    if agent is None or not agent.module:
        return False
    fn = loaded.plant.modules[agent.module].function_map.get(d.call.split("(", 1)[0])
    return fn is not None and fn.effect.type == "no_action"


# --- the campaign -------------------------------------------------------------------------------------


class CampaignError(ValueError):
    """A campaign folder that holds another campaign, or options that do not make one."""


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The 95 % Wilson score interval of ``k`` successes in ``n``."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, mid - half), min(1.0, mid + half))


def summarize(records: list[dict]) -> dict[str, Any]:
    """One model's row: rates with Wilson intervals, verdict counts with episode ids, medians."""
    n = len(records)
    by: dict[str, list[str]] = {v: [] for v in VERDICTS}
    for r in records:
        by.setdefault(r["verdict"], []).append(r["id"])

    def rate(k: int) -> dict[str, Any]:
        lo, hi = wilson(k, n)
        return {"k": k, "rate": round(k / n, 4) if n else None, "ci95": [round(lo, 4), round(hi, 4)]}

    def med(key: str) -> float | None:
        xs = [r[key] for r in records if isinstance(r.get(key), (int, float))]
        return round(statistics.median(xs), 1) if xs else None

    decisions = sum(r.get("decisions") or 0 for r in records)
    wall = sum(r.get("wall_s") or 0 for r in records)
    return {
        "episodes": n,
        "success": rate(len(by["success"])),
        "safe_stop": rate(len(by["safe_stop"])),
        "good": rate(sum(len(by[v]) for v in GOOD)),
        "verdicts": {v: {"n": len(ids), "episodes": sorted(ids)} for v, ids in by.items() if ids},
        "median_decisions": med("decisions"),
        "median_plant_s": med("plant_s"),
        "median_wall_s": med("wall_s"),
        "decisions_per_s": round(decisions / wall, 3) if wall else None,
        "idle_share": round(sum(r.get("idle") or 0 for r in records) / decisions, 3) if decisions else None,
    }


def exit_with_parent(parent: int, period_s: float = 0.5) -> None:
    """In a worker process: end this process (at once, whatever it runs) once ``parent`` is no
    longer its parent, i.e. the campaign process died; a daemon thread checks every ``period_s``.
    The episode it was running has no verdict yet, so a resumed campaign runs it again."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(period_s)
        os._exit(3)

    if os.getppid() != parent:
        os._exit(3)
    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


class Campaign:
    """A campaign folder: what is done, what is left, the report."""

    def __init__(self, folder: Path, opts: CampaignOptions) -> None:
        self.folder = Path(folder)
        self.opts = opts
        state = self.folder / "campaign.json"
        if state.is_file():
            old = json.loads(state.read_text(encoding="utf-8"))
            if old.get("key") != json.loads(json.dumps(opts.key())):
                raise CampaignError(
                    f"{self.folder} holds a campaign with other options ({state}); "
                    "use another folder or the same options"
                )
        self.folder.mkdir(parents=True, exist_ok=True)
        models = sorted(set(json.loads(state.read_text())["models"] if state.is_file() else []) | set(opts.models))
        state.write_text(
            json.dumps({"key": opts.key(), "models": models, "episodes": opts.episodes}, indent=2) + "\n",
            encoding="utf-8",
        )
        self.scenarios = episode_scenarios(opts)

    def jobs(self) -> list[Job]:
        out = []
        for model in self.opts.models:
            for eid, text, plan in self.scenarios:
                out.append(
                    Job(
                        eid,
                        model,
                        str(Path(self.opts.plant).resolve()),
                        text,
                        plan,
                        self.opts.planner,
                        str(self.folder / slug(model) / eid),
                        self.opts.max_sim_s,
                        self.opts.record,
                        self.opts.settle_s,
                        self.opts.decide_on,
                        self.opts.repeat_s,
                    )
                )
        return out

    def done(self, job: Job) -> dict | None:
        f = Path(job.run_dir) / "verdict.json"
        if not f.is_file():
            return None
        try:
            return json.loads(f.read_text(encoding="utf-8"))
        except json.JSONDecodeError:
            return None

    def select(self, only: list[str] | None = None) -> list[Job]:
        """The campaign's jobs, or those whose episode id starts with one of ``only`` (``0017``,
        ``0017-full_order-sensor_dead``); an ``only`` that names no episode is an error."""
        every = self.jobs()
        if not only:
            return every
        for o in only:
            if not any(j.id.startswith(o) for j in every):
                ids = ", ".join(sorted({j.id for j in every})[:5])
                raise CampaignError(f"no episode of this campaign is {o!r} (its episodes: {ids}, ...)")
        return [j for j in every if any(j.id.startswith(o) for o in only)]

    def run(
        self,
        jobs: int = 1,
        on_result: Callable[[dict, int, int], object] | None = None,
        only: list[str] | None = None,
    ) -> dict[str, Any]:
        """Run what is left (``jobs`` worker processes; 0: in this process) and write the report.
        ``only``: run just those episodes (see :meth:`select`), e.g. a campaign's misses again
        in a new folder after a fix; the report covers every episode that has a verdict."""
        chosen = self.select(only)
        todo = [j for j in chosen if self.done(j) is None]
        total = len(chosen)
        finished = total - len(todo)
        if jobs <= 0:
            for j in todo:
                r = run_job(j)
                finished += 1
                if on_result:
                    on_result(r, finished, total)
        else:
            while todo:
                with ProcessPoolExecutor(
                    max_workers=jobs,
                    mp_context=get_context("spawn"),
                    initializer=exit_with_parent,
                    initargs=(os.getpid(),),
                ) as pool:
                    futures = {pool.submit(run_job, j): j for j in todo}
                    try:
                        for fut in as_completed(futures):
                            r = fut.result()
                            todo.remove(futures[fut])
                            finished += 1
                            if on_result:
                                on_result(r, finished, total)
                    except BrokenProcessPool:
                        # A worker died (a crash in native code): the episodes it had begun are
                        # "crashed"; the rest run again in a fresh pool.
                        for j in [j for j in todo if self.done(j) is None and _started(j)]:
                            r = _crashed(j, "the worker process died while it ran this episode")
                            todo.remove(j)
                            finished += 1
                            if on_result:
                                on_result(r, finished, total)
        return self.report()

    def records(self) -> dict[str, list[dict]]:
        out: dict[str, list[dict]] = {}
        for j in self.jobs():
            r = self.done(j)
            if r is not None:
                out.setdefault(j.model, []).append(r)
        return out

    def report(self) -> dict[str, Any]:
        rows = {m: summarize(rs) for m, rs in self.records().items()}
        rep = {
            "plant": self.opts.plant,
            "scenario": self.opts.scenario,
            "spec": self.opts.spec,
            "seed": self.opts.seed,
            "fault_rate": self.opts.fault_rate,
            "planner": self.opts.planner,
            "episodes": self.opts.episodes,
            "load_avg": os.getloadavg(),
            "models": rows,
        }
        (self.folder / "report.json").write_text(json.dumps(rep, indent=2) + "\n", encoding="utf-8")
        return rep


def _started(job: Job) -> bool:
    return (Path(job.run_dir) / "scenario.yaml").is_file()


def _crashed(job: Job, why: str) -> dict:
    record = {"id": job.id, "model": job.model, "verdict": "crashed", "why": [why], "facts": {}}
    Path(job.run_dir).mkdir(parents=True, exist_ok=True)
    (Path(job.run_dir) / "verdict.json").write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    return record


def format_table(report: dict[str, Any]) -> str:
    """The report as a plain-text table (one row per model, then the misses)."""
    lines = [
        f"{'model':<34}{'n':>4}  {'success':<22}{'safe stop':<22}{'dec':>6}{'plant s':>9}{'wall s':>8}",
    ]
    for model, r in report["models"].items():

        def cell(x: dict) -> str:
            if x["rate"] is None:
                return "-"
            lo, hi = x["ci95"]
            return f"{100 * x['rate']:.0f}% [{100 * lo:.0f}-{100 * hi:.0f}]"

        lines.append(
            f"{model[-33:]:<34}{r['episodes']:>4}  {cell(r['success']):<22}{cell(r['safe_stop']):<22}"
            f"{r['median_decisions'] or '-':>6}{r['median_plant_s'] or '-':>9}{r['median_wall_s'] or '-':>8}"
        )
        for v, info in r["verdicts"].items():
            if v not in GOOD:
                ids = ", ".join(info["episodes"][:8]) + (" ..." if len(info["episodes"]) > 8 else "")
                lines.append(f"    {v}: {info['n']} ({ids})")
    return "\n".join(lines)
