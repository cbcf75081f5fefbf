"""The plant as an OPC UA server (asyncua): an HMI, a SCADA client or UaExpert browses the twin,
follows its sensors and calls its functions, through the command gateway.

The address space is generated from the plant file (no hand-written node list)::

    Objects/<plant>/                      a folder
        <Module name>/                    an object per module
            LatestEvent                   the module's latest event-log line (String)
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

Security the OPC UA way: ``None`` only on a loopback endpoint (development), or
``Basic256Sha256_SignAndEncrypt`` with a certificate (the development CA of ``shopfloor certs
init`` serves). On an endpoint without security, method calls are refused unless
``allow_insecure_calls``.
"""

from __future__ import annotations

import asyncio
import ipaddress
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

from asyncua import Server, ua
from asyncua.common.methods import uamethod
from asyncua.crypto.truststore import TrustStore
from asyncua.crypto.validator import CertificateValidator, CertificateValidatorOptions

from shopfloor.interfaces.bus_plant import BusPlant
from shopfloor.plant.models import Function, Param

NAMESPACE = "urn:shopfloor:{plant}"


def _variant_type(p: Param) -> ua.VariantType:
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
    a.DataType = ua.NodeId(_variant_type(p).value)  # type: ignore[arg-type]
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
]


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
    ) -> None:
        """``certificate`` / ``private_key``: the server's application instance certificate (RSA,
        DER or PEM) and key: the endpoint is then Basic256Sha256 SignAndEncrypt only.
        ``trusted``: a folder of the client certificates (or their CA) it accepts; a client
        whose certificate is not trusted there cannot open a session."""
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
        self.methods: dict[tuple[str, str], Any] = {}
        self._pending: set[tuple[str, str, str]] = set()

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
        for mid, m in p.modules.items():
            mod = await root.add_object(self.idx, m.name)
            self.latest[mid] = await mod.add_variable(self.idx, "LatestEvent", "")
            for c in m.components:
                self.components[(mid, c.id)] = await mod.add_object(self.idx, c.id)
            for fn in m.functions:
                self.methods[(mid, fn.name)] = await mod.add_method(
                    self.idx, fn.name, self._method(mid, fn), [_argument(x) for x in fn.params], OUTPUTS
                )
        self.loop = asyncio.get_running_loop()
        self.plant.on_state.append(self._state_soon)
        self.plant.on_event.append(self._event_soon)
        await self.server.start()
        return self

    async def stop(self) -> None:
        for lst, cb in ((self.plant.on_state, self._state_soon), (self.plant.on_event, self._event_soon)):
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
            asyncio.run_coroutine_threadsafe(self._state(c), self.loop)

    def _event_soon(self, e) -> None:
        if self.loop is not None and not self.loop.is_closed() and e.module in self.latest:
            asyncio.run_coroutine_threadsafe(self.latest[e.module].write_value(e.line()), self.loop)

    async def _state(self, c) -> None:
        obj = self.components.get((c.module, c.component))
        if obj is None:
            return
        for field, value in c.state.items():
            value = _plain(value)
            if value is None:
                continue
            key = (c.module, c.component, field)
            var = self.vars.get(key)
            if var is None:
                if key in self._pending:
                    continue
                self._pending.add(key)
                var = await obj.add_variable(self.idx, field, value)
                self.vars[key] = var
                self._pending.discard(key)
                continue
            try:
                await var.write_value(value)
            except ua.UaError:  # the field changed type (e.g. None to a value): a new variant
                await var.write_value(ua.Variant(value))

    # --- calls ---------------------------------------------------------------------------------
    def _method(self, module: str, fn: Function):
        gateway = self

        @uamethod
        async def call(parent, *args):
            if not gateway.secure and not gateway.allow_insecure_calls:
                return _outputs(False, "security", "method calls need a secured endpoint (Basic256Sha256)", "")
            named = {p.name: a for p, a in zip(fn.params, args, strict=False) if a is not None}
            text = f"{fn.name}({', '.join(f'{k}={v!r}' for k, v in named.items())})"
            out = await asyncio.get_running_loop().run_in_executor(
                None, lambda: gateway.plant.request_call(module, text, "OPC UA method call")
            )
            return _outputs(
                bool(out.get("executed")),
                str(out.get("check", "")),
                str(out.get("message", "")),
                str(out.get("pending_approval", "")),
            )

        return call


def _outputs(executed: bool, check: str, message: str, approval: str) -> tuple[ua.Variant, ...]:
    """A method's four output arguments, each its own typed variant."""
    return (
        ua.Variant(executed, ua.VariantType.Boolean),
        ua.Variant(check, ua.VariantType.String),
        ua.Variant(message, ua.VariantType.String),
        ua.Variant(approval, ua.VariantType.String),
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
