"""``shopfloor audit verify``: check a run's hash-chained gateway audit log."""

from __future__ import annotations

from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import fail

audit_app = typer.Typer(help="The command gateway's audit log (tamper-evident).", no_args_is_help=True)
app.add_typer(audit_app, name="audit")

#: The audit log's file name in a run directory.
AUDIT_FILE = "audit.jsonl"


@audit_app.command("verify")
def audit_verify(
    run: Path = typer.Argument(..., help="A run directory (runs/<timestamp>) or its audit.jsonl."),
    key: Path | None = typer.Option(None, help="HMAC key file the log was written with (mode 0600)."),
) -> None:
    """Check every record's hash, its link to the one before and its sequence number; name the
    first record that fails (exit 1)."""
    from shopfloor.gateway import AuditError, load_key, verify

    path = run / AUDIT_FILE if run.is_dir() else run
    if not path.is_file():
        fail(f"{path}: no audit log")
    try:
        res = verify(path, load_key(key) if key else None)
    except AuditError as exc:
        fail(str(exc))
    typer.echo(res.summary(path))
    if not res.ok:
        raise typer.Exit(1)
