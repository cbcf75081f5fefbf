"""The command gateway: the one point every command to a module passes before the actuator.

It sits in the twin's command path (:meth:`services.twin_mujoco.core.Twin.execute`), so the
agent runners, ``shopfloor record``, bus clients and every later interface (OPC UA, MCP)
go through it; docs/ARCHITECTURE.md says why there. The agent-side shield stays as an early
refusal that lets the model try again; this gateway is the one that decides.

Checks, in this order (the first that refuses is recorded as ``check``):

1. ``form``: parse and bind against the module's functions (types, enums, ranges: the one
   implementation in :mod:`shopfloor.calls`, shared with the agent side).
2. ``scope``: the sender may command this module (an operator agent its own module; other
   identities as the plant's ``gateway: identities:`` say; an in-process caller holding the
   twin, :data:`LOCAL`, any).
3. ``interlock``: engaged from the twin's own observations (accepted calls, outcomes, state
   edges) by the plant's interlocks; a watchdog that expires keeps it engaged (fail closed)
   and is recorded, until a release event or a human's :meth:`Gateway.clear`.
4. ``task``: a call whose arguments the SOP takes from the task must be the task's call.
5. ``rate``: a function's ``cooldown_s`` since the module's last executed call of it.
6. ``policy``: the function's risk (``risk:``, default by effect) and the plant's policy for
   it: ``auto``, ``deny``, or ``approve``: select-before-operate (a pending
   :class:`Approval` bound to the hash of the exact canonical call, executed only after an
   approval of that hash before its expiry, every check run again then).

``emergency_stop`` is always allowed (form and scope only) and never waits. Every request,
verdict, approval, execution, outcome and watchdog expiry is appended to the audit log
(:mod:`shopfloor.gateway.audit`); a command whose record cannot be made durable is refused
(check ``audit``).
"""

from __future__ import annotations

import hashlib
import logging
import threading
import uuid
from collections import Counter
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

from shopfloor.bus.payloads import CallAccepted, Outcome
from shopfloor.calls import BoundCall, CallError, parse_and_bind
from shopfloor.gateway.audit import AuditError, AuditLog
from shopfloor.gateway.checks import TaskCheck, matching_rules
from shopfloor.plant.effects import EFFECTS
from shopfloor.plant.models import Function, Interlock, Plant
from shopfloor.registry import did_you_mean

log = logging.getLogger("shopfloor.gateway")

#: The identity of an in-process caller that holds the twin object itself (tests, the
#: in-process episode's own plumbing): it may command every module. Bus requests never
#: get it.
LOCAL = "local"
#: The checks in the order they run (``audit``: the record could not be made durable).
CHECKS = ("form", "scope", "interlock", "task", "rate", "policy", "approval", "audit")
MAX_CONTEXT_LINES = 20
#: Gateway notices that start no decision: the agent's call is on its way (pending, approved)
#: or a human acted. Rejected, expired or refused approvals and expired watchdogs do.
SILENT_NOTICES = frozenset({"approval_pending", "approval_approved", "interlock_cleared"})
#: The fields of a notice its observation carries as data.
NOTICE_DATA = ("interlock", "id", "call", "state", "expires_t", "risk", "why")
RISKS = ("low", "medium", "high")
POLICIES = ("auto", "approve", "deny")


def approve_from(level: str) -> dict[str, str]:
    """The policy that asks a human for every call of risk ``level`` or higher."""
    if level not in RISKS:
        raise ValueError(f"unknown risk level {level!r}: one of {', '.join(RISKS)}")
    return {r: "approve" for r in RISKS[RISKS.index(level) :]}


def call_hash(module: str, canonical: str) -> str:
    """What an approval is bound to: SHA-256 of the module and the exact canonical call."""
    return hashlib.sha256(f"{module}\n{canonical}".encode()).hexdigest()


def function_risk(fn: Function) -> str:
    """The function's declared risk, else its effect type's default (``low`` / ``medium``)."""
    return fn.risk or EFFECTS.get(fn.effect.type).risk


