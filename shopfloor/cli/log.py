"""``shopfloor log tail / export``: the live event log and a run's log."""

from __future__ import annotations

from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import MODE_HELP, ZENOH_CONFIG_HELP, bus_config, fail, load_or_exit

log_app = typer.Typer(help="The event log: follow it live or export a run's log.", no_args_is_help=True)


app.add_typer(log_app, name="log")


@log_app.command("tail")
def log_tail(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    scope: str | None = typer.Option(None, help="Only this scope (a module's display name or the MES)."),
    agent: str | None = typer.Option(None, help="Only what this agent's subscription lets it see."),
    last: int = typer.Option(0, help="First print this many earlier lines."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    zenoh_config: Path | None = typer.Option(None, "--zenoh-config", help=ZENOH_CONFIG_HELP),
    duration: float | None = typer.Option(None, help="Stop after this many seconds."),
) -> None:
    """Print live event lines in the reference format."""
    import signal
    import threading

    from services.observer import tail_log
    from shopfloor.bus.keys import Keys

    lp = load_or_exit(plant)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    if duration:
        threading.Timer(duration, stop.set).start()
    with bus_config(mode, [], connect, zenoh_config).open() as session:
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
