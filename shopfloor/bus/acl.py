"""A secured bus for a plant, the Zenoh way: mTLS (each service's certificate names it) and a
router access-control list generated from the plant YAML.

What the list says (``default_permission: allow``; denials win over allows in Zenoh, so
each identity gets the denials that fence it in):

- only the twin (the command gateway) may serve ``cmd/**`` and ``gateway/**``;
- an operator may request commands only on its own key ``cmd/<module>/<its id>`` (every
  other identity's command keys are denied to it) and may not answer approvals;
- a plant identity declared with ``modules:`` likewise commands as itself; one declared with
  ``approve: true`` may use ``gateway/**`` (approvals);
- the observer, recorder, manager and summarizer services may not command;
- a ``viewer`` may only read: no put, delete or command anywhere under the plant's keys.

Clients run in ``client`` mode with multicast scouting off (peers that scout find each
other around the router). The twin is started with ``keyed_identity`` so that the bare
``cmd/<module>`` key, where a sender names itself, is refused.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from shopfloor.bus.keys import Keys
from shopfloor.plant.models import Plant

#: Services that read and publish but never command.
NON_COMMANDING = ("observer", "recorder", "manager", "summarizer")
READ_ONLY = "viewer"
TWIN = "twin"
ROUTER = "router"


def identities(plant: Plant) -> dict[str, str]:
    """Every identity of a deployment → its role (twin, service, operator, identity, viewer)."""
    out = {TWIN: "twin", **{n: "service" for n in NON_COMMANDING}, READ_ONLY: "viewer"}
    out.update({a: "operator" for a, ag in plant.agents.items() if ag.role == "operator"})
    out.update({n: "identity" for n in plant.gateway.identities})
    return out


def access_control(plant: Plant) -> dict[str, Any]:
    """The router's ``access_control`` block for ``plant`` (see the module docstring)."""
    root = Keys(plant.name).root
    who = identities(plant)
    commanders = [
        n
        for n, role in who.items()
        if role == "operator" or (role == "identity" and plant.gateway.identities[n].modules)
    ]
    approvers = [n for n, i in plant.gateway.identities.items() if i.approve]
    cmd, gateway = f"{root}/cmd/**", f"{root}/gateway/**"
    rules: list[dict[str, Any]] = [
        {"id": "no_commands", "permission": "deny", "messages": ["query", "put", "delete"], "key_exprs": [cmd]},
        {"id": "no_approvals", "permission": "deny", "messages": ["query", "put", "delete"], "key_exprs": [gateway]},
        {"id": "no_serving", "permission": "deny", "messages": ["declare_queryable"], "key_exprs": [cmd, gateway]},
        {"id": "read_only", "permission": "deny", "messages": ["put", "delete"], "key_exprs": [f"{root}/**"]},
    ]
    for n in commanders:
        others = [f"{root}/cmd/*/{o}" for o in commanders if o != n] + [f"{root}/cmd/*"]
        rules.append({"id": f"only_as_{n}", "permission": "deny", "messages": ["query", "put"], "key_exprs": others})
    subjects = [{"id": n, "cert_common_names": [n]} for n in who if n != TWIN]
    policies: list[dict[str, Any]] = []
    for n, role in who.items():
        if role == "twin":
            continue
        fence = ["no_serving", f"only_as_{n}" if n in commanders else "no_commands"]
        if n not in approvers:
            fence.append("no_approvals")
        if role == "viewer":
            fence.append("read_only")
        policies.append({"id": f"{n}_policy", "rules": fence, "subjects": [n]})
    for r in rules:
        r["flows"] = ["ingress", "egress"]
    return {"enabled": True, "default_permission": "allow", "rules": rules, "subjects": subjects, "policies": policies}


def _tls(certs: Path, name: str, listen: bool) -> dict[str, Any]:
    side = "listen" if listen else "connect"
    return {
        "root_ca_certificate": str(certs / "ca.pem"),
        "enable_mtls": True,
        f"{side}_private_key": str(certs / f"{name}.key"),
        f"{side}_certificate": str(certs / f"{name}.pem"),
    }


def router_config(plant: Plant, certs: Path, endpoint: str) -> dict[str, Any]:
    return {
        "mode": "router",
        "listen": {"endpoints": [endpoint]},
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "transport": {"link": {"tls": _tls(certs, ROUTER, listen=True)}},
        "access_control": access_control(plant),
    }


def client_config(certs: Path, name: str, endpoint: str) -> dict[str, Any]:
    return {
        "mode": "client",
        "connect": {"endpoints": [endpoint]},
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "transport": {"link": {"tls": _tls(certs, name, listen=False)}},
    }


def write_deployment(plant: Plant, out: Path, endpoint: str, certs: Path | None = None) -> dict[str, Path]:
    """``router.json5`` and one ``<identity>.json5`` client configuration per identity into
    ``out`` (certificate paths under ``certs``, default ``out``). Returns name → file."""
    certs = certs or out
    out.mkdir(parents=True, exist_ok=True)
    files = {ROUTER: out / "router.json5"}
    files[ROUTER].write_text(json.dumps(router_config(plant, certs, endpoint), indent=2) + "\n")
    for n in identities(plant):
        files[n] = out / f"{n}.json5"
        files[n].write_text(json.dumps(client_config(certs, n, endpoint), indent=2) + "\n")
    return files
