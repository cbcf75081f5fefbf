"""The plant as an OPC UA server (asyncua): an HMI, a SCADA client or UaExpert browses the twin,
follows its sensors and calls its functions, through the command gateway.

The address space is generated from the plant file (no hand-written node list)::

    Objects/<plant>/                      a folder
        PlantTime                         the twin's clock, seconds since midnight (Double)
        <Module name>/                    an object per module
            LatestEvent                   the module's latest event-log line (String); each line is
                                          also an OPC UA event emitted by the module's object
                                          (BaseEventType: Message the line, Time its plant time,
                                          SourceName the module, Severity by the event's source)
            LatestOutcome                 the module's latest function outcome (String, JSON:
                                          component, function, outcome, data, request_id, tseq)
            <component id>/               an object per component
                <state field>             a variable per field the twin reports (occupied, open,
                                          running, busy, position...), updated on every change
            <function>(args) -> (Executed, Check, Message, ApprovalId)
                                          a method per function: named, typed input arguments
                                          whose descriptions give the declared range or values

A method call is a command request to the gateway on the twin, as the plant identity the server
runs as (``gateway: identities:``), and returns its verdict: executed, the check that refused it
(``form`` for an argument out of range, before the twin acts), or the id of the approval it waits
for. Every variable is read-only: writing a state would bypass the gateway.

Every value carries the plant time of its change as its ``SourceTimestamp`` (the day
:data:`PLANT_DAY` plus the twin's seconds since midnight), so a client sees when on the plant's
clock a sensor changed, as it would from a real line's PLC (see ``opcua_bridge``).

**Stepping** (``stepping=True``, the twin ``stepped`` in lockstep): the server is a co-simulation
slave. ``Objects/<plant>/Simulation/Step() -> (PlantTime, Changes)`` advances the twin one control
tick and returns what changed, in the twin's order: a JSON list of ``[node id, value, plant
time]``, one per variable write (a component's other fields before its main field, as on the
variables). Each method then has a sixth output, ``Changes``: what the call did, the same way.
A client that steps the twin (``opcua_bridge`` in lockstep) gets every change of every tick in
order and at its plant time, whatever the subscription's publishing interval would merge.

Security the OPC UA way: ``None`` only on a loopback endpoint (development), or
``Basic256Sha256_SignAndEncrypt`` with a certificate (the development CA of ``shopfloor certs
init`` serves). On an endpoint without security, method calls are refused unless
``allow_insecure_calls``.
"""

from __future__ import annotations

import asyncio
import datetime as dt
import ipaddress
import json
import logging
import threading
import time
from pathlib import Path
from typing import Any, cast
from urllib.parse import urlparse

from asyncua import Server, ua
from asyncua.common.methods import uamethod
from asyncua.crypto.truststore import TrustStore
from asyncua.crypto.validator import CertificateValidator, CertificateValidatorOptions

from services.twin_mujoco.behaviours import BEHAVIOURS
from shopfloor.bus.payloads import LockstepFlag, ObservationBatch, Outcome, StateChange, encode
from shopfloor.interfaces.bus_plant import BusPlant
from shopfloor.plant.models import Function, Param

log = logging.getLogger("shopfloor.opcua")
NAMESPACE = "urn:shopfloor:{plant}"
#: The date of the source timestamps (a twin's clock is seconds since midnight, no date).
PLANT_DAY = dt.datetime(2000, 1, 1, tzinfo=dt.UTC)


def main_field(kind: str) -> str | None:
    """The field a component kind's edges are read from (the twin's behaviour for the kind says)."""
    return BEHAVIOURS.get(kind).main_field if kind in BEHAVIOURS else None


def plant_timestamp(t: float) -> ua.DateTime:
    """A twin time (seconds since midnight) as an OPC UA source timestamp."""
    return cast(ua.DateTime, PLANT_DAY + dt.timedelta(seconds=t))


