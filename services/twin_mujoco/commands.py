"""Function calls on the twin: validate, execute once per request id, reply.

Every call first passes the command gateway (:mod:`shopfloor.gateway`: form, scope,
interlocks, task, rate, policy, audit); a refused call gets the gateway's ``error_code`` and
``check`` and changes nothing. An accepted call is observed
(``CallAccepted``), counts towards faults waiting for the n-th call, and runs its
effect's implementation (:data:`~services.twin_mujoco.effects.EFFECT_IMPLS`), which
reports the outcomes. A module without power only runs the effects that need none.
"""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING

from services.twin_mujoco.effects import EFFECT_IMPLS, EffectContext
from shopfloor.bus.payloads import CallAccepted, CommandReply
from shopfloor.gateway import LOCAL

if TYPE_CHECKING:
    from services.twin_mujoco.core import Twin

#: Effects that work without power (a human is told; nothing is actuated).
POWERLESS_OK = {"alert", "no_action", "emergency_stop"}
#: Replies kept for requests seen again (the oldest go first).
MAX_REPLIES = 10_000


class Commands:
    """Executes calls on the twin, at most once per request id (see the module docstring)."""

    def __init__(self, twin: Twin) -> None:
        self.twin = twin
        #: The current task text per module (verification effects check workpieces against it).
        self.tasks: dict[str, str] = {}
        self._replies: dict[str, CommandReply] = {}
        self._calls: Counter = Counter()

    def execute(
        self,
        call: str,
        module: str,
        request_id: str | None = None,
        agent: str | None = None,
        *,
        identity: str = LOCAL,
        reason: str | None = None,
        approval_id: str | None = None,
        context: list[str] | tuple[str, ...] = (),
    ) -> CommandReply:
        """Gate, then execute one call on ``module`` (see :meth:`Twin.execute`)."""
        rid = request_id or f"local-{len(self._replies) + 1}"
        if rid in self._replies:
            return self._replies[rid]
        reply = self._execute(call, module, rid, agent, identity, reason, approval_id, context)
        if len(self._replies) >= MAX_REPLIES:
            self._replies.pop(next(iter(self._replies)))
        self._replies[rid] = reply
        return reply

    def _execute(self, text, module, rid, agent, identity, reason, approval_id, context) -> CommandReply:
        tw = self.twin
        verdict = tw.gateway.admit(
            module,
            text,
            identity=identity,
            request_id=rid,
            t=tw.now,
            task=self.tasks.get(module),
            reason=reason,
            approval_id=approval_id,
            context=context,
        )
        if not verdict.allowed:
            return CommandReply(
                request_id=rid,
                accepted=False,
                canonical=verdict.canonical,
                error_code=verdict.code,
                check=verdict.check,
                approval_id=verdict.approval.id if verdict.approval else None,
                message=verdict.message,
                t=tw.now,
            )
        bound = verdict.bound
        assert bound is not None
        fn = bound.function
        canonical = bound.canonical()
        tw.reporter.emit(CallAccepted, module=module, call=canonical, agent=agent, request_id=rid)
        tw.gateway.executed(module, verdict, rid, tw.now, approval_id)
        self._calls[(module, fn.name)] += 1
        for p in tw.faults.due_by_call(module, fn.name, self._calls[(module, fn.name)]):
            tw.activate_fault(p.kind, p.module, p.component, p.duration, p.params)
        args = {**fn.effect.args, **bound.as_dict()}
        ctx = EffectContext(tw, module, fn, args, rid)
        etype = fn.effect.type
        if module in tw.unpowered and etype not in POWERLESS_OK:
            ctx.fail()
        else:
            EFFECT_IMPLS.get(etype)(ctx)
        return CommandReply(
            request_id=rid, accepted=True, canonical=canonical, t=tw.now, message=f"{canonical} accepted"
        )

    def set_task(self, module: str, task: str | None) -> None:
        """The module's current task text (None: no task)."""
        if task is None:
            self.tasks.pop(module, None)
        else:
            self.tasks[module] = task
