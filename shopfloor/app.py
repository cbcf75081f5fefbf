"""Composition root: which services exist and how ``shopfloor up`` builds them.

``SERVICES`` maps a service name to a factory ``(ctx) -> Service``; ``all`` is every one
of them on one Zenoh session. With ``clock="lockstep"`` the twin, observer, manager and
agent runner form the lockstep barrier (``services/twin_mujoco/service.py``); the twin's
time starts with the first task assignment. Factories import their service lazily so that running one
service does not load the others (MuJoCo, llama.cpp).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import zenoh

from shopfloor.bus.keys import Keys
from shopfloor.bus.service import Service
from shopfloor.plant.loader import LoadedPlant
from shopfloor.registry import Registry


@dataclass
class UpContext:
    loaded: LoadedPlant
    session: zenoh.Session
    keys: Keys
    run_dir: Path
    scenario: Path | None = None
    clock: str = "fast"
    seed: int = 0
    model: str | None = None  # overrides every agent's model
    agents: list[str] | None = None
    echo: Callable[[str], object] | None = None
    backend_for: Callable | None = None
    extra: dict = field(default_factory=dict)  # e.g. lockstep_start ("task" | "now"), lockstep_timeout (s)

    def backend(self, model: str):
        from shopfloor.llm.backends import backend_for

        if self.backend_for is not None:
            return self.backend_for(self.model or model)
        return backend_for(self.model or model, self.loaded)


SERVICES: Registry[Callable[[UpContext], Service]] = Registry("service")


@SERVICES.register("twin")
def _twin(ctx: UpContext) -> Service:
    from services.twin_mujoco import build_twin_service

    options: dict[str, Any] = {}
    if ctx.clock == "lockstep":
        # Time starts with the first task (the order), so the run does not depend on when it came.
        options = dict(
            lockstep_start=ctx.extra.get("lockstep_start", "task"),
            lockstep_timeout=ctx.extra.get("lockstep_timeout", 120.0),
        )
        if ctx.extra.get("opcua_stepping"):  # the OPC UA server's client steps it (no order on this bus)
            options.update(stepped=True, lockstep_start="now")
    return build_twin_service(
        ctx.loaded,
        ctx.session,
        ctx.keys,
        scenario_path=ctx.scenario,
        clock=ctx.clock,
        seed=ctx.seed,
        audit_path=ctx.run_dir / "audit.jsonl",
        keyed_identity=bool(ctx.extra.get("keyed_identity", False)),
        gateway_policy=ctx.extra.get("gateway_policy"),
        **options,
    )


@SERVICES.register("observer")
def _observer(ctx: UpContext) -> Service:
    from services.observer import build_observer_service

    return build_observer_service(ctx.loaded, ctx.session, ctx.keys, ctx.run_dir)


@SERVICES.register("recorder")
def _recorder(ctx: UpContext) -> Service:
    from shopfloor.recording import build_recorder_service

    return build_recorder_service(ctx.loaded, ctx.session, ctx.keys, ctx.run_dir / "run.rrd")


@SERVICES.register("agents")
def _agents(ctx: UpContext) -> Service:
    from services.agent_runner.service import AgentRunnerService

    return AgentRunnerService(
        ctx.session,
        ctx.keys,
        ctx.loaded,
        ctx.backend,
        agents=ctx.agents,
        lockstep=ctx.clock == "lockstep",
        decisions_path=ctx.run_dir / "decisions.jsonl",
    )


@SERVICES.register("manager")
def _manager(ctx: UpContext) -> Service:
    from services.agent_runner.service import ManagerService

    agent = next((a for a in ctx.loaded.plant.agents.values() if a.role == "manager"), None)
    return ManagerService(
        ctx.session,
        ctx.keys,
        ctx.loaded,
        ctx.backend(ctx.loaded.plant.resolve_model(agent.model if agent else "default")),
        lockstep=ctx.clock == "lockstep",
    )


@SERVICES.register("summarizer")
def _summarizer(ctx: UpContext) -> Service:
    from services.summarizer.service import SummarizerService

    agent = next((a for a in ctx.loaded.plant.agents.values() if a.role == "summarizer"), None)
    return SummarizerService(
        ctx.session,
        ctx.keys,
        ctx.loaded,
        ctx.backend(ctx.loaded.plant.resolve_model(agent.model if agent else "default")),
        echo=ctx.echo,
    )


@SERVICES.register("opcua")
def _opcua(ctx: UpContext):
    """The plant as an OPC UA server (started only when named: it needs a plant identity)."""
    from shopfloor.interfaces.bus_plant import BusPlant
    from shopfloor.interfaces.opcua_server import OpcUaService

    identity = ctx.extra.get("opcua_identity", "opcua")
    return OpcUaService(
        BusPlant(ctx.session, ctx.loaded, identity),
        ctx.extra.get("opcua_endpoint", "opc.tcp://127.0.0.1:4840/shopfloor/"),
        certificate=ctx.extra.get("opcua_certificate"),
        private_key=ctx.extra.get("opcua_private_key"),
        trusted=ctx.extra.get("opcua_trusted"),
        stepping=bool(ctx.extra.get("opcua_stepping")),
    )


@SERVICES.register("opcua-bridge")
def _opcua_bridge(ctx: UpContext):
    """A real line instead of the twin: its OPC UA server, bound by a mapping file (only when named)."""
    from shopfloor.gateway.audit import AuditLog
    from shopfloor.interfaces.opcua_bridge import OpcUaBridge, load_mapping

    path = ctx.extra.get("opcua_mapping")
    if path is None:
        raise ValueError("--service opcua-bridge needs --opcua-mapping FILE (`shopfloor opcua-mapping` writes one)")
    return OpcUaBridge(
        ctx.session,
        ctx.keys,
        ctx.loaded,
        load_mapping(Path(path), ctx.loaded),
        audit=AuditLog(ctx.run_dir / "audit.jsonl"),
        keyed_identity=bool(ctx.extra.get("keyed_identity")),
        lockstep=ctx.clock == "lockstep",
        lockstep_start=ctx.extra.get("lockstep_start", "task"),
        lockstep_timeout=ctx.extra.get("lockstep_timeout", 120.0),
    )


# Start order: the log first (so nothing is missed), the twin last; the interfaces after it.
ORDER = ["observer", "recorder", "summarizer", "manager", "agents", "twin"]
#: Services started only when named (``all`` does not include them).
ON_REQUEST = ["opcua", "opcua-bridge"]


def build(ctx: UpContext, names: list[str]) -> list[Service]:
    wanted = ORDER if "all" in names else names
    wanted = list(wanted) + [n for n in names if n in ON_REQUEST and n not in wanted]
    for n in wanted:
        SERVICES.get(n)  # unknown names fail before anything starts
    if "opcua-bridge" in wanted and "twin" in wanted:
        raise ValueError("the opcua bridge stands for the twin (a real line): name the services without twin")
    order = ORDER + ON_REQUEST
    if ctx.extra.get("opcua_stepping"):
        if ctx.clock != "lockstep" or not {"twin", "opcua"} <= set(wanted):
            raise ValueError(
                "--opcua-stepping steps the twin from its OPC UA server: -s twin -s opcua --clock lockstep"
            )
        order = [n for n in order if n != "opcua"]
        order.insert(order.index("twin"), "opcua")  # listening before the twin's first report
    return [SERVICES.get(n)(ctx) for n in order if n in wanted]