def plant_seconds(ts: dt.datetime) -> float:
    """Seconds since midnight (UTC) of a source timestamp: the plant time of a change."""
    if ts.tzinfo is None:
        ts = ts.replace(tzinfo=dt.UTC)
    ts = ts.astimezone(dt.UTC)
    return (ts - ts.replace(hour=0, minute=0, second=0, microsecond=0)).total_seconds()


def variant_type(p: Param) -> ua.VariantType:
    """The OPC UA type of a function parameter (int Int64, float Double, bool Boolean, else String)."""
    return {"int": ua.VariantType.Int64, "float": ua.VariantType.Double, "bool": ua.VariantType.Boolean}.get(
        p.type, ua.VariantType.String
    )


def _arg_description(p: Param) -> str:
    bits = [p.description] if p.description else []
    if p.enum:
        bits.append("one of " + ", ".join(map(str, p.enum)))
    if p.min is not None or p.max is not None:
        bits.append(f"EURange {p.min if p.min is not None else '-inf'} .. {p.max if p.max is not None else 'inf'}")
    return "; ".join(bits)


def _argument(p: Param) -> ua.Argument:
    a = ua.Argument()
    a.Name = p.name
    a.DataType = ua.NodeId(variant_type(p).value)  # type: ignore[arg-type]
    a.ValueRank = -1
    a.ArrayDimensions = []
    a.Description = ua.LocalizedText(_arg_description(p))
    return a


def _out(name: str, vt: ua.VariantType, text: str) -> ua.Argument:
    a = ua.Argument()
    a.Name = name
    a.DataType = ua.NodeId(vt.value)  # type: ignore[arg-type]
    a.ValueRank = -1
    a.ArrayDimensions = []
    a.Description = ua.LocalizedText(text)
    return a


OUTPUTS = [
    _out("Executed", ua.VariantType.Boolean, "The twin executed the call."),
    _out("Check", ua.VariantType.String, "The gateway check that refused it (form, scope, interlock, ...)."),
    _out("Message", ua.VariantType.String, "The gateway's answer."),
    _out("ApprovalId", ua.VariantType.String, "The pending approval it waits for, if any."),
    _out("PlantTime", ua.VariantType.Double, "The plant time of the gateway's answer (seconds since midnight)."),
]
CHANGES = _out("Changes", ua.VariantType.String, "What changed, in order: JSON [[node id, value, plant time], ...].")
#: OPC UA event severity (1-1000) by the log line's source: an operator's alert or a manager's
#: report matter more than a sensor edge.
EVENT_SEVERITY = {"System": 100, "Manager": 300, "Operator": 500}
#: The stepping client's lockstep flag.
STEPPER = "opcua-stepper"


def state_node_id(idx: int, module: str, component: str, field: str) -> ua.NodeId:
    """The node id of a component state variable (stable: a stepping client's changes name it)."""
    return ua.NodeId(cast(Any, f"{module}.{component}.{field}"), cast(Any, idx))


def outcome_node_id(idx: int, module: str) -> ua.NodeId:
    return ua.NodeId(cast(Any, f"{module}.LatestOutcome"), cast(Any, idx))


def outcome_text(o: Outcome) -> str:
    """A function outcome as the module's ``LatestOutcome`` holds it (JSON)."""
    return json.dumps(
        {
            "component": o.component,
            "function": o.function,
            "outcome": o.outcome,
            "data": o.data,
            "request_id": o.request_id,
            "tseq": o.tseq,  # so that the same outcome twice is two changes
        },
        default=str,
    )


