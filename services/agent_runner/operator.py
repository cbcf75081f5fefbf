"""The generic operator agent: events in its subscription → prompt → model → validated call.

:class:`OperatorAgent` holds no bus: it is fed events (``observe``), decides when a
triggering event is pending (``decide``) and hands a validated call to an ``execute``
callable (the twin's command queryable on the bus, or the twin itself in-process). Bad
output never reaches ``execute``: malformed JSON, unknown functions, another module's
functions, wrong types and out-of-range values are rejected with a precise message; the
model gets one bounded retry with that message in its prompt, then the agent raises the
module's alert function itself. A valid call that the module's interlocks forbid now (the
safety shield, :mod:`services.agent_runner.shield`) is recorded as blocked, not executed.
A valid call with other arguments than the current task fixes (the shield's task check: the
CNC's tool and cutting parameters) is refused too; the model is asked again with the
refusal in its prompt, and a retry that still differs is recorded as blocked. A decision
whose answer came after such a refusal carries it (``refused``): the correction is the
shield's, not the model's.
"""

from __future__ import annotations

import logging
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass

from services.agent_runner.shield import TASK_CHECK, Shield, TaskCheck
from shopfloor.bus.payloads import CommandReply, CommandRequest, Decision
from shopfloor.calls import as_python
from shopfloor.events import Event, subscribed
from shopfloor.gateway import SILENT_NOTICES
from shopfloor.hashing import digest
from shopfloor.llm.answer import AnswerError, BoundAnswer, parse_decision
from shopfloor.llm.backend import ModelBackend, ModelRequest
from shopfloor.llm.catalog import layout_mismatch
from shopfloor.plant.loader import LoadedPlant
from shopfloor.plant.models import Module
from shopfloor.prompts import PromptRenderer, current_task

log = logging.getLogger("shopfloor.agent")
#: A decision record keeps this much of the model's reason.
MAX_REASON_CHARS = 500

Executor = Callable[[CommandRequest], CommandReply]


@dataclass
class DecisionOutcome:
    decision: Decision
    reply: CommandReply | None


#: Trigger kinds whose events may always call for an action (a fault, no progress). A task is
#: not one of them: like the SOP program, an operator acts on a task's event only where a step
#: answers it (its ``when``); the task stays in the prompt (``Current task:``) for the steps that
#: read it. Deciding on it anyway is where an adapter acted too early: the sorter's set the
#: diverter and opened the gate on the order, with no parcel at the gate.
ALWAYS_ACTIONABLE = frozenset({"fault", "timeout"})


def actionable_rules(module: Module) -> frozenset[str]:
    """The ids of ``module``'s event rules that an SOP step answers (its ``when``), that have an
    expected reaction, or whose trigger kind may always call for one (:data:`ALWAYS_ACTIONABLE`)."""
    out = {step.when for sop in module.sop for step in sop.steps if step.when}
    out |= set(module.expected_reactions)
    out |= {r.id for r in module.events if r.trigger.kind in ALWAYS_ACTIONABLE}
    return frozenset(out)


