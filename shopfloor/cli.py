"""The ``shopfloor`` command line."""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Optional

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

import typer

app = typer.Typer(
    name="shopfloor",
    help="Run industrial automation with LLM agents on a Zenoh-distributed MuJoCo digital twin.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def fail(message: str, code: int = 1) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def _load(plant: Path, check_files: bool = True):
    from shopfloor.plant import PlantError, load_plant

    try:
        return load_plant(plant, check_files=check_files)
    except PlantError as exc:
        first, *rest = exc.problems
        typer.echo(f"error: {first}", err=True)
        for p in rest:
            typer.echo(f"       {p}", err=True)
        raise typer.Exit(1) from None


@app.command()
def validate(plants: list[Path] = typer.Argument(..., help="Plant YAML files to check.")) -> None:
    """Validate plant files in stages (schema, cross references, files); start nothing.

    Prints one line per plant; on a broken plant prints `file:line:col: path: message`
    for each problem and exits 1.
    """
    failed = False
    from shopfloor.plant import PlantError, load_plant

    for path in plants:
        try:
            lp = load_plant(path)
        except PlantError as exc:
            failed = True
            for p in exc.problems:
                typer.echo(f"error: {p}", err=True)
            continue
        p = lp.plant
        typer.echo(f"ok: {path}: plant {p.name!r}, {len(p.modules)} modules, "
                   f"{sum(len(m.functions) for m in p.modules.values())} functions, "
                   f"{sum(len(m.events) for m in p.modules.values())} event rules, "
                   f"{len(p.agents)} agents")
    if failed:
        raise typer.Exit(1)


@app.command()
def prompt(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    module: Optional[str] = typer.Option(None, "--module", "-m", help="Module id (operator prompt)."),
    agent: Optional[str] = typer.Option(None, "--agent", "-a", help="Agent id (any role)."),
    events: Optional[Path] = typer.Option(None, "--events", "-e",
                                          help="File of event lines ([scope][source][HH:MM:SS] text)."),
    order: str = typer.Option("", "--order", help="Order text for the manager or summarizer."),
) -> None:
    """Print a rendered agent prompt (operator for --module, any role for --agent)."""
    from shopfloor.events import EventParseError, parse_event_log
    from shopfloor.prompts import PromptRenderer
    from shopfloor.registry import UnknownName

    lp = _load(plant)
    event_list = []
    if events is not None:
        try:
            event_list = parse_event_log(events.read_text(encoding="utf-8"))
        except OSError as exc:
            fail(f"{events}: cannot read: {exc.strerror}")
        except EventParseError as exc:
            fail(f"{events}: {exc}")
    renderer = PromptRenderer(lp)
    try:
        if agent:
            if agent not in lp.plant.agents:
                from shopfloor.registry import did_you_mean

                fail(f"unknown agent {agent!r}.{did_you_mean(agent, list(lp.plant.agents))} "
                     f"Known: {', '.join(lp.plant.agents)}")
            text = renderer.for_agent(agent, event_list, order)
        elif module:
            text = renderer.operator(module, event_list)
        else:
            fail("give --module MODULE or --agent AGENT")
    except UnknownName as exc:
        fail(str(exc))
    typer.echo(text)


@app.command()
def schema() -> None:
    """Print the JSON Schema of plant files (committed as schemas/plant.schema.json)."""
    from shopfloor.plant.schema import plant_json_schema

    typer.echo(json.dumps(plant_json_schema(), indent=2, sort_keys=True))


dataset_app = typer.Typer(help="Datasets of test cases: import, export, generate, record.", no_args_is_help=True)
app.add_typer(dataset_app, name="dataset")


def _load_cases(loaded, dataset: Path):
    """Cases of a dataset directory, or of a file in the reference JSON Lines format."""
    from shopfloor.dataset import read_dataset
    from shopfloor.dataset.importer import import_reference_jsonl

    if dataset.is_dir():
        try:
            _, suites = read_dataset(dataset)
        except ValueError as exc:
            fail(str(exc))
        if not suites:
            fail(f"{dataset}: no suites (*.jsonl) in this directory")
        return suites
    if not dataset.is_file():
        fail(f"{dataset}: no such dataset directory or file")
    report = import_reference_jsonl(dataset, loaded)
    for p in report.problems:
        typer.echo(f"warning: {p}", err=True)
    if not report.cases:
        fail(f"{dataset}: no importable test cases")
    return {dataset.stem: report.cases}


def _parse_tags(tags: list[str]) -> dict[str, str]:
    """``--tag KEY=VALUE`` options as a dict (a malformed one fails with its text)."""
    wanted: dict[str, str] = {}
    for t in tags:
        key, sep, value = t.partition("=")
        if not sep or not key:
            fail(f"--tag {t!r}: expected KEY=VALUE")
        wanted[key] = value
    return wanted


def _has_tags(case, wanted: dict[str, str]) -> bool:
    return all(str(case.tags.get(k)) == v for k, v in wanted.items())


@dataset_app.command("import")
def dataset_import(
    file: Path = typer.Argument(..., help="Reference-format JSON Lines (agent, id, type, events, expected_command, reference_reason)."),
    plant: Path = typer.Option(..., "--plant", "-p", help="Plant YAML the test points belong to."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Dataset directory (default datasets/<plant>-imported)."),
) -> None:
    """Import test points of the reference work as a dataset suite. Unknown agents or
    functions are reported, never guessed; exit 1 if any line was not imported."""
    from shopfloor.dataset import Manifest, write_dataset
    from shopfloor.dataset.importer import import_reference_jsonl

    lp = _load(plant)
    if not file.is_file():
        fail(f"{file}: no such file")
    report = import_reference_jsonl(file, lp)
    for p in report.problems:
        typer.echo(f"error: {p}", err=True)
    out = out or Path("datasets") / f"{lp.plant.name}-imported"
    manifest = write_dataset(out, {file.stem: report.cases},
                             Manifest(plant=lp.plant.name, plant_digest=lp.digest, generator="import",
                                      params={"source": file.name}))
    typer.echo(f"imported {len(report.cases)} cases into {out} ({manifest.counts['type']})")
    if report.problems:
        raise typer.Exit(1)


@app.command()
def record(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    scenario: Optional[Path] = typer.Option(None, help="Scenario YAML."),
    script: Optional[Path] = typer.Option(None, help="A file of console lines instead of typing them."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Dataset directory (default datasets/<plant>-recorded)."),
    suite: str = typer.Option("recorded", help="Suite name."),
    seed: int = typer.Option(0),
) -> None:
    """Operate the plant by hand (twin and observer in lockstep) and record every call as a
    test case: `<module> <call>  # reason` (`# !reason` marks it unexpected), `wait S`,
    `until TEXT`, `task MODULE TEXT`, `log`, `describe TEXT`, `quit`."""
    from shopfloor.dataset import Manifest, read_dataset, write_dataset
    from shopfloor.dataset.record import Recorder
    from services.twin_mujoco import ScenarioError, load_scenario

    lp = _load(plant)
    try:
        sc = load_scenario(scenario, plant=lp.plant) if scenario else None
    except ScenarioError as exc:
        fail(str(exc))
    rec = Recorder(lp, sc, seed=seed, out=typer.echo)
    if script is not None:
        try:
            cases = rec.run_script(script.read_text(encoding="utf-8").splitlines())
        except OSError as exc:
            fail(f"{script}: cannot read: {exc.strerror}")
    else:
        cases = rec.console()
    out = out or Path("datasets") / f"{lp.plant.name}-recorded"
    suites = {}
    if out.is_dir():
        _, suites = read_dataset(out)
    suites[suite] = cases
    write_dataset(out, suites, Manifest(plant=lp.plant.name, plant_digest=lp.digest, generator="record",
                                        seed=seed, params={"scenario": str(scenario) if scenario else None}))
    typer.echo(f"recorded {len(cases)} cases into {out}/{suite}.jsonl")


@dataset_app.command("generate")
def dataset_generate(
    plant: Path = typer.Option(..., "--plant", "-p"),
    spec: Path = typer.Option(..., "--spec", help="Generator spec (plants/generators/<plant>.yaml)."),
    scenarios: int = typer.Option(100, help="Number of randomised scenarios (one suite each)."),
    seed: int = typer.Option(0),
    idle_rate: float = typer.Option(0.15, help="Share of 'nothing to do' decision points kept."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Default datasets/<plant>."),
    max_cases: Optional[int] = typer.Option(None, help="Cap on the number of cases kept."),
    unexpected_ratio: Optional[float] = typer.Option(None, help="Share of unexpected cases after balancing "
                                                     "(default: the spec's)."),
    idle_by_trigger: bool = typer.Option(False, "--idle-by-trigger",
                                         help="Take each module's 'nothing to do' cases round robin over "
                                         "their triggering events."),
    idle_turns: Optional[int] = typer.Option(None, help="Picks per balancing round for each module's 'nothing "
                                             "to do' cases (default 1: a step's share)."),
    fault_rate: Optional[float] = typer.Option(None, help="Share of scenarios with an injected fault "
                                               "(default: the spec's)."),
    learner: Optional[str] = typer.Option(None, help="On-policy data (DAgger): this model acts, the SOP "
                                          "teacher labels the states it reaches; every wrong answer is kept."),
    beta: float = typer.Option(0.0, help="With --learner: share of decisions the teacher makes instead."),
    intervene: bool = typer.Option(False, "--intervene", help="With --learner: where the learner is wrong, "
                                   "execute the teacher's command instead, so every later mistake is "
                                   "labelled too (not only a module's first)."),
) -> None:
    """Generate test suites by operating the twin with the SOP teacher on randomised
    scenarios with injected faults; reproducible from the seed (see the manifest)."""
    from shopfloor.dataset.generate import generate, load_spec

    lp = _load(plant)
    if intervene and learner is None:
        fail("--intervene needs --learner (it says what happens where the learner is wrong)")
    try:
        sp = load_spec(spec)
        given = {"unexpected_ratio": unexpected_ratio, "fault_rate": fault_rate,
                 "idle_by_trigger": idle_by_trigger or None, "idle_turns": idle_turns}
        overrides = {k: v for k, v in given.items() if v is not None}
        if overrides:
            sp = sp.model_validate({**sp.model_dump(), **overrides})
    except (ValueError, OSError) as exc:
        fail(str(exc))
    out = out or Path("datasets") / lp.plant.name

    def progress(i, n, name, state, kept):
        typer.echo(f"[{i}/{n}] {name}: {state}, {kept} cases", err=True)

    manifest, stats = generate(lp, sp, out, scenarios, seed=seed, idle_rate=idle_rate,
                               max_cases=max_cases, progress=progress, learner=learner, beta=beta,
                               intervene=intervene, every_fault=learner is None)
    typer.echo(f"wrote {out}: {manifest.counts['total']['cases']} cases in {len(manifest.suites)} suites; "
               f"types {manifest.counts['type']}; faults {manifest.counts['fault']}")
    for f in stats.failures:
        typer.echo(f"warning: scenario failed: {f}", err=True)


@dataset_app.command("select")
def dataset_select(
    dataset: Path = typer.Option(..., "--dataset", "-d", help="Dataset directory."),
    call: list[str] = typer.Option([], "--call", help="Keep cases whose expected call is of this function "
                                   "(repeatable)."),
    tag: list[str] = typer.Option([], "--tag", help="Keep cases whose tag KEY has VALUE (KEY=VALUE, repeatable)."),
    out: Path = typer.Option(..., "--out", "-o"),
) -> None:
    """A dataset of some cases of another, suite by suite (so each case keeps its split):
    e.g. every run_CNC decision of many generated scenarios, to train one step more."""
    from shopfloor.dataset.model import read_dataset, write_dataset

    if not call and not tag:
        fail("nothing to select by: give --call and/or --tag")
    wanted = _parse_tags(tag)
    try:
        manifest, suites = read_dataset(dataset)
    except ValueError as exc:
        fail(str(exc))
    if manifest is None or not suites:
        fail(f"{dataset}: not a dataset directory (manifest.json and suites *.jsonl)")
    if out.resolve() == dataset.resolve():
        fail("--out must differ from --dataset")
    kept = {}
    for name, cases in suites.items():
        sel = [c for c in cases if (not call or c.expected.split("(", 1)[0].strip() in call)
               and _has_tags(c, wanted)]
        if sel:
            kept[name] = sel
    if not kept:
        fail("no case matches the selection")
    from shopfloor.finetune.data import manifest_digest

    params = {**manifest.params, "selected_from": str(dataset), "source_manifest_sha256": manifest_digest(dataset),
              "select": {"call": call, "tag": wanted}}
    m = write_dataset(out, kept, manifest.model_copy(update={"params": params}))
    typer.echo(f"wrote {out}: {sum(m.suites.values())} cases in {len(m.suites)} suites")


@dataset_app.command("plans")
def dataset_plans(
    plant: Path = typer.Option(..., "--plant", "-p"),
    spec: Path = typer.Option(..., "--spec", help="Order spec (plants/generators/<plant>_orders.yaml)."),
    n: int = typer.Option(400, "--n", help="Number of distinct orders."),
    seed: int = typer.Option(0),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Default datasets/<plant>_plans."),
) -> None:
    """Orders and the plans that serve them, for the manager (MES) agent: drawn from the
    spec's recipes and phrasings, each plan checked against the plant; the test split
    holds phrasings training never sees."""
    from shopfloor.dataset.plans import generate_plans, load_order_spec

    lp = _load(plant)
    if n < 1:
        fail("--n must be at least 1")
    out = out or Path("datasets") / f"{lp.plant.name}_plans"
    try:
        manifest = generate_plans(lp, load_order_spec(spec), out, n, seed=seed, spec_path=spec)
    except (ValueError, OSError) as exc:
        fail(str(exc))
    typer.echo(f"wrote {out}: {n} orders; splits {manifest['counts']['split']}; recipes {manifest['counts']['recipe']}")


@dataset_app.command("export")
def dataset_export(
    dataset: Path = typer.Option(..., "--dataset", "-d", help="Dataset directory or reference-format file."),
    plant: Path = typer.Option(..., "--plant", "-p"),
    fmt: str = typer.Option("trl", "--format", "-f", help="openai | trl | hf"),
    out: Path = typer.Option(..., "--out", "-o", help="Output directory."),
    seed: int = typer.Option(0, help="Seed of the train/validation/test split by suite."),
) -> None:
    """Export for fine-tuning: OpenAI chat JSONL, TRL prompt/completion JSONL (loss on the
    completion only) or a Hugging Face datasets folder; split by suite."""
    from shopfloor.dataset.export import export

    lp = _load(plant)
    suites = _load_cases(lp, dataset)
    try:
        counts = export(lp, suites, fmt, out, seed=seed)
    except (ValueError, RuntimeError) as exc:
        fail(str(exc))
    typer.echo(f"wrote {fmt} export to {out}: {counts}")


@app.command("eval")
def eval_cmd(
    plant: Path = typer.Option(..., "--plant", "-p"),
    dataset: Path = typer.Option(..., "--dataset", "-d", help="Dataset directory or reference-format file."),
    model: list[str] = typer.Option(["sop-program"], "--model", "-m",
                                    help="Model strings (litellm, local/...), or sop-program for the SOP baseline."),
    json_out: Optional[Path] = typer.Option(None, "--json", help="Write the report(s) as JSON here."),
    judge: Optional[str] = typer.Option(None, help="Judge model for reason plausibility (off when unset)."),
    no_grammar: bool = typer.Option(False, "--no-grammar", help="Free-form decoding (no constraint)."),
    concurrency: int = typer.Option(1, help="Parallel requests (remote models)."),
    split: Optional[str] = typer.Option(None, help="Only this split of a dataset directory (train|validation|test)."),
    tag: list[str] = typer.Option([], "--tag", help="Only cases whose tag KEY has VALUE (KEY=VALUE, repeatable; "
                                  "e.g. scenario_fault=switch_stuck)."),
    card: Optional[Path] = typer.Option(None, help="A trained model's folder (models/NAME): add these results "
                                        "to its card.json and card.md."),
) -> None:
    """Score models on test cases: strict and lenient command correctness, reason
    similarity (and plausibility with --judge), split all / sop / unexpected."""
    from shopfloor.dataset.evaluate import Judge, evaluate, misses, model_answerer, sop_program_answerer, table
    from shopfloor.dataset.model import split_of

    lp = _load(plant)
    wanted = _parse_tags(tag)
    from shopfloor.dataset.plans import is_plan_dataset

    if dataset.is_dir() and is_plan_dataset(dataset):
        _eval_plans(lp, dataset, model, split, wanted, not no_grammar, card, json_out)
        return
    suites = _load_cases(lp, dataset)
    cases = [c for name, cs in sorted(suites.items()) if split is None or split_of(name) == split for c in cs
             if _has_tags(c, wanted)]
    if not cases:
        fail("no test cases selected")
    reports = []
    judge_obj = None
    if judge:
        from services.agent_runner.backends import backend_for

        judge_obj = Judge(backend_for(judge), judge)
    for m in model:
        if m == "sop-program":
            answerer = sop_program_answerer(lp)
        else:
            from services.agent_runner.backends import backend_for

            answerer = model_answerer(lp, backend_for(lp.plant.resolve_model(m)), lp.plant.resolve_model(m),
                                      grammar=not no_grammar)
        report = evaluate(lp, cases, answerer, m, str(dataset), judge=judge_obj, concurrency=concurrency)
        reports.append(report)
        typer.echo(misses(report))
    typer.echo(table(reports))
    if card is not None:
        from shopfloor.finetune.card import add_evaluation

        selection = {"dataset": str(dataset), "split": split, "tags": wanted, "grammar": not no_grammar}
        try:
            add_evaluation(card, reports, selection)
        except (OSError, ValueError) as exc:
            fail(f"--card {card}: {exc}")
        typer.echo(f"added to {card / 'card.md'}")
    if json_out:
        json_out.parent.mkdir(parents=True, exist_ok=True)
        json_out.write_text(json.dumps(reports[0] if len(reports) == 1 else reports, indent=2, ensure_ascii=False))


def _eval_plans(lp, dataset: Path, models: list[str], split: Optional[str], wanted: dict, grammar: bool,
                card: Optional[Path], json_out: Optional[Path]) -> None:
    """``shopfloor eval`` on a plan dataset: the manager plans each order; exact / valid plans."""
    from services.agent_runner.backends import backend_for
    from shopfloor.dataset.plans import evaluate_plans, load_plan_cases, plan_misses, plan_table

    try:
        _, cases = load_plan_cases(dataset, lp)
    except (ValueError, OSError) as exc:
        fail(str(exc))
    cases = [c for c in cases if (split is None or c.split == split)
             and _has_tags(c, wanted)]
    if not cases:
        fail("no orders selected")
    reports = []
    for m in models:
        if m == "sop-program":
            fail("sop-program answers operator decisions; a plan dataset needs a model (-m MODEL)")
        resolved = lp.plant.resolve_model(m)
        report = evaluate_plans(lp, cases, backend_for(resolved), resolved, grammar=grammar, dataset=str(dataset))
        report["model"] = m
        reports.append(report)
        typer.echo(plan_misses(report))
    typer.echo(plan_table(reports))
    if card is not None:
        from shopfloor.finetune.card import add_evaluation

        try:
            add_evaluation(card, reports, {"dataset": str(dataset), "split": split, "tags": wanted, "grammar": grammar})
        except (OSError, ValueError) as exc:
            fail(f"--card {card}: {exc}")
        typer.echo(f"added to {card / 'card.md'}")
    if json_out:
        json_out.parent.mkdir(parents=True, exist_ok=True)
        json_out.write_text(json.dumps(reports[0] if len(reports) == 1 else reports, indent=2, ensure_ascii=False))


def _bus(mode: str, listen: list[str], connect: list[str]):
    from shopfloor.bus.config import BusConfig

    try:
        return BusConfig(mode=mode, listen=listen, connect=connect)
    except ValueError as exc:
        fail(f"bad bus settings: {exc}")


def _run_dir(run_dir: Optional[Path]) -> Path:
    import time as _time

    d = run_dir or Path("runs") / _time.strftime("%Y%m%d-%H%M%S")
    d.mkdir(parents=True, exist_ok=True)
    return d


MODE_HELP = "Zenoh mode: peer, client (through a router) or router."


@app.command()
def up(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    service: list[str] = typer.Option(["all"], "--service", "-s",
                                      help="twin, observer, agents, manager, summarizer, recorder, or all."),
    scenario: Optional[Path] = typer.Option(None, help="Scenario YAML (twin)."),
    clock: str = typer.Option("fast", help="realtime | fast | lockstep (twin and agents)."),
    seed: int = typer.Option(0),
    model: Optional[str] = typer.Option(None, help="Use this model for every agent."),
    run_dir: Optional[Path] = typer.Option(None, help="Where the event log and recording go (default runs/<timestamp>)."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    listen: list[str] = typer.Option([], help="Zenoh listen endpoint, e.g. tcp/0.0.0.0:7447 (repeatable)."),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to (repeatable)."),
    duration: Optional[float] = typer.Option(None, help="Stop after this many wall seconds (default: until Ctrl-C)."),
    lockstep_timeout: float = typer.Option(120.0, help="Lockstep: wall seconds the twin waits for a barrier "
                                                        "before it warns and advances anyway."),
) -> None:
    """Run services on the bus: one alone (they find each other over Zenoh, across hosts
    through a router) or all in one process. With --clock lockstep the plant's time
    starts with the first task (send the order with `shopfloor order`) and moves only
    when the observer, the manager and every agent have dealt with what happened."""
    import signal
    import threading

    from shopfloor.app import UpContext, build
    from shopfloor.bus.keys import Keys
    from shopfloor.registry import UnknownName

    lp = _load(plant)
    cfg = _bus(mode, listen, connect)
    rd = _run_dir(run_dir)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    with cfg.open() as session:
        ctx = UpContext(lp, session, Keys(lp.plant.name), rd, scenario=scenario, clock=clock, seed=seed,
                        model=model, echo=typer.echo, extra={"lockstep_timeout": lockstep_timeout})
        try:
            services = build(ctx, service)
        except UnknownName as exc:
            fail(str(exc))
        started = []
        try:
            for svc in services:
                svc.start()
                started.append(svc)
                typer.echo(f"started {svc.kind} ({svc.name})", err=True)
            stop.wait(duration)
        finally:
            for svc in reversed(started):
                svc.stop()


log_app = typer.Typer(help="The event log: follow it live or export a run's log.", no_args_is_help=True)
app.add_typer(log_app, name="log")


@log_app.command("tail")
def log_tail(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    scope: Optional[str] = typer.Option(None, help="Only this scope (a module's display name or the MES)."),
    agent: Optional[str] = typer.Option(None, help="Only what this agent's subscription lets it see."),
    last: int = typer.Option(0, help="First print this many earlier lines."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    duration: Optional[float] = typer.Option(None, help="Stop after this many seconds."),
) -> None:
    """Print live event lines in the reference format."""
    import signal
    import threading

    from services.observer import tail_log
    from shopfloor.bus.keys import Keys

    lp = _load(plant)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    if duration:
        threading.Timer(duration, stop.set).start()
    with _bus(mode, [], connect).open() as session:
        tail_log(session, Keys(lp.plant.name), lp, scope=scope, agent=agent, out=typer.echo, stop_event=stop, last=last)


@log_app.command("export")
def log_export(
    run: Path = typer.Argument(..., help="A run directory (runs/<timestamp>) or its events.jsonl."),
    fmt: str = typer.Option("lines", "--format", "-f", help="lines | jsonl"),
) -> None:
    """Print a run's event log as reference-format lines or JSON Lines."""
    from services.observer import export_log

    try:
        typer.echo(export_log(run, fmt), nl=False)
    except (OSError, ValueError) as exc:
        fail(str(exc))


@app.command()
def order(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    text: str = typer.Argument(..., help="The order in plain language."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    wait: float = typer.Option(0.0, help="Wait this many seconds for the order to end, printing its status."),
) -> None:
    """Send an order to the manager over the bus."""
    import threading
    import uuid

    from shopfloor.bus.keys import Keys
    from services.agent_runner.service import NoManager, send_order
    from shopfloor.bus.payloads import Order, OrderStatus, decode

    lp = _load(plant)
    keys = Keys(lp.plant.name)
    done = threading.Event()
    oid = uuid.uuid4().hex[:8]

    def on_status(sample) -> None:
        st = decode(OrderStatus, sample.payload.to_bytes())
        if st.order_id == oid:
            typer.echo(f"order {oid}: {st.state} {st.message}")
            if st.state in ("completed", "stopped", "failed", "timeout"):
                done.set()

    with _bus(mode, [], connect).open() as session:
        sub = session.declare_subscriber(keys.order_status, on_status)
        try:
            try:
                send_order(session, keys, Order(order_id=oid, text=text))
            except NoManager as exc:
                fail(str(exc))
            typer.echo(f"order {oid} sent")
            if wait:
                done.wait(wait)
        finally:
            sub.undeclare()


@app.command()
def finetune(
    dataset: list[str] = typer.Option(["datasets/lab"], "--dataset", "-d",
                                      help="Dataset directory; repeat for a mixture; PATH:N samples N of its "
                                      "train cases (e.g. replay of an earlier stage's data)."),
    plant: Path = typer.Option(Path("plants/lab.yaml"), "--plant", "-p"),
    base: str = typer.Option("gemma3-270m", help="Embedded base model."),
    method: str = typer.Option("lora", help="lora | full"),
    epochs: int = typer.Option(2),
    out: Optional[Path] = typer.Option(None, help="Output directory (default models/<plant>-<method>)."),
    device: str = typer.Option("cpu", help="cpu | cuda"),
    seed: int = typer.Option(0),
    lr: Optional[float] = typer.Option(None, help="Learning rate (default 2e-4 LoRA, 2e-5 full)."),
    max_tokens: int = typer.Option(4000, help="Longest example in tokens (history events are dropped to fit)."),
    grad_accum: int = typer.Option(8, help="Examples per optimizer step."),
    holdout_fault: Optional[str] = typer.Option(None, help="Keep scenarios with this fault kind out of training."),
    limit: Optional[int] = typer.Option(None, help="Train on at most this many examples (smoke runs)."),
    init_adapter: Optional[Path] = typer.Option(None, help="Go on training this LoRA model (models/NAME) "
                                                "instead of a fresh adapter."),
    validation_limit: Optional[int] = typer.Option(None, help="Validate on a seeded sample of this many "
                                                   "validation cases (each epoch's pass stays short)."),
    threads: Optional[int] = typer.Option(None, help="Torch CPU threads (default: chosen by the load average)."),
    oversample: Optional[str] = typer.Option(None, help="TAG=VALUE:K: train cases with this tag appear K times "
                                             "(e.g. learner=wrong:4 for on-policy mistakes)."),
) -> None:
    """Fine-tune the embedded model on a dataset's train split (loss on the answer only),
    validate every epoch, convert the adapter to GGUF and write a card; the result runs
    as local/<base>+<name>. Needs the training extra: pip install -e '.[train]'."""
    from shopfloor.finetune import finetune_main

    try:
        card = finetune_main(dataset, plant, base=base, method=method, epochs=epochs, out=out, device=device,
                             seed=seed, lr=lr, max_tokens=max_tokens, limit=limit, grad_accum=grad_accum,
                             holdout_fault=holdout_fault, init_adapter=init_adapter,
                             validation_limit=validation_limit, threads=threads, oversample=oversample)
    except (ImportError, ValueError, FileNotFoundError) as exc:
        fail(str(exc))
    typer.echo(json.dumps({"model": card.get("model_string"), "validation": card.get("validation"),
                           "wall_seconds": card.get("wall_seconds")}, indent=2))


@app.command()
def view(run: Path = typer.Argument(..., help="A run directory or its run.rrd.")) -> None:
    """Open a run's Rerun recording in the viewer, or say how to."""
    from shopfloor.recording import view_run

    try:
        typer.echo(view_run(run))
    except (OSError, ValueError) as exc:
        fail(str(exc))


@app.command()
def demo(
    plant: Path = typer.Option(Path("plants/lab.yaml"), help="Plant YAML file."),
    scenario: Path = typer.Option(Path("plants/scenarios/lab_default.yaml"), help="Scenario with the order."),
    order_text: Optional[str] = typer.Option(None, "--order", help="Order text (default: the scenario's)."),
    model: Optional[str] = typer.Option(None, help="Use this model for every agent (default: the plant's); "
                                                   "sop-program: the plant's SOP program for every agent."),
    seed: int = typer.Option(0),
    max_sim_s: float = typer.Option(1800.0, help="Give up after this much plant time (s)."),
    run_dir: Optional[Path] = typer.Option(None, help="Default runs/<timestamp>."),
    quiet: bool = typer.Option(False, help="Do not print the live event log."),
) -> None:
    """The whole plant, all agents, the embedded local model, lockstep clock: runs the
    scenario's order and prints the live event log, the summary and an honest outcome.
    Writes events.jsonl, decisions.jsonl, run.rrd, summary.txt and outcome.json."""
    from services.agent_runner.backends import backend_for
    from services.agent_runner.episode import Episode
    from services.agent_runner.teacher import SopTeacher
    from services.twin_mujoco import ScenarioError, load_scenario

    lp = _load(plant)
    try:
        sc = load_scenario(scenario, plant=lp.plant)
    except ScenarioError as exc:
        fail(str(exc))
    rd = _run_dir(run_dir)
    typer.echo(f"Shopfloor demo: plant {lp.plant.name!r}, scenario {scenario}, run directory {rd}", err=True)
    models = sorted({model or lp.plant.resolve_model(a.model) for a in lp.plant.agents.values()})
    typer.echo(f"models: {', '.join(models)}; clock: lockstep", err=True)
    backends = backend_for
    if model == "sop-program":
        # Plain automation for every agent: the operators follow their SOPs, the manager plans
        # an order with the plant's planning example for it.
        teacher = SopTeacher(lp, plans={ex.order: [t.model_dump() for t in ex.tasks]
                                        for ex in lp.plant.planning_examples})
        backends = lambda _model: teacher  # noqa: E731
    with Episode(lp, backends, scenario=sc, seed=seed, model=model, run_dir=rd,
                 echo=None if quiet else typer.echo) as ep:
        result = ep.run(order_text, max_sim_s=max_sim_s)
    typer.echo("\n=== Summary ===")
    typer.echo(result.summary)
    typer.echo("\n=== Outcome ===")
    verdict = {"completed": "ORDER COMPLETED"}.get(result.state, f"ORDER NOT COMPLETED ({result.state})")
    typer.echo(f"{verdict}: {result.message}")
    typer.echo(f"tasks done {result.tasks_done}/{result.tasks_total}; {result.decisions} decisions "
               f"({result.valid_decisions} valid, {result.executed} executed"
               f"{f', {result.blocked} blocked by the shield' if result.blocked else ''}"
               f"{f', {result.corrected} answered again after the task check refused a call' if result.corrected else ''}"
               f"); {result.sim_seconds:.0f} s plant time "
               f"in {result.wall_seconds:.0f} s wall")
    typer.echo(f"event log: {rd / 'events.jsonl'}; decisions: {rd / 'decisions.jsonl'}; recording: {rd / 'run.rrd'} "
               f"(open with: shopfloor view {rd})")


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