def is_loopback(url: str) -> bool:
    host = urlparse(url).hostname or ""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class OpcUaGateway:
    """The OPC UA server of a plant over the bus (see the module docstring)."""

    def __init__(
        self,
        plant: BusPlant,
        endpoint: str = "opc.tcp://127.0.0.1:4840/shopfloor/",
        *,
        certificate: Path | None = None,
        private_key: Path | None = None,
        trusted: Path | None = None,
        allow_insecure_calls: bool | None = None,
        stepping: bool = False,
        step_timeout_s: float = 30.0,
    ) -> None:
        """``certificate`` / ``private_key``: the server's application instance certificate (RSA,
        DER or PEM) and key: the endpoint is then Basic256Sha256 SignAndEncrypt only.
        ``trusted``: a folder of the client certificates (or their CA) it accepts; a client
        whose certificate is not trusted there cannot open a session. ``stepping``: serve
        ``Simulation/Step`` and the ``Changes`` output (see the module docstring); the twin
        must be ``stepped``."""
        secure = certificate is not None and private_key is not None
        if trusted is not None and not secure:
            raise ValueError("a trust list needs a secured endpoint: give the server's certificate and key")
        if not secure and not is_loopback(endpoint):
            raise ValueError(
                f"{endpoint}: an endpoint without security must be on loopback; give a certificate and key "
                "(Basic256Sha256 SignAndEncrypt) to serve other hosts"
            )
        self.plant = plant
        self.endpoint = endpoint
        self.secure = secure
        self.certificate, self.private_key, self.trusted = certificate, private_key, trusted
        # Calls without security only where asked (default: on loopback development endpoints).
        self.allow_insecure_calls = (not secure) if allow_insecure_calls is None else allow_insecure_calls
        self.server = Server()
        self.idx = 0
        self.loop: asyncio.AbstractEventLoop | None = None
        self.vars: dict[tuple[str, str, str], Any] = {}  # (module, component, field) -> variable node
        self.components: dict[tuple[str, str], Any] = {}
        self.latest: dict[str, Any] = {}  # module -> LatestEvent variable
        self.outcomes: dict[str, Any] = {}  # module -> LatestOutcome variable
        self.clock: Any = None  # the PlantTime variable
        self._t = -1.0
        self.methods: dict[tuple[str, str], Any] = {}
        self.events: dict[str, Any] = {}  # module -> its event generator
        self.events_sent = 0
        self._pending: set[tuple[str, str, str]] = set()
        self._untyped: set[tuple[str, str, str]] = set()
        self.stepping = stepping
        self.step_timeout_s = step_timeout_s
        # The changes journal of a stepping server (bus threads append, Step and calls drain).
        self._journal_lock = threading.Condition()
        self._journal: list[list[Any]] = []
        self._journal_values: dict[str, Any] = {}
        self._seen_tseq = -1
        self._seen_clock = float("-inf")
        self._twin_t: float | None = None
        self.steps = 0

    # --- building ---------------------------------------------------------------------------
    async def start(self) -> OpcUaGateway:
        p = self.plant.plant
        await self.server.init()
        self.server.set_endpoint(self.endpoint)
        self.server.set_server_name(f"Shopfloor {p.name}")
        if self.secure:
            await self.server.load_certificate(str(self.certificate))
            await self.server.load_private_key(str(self.private_key))
            self.server.set_security_policy([ua.SecurityPolicyType.Basic256Sha256_SignAndEncrypt])
            if self.trusted is not None:
                store = TrustStore([Path(self.trusted)], [])
                await store.load()
                # TRUSTED must be asked for: asyncua's default options check time and URI only, and
                # would let any self-signed client in whatever the trust store holds.
                options = CertificateValidatorOptions.TRUSTED_VALIDATION | CertificateValidatorOptions.PEER_CLIENT
                self.server.set_certificate_validator(CertificateValidator(options, store))
        else:
            self.server.set_security_policy([ua.SecurityPolicyType.NoSecurity])
        self.idx = await self.server.register_namespace(NAMESPACE.format(plant=p.name))
        root = await self.server.nodes.objects.add_folder(self.idx, p.name)
        self.clock = await root.add_variable(self.idx, "PlantTime", 0.0)
        if self.stepping:
            sim = await root.add_object(self.idx, "Simulation")
            await sim.add_method(
                self.idx,
                "Step",
                self._step_method(),
                [],
                [_out("PlantTime", ua.VariantType.Double, "The plant time after the step."), CHANGES],
            )
        for mid, m in p.modules.items():
            mod = await root.add_object(self.idx, m.name)
            self.latest[mid] = await mod.add_variable(self.idx, "LatestEvent", "")
            self.outcomes[mid] = await mod.add_variable(
                outcome_node_id(self.idx, mid), ua.QualifiedName("LatestOutcome", self.idx), ""
            )
            self.events[mid] = await self.server.get_event_generator(emitting_node=mod.nodeid)
            self.events[mid].event.SourceName = m.name
            for c in m.components:
                self.components[(mid, c.id)] = await mod.add_object(self.idx, c.id)
            for fn in m.functions:
                self.methods[(mid, fn.name)] = await mod.add_method(
                    self.idx,
                    fn.name,
                    self._method(mid, fn),
                    [_argument(x) for x in fn.params],
                    OUTPUTS + ([CHANGES] if self.stepping else []),
                )
        self.loop = asyncio.get_running_loop()
        self.plant.on_state.append(self._state_soon)
        self.plant.on_event.append(self._event_soon)
        self.plant.on_outcome.append(self._outcome_soon)
        if self.stepping:
            self.plant.on_batch.append(self._journal_batch)
        await self.server.start()
        return self

    async def stop(self) -> None:
        callbacks: list[tuple[list, Any]] = [
            (self.plant.on_state, self._state_soon),
            (self.plant.on_event, self._event_soon),
            (self.plant.on_outcome, self._outcome_soon),
            (self.plant.on_batch, self._journal_batch),
        ]
        for lst, cb in callbacks:
            if cb in lst:
                lst.remove(cb)
        await self.server.stop()

    async def __aenter__(self) -> OpcUaGateway:
        return await self.start()

    async def __aexit__(self, *exc) -> None:
        await self.stop()

    # --- live values (bus threads -> the server's loop) -----------------------------------------
    def _state_soon(self, c) -> None:
        if self.loop is not None and not self.loop.is_closed():
            asyncio.run_coroutine_threadsafe(self._state(c), self.loop).add_done_callback(_log_failure)

    def _outcome_soon(self, o) -> None:
        if self.loop is not None and not self.loop.is_closed() and o.module in self.outcomes:
            text = outcome_text(o)
            value = ua.DataValue(ua.Variant(text, ua.VariantType.String), SourceTimestamp=plant_timestamp(o.t))
            asyncio.run_coroutine_threadsafe(self.outcomes[o.module].write_value(value), self.loop).add_done_callback(
                _log_failure
            )

    def _event_soon(self, e) -> None:
        if self.loop is not None and not self.loop.is_closed() and e.module in self.latest:
            asyncio.run_coroutine_threadsafe(self._event(e), self.loop).add_done_callback(_log_failure)

    async def _event(self, e) -> None:
        line = e.line()
        await self.latest[e.module].write_value(line)
        gen = self.events.get(e.module)
        if gen is not None:
            gen.event.Severity = EVENT_SEVERITY.get(e.source, 100)
            await gen.trigger(time_attr=plant_timestamp(e.t), message=line)
            self.events_sent += 1

    async def _state(self, c) -> None:
        obj = self.components.get((c.module, c.component))
        if obj is None:
            return
        ts = plant_timestamp(c.t)
        with self._journal_lock:
            self._twin_t = c.t if self._twin_t is None else max(self._twin_t, c.t)
        if c.t > self._t and self.clock is not None:
            self._t = c.t
            await self.clock.write_value(
                ua.DataValue(ua.Variant(float(c.t), ua.VariantType.Double), SourceTimestamp=ts)
            )
        main = main_field(c.kind)
        # the main field last: a client that reads a sensor's edge has its object already
        for field, value in sorted(c.state.items(), key=lambda kv: kv[0] == main):
            try:
                await self._field(obj, c.module, c.component, field, _plain(value), ts)
            except ua.UaError as exc:  # one field that cannot be written: the others still go
                log.warning("opcua: %s.%s.%s: %s", c.module, c.component, field, exc)

    async def _field(self, obj, module: str, component: str, field: str, value: Any, ts) -> None:
        key = (module, component, field)
        var = self.vars.get(key)
        if var is None:
            if key in self._pending:
                return
            self._pending.add(key)
            # A field with no value yet (a sensor that sees nothing has no object) is created at
            # once, untyped, so that a component's variables are all there from its first report;
            # its data type is set with its first value.
            var = await obj.add_variable(
                state_node_id(self.idx, module, component, field), ua.QualifiedName(field, self.idx), ua.Variant(value)
            )
            if value is None:
                self._untyped.add(key)
            else:
                await var.write_value(ua.DataValue(ua.Variant(value), SourceTimestamp=ts))
            self.vars[key] = var
            self._pending.discard(key)
            return
        if value is None or await var.read_value() == value:
            return  # no value (the last one stays, as the twin's edges keep the object), or no change
        variant = ua.Variant(value)
        if key in self._untyped:
            dtype = ua.NodeId(cast(Any, variant.VariantType.value))
            await var.write_attribute(ua.AttributeIds.DataType, ua.DataValue(ua.Variant(dtype, ua.VariantType.NodeId)))
            self._untyped.discard(key)
        await var.write_value(ua.DataValue(variant, SourceTimestamp=ts))

    # --- stepping (a co-simulation slave) ------------------------------------------------------
    def _journal_batch(self, batch: ObservationBatch) -> None:
        """A batch of the twin's observations (bus thread): its variable changes, in order."""
        with self._journal_lock:
            for obs in batch.items:
                self._seen_tseq = max(self._seen_tseq, obs.tseq)
                self._twin_t = obs.t if self._twin_t is None else max(self._twin_t, obs.t)
                if isinstance(obs, StateChange):
                    main = main_field(self._kind(obs.module, obs.component) or "")
                    fields = [(k, v) for k, v in obs.data.items() if k != obs.field] if obs.field == main else []
                    for field, value in [*fields, (obs.field, obs.new)]:
                        node = state_node_id(self.idx, obs.module, obs.component, field).to_string()
                        value = _plain(value)
                        if value is None or self._journal_values.get(node, object()) == value:
                            continue  # as on the variables: no value, or no change
                        self._journal_values[node] = value
                        self._journal.append([node, value, obs.t])
                elif isinstance(obs, Outcome) and obs.module in self.outcomes:
                    self._journal.append([outcome_node_id(self.idx, obs.module).to_string(), outcome_text(obs), obs.t])
            if batch.clock is not None:
                self._seen_clock = max(self._seen_clock, batch.clock)
                self._twin_t = batch.clock if self._twin_t is None else max(self._twin_t, batch.clock)
            self._journal_lock.notify_all()

    def _kind(self, module: str, component: str) -> str | None:
        m = self.plant.plant.modules.get(module)
        c = next((c for c in m.components if c.id == component), None) if m is not None else None
        return c.kind if c is not None else None

    def _take_changes(self, until: Any) -> str:
        """Wait (worker thread) until ``until()`` holds, then the journal since the last take, as JSON."""
        deadline = time.monotonic() + self.step_timeout_s
        with self._journal_lock:
            while not until():
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"the twin did not answer within {self.step_timeout_s:.0f} s (is it stepped?)")
                self._journal_lock.wait(left)
            changes, self._journal = self._journal, []
        return json.dumps(changes, default=str)

    def step(self) -> tuple[float, str]:
        """One control tick of the stepped twin (worker thread): the plant time after it, and the changes."""
        with self._journal_lock:
            if self._twin_t is None:
                raise RuntimeError("the twin's time is not known yet (no report from it)")
            target = self._twin_t + 1e-6
        flag = LockstepFlag(agent=STEPPER, pending=False, until_t=target, service=f"opcua/{STEPPER}")
        self.plant.session.put(self.plant.keys.lockstep(STEPPER), encode(flag))
        changes = self._take_changes(lambda: self._seen_clock >= target)
        self.steps += 1
        with self._journal_lock:
            return self._seen_clock, changes

    def _step_method(self):
        gateway = self

        @uamethod
        async def step(parent):
            if not gateway.secure and not gateway.allow_insecure_calls:
                return (ua.Variant(0.0, ua.VariantType.Double), ua.Variant("[]", ua.VariantType.String))
            t, changes = await asyncio.get_running_loop().run_in_executor(None, gateway.step)
            return (ua.Variant(float(t), ua.VariantType.Double), ua.Variant(changes, ua.VariantType.String))

        return step

    # --- calls ---------------------------------------------------------------------------------
    def _method(self, module: str, fn: Function):
        gateway = self

        @uamethod
        async def call(parent, *args):
            if not gateway.secure and not gateway.allow_insecure_calls:
                return _outputs(False, "security", "method calls need a secured endpoint (Basic256Sha256)", "")
            named = {p.name: a for p, a in zip(fn.params, args, strict=False) if a is not None}
            text = f"{fn.name}({', '.join(f'{k}={v!r}' for k, v in named.items())})"

            def ask() -> tuple[dict, str | None]:
                out = gateway.plant.request_call(module, text, "OPC UA method call")
                if not gateway.stepping:
                    return out, None
                upto = out.get("tseq", -1)  # what the call did, journalled up to there
                return out, gateway._take_changes(lambda: gateway._seen_tseq >= upto)

            out, changes = await asyncio.get_running_loop().run_in_executor(None, ask)
            outputs = _outputs(
                bool(out.get("executed")),
                str(out.get("check", "")),
                str(out.get("message", "")),
                str(out.get("pending_approval", "")),
                float(out.get("t") or 0.0),
            )
            return outputs if changes is None else (*outputs, ua.Variant(changes, ua.VariantType.String))

        return call


