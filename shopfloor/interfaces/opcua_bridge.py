"""A real line instead of the twin: the plant's components and functions bound to the nodes of an
external OPC UA server, presented to the bus as the twin presents itself, so the observer and the
agents run unchanged.

A **mapping file** (YAML, :class:`Mapping`) binds

- each component state the observer reads (``module``, ``component``, ``field``) to a variable
  of the server, by node id (``node: "ns=3;s=Line1.PE1"``) or by browse path under ``Objects``
  (``path: [sorter, Sorting Cell, PE1, occupied]``, names in the mapping's ``namespace``);
- each function to a method (``method:`` the method's node or path; its parent object is the
  object it is called on) or to a write (``write: {node|path, value}``: ``value`` a literal, or
  ``$name`` for the call's argument of that name);
- optionally ``clock:`` a variable holding the plant time in seconds since midnight (else the
  plant time of a change is its ``SourceTimestamp``, seconds since midnight UTC).

``shopfloor opcua mapping PLANT --endpoint URL`` writes the mapping of a Shopfloor OPC UA server
(the twin's own, ``shopfloor up -s opcua``): the test double of a real line, and the template of
a real one's mapping (replace the paths with the PLC's nodes).

:class:`OpcUaBridge` is an OPC UA client and a bus service:

- every data change of a bound variable becomes a ``StateChange`` observation (in ``tseq``
  order, on ``keys.observations``) and the component's ``ComponentState`` (``keys.state``), as
  the twin publishes them; the first value of each variable is its starting state (not a change);
- a command (``keys.command(module)``, the sender's identity from the key as on the twin) goes
  through the bridge's own command gateway (:class:`shopfloor.gateway.Gateway`: every check, the
  audit log) and only then to the server: the mapped method called with typed arguments, or the
  write. A Shopfloor server's method answers with its verdict (Executed, Check, Message,
  ApprovalId), which the bridge passes on; any other server's method succeeds unless it raises.
  An executed call is observed (``CallAccepted``), as the twin does.

- ``outcomes:`` a variable per module where the line reports function outcomes (a query's
  answer, a check's result) as JSON objects (``outcome``, ``component``, ``function``, ``data``);
  each change becomes an ``Outcome`` observation (the Shopfloor server's ``LatestOutcome``).

The bridge's gateway is the line's enforcement point, as the twin's is the twin's: it sees every
observation it publishes (interlocks engage and release on them, watchdogs and approvals expire
with the line's clock), checks calls against the tasks assigned on the bus, publishes its
notices (an approval pending, approved, rejected or expired; an interlock's watchdog) as
``GatewayNotice`` observations, and serves ``keys.approvals`` (list, approve, reject, clear): an
approved call passes every check again and is then called on the line.

``security:`` opens the client session with ``Basic256Sha256 SignAndEncrypt`` and the bridge's
own application certificate (the server must trust it); without it the session is unsecured,
which a Shopfloor server allows on loopback only.

**Lockstep** (``lockstep=True``, a mapping with ``step:``): the bridge holds its bus's lockstep
barrier, as a lockstep twin does (the participants' flags, the observer's watermark, decision
turns), and whenever the barrier lets time advance it calls the line's ``Step`` method (a
Shopfloor server in stepping mode, over a stepped twin) and publishes that tick's changes, which
come in the answer, in order; a call's changes come with its answer. A whole episode on the
control side is then the twin's own, line for line (``tests/test_opcua_lockstep.py``).

Not read: a line's OPC UA events (the log is built from the variables' changes, as on the twin).
"""

from __future__ import annotations

import asyncio
import functools
import itertools
import json
import logging
import re
import threading
from pathlib import Path
from typing import Any, Literal

import yaml
import zenoh
from asyncua import Client, Node, ua
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from services.twin_mujoco.service import ANONYMOUS
from shopfloor.bus.keys import Keys
from shopfloor.bus.lockstep_host import LockstepHost
from shopfloor.bus.payloads import (
    ApprovalReply,
    ApprovalRequest,
    CallAccepted,
    Clock,
    CommandReply,
    CommandRequest,
    ComponentState,
    GatewayNotice,
    ObservationBatch,
    Outcome,
    PayloadError,
    StateChange,
    TaskAssignment,
    approval_request,
    decode,
    encode,
)
from shopfloor.bus.service import Service
from shopfloor.gateway import Gateway, GatewayError
from shopfloor.gateway.audit import AuditLog
from shopfloor.interfaces.opcua_server import NAMESPACE, main_field, plant_seconds, variant_type
from shopfloor.lockstep import LockstepStart
from shopfloor.plant.loader import LoadedPlant