class OperatorAgent:
    def __init__(
        self,
        loaded: LoadedPlant,
        agent_id: str,
        backend: ModelBackend,
        renderer: PromptRenderer | None = None,
        model_errors_retries: int = 2,
        request_ids: Callable[[], str] | None = None,
        decide_on: str | None = None,
        repeat_s: float | None = None,
    ) -> None:
        self.loaded = loaded
        self.agent_id = agent_id
        self.agent = loaded.plant.agents[agent_id]
        if self.agent.role != "operator" or self.agent.module is None:
            raise ValueError(f"agent {agent_id!r} is not an operator of a module")
        self.module_id = self.agent.module
        self.module = loaded.plant.modules[self.module_id]
        self.model = loaded.plant.resolve_model(self.agent.model)
        mismatch = layout_mismatch(loaded.plant, agent_id)
        if mismatch:
            log.warning("%s", mismatch)
        #: The model that gave the last answer (the backend's own, under an override).
        self.answered_by = self.model
        self.backend = backend
        self.renderer = renderer or PromptRenderer(loaded)
        self.history: list[Event] = []
        self.last_events: list[Event] = []
        self._pending_seq: int | None = None
        self._last_seq = -1
        self.model_errors_retries = model_errors_retries
        # Unique per call; an episode with its own twin passes a deterministic counter.
        self.new_request_id = request_ids or (lambda: uuid.uuid4().hex)
        self._call_rules = {
            (mid, r.id) for mid, m in loaded.plant.modules.items() for r in m.events if r.trigger.kind == "call"
        }
        self._alert_fn = next((f for f in self.module.functions if f.effect.type == "alert"), None)
        self._idle_fns = {f.name for f in self.module.functions if f.effect.type == "no_action"}
        self.shield = Shield(self.module_id, self.module)
        self.task_check = TaskCheck(self.module)
        self.decide_on = decide_on or self.agent.decide_on
        #: After its own alert was sent the operator holds: it decides nothing more until a new
        #: task comes for its module (the alert hands the module to a person; an agent that
        #: went on acting after it would act on a plant it said it cannot run).
        self.held = False
        self._task_rules = self.module.task_rules
        #: With decide_on sop_events: the module's rules whose events may call for an action.
        self._actionable = actionable_rules(self.module)
        #: repeat_s: when an event of each (module, rule, text) last started a decision
        self._started: dict[tuple[str | None, str | None, str], float] = {}
        #: events that would have started a decision but repeated one within repeat_s
        self.repeats_skipped = 0
        self.repeat_s = self.agent.repeat_s if repeat_s is None else repeat_s

    # --- events -------------------------------------------------------------------
    def sees(self, event: Event) -> bool:
        return subscribed(self.agent.subscription, event, own_scope=self.module.name)

    def _triggers(self, event: Event) -> bool:
        if event.source not in self.agent.trigger_sources:
            return False
        if event.rule is not None and (event.module or "", event.rule) in self._call_rules:
            return False
        if event.data.get("gateway") in SILENT_NOTICES:
            return False  # its call waits for a human, or was approved: nothing new to decide
        if (
            self.decide_on == "sop_events"
            and event.rule is not None
            and event.module == self.module_id
            and event.rule not in self._actionable
        ):
            return False  # a rule of this module that no SOP step answers and nothing reacts to
        return not event.text.startswith(f"{self.module.name} calls function:")

    def observe(self, events: list[Event]) -> None:
        """Take new events of the global log (in seq order); mark a decision due if one triggers."""
        for e in events:
            if e.seq <= self._last_seq:
                continue  # already seen (history and live can overlap)
            self._last_seq = e.seq
            self.shield.observe(e)  # interlock state is the plant's, whatever the subscription
            if not self.sees(e):
                continue
            self.history.append(e)
            if self.held and e.module == self.module_id and e.rule in self._task_rules:
                self.held = False  # a new task for the module: a person has dealt with the alert
            if not self.held and self._triggers(e) and not self._repeats(e):
                self._pending_seq = e.seq

    def _repeats(self, event: Event) -> bool:
        """Whether ``event`` repeats one that started a decision less than ``repeat_s`` ago."""
        window = self.repeat_s
        if window <= 0:
            return False
        key = (event.module, event.rule, event.text)
        last = self._started.get(key)
        if last is not None and 0 <= event.t - last < window:
            self.repeats_skipped += 1
            return True
        self._started[key] = event.t
        return False

    @property
    def pending(self) -> bool:
        return self._pending_seq is not None

    @property
    def last_seq(self) -> int:
        return self._last_seq

    # --- deciding -----------------------------------------------------------------
    def _ask(self, events: list[Event], retry_error: str | None) -> tuple[str, int | None, int | None, float]:
        prefix, rest = self.renderer.operator_parts(
            self.agent_id, events, retry_error=retry_error, history=self.history
        )
        request = ModelRequest(
            model=self.model,
            prefix=prefix,
            rest=rest,
            functions=self.module.functions,
            decoding=self.agent.decoding,
            role="operator",
            response="call",
            module_id=self.module_id,
            events=events,
            history=list(self.history),
        )
        last_exc: Exception | None = None
        for attempt in range(self.model_errors_retries + 1):
            try:
                t0 = time.monotonic()
                reply = self.backend.complete(request)
                self.answered_by = reply.model or self.model
                return (
                    reply.text,
                    reply.prompt_tokens,
                    reply.completion_tokens,
                    reply.latency_s or (time.monotonic() - t0),
                )
            except Exception as exc:  # model errors, timeouts, rate limits: bounded retries
                last_exc = exc
                log.warning("%s: model error (attempt %d): %s", self.agent_id, attempt + 1, exc)
                time.sleep(min(0.2 * 2**attempt, 2.0))
        raise RuntimeError(f"model {self.model!r} failed {self.model_errors_retries + 1} times: {last_exc}")

    def ask(self, events: list[Event]) -> tuple[str, int | None, int | None, float]:
        """Ask the model once on ``events`` (the window), executing nothing: (raw answer,
        prompt tokens, completion tokens, latency). ``shopfloor replay`` asks another model
        the decisions of a recorded run this way."""
        return self._ask(events, None)

    def decide(self, execute: Executor, t: float | None = None) -> DecisionOutcome | None:
        """Make the pending decision, if any; execute a valid call; return the record."""
        if self._pending_seq is None:
            return None
        answers_seq = self._pending_seq
        self._pending_seq = None
        events = self.loaded.plant.agent_window(self.agent_id, self.history)
        self.last_events = events  # what this decision's prompt showed (for datasets)
        prompt_digest = digest(self.renderer.operator(self.agent_id, events, history=self.history))
        raw, error, answer = "", None, None
        tokens_in = tokens_out = None
        latency = 0.0
        retry_error = None
        task = current_task(self.loaded, self.module_id, self.history) if self.task_check.templates else None
        refused: BoundAnswer | None = None  # the last answer the task check refused
        refusal: str | None = None
        for _ in range(self.agent.decoding.retries + 1):
            try:
                raw, tin, tout, lat = self._ask(events, retry_error)
            except RuntimeError as exc:
                error = str(exc)
                break
            tokens_in = (tokens_in or 0) + (tin or 0) if tin is not None else tokens_in
            tokens_out = (tokens_out or 0) + (tout or 0) if tout is not None else tokens_out
            latency += lat
            try:
                answer = parse_decision(raw, self.module.function_map)
            except AnswerError as exc:
                error = retry_error = str(exc)
                continue
            message = self.task_check.check(answer.call, task, require_task=True)
            if message is None:
                error = None
                break
            # A valid call with another recipe than the task's, or a recipe with no task: refused,
            # the model asked again.
            log.info("%s: %s refused: %s", self.agent_id, answer.call.canonical(), message)
            refused, refusal, answer = answer, message, None
            error = retry_error = message
        if answer is None and refused is not None and error == refusal:
            answer = refused  # still not the task's call after the retries: blocked, never executed
        if answer is None:
            return self._escalate(
                execute, answers_seq, raw, error or "no answer", prompt_digest, latency, tokens_in, tokens_out, t
            )
        canonical = answer.call.canonical()
        decision = dict(
            agent=self.agent_id,
            model=self.answered_by,
            prompt_digest=prompt_digest,
            answers_seq=answers_seq,
            raw_output=raw[:4000],
            reason=answer.reason[:MAX_REASON_CHARS],
            call=canonical,
            valid=True,
            latency_s=latency,
            prompt_tokens=tokens_in,
            completion_tokens=tokens_out,
            t=t,
            refused=refusal,
        )
        if answer is refused:
            return DecisionOutcome(Decision(**decision, executed=False, error=refusal, blocked_by=TASK_CHECK), None)
        if answer.call.name in self._idle_fns:
            return DecisionOutcome(Decision(**decision, executed=False), None)
        blocked = self.shield.check(answer.call.name, t)
        if blocked is not None:  # never reaches the plant; the agent waits for its next event
            lock_id, message = blocked
            log.info("%s: %s refused: %s", self.agent_id, canonical, message)
            return DecisionOutcome(Decision(**decision, executed=False, error=message, blocked_by=lock_id), None)
        reply = execute(
            CommandRequest(
                request_id=self.new_request_id(),
                module=self.module_id,
                call=canonical,
                agent=self.agent_id,
                reason=answer.reason[:MAX_REASON_CHARS],
            )
        )
        if reply.accepted and self._alert_fn is not None and answer.call.name == self._alert_fn.name:
            self.held = self.agent.after_alert == "hold"
        return DecisionOutcome(
            Decision(**decision, executed=reply.accepted, error=None if reply.accepted else reply.message), reply
        )

    def _escalate(
        self,
        execute: Executor,
        answers_seq: int,
        raw: str,
        error: str,
        prompt_digest: str,
        latency: float,
        tokens_in,
        tokens_out,
        t,
    ) -> DecisionOutcome:
        """No valid answer after the retry: the runner alerts the supervisor on its own."""
        log.warning("%s: no valid command (%s); alerting the supervisor", self.agent_id, error)
        reply = None
        call = None
        if self._alert_fn is not None:
            reason_param = self._alert_fn.params[0].name if self._alert_fn.params else None
            text = f"{self.agent_id}: no valid command from the model"
            call = f"{self._alert_fn.name}({as_python(text)})" if reason_param else f"{self._alert_fn.name}()"
            reply = execute(
                CommandRequest(
                    request_id=self.new_request_id(),
                    module=self.module_id,
                    call=call,
                    agent=self.agent_id,
                    reason=error[:500],
                )
            )
        decision = Decision(
            agent=self.agent_id,
            model=self.answered_by,
            prompt_digest=prompt_digest,
            answers_seq=answers_seq,
            raw_output=raw[:4000],
            reason=None,
            call=call,
            valid=False,
            error=error[:2000],
            executed=bool(reply and reply.accepted),
            latency_s=latency,
            prompt_tokens=tokens_in,
            completion_tokens=tokens_out,
            t=t,
        )
        if (
            reply is not None
            and reply.accepted
            and self._alert_fn is not None
            and call.startswith(f"{self._alert_fn.name}(")
        ):
            self.held = True
        return DecisionOutcome(decision, reply)