def _log_failure(fut) -> None:
    """A live update that failed is logged (a future nobody awaits would drop it silently)."""
    if not fut.cancelled() and fut.exception() is not None:
        log.error("opcua: a live update failed: %s", fut.exception())


def _outputs(executed: bool, check: str, message: str, approval: str, t: float = 0.0) -> tuple[ua.Variant, ...]:
    """A method's output arguments (:data:`OUTPUTS`), each its own typed variant."""
    return (
        ua.Variant(executed, ua.VariantType.Boolean),
        ua.Variant(check, ua.VariantType.String),
        ua.Variant(message, ua.VariantType.String),
        ua.Variant(approval, ua.VariantType.String),
        ua.Variant(float(t), ua.VariantType.Double),
    )


def _plain(value: Any) -> Any:
    """A state value as an OPC UA variable holds it (lists of numbers as text)."""
    if isinstance(value, (bool, int, float, str)):
        return value
    if value is None:
        return None
    return str(value)


class OpcUaService:
    """:class:`OpcUaGateway` as a service of ``shopfloor up`` (``--service opcua``): its own
    thread and asyncio loop beside the bus services, started and stopped like them."""

    kind = "opcua"

    def __init__(self, plant: BusPlant, endpoint: str, **options: Any) -> None:
        import threading

        self.plant = plant
        self.gateway = OpcUaGateway(plant, endpoint, **options)
        self.name = endpoint
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None

    def start(self) -> OpcUaService:
        import threading

        self.plant.start()

        def run() -> None:
            loop = self._loop = asyncio.new_event_loop()
            try:
                loop.run_until_complete(self.gateway.start())
            except BaseException as exc:  # noqa: BLE001 - reported by start()
                self._error = exc
                self._ready.set()
                return
            self._ready.set()
            loop.run_forever()
            loop.run_until_complete(self.gateway.stop())
            loop.close()

        self._thread = threading.Thread(target=run, name="opcua", daemon=True)
        self._thread.start()
        self._ready.wait(30)
        if self._error is not None:
            self.plant.close()
            raise RuntimeError(f"the OPC UA server did not start on {self.name}: {self._error}") from self._error
        return self

    def stop(self) -> None:
        if self._loop is not None and self._thread is not None:
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join(10)
        self.plant.close()
