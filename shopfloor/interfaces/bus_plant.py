"""The plant over the bus as one identity sees it: the live event log, the twin's component
states, its functions, and calls through the command gateway on the twin. What the plant's
interfaces for other software (MCP, OPC UA) are built on: none of them goes around the gateway."""

from __future__ import annotations

import threading
import uuid
from collections import deque
from collections.abc import Callable
from typing import Any, Literal

from services.agent_runner.service import NoManager, send_order
from shopfloor.bus.keys import Keys
from shopfloor.bus.logclient import EventLogClient
from shopfloor.bus.payloads import (
    ApprovalRequest,
    CommandReply,
    CommandRequest,
    ComponentState,
    ObservationBatch,
    Order,
    Outcome,
    PayloadError,
    Snapshot,
    decode,
    encode,
)
from shopfloor.events import Event
from shopfloor.gateway.client import NoGateway, ask_gateway
from shopfloor.gateway.core import function_risk
from shopfloor.plant.loader import LoadedPlant

#: How many events the server keeps for get_events and the log resources.
MAX_EVENTS = 5000


class PlantLinkError(ValueError):
    """A deployment an interface cannot serve (an identity the plant does not declare)."""


class BusPlant:
    """The plant over the bus, as seen by one identity (see the module docstring)."""

    def __init__(self, session, loaded: LoadedPlant, identity: str, timeout: float = 10.0) -> None:
        plant = loaded.plant
        ident = plant.gateway.identities.get(identity)
        if ident is None:
            known = ", ".join(plant.gateway.identities) or "none"
            raise PlantLinkError(
                f"identity {identity!r} is not in the plant's gateway: identities: (declared: {known}); "
                "the gateway would refuse every call it asks for"
            )
        self.session = session
        self.loaded = loaded
        self.plant = plant
        self.identity = identity
        self.may_approve = ident.approve
        self.modules = [m for m in plant.modules if ident.may_command(m)]
        self.keys = Keys(plant.name)
        self.timeout = timeout
        self._events: deque[Event] = deque(maxlen=MAX_EVENTS)
        self._lock = threading.Lock()
        self._snapshot: Snapshot | None = None
        self._log = EventLogClient(session, self.keys, loaded, None)
        self._sub = None
        self._state_sub = None
        #: Called with every ComponentState the twin publishes (snapshots and changes), and
        #: with every Event: what an interface keeps live (OPC UA variables).
        self.on_state: list[Callable[[ComponentState], None]] = []
        self.on_event: list[Callable[[Event], None]] = []
        #: Called with every function outcome the twin reports (a query's answer, a check's result).
        self.on_outcome: list[Callable[[Outcome], None]] = []
        #: Called with every batch of the twin's observations, in order (what a stepping server
        #: hands its client).
        self.on_batch: list[Callable[[ObservationBatch], None]] = []
        self._obs_sub = None

    def start(self) -> BusPlant:
        self._log.start(self._on_event)
        self._sub = self.session.declare_subscriber(self.keys.snapshot, self._on_snapshot)
        self._state_sub = self.session.declare_subscriber(self.keys.state_all, self._on_state)
        self._obs_sub = self.session.declare_subscriber(self.keys.observations, self._on_observations)
        return self

    def close(self) -> None:
        self._log.stop()
        for sub in (self._sub, self._state_sub, self._obs_sub):
            if sub is not None:
                sub.undeclare()
        self._sub = self._state_sub = self._obs_sub = None

    def __enter__(self) -> BusPlant:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()

    def _on_event(self, e: Event) -> None:
        with self._lock:
            self._events.append(e)
        for cb in self.on_event:
            cb(e)

    def _on_snapshot(self, sample) -> None:
        try:
            snap = decode(Snapshot, sample.payload.to_bytes())
        except PayloadError:
            return
        with self._lock:
            self._snapshot = snap
        for c in snap.components:
            for cb in self.on_state:
                cb(c)

    def _on_observations(self, sample) -> None:
        if not self.on_outcome and not self.on_batch:
            return
        try:
            batch = decode(ObservationBatch, sample.payload.to_bytes())
        except PayloadError:
            return
        for on_batch in self.on_batch:
            on_batch(batch)
        for obs in batch.items:
            if isinstance(obs, Outcome):
                for on_outcome in self.on_outcome:
                    on_outcome(obs)

    def _on_state(self, sample) -> None:
        try:
            c = decode(ComponentState, sample.payload.to_bytes())
        except PayloadError:
            return
        with self._lock:
            if self._snapshot is not None:  # keep the latest view current between snapshots
                comps = [x for x in self._snapshot.components if (x.module, x.component) != (c.module, c.component)]
                self._snapshot = self._snapshot.model_copy(update={"components": comps + [c]})
        for cb in self.on_state:
            cb(c)

    # --- reading ---------------------------------------------------------------------------
    def events(self, scope: str | None = None, since: int = -1, limit: int = 50) -> list[dict[str, Any]]:
        """The latest events after ``since`` (seq), of one scope (a module id or name) or all."""
        name = self.plant.modules[scope].name if scope in self.plant.modules else scope
        with self._lock:
            found = [e for e in self._events if e.seq > since and (name is None or e.scope == name)]
        return [{"seq": e.seq, "line": e.line(), "rule": e.rule} for e in found[-max(1, limit) :]]

    def state(self, module: str) -> dict[str, Any]:
        """The components of ``module`` in the twin's latest snapshot."""
        self._module(module)
        with self._lock:
            snap = self._snapshot
        if snap is None:
            return {"module": module, "t": None, "components": {}, "note": "no snapshot from the twin yet"}
        comps = {c.component: {"kind": c.kind, **c.state} for c in snap.components if c.module == module}
        return {"module": module, "t": snap.t, "components": comps}

    def functions(self, module: str) -> list[dict[str, Any]]:
        m = self._module(module)
        return [
            {
                "name": f.name,
                "description": f.description,
                "risk": function_risk(f),
                "params": [p.model_dump(exclude_defaults=True) for p in f.params],
                "examples": list(f.examples),
            }
            for f in m.functions
        ]

    def _module(self, module: str):
        if module not in self.plant.modules:
            raise ValueError(f"unknown module {module!r}; the plant has {', '.join(self.plant.modules)}")
        return self.plant.modules[module]

    # --- acting (through the gateway) --------------------------------------------------------
    def request_call(self, module: str, call: str, reason: str = "") -> dict[str, Any]:
        """Ask the gateway on the twin to execute ``call`` in ``module``: its verdict."""
        self._module(module)
        req = CommandRequest(
            request_id=f"mcp-{uuid.uuid4().hex[:12]}", module=module, call=call, agent=self.identity, reason=reason
        )
        try:
            for reply in self.session.get(
                self.keys.command_as(module, self.identity), payload=encode(req), timeout=self.timeout
            ):
                if reply.ok is not None:
                    return _verdict(decode(CommandReply, reply.ok.payload.to_bytes()))
                return {"executed": False, "check": "twin", "message": reply.err.payload.to_string()}
        except (PayloadError, ValueError) as exc:
            return {"executed": False, "check": "bus", "message": f"command not delivered: {exc}"}
        return {"executed": False, "check": "bus", "message": f"no twin answered within {self.timeout:.0f} s"}

    def approvals(self, action: Literal["list", "approve", "reject"], **kw: Any) -> dict[str, Any]:
        if not self.may_approve:
            raise PermissionError(f"identity {self.identity!r} may not approve (gateway: identities:)")
        try:
            out = ask_gateway(self.session, self.keys, ApprovalRequest(action=action, by=self.identity, **kw))
        except NoGateway as exc:
            return {"ok": False, "message": str(exc)}
        return out.model_dump(exclude_defaults=True)

    def send_order(self, text: str) -> dict[str, Any]:
        oid = f"mcp-{uuid.uuid4().hex[:8]}"
        try:
            send_order(self.session, self.keys, Order(order_id=oid, text=text), timeout=self.timeout)
        except NoManager as exc:
            return {"sent": False, "message": str(exc)}
        return {"sent": True, "order_id": oid}


def _verdict(r: CommandReply) -> dict[str, Any]:
    out: dict[str, Any] = {"executed": r.accepted, "call": r.canonical or None, "message": r.message, "t": r.t}
    if r.tseq is not None:
        out["tseq"] = r.tseq
    if not r.accepted:
        out["check"] = r.check or r.error_code
    if r.approval_id:
        out["pending_approval"] = r.approval_id
    return {k: v for k, v in out.items() if v not in (None, "")}
