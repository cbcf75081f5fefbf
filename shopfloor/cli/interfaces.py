"""``shopfloor mcp PLANT``: the plant as an MCP server (:mod:`shopfloor.interfaces.mcp_server`)."""

from __future__ import annotations

from pathlib import Path

import typer

from shopfloor.cli.base import app
from shopfloor.cli.common import MODE_HELP, ZENOH_CONFIG_HELP, bus_config, fail, load_or_exit


@app.command("mcp")
def mcp(
    plant: Path = typer.Argument(..., help="Plant YAML file (its running services are reached over the bus)."),
    identity: str = typer.Option(
        ..., help="Who the MCP client is to the gateway: one of the plant's `gateway: identities:`."
    ),
    http: str | None = typer.Option(None, help="HOST:PORT: serve streamable HTTP there instead of stdio."),
    mode: str = typer.Option("peer", help=MODE_HELP),
    connect: list[str] = typer.Option([], help="Zenoh endpoint to connect to."),
    zenoh_config: Path | None = typer.Option(None, "--zenoh-config", help=ZENOH_CONFIG_HELP),
) -> None:
    """Serve the plant to MCP clients: the plant file, SOPs and live log as resources; events,
    state and functions as tools; calls and orders through the command gateway."""
    from shopfloor.interfaces.bus_plant import BusPlant, PlantLinkError
    from shopfloor.interfaces.mcp_server import build_server

    loaded = load_or_exit(plant)
    with bus_config(mode, [], connect, zenoh_config).open() as session:
        try:
            link = BusPlant(session, loaded, identity)
        except PlantLinkError as exc:
            fail(str(exc))
        with link:
            srv = build_server(link)
            if http is None:
                srv.run("stdio")
            else:
                host, _, port = http.rpartition(":")
                if not port.isdigit():
                    fail(f"--http {http}: give HOST:PORT")
                srv.run("streamable-http", host=host or "127.0.0.1", port=int(port))


@app.command("opcua-mapping")
def opcua_mapping(
    plant: Path = typer.Argument(..., help="Plant YAML file."),
    endpoint: str = typer.Option(..., help="A running Shopfloor OPC UA server (`shopfloor up -s opcua`)."),
    out: Path | None = typer.Option(None, help="Write the mapping here (default: print it)."),
    wait: float = typer.Option(10.0, help="Seconds to wait for the server's state variables to appear."),
    cert: Path | None = typer.Option(None, help="The bridge's certificate (DER): a secured session."),
    key: Path | None = typer.Option(None, help="The bridge's private key (PEM), with --cert."),
    server_cert: Path | None = typer.Option(None, help="The server's certificate (DER), with --cert."),
) -> None:
    """Write the OPC UA mapping of a plant (each component state and function bound to a node) by
    browsing a Shopfloor OPC UA server: the test double of a real line for `shopfloor up -s
    opcua-bridge --opcua-mapping FILE`, and the template of a real line's mapping. With --cert,
    --key and --server-cert the session is Basic256Sha256 SignAndEncrypt, and the mapping says so
    (the bridge opens its sessions the same way)."""
    import asyncio

    from shopfloor.interfaces.opcua_bridge import Security, discover_mapping, mapping_yaml

    loaded = load_or_exit(plant)
    given = [x for x in (cert, key, server_cert) if x is not None]
    if given and len(given) < 3:
        fail("a secured session needs all of --cert, --key and --server-cert")
    security = None
    if cert is not None and key is not None and server_cert is not None:
        security = Security(
            certificate=cert.resolve(), private_key=key.resolve(), server_certificate=server_cert.resolve()
        )
    try:
        mapping = asyncio.run(discover_mapping(loaded, endpoint, wait_s=wait, security=security))
    except (OSError, TimeoutError, ValueError) as exc:
        fail(f"{endpoint}: {exc}")
    except Exception as exc:  # asyncua's errors (a node the server lacks, a refused session)
        fail(f"{endpoint}: {exc.__class__.__name__}: {exc}")
    text = mapping_yaml(mapping)
    if out is None:
        typer.echo(text, nl=False)
    else:
        out.write_text(text, encoding="utf-8")
        typer.echo(f"wrote {out}: {len(mapping.states)} states, {len(mapping.functions)} functions", err=True)
