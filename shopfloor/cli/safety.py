"""``shopfloor audit verify`` (a run's hash-chained gateway audit log) and ``shopfloor approvals``
(the gateway's pending calls, from any host on the bus)."""

from __future__ import annotations

from pathlib import Path

import typer

from shopfloor.bus.payloads import ApprovalReply
from shopfloor.cli.base import app
from shopfloor.cli.common import MODE_HELP, ZENOH_CONFIG_HELP, bus_config, fail, load_or_exit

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


approvals_app = typer.Typer(
    help="Calls waiting for a human (select-before-operate): list, approve, reject; clear an interlock.",
    no_args_is_help=True,
)
app.add_typer(approvals_app, name="approvals")

_BY_HELP = "Who decides: an identity the plant's `gateway: identities:` lets approve."


def _gateway(plant: Path, mode: str, connect: list[str], zenoh_config: Path | None, request) -> ApprovalReply:
    from shopfloor.bus.keys import Keys
    from shopfloor.gateway.client import NoGateway, ask_gateway

    lp = load_or_exit(plant)
    with bus_config(mode, [], connect, zenoh_config).open() as session:
        try:
            return ask_gateway(session, Keys(lp.plant.name), request)
        except NoGateway as exc:
            fail(str(exc))
            raise  # fail() exits


def _report(out: ApprovalReply) -> None:
    """Print the gateway's answer; exit 1 if it refused."""
    typer.echo(out.message)
    if not out.ok:
        raise typer.Exit(1)


def _show(pending: list[dict]) -> None:
    if not pending:
        typer.echo("no pending approvals")
    for a in pending:
        typer.echo(
            f"{a['id']}  {a['module']}: {a['call']}  ({a['risk']} risk, from {a['identity']}, "
            f"expires at plant time {a['expires_t']:.0f} s)\n    reason: {a.get('reason') or '-'}\n    hash: {a['call_hash']}"
        )
        for line in a.get("context") or []:
            typer.echo(f"    | {line}")


@approvals_app.command("list")
def approvals_list(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    zenoh_config: Path | None = typer.Option(None, "--zenoh-config", help=ZENOH_CONFIG_HELP),
) -> None:
    """The calls waiting for approval, with the exact call, its hash and the sender's reason."""
    from shopfloor.bus.payloads import ApprovalRequest

    out = _gateway(plant, mode, connect, zenoh_config, ApprovalRequest(action="list"))
    _show(out.pending)
    for e in out.engaged:
        typer.echo(f"engaged interlock: {e}")


@approvals_app.command("approve")
def approvals_approve(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    approval_id: str = typer.Argument(..., help="The approval's id (from `shopfloor approvals list`)."),
    by: str = typer.Option(..., help=_BY_HELP),
    call_hash: str | None = typer.Option(
        None, "--hash", help="The call's hash as listed (default: the one listed now)."
    ),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    zenoh_config: Path | None = typer.Option(None, "--zenoh-config", help=ZENOH_CONFIG_HELP),
) -> None:
    """Approve one pending call; the gateway checks every gate again and runs it."""
    from shopfloor.bus.payloads import ApprovalRequest

    if call_hash is None:
        listed = _gateway(plant, mode, connect, zenoh_config, ApprovalRequest(action="list"))
        match = next((a for a in listed.pending if a["id"] == approval_id), None)
        if match is None:
            fail(f"no pending approval {approval_id!r}")
        assert match is not None
        typer.echo(f"approving {match['module']}: {match['call']}")
        call_hash = match["call_hash"]
    out = _gateway(
        plant,
        mode,
        connect,
        zenoh_config,
        ApprovalRequest(action="approve", approval_id=approval_id, call_hash=call_hash, by=by),
    )
    _report(out)


@approvals_app.command("reject")
def approvals_reject(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    approval_id: str = typer.Argument(..., help="The approval's id."),
    by: str = typer.Option(..., help=_BY_HELP),
    why: str = typer.Option(..., help="Why (the agent sees it in its log)."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    zenoh_config: Path | None = typer.Option(None, "--zenoh-config", help=ZENOH_CONFIG_HELP),
) -> None:
    """Reject one pending call; it is never executed."""
    from shopfloor.bus.payloads import ApprovalRequest

    out = _gateway(
        plant, mode, connect, zenoh_config, ApprovalRequest(action="reject", approval_id=approval_id, by=by, why=why)
    )
    _report(out)


@approvals_app.command("clear")
def approvals_clear(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    module: str = typer.Argument(..., help="Module id."),
    interlock: str = typer.Argument(..., help="Interlock id (engaged, e.g. after its watchdog expired)."),
    by: str = typer.Option(..., help=_BY_HELP),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    zenoh_config: Path | None = typer.Option(None, "--zenoh-config", help=ZENOH_CONFIG_HELP),
) -> None:
    """Release an engaged interlock by hand (recorded in the audit log)."""
    from shopfloor.bus.payloads import ApprovalRequest

    out = _gateway(
        plant, mode, connect, zenoh_config, ApprovalRequest(action="clear", module=module, interlock=interlock, by=by)
    )
    _report(out)


certs_app = typer.Typer(
    help="Development certificates and a secured bus (mTLS + access control).", no_args_is_help=True
)
app.add_typer(certs_app, name="certs")


@certs_app.command("init")
def certs_init(
    out: Path = typer.Argument(..., help="Folder for the CA, the certificates and the Zenoh configurations."),
    plant: Path = typer.Option(..., help="Plant YAML file (its operators and gateway identities get certificates)."),
    endpoint: str = typer.Option("tls/localhost:7447", help="The router's TLS endpoint the configurations name."),
    host: list[str] = typer.Option(["localhost", "127.0.0.1"], help="Host names / addresses the certificates are for."),
    days: int = typer.Option(365, help="Validity of the certificates."),
    opcua: list[str] = typer.Option(
        [],
        help="Also an OPC UA application certificate (RSA, DER) from the same CA for this name (repeatable: "
        "the server, each client such as an HMI or the bridge).",
    ),
) -> None:
    """A development CA, one certificate per identity (common name = identity), the router's
    configuration with mTLS and the access-control list generated from the plant, and one
    client configuration per identity (``--zenoh-config DIR/<identity>.json5``). With --opcua,
    OPC UA application certificates from the same CA (``DIR/opcua/<name>.der`` and ``.pem``):
    a server given ``--opcua-trusted`` a folder with ``ca.pem`` accepts the clients it issued."""
    from shopfloor.bus.acl import ROUTER, identities, write_deployment
    from shopfloor.bus.certs import init_ca, init_opcua, opcua_uri

    lp = load_or_exit(plant)
    names = [ROUTER, *identities(lp.plant)]
    init_ca(out, names, days=days, hosts=tuple(host))
    files = write_deployment(lp.plant, out.resolve(), endpoint)
    typer.echo(f"CA: {out / 'ca.pem'} (key {out / 'ca.key'}, mode 0600); {len(names)} certificates: {', '.join(names)}")
    typer.echo(f"router: shopfloor up {plant} --service ... --zenoh-config {files[ROUTER]}  (or any router with it)")
    typer.echo(f"clients: --zenoh-config {out}/<identity>.json5, e.g. {files['twin']}")
    for name, (cert, key) in init_opcua(out, opcua, days=days, hosts=tuple(host)).items():
        typer.echo(f"OPC UA {name}: {cert} (key {key}, application URI {opcua_uri(name)})")