@dataclass
class LockState:
    by: str  # the call or observation that engaged it
    t: float
    expired: bool = False  # its watchdog ran out: still engaged, a human must clear it


@dataclass
class Approval:
    """A call waiting for a human (select-before-operate)."""

    id: str
    module: str
    call: str  # the exact canonical call
    call_hash: str
    identity: str
    reason: str | None
    risk: str
    t: float
    expires_t: float
    context: list[str] = field(default_factory=list)  # the events the sender showed
    state: Literal["pending", "approved", "rejected", "expired", "executed", "refused"] = "pending"
    decided_by: str | None = None
    why: str | None = None

    def public(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Verdict:
    status: Literal["execute", "refused", "pending"]
    check: str | None = None  # the check that refused (or ``policy`` for a pending approval)
    message: str = ""
    code: str | None = None  # the reply's error code (the form check's CallError code, or the check)
    canonical: str | None = None
    bound: BoundCall | None = None
    approval: Approval | None = None

    @property
    def allowed(self) -> bool:
        return self.status == "execute"


class GatewayError(ValueError):
    """A request to the gateway itself (approve, reject, clear) that it cannot do."""


class Gateway:
    """See the module docstring. Thread-safe; time is the plant's (``t`` arguments)."""

    def __init__(self, plant: Plant, audit: AuditLog | None = None, policy: dict[str, str] | None = None) -> None:
        """``policy``: risk level → auto | approve | deny, over the plant's (a deployment's say)."""
        self.plant = plant
        self.spec = plant.gateway
        if policy:
            bad = {k: v for k, v in policy.items() if k not in RISKS or v not in POLICIES}
            if bad:
                raise ValueError(f"bad gateway policy {bad}: levels {', '.join(RISKS)}, values {', '.join(POLICIES)}")
            self.spec = self.spec.model_copy(update={"policy": {**self.spec.policy, **policy}})
        self.audit = audit
        self._lock = threading.RLock()
        self.locks: dict[tuple[str, str], LockState] = {}
        self._interlocks: dict[str, list[Interlock]] = {mid: list(m.interlocks) for mid, m in plant.modules.items()}
        self._task_checks = {mid: TaskCheck(m) for mid, m in plant.modules.items()}
        self.last_executed: dict[tuple[str, str], float] = {}
        self.approvals: dict[str, Approval] = {}
        self.refused: Counter[str] = Counter()
        self.executed_n = 0
        self.notices: list[dict[str, Any]] = []  # watchdog expiries, approvals decided: for the log

    # --- recording -----------------------------------------------------------------------
    def _record(self, record: dict[str, Any], *, required: bool) -> bool:
        """Append to the audit log; False if it could not be made durable (logged). With
        ``required`` the caller must then refuse what the record was for."""
        if self.audit is None:
            return True
        try:
            self.audit.append(record)
            return True
        except AuditError as exc:
            log.error("gateway: %s%s", exc, " — refusing the command (fail closed)" if required else "")
            return False

    # --- the twin's observations -----------------------------------------------------------
    def observe(self, obs: Any) -> None:
        """Every observation of the twin, in order: interlocks engage and release on them,
        outcomes are audited."""
        module = self.plant.modules.get(getattr(obs, "module", None) or "")
        if module is None:
            return
        mid = obs.module
        with self._lock:
            called = obs.call.split("(", 1)[0].strip() if isinstance(obs, CallAccepted) else None
            rules = set(matching_rules(module, obs)) if module.events else set()
            for lock in self._interlocks.get(mid, ()):
                key = (mid, lock.id)
                if rules & set(lock.until):
                    if key in self.locks:
                        self._record(
                            {
                                "kind": "interlock_released",
                                "module": mid,
                                "interlock": lock.id,
                                "t": obs.t,
                                "by": sorted(rules & set(lock.until)),
                            },
                            required=False,
                        )
                    self.locks.pop(key, None)
                elif (called is not None and called in lock.on_calls) or rules & set(lock.on_events):
                    self.locks[key] = LockState(by=getattr(obs, "call", None) or ", ".join(sorted(rules)), t=obs.t)
            if isinstance(obs, Outcome):
                self._record(
                    {
                        "kind": "outcome",
                        "module": mid,
                        "function": obs.function,
                        "outcome": obs.outcome,
                        "request_id": obs.request_id,
                        "t": obs.t,
                    },
                    required=False,
                )

    def tick(self, t: float) -> list[dict[str, Any]]:
        """Watchdogs and approval expiries due at plant time ``t``; the notices they raise."""
        out = []
        with self._lock:
            for (mid, lid), st in self.locks.items():
                lock = next(lk for lk in self._interlocks[mid] if lk.id == lid)
                if not st.expired and t - st.t > lock.timeout_s:
                    st.expired = True
                    out.append(
                        {
                            "kind": "interlock_expired",
                            "module": mid,
                            "interlock": lid,
                            "t": t,
                            "message": f"interlock {lid!r} ({lock.text}) saw no {' / '.join(lock.until)} in "
                            f"{lock.timeout_s:g} s; it stays engaged until the plant reports a release or a "
                            "human clears it",
                        }
                    )
                    log.warning("gateway: %s: %s", mid, out[-1]["message"])
            for a in self.approvals.values():
                if a.state == "pending" and t > a.expires_t:
                    a.state = "expired"
                    out.append({**a.public(), "kind": "approval_expired", "t": t})
            for n in out:
                self._record(n, required=False)
            self.notices.extend(out)
        return out

    # --- the checks ----------------------------------------------------------------------
    def _scope(self, identity: str, module: str) -> str | None:
        if identity == LOCAL:
            return None
        agent = self.plant.agents.get(identity)
        if agent is not None:
            if agent.role == "operator" and agent.module == module:
                return None
            return f"{identity!r} ({agent.role} of {agent.module or 'the plant'}) may not command {module!r}"
        ident = self.spec.identities.get(identity)
        if ident is not None:
            if ident.may_command(module):
                return None
            return f"identity {identity!r} may not command {module!r} (it may: {', '.join(ident.modules) or 'none'})"
        known = [a for a, ag in self.plant.agents.items() if ag.role == "operator"] + list(self.spec.identities)
        return f"unknown identity {identity!r}: it may command nothing.{did_you_mean(identity, known)}"

    def _interlock(self, module: str, fn: str, t: float) -> str | None:
        for lock in self._interlocks.get(module, ()):
            st = self.locks.get((module, lock.id))
            if st is None or fn not in lock.blocks:
                continue
            if not st.expired and t - st.t > lock.timeout_s:
                self.tick(t)
            expired = " its watchdog expired: a human must clear it;" if st.expired else ""
            return (
                f"blocked by interlock {lock.id!r}: {lock.text} (engaged by {st.by!r};{expired} released by "
                f"{', '.join(lock.until)})"
            )
        return None

    def _rate(self, module: str, fn: Function, t: float) -> str | None:
        if not fn.cooldown_s:
            return None
        last = self.last_executed.get((module, fn.name))
        if last is not None and t - last < fn.cooldown_s:
            return f"{fn.name} ran {t - last:.1f} s ago; its cooldown is {fn.cooldown_s:g} s"
        return None

    def admit(
        self,
        module: str,
        text: str,
        *,
        identity: str,
        request_id: str,
        t: float,
        task: str | None = None,
        reason: str | None = None,
        approval_id: str | None = None,
        context: list[str] | tuple[str, ...] = (),
    ) -> Verdict:
        """The verdict on one request (see the module docstring); ``execute`` only once its
        audit record is durable. The caller executes and then calls :meth:`executed`."""
        with self._lock:
            verdict = self._decide(module, text, identity, t, task, reason, approval_id, list(context))
            record = {
                "kind": "gate",
                "request_id": request_id,
                "module": module,
                "identity": identity,
                "call": text[:1000],
                "canonical": verdict.canonical,
                "reason": (reason or "")[:500] or None,
                "status": verdict.status,
                "check": verdict.check,
                "message": verdict.message[:1000],
                "approval": verdict.approval.id if verdict.approval else approval_id,
                "t": t,
            }
            durable = self._record(record, required=verdict.allowed)
            if verdict.allowed and not durable:
                verdict = Verdict(
                    "refused",
                    "audit",
                    "the audit record could not be made durable: refused (fail closed)",
                    "audit",
                    verdict.canonical,
                )
            if verdict.status == "pending" and verdict.approval is not None:
                self.approvals[verdict.approval.id] = verdict.approval
                self.notices.append({"kind": "approval_pending", **verdict.approval.public()})
            if verdict.status == "refused":
                self.refused[verdict.check or "?"] += 1
            return verdict

    def _decide(self, module, text, identity, t, task, reason, approval_id, context) -> Verdict:
        mod = self.plant.modules.get(module)
        if mod is None:
            msg = f"unknown module {module!r}.{did_you_mean(module, list(self.plant.modules))}"
            return Verdict("refused", "form", msg, "unknown_module")
        try:
            bound = parse_and_bind(text, mod.function_map)
        except CallError as exc:
            return Verdict("refused", "form", str(exc), exc.code)
        fn, canonical = bound.function, bound.canonical()

        def refuse(check: str, message: str) -> Verdict:
            return Verdict("refused", check, message, check, canonical, bound)

        why = self._scope(identity, module)
        if why is not None:
            return refuse("scope", why)
        if fn.effect.type == "emergency_stop":
            return Verdict("execute", None, "", None, canonical, bound)
        for check, why in (
            ("interlock", self._interlock(module, fn.name, t)),
            ("task", self._task_checks[module].check(bound, task)),
            ("rate", self._rate(module, fn, t)),
        ):
            if why is not None:
                return refuse(check, why)
        risk = function_risk(fn)
        policy = self.spec.policy_for(risk)
        if policy == "deny":
            return refuse("policy", f"{fn.name} is {risk} risk and the policy for {risk} risk is deny")
        if policy == "approve":
            h = call_hash(module, canonical)
            if approval_id is None:
                a = Approval(
                    id=uuid.uuid4().hex[:12],
                    module=module,
                    call=canonical,
                    call_hash=h,
                    identity=identity,
                    reason=reason,
                    risk=risk,
                    t=t,
                    expires_t=t + self.spec.approval_ttl_s,
                    context=[str(c)[:300] for c in context[-MAX_CONTEXT_LINES:]],
                )
                msg = f"{canonical} is {risk} risk: pending approval {a.id} (expires in {self.spec.approval_ttl_s:g} s)"
                return Verdict("pending", "policy", msg, "approval_pending", canonical, bound, a)
            granted = self.approvals.get(approval_id)
            if granted is None or granted.state != "approved" or granted.call_hash != h or t > granted.expires_t:
                state = "unknown" if granted is None else ("changed" if granted.call_hash != h else granted.state)
                return refuse("approval", f"approval {approval_id} does not cover {canonical} now ({state})")
        return Verdict("execute", None, "", None, canonical, bound)

    def executed(
        self, module: str, verdict: Verdict, request_id: str, t: float, approval_id: str | None = None
    ) -> None:
        """The call of an ``execute`` verdict was handed to the actuator."""
        with self._lock:
            assert verdict.bound is not None
            self.last_executed[(module, verdict.bound.name)] = t
            self.executed_n += 1
            if approval_id in self.approvals:
                self.approvals[approval_id].state = "executed"
            self._record(
                {"kind": "executed", "request_id": request_id, "module": module, "call": verdict.canonical, "t": t},
                required=False,
            )

    # --- humans ------------------------------------------------------------------------
    def _may_approve(self, by: str) -> None:
        ident = self.spec.identities.get(by)
        if by != LOCAL and (ident is None or not ident.approve):
            approvers = [n for n, i in self.spec.identities.items() if i.approve]
            raise GatewayError(
                f"{by!r} may not approve or clear (identities that may: {', '.join(approvers) or 'none declared'})"
            )

    def pending(self) -> list[Approval]:
        with self._lock:
            return [a for a in self.approvals.values() if a.state == "pending"]

    def approve(self, approval_id: str, hash_: str, by: str, t: float) -> Approval:
        """Approve the pending call whose exact hash is ``hash_``; the caller then executes it
        (:meth:`admit` with ``approval_id``: every check runs again)."""
        with self._lock:
            self._may_approve(by)
            a = self.approvals.get(approval_id)
            if a is None:
                raise GatewayError(f"no approval {approval_id!r}")
            self.tick(t)
            if a.state != "pending":
                raise GatewayError(f"approval {approval_id} is {a.state}")
            if hash_ != a.call_hash:
                raise GatewayError(f"approval {approval_id}: the hash is not that of {a.call} (the call changed?)")
            if not self._record(
                {"kind": "approved", "approval": a.id, "call": a.call, "by": by, "t": t}, required=True
            ):
                raise GatewayError("the approval could not be recorded durably: not approved (fail closed)")
            a.state, a.decided_by = "approved", by
            self.notices.append({"kind": "approval_approved", **a.public()})
            return a

    def reject(self, approval_id: str, by: str, why: str, t: float) -> Approval:
        with self._lock:
            self._may_approve(by)
            a = self.approvals.get(approval_id)
            if a is None:
                raise GatewayError(f"no approval {approval_id!r}")
            if a.state != "pending":
                raise GatewayError(f"approval {approval_id} is {a.state}")
            a.state, a.decided_by, a.why = "rejected", by, why
            self._record(
                {"kind": "rejected", "approval": a.id, "call": a.call, "by": by, "why": why, "t": t}, required=False
            )
            self.notices.append({"kind": "approval_rejected", **a.public()})
            return a

    def clear(self, module: str, interlock: str, by: str, t: float) -> None:
        """A human releases an engaged interlock (after its watchdog expired, say)."""
        with self._lock:
            self._may_approve(by)
            if (module, interlock) not in self.locks:
                raise GatewayError(f"interlock {interlock!r} of {module!r} is not engaged")
            del self.locks[(module, interlock)]
            self._record(
                {"kind": "interlock_cleared", "module": module, "interlock": interlock, "by": by, "t": t},
                required=False,
            )

    def take_notices(self) -> list[dict[str, Any]]:
        """The notices raised since the last call, as the fields of a ``GatewayNotice``
        observation (``module``, ``kind``, ``message``, ``data``): what the actuator's side (the
        twin, the OPC UA bridge) tells the module's log."""
        with self._lock:
            notices, self.notices = self.notices, []
        return [
            {
                "module": n["module"],
                "kind": n["kind"],
                "message": n.get("message") or notice_text(n),
                "data": {k: v for k, v in n.items() if k in NOTICE_DATA},
            }
            for n in notices
        ]

    def summary(self) -> dict[str, Any]:
        with self._lock:
            return {
                "executed": self.executed_n,
                "refused": dict(self.refused),
                "approvals": dict(Counter(a.state for a in self.approvals.values())),
                "engaged": sorted(f"{m}/{i}" + (" (expired)" if s.expired else "") for (m, i), s in self.locks.items()),
            }


def notice_text(n: dict[str, Any]) -> str:
    """The log sentence of a gateway notice that brings no message of its own."""
    kind, call = n["kind"], n.get("call")
    if kind == "approval_pending":
        return f"{call} waits for approval {n['id']} ({n['risk']} risk)."
    if kind == "approval_approved":
        return f"{call} approved by {n.get('decided_by')}."
    if kind == "approval_rejected":
        return f"{call} rejected by {n.get('decided_by')}: {n.get('why') or 'no reason given'}."
    if kind == "approval_expired":
        return f"approval {n.get('approval') or n.get('id')} for {call} expired; not executed."
    return f"{kind}: {call or ''}".strip()