log = logging.getLogger("shopfloor.opcua_bridge")
_LITERAL = re.compile(r"^[A-Za-z0-9_\-]+$")


class MappingError(ValueError):
    """A mapping file that does not fit its plant or its server."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class NodeRef(_Strict):
    node: str | None = Field(default=None, description="A node id, e.g. ns=3;s=Line1.PE1.")
    path: list[str] | None = Field(default=None, description="Browse names under Objects, in the mapping's namespace.")

    @model_validator(mode="after")
    def _one(self) -> NodeRef:
        if (self.node is None) == (self.path is None):
            raise ValueError("give exactly one of node and path")
        return self

    def label(self) -> str:
        return self.node or "/".join(self.path or [])


class StateBinding(NodeRef):
    module: str
    component: str
    field: str


class OutcomeBinding(NodeRef):
    """A variable where the line reports a module's function outcomes, each a JSON object with
    ``outcome`` and optionally ``component``, ``function``, ``data``, ``request_id``."""

    module: str


class WriteBinding(NodeRef):
    value: Any = Field(description="A literal, or $name: the call's argument of that name.")


class FunctionBinding(_Strict):
    module: str
    function: str
    method: NodeRef | None = None
    write: WriteBinding | None = None

    @model_validator(mode="after")
    def _one(self) -> FunctionBinding:
        if (self.method is None) == (self.write is None):
            raise ValueError(f"{self.module}.{self.function}: give exactly one of method and write")
        return self


class Security(_Strict):
    """The bridge's side of a secured session (``Basic256Sha256 SignAndEncrypt``): its application
    instance certificate (DER) and private key (PEM), the server's certificate, and the
    application URI its certificate names. Relative paths are read from the mapping file's folder."""

    certificate: Path
    private_key: Path
    server_certificate: Path
    application_uri: str = "urn:shopfloor:opcua-bridge"

    def resolved(self, folder: Path) -> Security:
        return self.model_copy(
            update={k: folder / getattr(self, k) for k in ("certificate", "private_key", "server_certificate")}
        )


async def open_client(endpoint: str, security: Security | None) -> Client:
    """A client for ``endpoint``, secured when ``security`` is given (not yet connected)."""
    client = Client(endpoint)
    if security is not None:
        from asyncua.crypto.security_policies import SecurityPolicyBasic256Sha256

        for what in ("certificate", "private_key", "server_certificate"):
            if not getattr(security, what).is_file():
                raise MappingError(f"security.{what}: no file {getattr(security, what)}")
        client.application_uri = security.application_uri
        await client.set_security(
            SecurityPolicyBasic256Sha256,
            str(security.certificate),
            str(security.private_key),
            server_certificate=str(security.server_certificate),
            mode=ua.MessageSecurityMode.SignAndEncrypt,
        )
    return client


class Mapping(_Strict):
    plant: str
    endpoint: str
    namespace: str | None = Field(None, description="The namespace URI of the browse names in paths.")
    security: Security | None = Field(None, description="Open the session secured (Basic256Sha256 SignAndEncrypt).")
    clock: NodeRef | None = None
    step: NodeRef | None = Field(
        None,
        description="A simulated line's Step method (the Shopfloor server's, stepping): in lockstep the bridge "
        "steps the line one tick at a time and gets each tick's changes in order.",
    )
    states: list[StateBinding] = Field(default_factory=list)
    outcomes: list[OutcomeBinding] = Field(default_factory=list)
    functions: list[FunctionBinding] = Field(default_factory=list)

    def check(self, loaded: LoadedPlant) -> None:
        """Every binding names a module, component, field's component and function of the plant."""
        plant = loaded.plant
        if self.plant != plant.name:
            raise MappingError(f"the mapping is for plant {self.plant!r}, not {plant.name!r}")
        problems = []
        for s in self.states:
            m = plant.modules.get(s.module)
            if m is None:
                problems.append(f"states: unknown module {s.module!r}")
            elif s.component not in {c.id for c in m.components}:
                problems.append(f"states: module {s.module!r} has no component {s.component!r}")
        for o in self.outcomes:
            if o.module not in plant.modules:
                problems.append(f"outcomes: unknown module {o.module!r}")
        for f in self.functions:
            m = plant.modules.get(f.module)
            if m is None:
                problems.append(f"functions: unknown module {f.module!r}")
            elif f.function not in m.function_map:
                problems.append(f"functions: module {f.module!r} has no function {f.function!r}")
            elif f.write is not None and isinstance(f.write.value, str) and f.write.value.startswith("$"):
                names = {p.name for p in m.function_map[f.function].params}
                if f.write.value[1:] not in names:
                    problems.append(f"functions: {f.function} has no argument {f.write.value[1:]!r} to write")
        if problems:
            raise MappingError("; ".join(problems))


