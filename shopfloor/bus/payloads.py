"""Every payload on the bus: versioned pydantic models encoded as JSON.

``encode(model)`` gives bytes; ``decode(Model, bytes)`` validates them back and raises
:class:`PayloadError` with the model name on anything malformed.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from shopfloor.events import Event

M = TypeVar("M", bound=BaseModel)


class PayloadError(ValueError):
    pass


class Payload(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    v: Literal[1] = 1


def encode(model: BaseModel) -> bytes:
    return model.model_dump_json().encode()


def decode(model: type[M], data: bytes | bytearray | memoryview | str) -> M:
    try:
        if not isinstance(data, str):
            data = bytes(data).decode("utf-8")
        return model.model_validate_json(data)
    except (ValidationError, UnicodeDecodeError) as exc:
        raise PayloadError(f"malformed {model.__name__} payload: {exc}") from None


# --- Twin ---------------------------------------------------------------------------


class ComponentState(Payload):
    """A component's state; ``state`` keys depend on the kind (running, occupied, open...)."""

    t: float
    module: str
    component: str
    kind: str
    state: dict[str, Any]


class WorkpieceState(Payload):
    id: str
    kind: str = Field(description="One of the plant's object kinds (`objects:`), e.g. workpiece.")
    position: tuple[float, float, float]
    data: dict[str, Any] = Field(default_factory=dict)


class Snapshot(Payload):
    t: float
    components: list[ComponentState]
    workpieces: list[WorkpieceState] = Field(default_factory=list)


class Clock(Payload):
    t: float
    mode: Literal["realtime", "fast", "lockstep"]
    paused: bool = False


class StateChange(Payload):
    """A component's field changed (``rising``/``falling`` triggers read the main field)."""

    type: Literal["state"] = "state"
    tseq: int
    t: float
    module: str
    component: str
    field: str
    old: Any = None
    new: Any = None
    data: dict[str, Any] = Field(default_factory=dict, description="e.g. {'object': 'carrier'}")


class Outcome(Payload):
    """A function effect reported a named outcome (see the effect registry)."""

    type: Literal["outcome"] = "outcome"
    tseq: int
    t: float
    module: str
    component: str | None = None
    function: str | None = None
    outcome: str
    data: dict[str, Any] = Field(default_factory=dict)
    request_id: str | None = None


class CallAccepted(Payload):
    """An operator's call was accepted for execution (logged as '<Module> calls function: ...')."""

    type: Literal["call"] = "call"
    tseq: int
    t: float
    module: str
    call: str
    agent: str | None = None
    request_id: str


class Request(Payload):
    """A module addressed another (``robot_request``): the target's ``request`` trigger."""

    type: Literal["request"] = "request"
    tseq: int
    t: float
    module: str  # target module id
    data: dict[str, Any] = Field(default_factory=dict)  # e.g. {'station': <requesting module's name>}


class Fault(Payload):
    """A fault with no function outcome (power loss, communication)."""

    type: Literal["fault"] = "fault"
    tseq: int
    t: float
    module: str
    fault: str
    data: dict[str, Any] = Field(default_factory=dict)


class GatewayNotice(Payload):
    """What the command gateway tells the module's log: an interlock watchdog expired (the
    interlock stays engaged), an approval is pending, approved, rejected or expired, or an
    approved call was refused when it came to run (``gateway`` triggers; built-in sentence)."""

    type: Literal["gateway"] = "gateway"
    tseq: int
    t: float
    module: str
    kind: str
    message: str
    data: dict[str, Any] = Field(default_factory=dict)


Observation = Annotated[
    StateChange | Outcome | CallAccepted | Request | Fault | GatewayNotice, Field(discriminator="type")
]


class ObservationBatch(Payload):
    """Observations of one simulation step, in causal order.

    ``clock``: after the items, the observer's clock moves to this simulated time (as a
    ``Clock`` would), so inactivity timeouts due by then fire in the same step. The
    lockstep twin sets it when the observer's watermark says a deadline is due.
    """

    items: list[Observation]
    clock: float | None = None


class CommandRequest(Payload):
    request_id: str = Field(min_length=1, max_length=128)
    module: str
    call: str = Field(max_length=4000)
    agent: str | None = None
    reason: str | None = Field(None, max_length=2000)
    context: list[str] = Field(
        default_factory=list, max_length=20, description="Events the sender saw (shown with a pending approval)."
    )


class CommandReply(Payload):
    request_id: str
    accepted: bool
    canonical: str | None = None
    error_code: str | None = None
    message: str = ""
    t: float | None = None
    check: str | None = Field(default=None, description="The gateway check that refused it (shopfloor.gateway.CHECKS).")
    approval_id: str | None = Field(
        default=None, description="The pending approval it waits for (error_code approval_pending)."
    )
    tseq: int | None = Field(
        default=None, description="The last observation the twin had published when it answered (the call's effects)."
    )


class ApprovalRequest(Payload):
    """To the command gateway: ``list`` the pending approvals, ``approve`` one (bound to the
    hash of the exact call it shows), ``reject`` one (``why``), or ``clear`` an engaged
    interlock (``module``, ``interlock``). ``by``: who decides (an identity the plant lets
    approve)."""

    action: Literal["list", "approve", "reject", "clear"]
    by: str = Field(default="", max_length=128)
    approval_id: str | None = Field(default=None, max_length=64)
    call_hash: str | None = Field(default=None, max_length=64)
    why: str | None = Field(default=None, max_length=500)
    module: str | None = None
    interlock: str | None = None


