"""Running the plant: ``up`` (one service or all), ``order``, ``demo``, ``view``."""

from __future__ import annotations

import functools
from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import MODE_HELP, ZENOH_CONFIG_HELP, bus_config, fail, load_or_exit, new_run_dir


@app.command()
def up(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    service: list[str] = typer.Option(
        ["all"],
        "--service",
        "-s",
        help="twin, observer, agents, manager, summarizer, recorder, or all; opcua (the plant as an "
        "OPC UA server) and opcua-bridge (a real line's OPC UA server instead of the twin) only when named.",
    ),
    scenario: Path | None = typer.Option(None, help="Scenario YAML (twin)."),
    clock: str = typer.Option("fast", help="realtime | fast | lockstep (twin and agents)."),
    seed: int = typer.Option(0),
    model: str | None = typer.Option(None, help="Use this model for every agent."),
    agent: list[str] = typer.Option([], help="With --service agents: only these operators (repeatable; default all)."),
    approve: str | None = typer.Option(
        None,
        help="low | medium | high: calls of this risk or higher wait for a human's approval "
        "(`shopfloor approvals`), over the plant's gateway policy (a deployment's say).",
    ),
    run_dir: Path | None = typer.Option(None, help="Where the event log and recording go (default runs/<timestamp>)."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    listen: list[str] = typer.Option([], help="Zenoh listen endpoint, e.g. tcp/0.0.0.0:7447 (repeatable)."),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to (repeatable)."),
    zenoh_config: Path | None = typer.Option(None, "--zenoh-config", help=ZENOH_CONFIG_HELP),
    duration: float | None = typer.Option(None, help="Stop after this many wall seconds (default: until Ctrl-C)."),
    lockstep_timeout: float = typer.Option(
        120.0, help="Lockstep: wall seconds the twin waits for a barrier before it warns and advances anyway."
    ),
    opcua_endpoint: str = typer.Option("opc.tcp://127.0.0.1:4840/shopfloor/", help="--service opcua: its endpoint."),
    opcua_identity: str = typer.Option("opcua", help="--service opcua: its identity (`gateway: identities:`)."),
    opcua_cert: Path | None = typer.Option(None, help="--service opcua: server certificate (Basic256Sha256)."),
    opcua_key: Path | None = typer.Option(None, help="--service opcua: its private key."),
    opcua_trusted: Path | None = typer.Option(
        None, help="--service opcua: folder of the client certificates (or their CA) it accepts."
    ),
    opcua_mapping: Path | None = typer.Option(
        None, help="--service opcua-bridge: the mapping file (`shopfloor opcua-mapping` writes one)."
    ),
    opcua_stepping: bool = typer.Option(
        False,
        help="--service twin --service opcua --clock lockstep: the twin moves only when an OPC UA client calls "
        "Simulation/Step (a simulated line for `-s opcua-bridge --clock lockstep`).",
    ),
) -> None:
    """Run services on the bus: one alone (they find each other over Zenoh, across hosts
    through a router) or all in one process. With --clock lockstep the plant's time
    starts with the first task (send the order with `shopfloor order`) and moves only
    when the observer, the manager and every agent have dealt with what happened."""
    import signal
    import threading

    from shopfloor.app import UpContext, build
    from shopfloor.bus.keys import Keys
    from shopfloor.gateway import approve_from
    from shopfloor.registry import UnknownName

    lp = load_or_exit(plant)
    try:
        policy = approve_from(approve) if approve else None
    except ValueError as exc:
        fail(str(exc))
    cfg = bus_config(mode, listen, connect, zenoh_config)
    rd = new_run_dir(run_dir)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    with cfg.open() as session:
        ctx = UpContext(
            lp,
            session,
            Keys(lp.plant.name),
            rd,
            scenario=scenario,
            clock=clock,
            seed=seed,
            model=model,
            agents=agent or None,
            echo=typer.echo,
            # On a secured bus the twin takes a command's sender from its key, never from the request.
            extra={
                "lockstep_timeout": lockstep_timeout,
                "keyed_identity": zenoh_config is not None,
                "gateway_policy": policy,
                "opcua_endpoint": opcua_endpoint,
                "opcua_identity": opcua_identity,
                "opcua_certificate": opcua_cert,
                "opcua_private_key": opcua_key,
                "opcua_trusted": opcua_trusted,
                "opcua_mapping": opcua_mapping,
                "opcua_stepping": opcua_stepping,
            },
        )
        try:
            services = build(ctx, service)
        except (UnknownName, ValueError) as exc:  # an unknown service, an identity the plant lacks
            fail(str(exc))
        started = []
        try:
            for svc in services:
                try:
                    svc.start()
                except RuntimeError as exc:  # e.g. the OPC UA port taken
                    typer.echo(f"error: {exc}", err=True)
                    raise typer.Exit(1) from None
                started.append(svc)
                typer.echo(f"started {svc.kind} ({svc.name})", err=True)
            stop.wait(duration)
        finally:
            for svc in reversed(started):
                svc.stop()


@app.command()
def order(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    text: str = typer.Argument(..., help="The order in plain language."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    zenoh_config: Path | None = typer.Option(None, "--zenoh-config", help=ZENOH_CONFIG_HELP),
    wait: float = typer.Option(0.0, help="Wait this many seconds for the order to end, printing its status."),
) -> None:
    """Send an order to the manager over the bus."""
    import threading
    import uuid

    from services.agent_runner.service import NoManager, send_order
    from shopfloor.bus.keys import Keys
    from shopfloor.bus.payloads import Order, OrderStatus, decode

    lp = load_or_exit(plant)
    keys = Keys(lp.plant.name)
    done = threading.Event()
    oid = uuid.uuid4().hex[:8]

    def on_status(sample) -> None:
        st = decode(OrderStatus, sample.payload.to_bytes())
        if st.order_id == oid:
            typer.echo(f"order {oid}: {st.state} {st.message}")
            if st.state in ("completed", "stopped", "failed", "timeout"):
                done.set()

    with bus_config(mode, [], connect, zenoh_config).open() as session:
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
def demo(
    plant: Path = typer.Option(Path("plants/lab.yaml"), help="Plant YAML file."),
    scenario: Path = typer.Option(Path("plants/scenarios/lab_default.yaml"), help="Scenario with the order."),
    order_text: str | None = typer.Option(None, "--order", help="Order text (default: the scenario's)."),
    model: str | None = typer.Option(
        None,
        help="Use this model for every agent (default: the plant's); "
        "sop-program: the plant's SOP program for every agent.",
    ),
    seed: int = typer.Option(0),
    max_sim_s: float = typer.Option(1800.0, help="Give up after this much plant time (s)."),
    run_dir: Path | None = typer.Option(None, help="Default runs/<timestamp>."),
    quiet: bool = typer.Option(False, help="Do not print the live event log."),
    approve: str | None = typer.Option(
        None,
        help="low | medium | high: calls of this risk or higher wait for an approval, which a scripted "
        "approver gives (the select-before-operate round trip, in the log, the audit and the recording).",
    ),
) -> None:
    """The whole plant, all agents, the embedded local model, lockstep clock: runs the
    scenario's order and prints the live event log, the summary and an honest outcome.
    Every command passes the command gateway. Writes events.jsonl, decisions.jsonl,
    audit.jsonl (hash-chained), run.rrd, summary.txt and outcome.json."""
    from services.twin_mujoco import ScenarioError, load_scenario
    from shopfloor.gateway import approve_from, verify
    from shopfloor.llm.backends import backend_for
    from shopfloor.orchestration.episode import Episode

    policy = None
    if approve is not None:
        try:
            policy = approve_from(approve)
        except ValueError as exc:
            fail(str(exc))

    def scripted_approver(a) -> tuple[bool, str]:
        typer.echo(f"    ↳ approval {a.id}: {a.module}: {a.call} ({a.risk} risk) — the scripted approver approves")
        return True, ""

    lp = load_or_exit(plant)
    try:
        sc = load_scenario(scenario, plant=lp.plant)
    except ScenarioError as exc:
        fail(str(exc))
    rd = new_run_dir(run_dir, fresh=True)
    typer.echo(f"Shopfloor demo: plant {lp.plant.name!r}, scenario {scenario}, run directory {rd}", err=True)
    models = sorted({model or lp.plant.resolve_model(a.model) for a in lp.plant.agents.values()})
    typer.echo(f"models: {', '.join(models)}; clock: lockstep", err=True)
    from shopfloor.progress import Progress, episode_progress

    # Lines, not a redrawn bar: the echoed events would break a redrawn line.
    with (
        Progress("demo", total=max_sim_s, unit=" s plant time", tty=False) as bar,
        Episode(
            lp,
            functools.partial(backend_for, loaded=lp),
            scenario=sc,
            seed=seed,
            model=model,
            run_dir=rd,
            echo=None if quiet else typer.echo,
            on_progress=episode_progress(bar),
            gateway_policy=policy,
            approver=scripted_approver if policy else None,
        ) as ep,
    ):
        result = ep.run(order_text, max_sim_s=max_sim_s)
    typer.echo("\n=== Summary ===")
    typer.echo(result.summary)
    typer.echo("\n=== Outcome ===")
    verdict = {"completed": "ORDER COMPLETED"}.get(result.state, f"ORDER NOT COMPLETED ({result.state})")
    typer.echo(f"{verdict}: {result.message}")
    typer.echo(
        f"tasks done {result.tasks_done}/{result.tasks_total}; {result.decisions} decisions "
        f"({result.valid_decisions} valid, {result.executed} executed"
        f"{f', {result.blocked} blocked by the shield' if result.blocked else ''}"
        f"{f', {result.corrected} answered again after the task check refused a call' if result.corrected else ''}"
        f"); {result.sim_seconds:.0f} s plant time "
        f"in {result.wall_seconds:.0f} s wall"
    )
    gw = result.gateway
    refused = ", ".join(f"{n} by {check}" for check, n in sorted(gw.get("refused", {}).items())) or "none"
    approvals = ", ".join(f"{n} {state}" for state, n in sorted(gw.get("approvals", {}).items()))
    audit = verify(rd / "audit.jsonl")
    typer.echo(
        f"gateway: {gw.get('executed', 0)} executed, refused: {refused}"
        f"{f'; approvals: {approvals}' if approvals else ''}; audit log: {audit.summary(rd / 'audit.jsonl')}"
    )
    typer.echo(
        f"event log: {rd / 'events.jsonl'}; decisions: {rd / 'decisions.jsonl'}; recording: {rd / 'run.rrd'} "
        f"(open with: shopfloor view {rd})"
    )


@app.command()
def view(run: Path = typer.Argument(..., help="A run directory or its run.rrd.")) -> None:
    """Open a run's Rerun recording in the viewer, or say how to."""
    from shopfloor.recording import view_run

    try:
        typer.echo(view_run(run))
    except (OSError, ValueError) as exc:
        fail(str(exc))