def load_mapping(path: Path, loaded: LoadedPlant) -> Mapping:
    """Read and check a mapping file (a clear error with the file's name when it does not fit)."""
    try:
        raw = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
        mapping = Mapping.model_validate(raw)
        mapping.check(loaded)
        if mapping.security is not None:
            mapping = mapping.model_copy(update={"security": mapping.security.resolved(Path(path).parent)})
    except (OSError, yaml.YAMLError, ValidationError, MappingError) as exc:
        raise MappingError(f"{path}: {exc}") from None
    return mapping


def mapping_for(
    loaded: LoadedPlant,
    endpoint: str,
    fields: dict[tuple[str, str], list[str]],
    security: Security | None = None,
    stepping: bool = False,
) -> Mapping:
    """The mapping of a Shopfloor OPC UA server of ``loaded`` (its generated address space):
    every function as its method, the clock, and the state ``fields`` of each (module,
    component) (see :func:`discover_mapping`, which reads them from the server)."""
    plant = loaded.plant
    states, functions, outcomes = [], [], []
    for mid, m in plant.modules.items():
        outcomes.append(OutcomeBinding(module=mid, path=[plant.name, m.name, "LatestOutcome"]))
        for c in m.components:
            for f in fields.get((mid, c.id), []):
                states.append(StateBinding(module=mid, component=c.id, field=f, path=[plant.name, m.name, c.id, f]))
        for fn in m.functions:
            functions.append(
                FunctionBinding(module=mid, function=fn.name, method=NodeRef(path=[plant.name, m.name, fn.name]))
            )
    return Mapping(
        plant=plant.name,
        endpoint=endpoint,
        namespace=NAMESPACE.format(plant=plant.name),
        security=security,
        clock=NodeRef(path=[plant.name, "PlantTime"]),
        step=NodeRef(path=[plant.name, "Simulation", "Step"]) if stepping else None,
        states=states,
        outcomes=outcomes,
        functions=functions,
    )


async def discover_mapping(
    loaded: LoadedPlant, endpoint: str, wait_s: float = 10.0, security: Security | None = None
) -> Mapping:
    """Browse a running Shopfloor OPC UA server and bind every state variable it serves. Its
    variables appear with the twin's first report: this waits up to ``wait_s`` until every
    component with a main field (a sensor, a conveyor, a holder...) has its variables."""
    plant = loaded.plant
    loop = asyncio.get_running_loop()
    deadline = loop.time() + wait_s
    async with await open_client(endpoint, security) as client:
        ns = await client.get_namespace_index(NAMESPACE.format(plant=plant.name))
        root = await client.nodes.objects.get_child(f"{ns}:{plant.name}")
        while True:
            fields: dict[tuple[str, str], list[str]] = {}
            for mid, m in plant.modules.items():
                mod = await root.get_child(f"{ns}:{m.name}")
                for c in m.components:
                    obj = await mod.get_child(f"{ns}:{c.id}")
                    names = [(await n.read_browse_name()).Name for n in await obj.get_variables()]
                    if names:
                        main = main_field(c.kind)
                        fields[(mid, c.id)] = [*sorted(n for n in names if n != main), *(n for n in names if n == main)]
            waiting = [
                f"{mid}.{c.id}"
                for mid, m in plant.modules.items()
                for c in m.components
                if main_field(c.kind) and (mid, c.id) not in fields
            ]
            if not waiting:
                break
            if loop.time() > deadline:
                raise MappingError(
                    f"{endpoint}: no state variables for {', '.join(waiting)} after {wait_s:.0f} s: the server "
                    "creates them with the twin's first report of each component (is the twin running, and was "
                    "the server listening when it started?)"
                )
            await asyncio.sleep(0.2)
        try:
            await root.get_child([f"{ns}:Simulation", f"{ns}:Step"])
            stepping = True
        except ua.UaError:
            stepping = False
    return mapping_for(loaded, endpoint, fields, security, stepping)