def approval_request(query: Any) -> ApprovalRequest | None:
    """The ``ApprovalRequest`` of a query on ``keys.approvals``; a bad one is answered with the
    reason (``ApprovalReply(ok=False)``) and gives None."""
    try:
        if query.payload is None:
            raise PayloadError("an approvals query needs an ApprovalRequest payload")
        return decode(ApprovalRequest, query.payload.to_bytes())
    except PayloadError as exc:
        query.reply(query.key_expr, encode(ApprovalReply(ok=False, message=str(exc))))
        return None


class ApprovalReply(Payload):
    ok: bool
    message: str = ""
    pending: list[dict[str, Any]] = Field(default_factory=list)
    reply: CommandReply | None = Field(default=None, description="The approved call's execution (approve).")
    engaged: list[str] = Field(default_factory=list)


class FaultInjection(Payload):
    module: str
    component: str | None = None
    fault: str
    params: dict[str, Any] = Field(default_factory=dict)


class LockstepFlag(Payload):
    """A participant's state in the lockstep barrier, on ``keys.lockstep(agent)``.

    A flag with ``role`` None is a plain hold: while ``pending`` the clock waits.
    ``role`` "operator" or "manager" takes part in the barrier (see
    ``services/twin_mujoco/service.py``): ``answers_seq`` is the last event seq the
    participant has processed (every event of the log, not only its subscription), and
    nothing it will do in reaction to events up to there is still to come. An operator
    that is ``pending`` waits for its :class:`LockstepTurn`; ``deciding`` is the turn it
    is deciding now, ``turn`` the last turn it has finished. A manager is ``pending``
    while it plans an order; ``tasks`` and ``statuses`` count the task assignments and
    order statuses it has published since it started.
    """

    agent: str
    pending: bool
    answers_seq: int | None = None
    role: Literal["operator", "manager"] | None = None
    service: str | None = Field(None, description="'<kind>/<name>' of the publishing service (its liveliness).")
    turn: int | None = None
    deciding: int | None = None
    tasks: int | None = None
    statuses: int | None = None
    until_t: float | None = Field(
        None,
        description="A plain flag that steps the twin: time may advance while it is before until_t, then holds "
        "(the OPC UA server's Step method; a co-simulation master).",
    )


class LockstepTurn(Payload):
    """The lockstep twin lets ``agent`` make its pending decision now (``keys.lockstep_turn``)."""

    agent: str
    turn: int
    seq: int = Field(description="Everything up to this event seq is settled.")
    t: float


class ObserverWatermark(Payload):
    """What the observer has handled, published on ``keys.lockstep_watermark`` after each batch.

    ``tseq``: last twin observation processed; ``seq``: last event it logged and
    published; ``tasks`` / ``statuses``: task assignments and order statuses processed
    since it started; ``clock_t``: the newest clock time processed; ``next_deadline``:
    the earliest simulated time at which an inactivity timeout would fire (None: none).
    """

    observer: str
    tseq: int
    seq: int
    tasks: int = 0
    statuses: int = 0
    clock_t: float | None = None
    next_deadline: float | None = None
    t: float | None = None


# --- Event log ------------------------------------------------------------------------


class EventBatch(Payload):
    events: list[Event]


class EventQuery(Payload):
    since_seq: int = Field(-1, description="Return events with seq > since_seq.")
    agent: str | None = Field(None, description="Filter by this agent's subscription.")
    limit: int = Field(10_000, gt=0)


class EventQueryReply(Payload):
    events: list[Event]
    last_seq: int
    more: bool = False


# --- Agents -----------------------------------------------------------------------------


class TaskAssignment(Payload):
    order_id: str
    task_id: str
    module: str
    task: str
    params: dict[str, Any] = Field(default_factory=dict)


class Decision(Payload):
    agent: str
    model: str
    prompt_digest: str
    answers_seq: int
    raw_output: str
    reason: str | None = None
    call: str | None = None
    valid: bool
    error: str | None = None
    executed: bool = False
    blocked_by: str | None = Field(
        None,
        description="The interlock of the safety shield that refused the call "
        "('task': the task check, the call differs from the current task's).",
    )
    refused: str | None = Field(
        None,
        description="The task check's refusal of an earlier answer to this "
        "decision; the model was asked again (a correction by the shield).",
    )
    latency_s: float
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    t: float | None = None


class Order(Payload):
    order_id: str
    text: str = Field(max_length=2000)


class OrderStatus(Payload):
    order_id: str
    state: Literal["planning", "running", "completed", "failed", "stopped", "timeout"]
    text: str = Field("", max_length=2000, description="The order's text.")
    message: str = ""
    tasks: list[TaskAssignment] = Field(default_factory=list)
    current: int | None = None
    done: list[str] = Field(default_factory=list, description="Ids of the tasks completed so far.")


#: The states an order ends in (it changes no more).
FINAL_ORDER_STATES = frozenset({"completed", "failed", "stopped", "timeout"})


class Summary(Payload):
    order_id: str | None = None
    text: str
    t: float | None = None
