"""Function calls on the twin: validate, execute once per request id, reply.

A call is parsed and bound against the module's declared functions; a bad call is
rejected with an ``error_code`` and changes nothing. An accepted call is observed
(``CallAccepted``), counts towards faults waiting for the n-th call, and runs its
effect's implementation (:data:`~services.twin_mujoco.effects.EFFECT_IMPLS`), which
reports the outcomes. A module without power only runs the effects that need none.
"""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING

from services.twin_mujoco.effects import EFFECT_IMPLS, EffectContext
from shopfloor.bus.payloads import CallAccepted, CommandReply
from shopfloor.calls import CallError, bind_call, parse_call
from shopfloor.registry import did_you_mean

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

    def execute(self, call: str, module: str, request_id: str | None = None, agent: str | None = None) -> CommandReply:
        """Validate and execute one call on ``module`` (see :meth:`Twin.execute`)."""
        rid = request_id or f"local-{len(self._replies) + 1}"
        if rid in self._replies:
            return self._replies[rid]
        reply = self._execute(call, module, rid, agent)
        if len(self._replies) >= MAX_REPLIES:
            self._replies.pop(next(iter(self._replies)))
        self._replies[rid] = reply
        return reply

    def _execute(self, text: str, module: str, rid: str, agent: str | None) -> CommandReply:
        tw = self.twin
        mod = tw.plant.modules.get(module)
        if mod is None:
            return CommandReply(
                request_id=rid,
                accepted=False,
                error_code="unknown_module",
                t=tw.now,
                message=f"unknown module {module!r}.{did_you_mean(module, list(tw.plant.modules))}",
            )
        try:
            bound = bind_call(parse_call(text), mod.function_map)
        except CallError as exc:
            return CommandReply(request_id=rid, accepted=False, error_code=exc.code, message=str(exc), t=tw.now)
        fn = bound.function
        canonical = bound.canonical()
        tw.reporter.emit(CallAccepted, module=module, call=canonical, agent=agent, request_id=rid)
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