def mapping_yaml(mapping: Mapping) -> str:
    head = (
        f"# OPC UA mapping of plant {mapping.plant!r} (shopfloor opcua mapping): each component state and\n"
        "# function bound to a node of the server. For a real line, replace the paths with its nodes.\n"
    )
    return head + yaml.safe_dump(
        mapping.model_dump(mode="json", exclude_none=True), sort_keys=False, allow_unicode=True
    )


class OpcUaBridge(LockstepHost, Service):
    """See the module docstring. ``start()`` connects and resolves every binding (a node the
    server does not have is an error naming it, after ``resolve_timeout_s``)."""

    kind = "twin"

    def __init__(
        self,
        session: zenoh.Session,
        keys: Keys,
        loaded: LoadedPlant,
        mapping: Mapping,
        *,
        audit: AuditLog | None = None,
        keyed_identity: bool = False,
        resolve_timeout_s: float = 10.0,
        call_timeout_s: float = 10.0,
        lockstep: bool = False,
        lockstep_start: LockstepStart = "task",
        lockstep_timeout: float = 120.0,
        lockstep_max_decisions: int = 12,
    ) -> None:
        """``lockstep``: the bridge holds the bus's lockstep barrier, as a lockstep twin does, and
        steps the line (the mapping's ``step``) one tick whenever the barrier lets time advance;
        the changes of each tick come with the step's answer, in order (no subscription)."""
        super().__init__(session, keys, name="opcua-bridge")
        mapping.check(loaded)
        if lockstep and mapping.step is None:
            raise MappingError("lockstep needs the mapping's step: the Step method of a simulated line's server")
        self.lockstep = lockstep
        self._init_lockstep(
            [a for a, ag in loaded.plant.agents.items() if ag.role == "operator"],
            start=lockstep_start,
            timeout=lockstep_timeout,
            max_decisions=lockstep_max_decisions,
        )
        self._stepper: threading.Thread | None = None
        self._step_node: tuple[Node, Node | None] | None = None
        self._stopping = threading.Event()
        self.steps = 0
        self.loaded = loaded
        self.plant = loaded.plant
        self.mapping = mapping
        self.gateway = Gateway(self.plant, audit)
        self.keyed_identity = keyed_identity
        self.resolve_timeout_s = resolve_timeout_s
        self.call_timeout_s = call_timeout_s
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._client: Client | None = None
        self._ready = threading.Event()
        self._stop: asyncio.Event | None = None
        self._error: BaseException | None = None
        self._state_lock = threading.Lock()
        self._pub_lock = threading.Lock()
        self._inflight = 0  # calls waiting for the server
        self._held: list = []  # observations that came while one was
        self._tseq = itertools.count(1)
        self.t = 0.0
        self.state: dict[tuple[str, str], dict[str, Any]] = {}
        self._by_node: dict[str, StateBinding | Literal["clock"]] = {}
        self._nodes: dict[tuple[str, str], tuple[Node, Node | None]] = {}  # function -> (node, parent)
        self._seen: set[str] = set()
        self.calls: list[str] = []  # the calls executed on the server
        self.tasks: dict[str, str] = {}  # each module's task, as assigned on the bus
        kinds = {(mid, c.id): c.kind for mid, m in self.plant.modules.items() for c in m.components}
        self._kind = kinds
        self._main_fields = {key: main_field(kind) for key, kind in kinds.items()}

    # --- lifecycle (Service.start / stop) ---------------------------------------------------
    def _on_start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="opcua-bridge", daemon=True)
        self._thread.start()
        if not self._ready.wait(self.resolve_timeout_s + 15):
            raise RuntimeError(f"opcua bridge: {self.mapping.endpoint} did not answer in time")
        if self._error is not None:  # no server there, a refused session, a node it lacks
            err = self._error
            raise RuntimeError(f"opcua bridge: {self.mapping.endpoint}: {err.__class__.__name__}: {err}") from err
        k = self.keys
        self._obs = self.declare_publisher(k.observations)
        self._clock = self.declare_publisher(k.clock)
        self._declare_lockstep(self.lockstep)
        self.declare_subscriber(k.tasks_all, self._on_task)
        self.declare_queryable(k.approvals, self._on_approval)
        for mid in self.plant.modules:
            self.declare_queryable(k.command(mid), functools.partial(self._on_command, mid))
            self.declare_queryable(k.command_any(mid), functools.partial(self._on_command, mid))
        if self.lockstep:
            self._stopping.clear()
            self._stepper = threading.Thread(target=self._step_loop, name="opcua-bridge-steps", daemon=True)
            self._stepper.start()

    def _on_stop(self) -> None:
        self._stopping.set()
        self._changed.set()
        if self._stepper is not None:
            self._stepper.join(timeout=self.call_timeout_s + 5)
            self._stepper = None
        if self._loop is not None and self._stop is not None and not self._loop.is_closed():
            self._loop.call_soon_threadsafe(self._stop.set)
        if self._thread is not None:
            self._thread.join(timeout=10)

    def _run(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as exc:  # reported to start(); a later failure is logged
            if not self._ready.is_set():
                self._error = exc
                self._ready.set()
            else:
                log.error("opcua bridge: %s", exc)

    async def _main(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._stop = asyncio.Event()
        async with await open_client(self.mapping.endpoint, self.mapping.security) as client:
            self._client = client
            ns = await client.get_namespace_index(self.mapping.namespace) if self.mapping.namespace else None
            deadline = self._loop.time() + self.resolve_timeout_s
            states = await self._resolve_all(client, ns, deadline)
            if self.lockstep:  # the starting state once; then each step's answer has the changes
                assert self.mapping.step is not None
                step = await self._resolve(client, ns, self.mapping.step)
                self._step_node = (step, await step.get_parent())
                for node in states:
                    self._apply(node.nodeid.to_string(), await node.read_value(), None)
                self._ready.set()
                await self._stop.wait()
                return
            # Every change queued (a pulse shorter than the publishing interval is two changes).
            sub = await client.create_subscription(20, self)
            if states:
                await sub.subscribe_data_change(states, queuesize=1000)
            self._ready.set()
            await self._stop.wait()
            await sub.delete()

    async def _resolve(self, client: Client, ns: int | None, ref: NodeRef) -> Node:
        if ref.node is not None:
            node = client.get_node(ref.node)
            await node.read_browse_name()  # fails here if the server has no such node
            return node
        if ns is None:
            raise MappingError(f"{ref.label()}: a browse path needs the mapping's namespace")
        return await client.nodes.objects.get_child([f"{ns}:{name}" for name in ref.path or []])

    async def _resolve_all(self, client: Client, ns: int | None, deadline: float) -> list[Node]:
        """Every binding's node; variables a server creates late (the twin's, with its first
        state) are waited for until ``deadline``."""
        assert self._loop is not None
        wanted: list[tuple[NodeRef, Any]] = [(s, s) for s in self.mapping.states]
        wanted += [(o, o) for o in self.mapping.outcomes]
        if self.mapping.clock is not None:
            wanted.append((self.mapping.clock, "clock"))
        nodes: list[Node] = []
        missing: list[str] = []
        for ref, what in wanted:
            while True:
                try:
                    node = await self._resolve(client, ns, ref)
                    break
                except (ua.UaError, MappingError) as exc:
                    if self._loop.time() > deadline:
                        missing.append(f"{ref.label()} ({exc.__class__.__name__})")
                        node = None
                        break
                    await asyncio.sleep(0.1)
            if node is not None:
                self._by_node[node.nodeid.to_string()] = what
                nodes.append(node)
        for f in self.mapping.functions:
            target: NodeRef | None = f.method or f.write
            assert target is not None
            try:
                fnode = await self._resolve(client, ns, target)
                parent = await fnode.get_parent() if f.method is not None else None
                self._nodes[(f.module, f.function)] = (fnode, parent)
            except (ua.UaError, MappingError) as exc:
                missing.append(f"{target.label()} ({exc.__class__.__name__})")
        if missing:
            raise MappingError(f"{self.mapping.endpoint} has no node for: " + ", ".join(missing))
        return nodes

    # --- data changes (the client's loop) -----------------------------------------------------
    def datachange_notification(self, node: Node, val: Any, data: Any) -> None:
        value_ts = getattr(getattr(data, "monitored_item", None), "Value", None)
        ts = getattr(value_ts, "SourceTimestamp", None)
        items = self._apply(node.nodeid.to_string(), val, plant_seconds(ts) if ts is not None else None)
        if items:
            self._publish(items)

    def _apply(self, key: str, val: Any, t: float | None) -> list:
        """One change of a bound variable: the observations it makes (none for a variable's first
        value, which is its starting state, or for no change); a state's change also publishes the
        component's state. ``t``: its plant time (None: the bridge's time)."""
        what = self._by_node.get(key)
        if what is None:
            return []
        if what == "clock":
            self._advance(float(val))
            return []
        if t is None:
            t = self.t
        if isinstance(what, OutcomeBinding):
            obs = self._outcome(what, key, val, t)
            return [obs] if obs is not None else []
        where = (what.module, what.component)
        with self._state_lock:
            comp = self.state.setdefault(where, {})
            first = key not in self._seen
            self._seen.add(key)
            old = comp.get(what.field)
            comp[what.field] = val
            if first or old == val:
                return []
            self.t = max(self.t, t)
            # The main field's change carries the component's other fields (a sensor's object),
            # as the twin's does; servers write those first (the Shopfloor server does).
            data = (
                {k: v for k, v in comp.items() if k != what.field} if what.field == self._main_fields.get(where) else {}
            )
            change = StateChange(
                tseq=0,  # numbered when published
                t=t,
                module=what.module,
                component=what.component,
                field=what.field,
                old=old,
                new=val,
                data=data,
            )
            state = ComponentState(
                t=t, module=what.module, component=what.component, kind=self._kind[where], state=dict(comp)
            )
        self.session.put(self.keys.state(what.module, what.component), encode(state))
        return [change]

    def _changes(self, text: str) -> list:
        """A stepping server's changes (JSON ``[[node id, value, plant time], ...]``), applied in order."""
        items: list = []
        for node, value, t in json.loads(text or "[]"):
            items += self._apply(str(node), value, float(t))
        return items

    def _outcome(self, binding: OutcomeBinding, key: str, val: Any, t: float) -> Outcome | None:
        first = key not in self._seen
        self._seen.add(key)
        if first or not val:
            return None  # the value before the bridge started, or none yet
        try:
            raw = json.loads(val)
            if not isinstance(raw, dict) or not isinstance(raw.get("outcome"), str):
                raise ValueError("not an object with an 'outcome'")
            with self._state_lock:
                self.t = max(self.t, t)
                obs = Outcome(
                    tseq=0,  # numbered when published
                    t=t,
                    module=binding.module,
                    component=raw.get("component"),
                    function=raw.get("function"),
                    outcome=raw["outcome"],
                    data=raw.get("data") or {},
                    request_id=raw.get("request_id"),
                )
        except (ValueError, ValidationError) as exc:  # a line's bad report: logged, never acted on
            msg = f"opcua bridge: {binding.label()}: ignored an outcome that is not one ({exc}): {str(val)[:200]}"
            log.warning(msg)
            self.errors.append(msg)
            return None
        return obs

    def status_change_notification(self, status: Any) -> None:
        log.warning("opcua bridge: subscription status %s", status)

    def _advance(self, t: float) -> None:
        if self.lockstep:
            return  # time moves by steps
        with self._state_lock:
            if t <= self.t:
                return
            self.t = t
        self._clock.put(encode(Clock(t=t, mode="realtime")))
        self.gateway.tick(t)  # watchdogs and approvals expire with the line's clock
        self._notices()

    def _notices(self) -> None:
        """The gateway's notices, published as observations (after what raised them)."""
        notices = self.gateway.take_notices()
        if notices:
            self._publish([GatewayNotice(tseq=0, t=self.t, **n) for n in notices])

    def _publish(self, items: list) -> None:
        """Publish observations, numbered (``tseq``) in the order they go out. While a call is in
        flight they wait for it: the server reports a call's effects (a stop opening, its outcome)
        before the method returns, and the twin's order is the call first, then its effects."""
        with self._pub_lock:
            if self._inflight:
                self._held.extend(items)
                return
            self._send(items)

    def _send(self, items: list, clock: float | None = None) -> None:  # with _pub_lock held
        if items or clock is not None:
            stamped = [o.model_copy(update={"tseq": next(self._tseq)}) for o in items]
            for o in stamped:  # in the order the bus gets them: interlocks engage and release on them
                self.gateway.observe(o)
            self._obs.put(encode(ObservationBatch(items=stamped, clock=clock)))
            if self.lockstep:  # the observer must catch up before time moves on
                with self._lock:
                    self.barrier.on_published(tseq=stamped[-1].tseq if stamped else None, clock=clock)

    # --- lockstep: the bridge steps the line --------------------------------------------------
    def _step_loop(self) -> None:
        try:
            while not self._stopping.is_set():
                self._changed.clear()
                # as the lockstep twin: time waits for the barrier, and for a human deciding an approval
                if not self._lockstep_gate(self.t) or self.gateway.pending():
                    self._changed.wait(0.05)
                    continue
                self._step_once()
        except Exception as exc:
            msg = f"opcua bridge: the step loop failed: {exc.__class__.__name__}: {exc}"
            log.error(msg)
            self.errors.append(msg)

    def _step_once(self) -> None:
        """One tick of the line: its changes, the gateway's clock, then the observations (and the
        clock, where the step has observations or the observer's deadline is due), as the twin."""
        assert self._loop is not None
        fut = asyncio.run_coroutine_threadsafe(self._step_call(), self._loop)
        t, changes = fut.result(timeout=self.call_timeout_s + 30)
        items = self._changes(changes)
        with self._state_lock:
            self.t = max(self.t, t)
        self.gateway.tick(self.t)
        items += [GatewayNotice(tseq=0, t=self.t, **n) for n in self.gateway.take_notices()]
        with self._lock:
            wm = self.barrier.watermark
            due = wm.next_deadline if wm is not None else None
        clock = self.t if items or (due is not None and due <= self.t) else None
        with self._pub_lock:
            self._send(items, clock=clock)
        self.steps += 1

    async def _step_call(self) -> tuple[float, str]:
        assert self._step_node is not None
        node, parent = self._step_node
        if parent is None:
            raise MappingError(f"{node}: a step method needs an object to be called on")
        out = await parent.call_method(node.nodeid)
        t, changes = out if isinstance(out, list) else (out, "[]")
        return float(t), str(changes or "[]")

    # --- commands (bus threads) ----------------------------------------------------------------
    def _on_command(self, module: str, query: zenoh.Query) -> None:
        try:
            if query.payload is None:
                raise PayloadError("a command query needs a CommandRequest payload")
            req = decode(CommandRequest, query.payload.to_bytes())
        except PayloadError as exc:
            query.reply(
                query.key_expr,
                encode(CommandReply(request_id="?", accepted=False, error_code="payload", message=str(exc))),
            )
            return
        query.reply(query.key_expr, encode(self.execute(module, req, str(query.key_expr))))

    def execute(self, module: str, req: CommandRequest, key: str) -> CommandReply:
        """One command request: identity, the gateway, then the server."""
        prefix = self.keys.command(module)
        keyed = key[len(prefix) + 1 :] if key.startswith(prefix + "/") else None
        identity = keyed if keyed is not None else (req.agent or ANONYMOUS)
        if req.module != module:
            return CommandReply(
                request_id=req.request_id,
                accepted=False,
                error_code="module_mismatch",
                message=f"the request names module {req.module!r} but was sent to {module!r}",
            )
        if (keyed is None and self.keyed_identity) or (
            keyed is not None and (not _LITERAL.match(keyed) or (req.agent is not None and req.agent != keyed))
        ):
            return CommandReply(
                request_id=req.request_id,
                accepted=False,
                error_code="identity_mismatch",
                check="scope",
                message=f"sent on {key} as {req.agent!r}: the key's identity must be one literal name, the sender's",
            )
        return self._gate_and_call(
            module, req.call, identity, req.request_id, agent=req.agent, reason=req.reason, context=req.context
        )

    def _gate_and_call(
        self,
        module: str,
        call: str,
        identity: str,
        request_id: str,
        *,
        agent: str | None = None,
        reason: str | None = None,
        context: list[str] | tuple[str, ...] = (),
        approval_id: str | None = None,
    ) -> CommandReply:
        """The gateway's verdict on one call, and if it may run, the call on the server."""
        t = self.t
        verdict = self.gateway.admit(
            module,
            call,
            identity=identity,
            request_id=request_id,
            t=t,
            task=self.tasks.get(module),
            reason=reason,
            approval_id=approval_id,
            context=context,
        )
        if verdict.status != "execute":
            self._notices()  # an approval pending
            return CommandReply(
                request_id=request_id,
                accepted=False,
                canonical=verdict.canonical,
                error_code=verdict.code,
                message=verdict.message,
                t=t,
                check=verdict.check,
                approval_id=verdict.approval.id if verdict.approval else None,
            )
        assert verdict.bound is not None and self._loop is not None
        with self._pub_lock:
            self._inflight += 1
        call_obs: list = []
        try:
            fut = asyncio.run_coroutine_threadsafe(self._call(module, verdict.bound), self._loop)
            effects: list = []
            try:
                ok, check, message, changes = fut.result(timeout=self.call_timeout_s)
                effects = self._changes(changes) if changes is not None else []
            except Exception as exc:  # the server refused or failed it: not executed
                ok, check, message = False, "server", f"the OPC UA server failed the call: {exc}"
            t = self.t  # a Shopfloor server answers with the plant time the call ran at
            if ok:
                call_obs = [
                    CallAccepted(
                        tseq=0, t=t, module=module, call=verdict.canonical or call, agent=agent, request_id=request_id
                    )
                ]
                self.gateway.executed(module, verdict, request_id, t, approval_id)
                self.calls.append(verdict.canonical or call)
        finally:
            with self._pub_lock:
                self._inflight -= 1
                held = self._held if not self._inflight else []
                if not self._inflight:
                    self._held = []
                self._send(call_obs + effects + held)  # the call first, then what it did
        self._notices()  # e.g. the approval that let it run
        if not ok:
            return CommandReply(
                request_id=request_id,
                accepted=False,
                canonical=verdict.canonical,
                error_code="server_refused",
                message=message,
                t=t,
                check=check or "server",
            )
        return CommandReply(request_id=request_id, accepted=True, canonical=verdict.canonical, message=message, t=t)

    # --- tasks and the gateway's humans (bus threads) -------------------------------------------
    def _on_task(self, sample: zenoh.Sample) -> None:
        try:
            task = decode(TaskAssignment, sample.payload.to_bytes())
        except PayloadError as exc:
            log.warning("opcua bridge: %s", exc)
            return
        if task.task is None:
            self.tasks.pop(task.module, None)
        else:
            self.tasks[task.module] = task.task
        with self._lock:
            self.barrier.on_task()
        self._changed.set()

    def _on_approval(self, query: zenoh.Query) -> None:
        """List the pending approvals, approve / reject one, clear an interlock (as on the twin)."""
        req = approval_request(query)
        if req is None:
            return
        query.reply(query.key_expr, encode(self.decide(req)))

    def decide(self, req: ApprovalRequest) -> ApprovalReply:
        """One request of the gateway's humans; an approved call passes every check again and runs."""
        gw, by = self.gateway, req.by or ANONYMOUS
        ok, message = True, ""
        executed: CommandReply | None = None
        try:
            if req.action == "approve":
                a = gw.approve(req.approval_id or "", req.call_hash or "", by, self.t)
                executed = self._gate_and_call(
                    a.module,
                    a.call,
                    a.identity,
                    f"approval-{a.id}",
                    agent=a.identity,
                    reason=a.reason,
                    approval_id=a.id,
                )
                if not executed.accepted:
                    a.state = "refused"
                    gw.notices.append(
                        {
                            "kind": "approval_refused",
                            **a.public(),
                            "message": f"approved {a.call} refused now: {executed.message}",
                        }
                    )
                ok, message = executed.accepted, executed.message
            elif req.action == "reject":
                message = f"{gw.reject(req.approval_id or '', by, req.why or '', self.t).call} rejected"
            elif req.action == "clear":
                gw.clear(req.module or "", req.interlock or "", by, self.t)
                gw.notices.append(
                    {
                        "kind": "interlock_cleared",
                        "module": req.module,
                        "interlock": req.interlock,
                        "message": f"interlock {req.interlock!r} cleared by {by}.",
                    }
                )
                message = f"interlock {req.interlock} of {req.module} cleared"
        except GatewayError as exc:
            ok, message = False, str(exc)
        self._notices()
        return ApprovalReply(
            ok=ok,
            message=message,
            reply=executed,
            pending=[a.public() for a in gw.pending()],
            engaged=gw.summary()["engaged"],
        )

    async def _call(self, module: str, bound: Any) -> tuple[bool, str, str, str | None]:
        """The call on the server: executed, the check that refused it, its message, and (a
        stepping Shopfloor server) the changes it made."""
        binding = next(f for f in self.mapping.functions if (f.module, f.function) == (module, bound.name))
        node, parent = self._nodes[(module, bound.name)]
        fn = self.plant.modules[module].function_map[bound.name]
        args = bound.as_dict()
        if binding.write is not None:
            value = binding.write.value
            if isinstance(value, str) and value.startswith("$"):
                value = args[value[1:]]
            await node.write_value(value)
            return True, "", "", None
        assert parent is not None
        typed = [ua.Variant(args[p.name], variant_type(p)) for p in fn.params if p.name in args]
        out = await parent.call_method(node.nodeid, *typed)
        outs = out if isinstance(out, list) else [out]
        if len(outs) in (5, 6) and isinstance(outs[0], bool):  # a Shopfloor server: its gateway's verdict
            if outs[4]:
                self._advance(float(outs[4]))  # the plant time the call ran at
            return bool(outs[0]), str(outs[1] or ""), str(outs[2] or ""), (str(outs[5]) if len(outs) == 6 else None)
        return True, "", "", None
