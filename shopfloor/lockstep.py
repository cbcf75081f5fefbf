"""The lockstep rule: when simulated time may advance, and whose turn it is to decide.

One rule for both ways of running a plant deterministically: the in-process episode
(``Episode``) and the twin on the bus (``TwinService`` in ``lockstep`` clock mode). Pure
state machines: no bus, no twin, no clock of their own (wall time is passed in), so the
rule is tested on its own (``tests/test_lockstep.py``).

:class:`TurnScheduler` — decisions one at a time, in *passes* over the operators in plant
order. A pass visits, from the start of the order, every operator pending when it is
reached; after a pass, another follows at once while some operator is pending and fewer
than ``max_decisions`` were made at this simulated time; then time advances (capped: it
advances although someone is pending). Asked what is next, it answers:

- ``turn``: the operator ``agent`` decides now;
- ``again``: a pass ended and another follows (a caller may check its stop conditions);
- ``advance``: take a simulation step.

:class:`LockstepBarrier` — the twin's side over the bus, where the participants are other
processes. Time may advance only when the plant is *settled*:

1. the observer has handled everything sent to it: its watermark's ``tseq`` is the last
   observation tseq published, its ``clock_t`` the last clock time published, its
   ``tasks`` / ``statuses`` counts reach what the manager's flag says it published (and
   the twin has received those tasks too);
2. every participant has reacted to every event: its ``answers_seq`` is at least the
   watermark's ``seq``, and no manager is ``pending`` (planning an order);
3. the last decision turn was answered (the operator's flag has ``turn`` >= it).

Settled, the :class:`TurnScheduler` decides between a turn and a step. A plain flag (no
``role``) holds time while ``pending``; with ``start="task"`` time holds until the first
task assignment was handled. If the barrier is not settled for ``timeout`` wall seconds
while nobody reports being busy, time advances anyway (``timed_out``). An observer that
registered late is only held to what was published after it registered.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Literal

from shopfloor.bus.payloads import LockstepFlag, LockstepTurn, ObserverWatermark

#: Decisions at one simulated time before the clock is advanced anyway.
MAX_DECISIONS_AT_ONE_TIME = 12

VerdictKind = Literal["advance", "turn", "again", "wait"]
LockstepStart = Literal["now", "task"]


@dataclass(frozen=True)
class Verdict:
    """What to do next.

    ``kind``: ``advance`` (step the simulation), ``turn`` (``agent`` decides; over the bus
    ``turn`` is the grant to publish), ``again`` (a pass ended, another follows: ask again
    at once) or ``wait`` (the barrier is not settled: ask again when an input arrives).
    ``capped``: advancing although operators are pending (the decision cap).
    ``timed_out``: advancing because the barrier waited this many wall seconds for
    ``waiting_for``.
    """

    kind: VerdictKind
    agent: str | None = None
    turn: LockstepTurn | None = None
    capped: bool = False
    timed_out: float | None = None
    waiting_for: tuple[str, ...] = ()


ADVANCE = Verdict("advance")
AGAIN = Verdict("again")
WAIT = Verdict("wait")


class TurnScheduler:
    """Whose turn it is: passes over the operators in plant order (see the module docstring)."""

    def __init__(self, max_decisions: int = MAX_DECISIONS_AT_ONE_TIME) -> None:
        self.max_decisions = max_decisions
        self.in_pass = False
        self.cursor = 0
        #: Decisions made since time last advanced.
        self.at_once = 0

    def next(self, order: Sequence[str], pending: Collection[str]) -> Verdict:
        """The next turn, ``again`` or ``advance``, given the operators in plant order and
        those pending now. A ``turn`` counts as made; ``advance`` starts a new time."""
        waiting = [a for a in order if a in pending]
        if waiting and not self.in_pass and self.at_once < self.max_decisions:
            self.in_pass, self.cursor = True, 0
        if self.in_pass:
            for i in range(self.cursor, len(order)):
                if order[i] in pending:
                    self.cursor = i + 1
                    self.at_once += 1
                    return Verdict("turn", agent=order[i])
            self.in_pass = False
            if waiting and self.at_once < self.max_decisions:
                return AGAIN
        self.at_once = 0
        return Verdict("advance", capped=True) if waiting else ADVANCE

    def reset(self) -> None:
        """Forget the current pass (time advances whatever it was)."""
        self.in_pass, self.at_once = False, 0


class LockstepBarrier:
    """The lockstep barrier of the twin on the bus (see the module docstring).

    Not thread-safe: the caller holds one lock around every call. ``operators`` are the
    plant's operator agents in plant order; flags of other operators come after them,
    sorted. Inputs: :meth:`on_flag`, :meth:`on_watermark`, :meth:`on_task`,
    :meth:`on_published`, :meth:`leave`; the rule: :meth:`gate`.
    """

    def __init__(
        self,
        operators: Sequence[str],
        *,
        start: LockstepStart = "now",
        timeout: float = 120.0,
        max_decisions: int = MAX_DECISIONS_AT_ONE_TIME,
        stepped: bool = False,
    ) -> None:
        """``stepped``: time advances only while a stepping client allows it (a plain flag whose
        ``until_t`` is ahead of plant time; none: time holds)."""
        if start not in ("now", "task"):
            raise ValueError(f"lockstep start must be 'now' or 'task', not {start!r}")
        if timeout <= 0:
            raise ValueError("the lockstep timeout must be positive")
        self.operators = list(operators)
        self.stepped = stepped
        self.timeout = timeout
        self.scheduler = TurnScheduler(max_decisions)
        self.flags: dict[str, LockstepFlag] = {}
        self.watermark: ObserverWatermark | None = None
        #: The last decision turn granted, until it is answered.
        self.turn: LockstepTurn | None = None
        self.turns = 0
        #: Times the barrier was given up after ``timeout`` (time advanced anyway).
        self.timeouts = 0
        self.stats: Counter[str] = Counter()
        self.started = start == "now"
        # What was sent to the observer (it must catch up), and what a late one is not held to.
        self.published_tseq = -1
        self.published_clock: float | None = None
        self.tasks_seen = 0
        self._forgiven_tseq = -1
        self._forgiven_clock: float | None = None
        self._forgiven_tasks = 0
        self._forgiven_statuses = 0
        self._wait_since: float | None = None

    # --- inputs -----------------------------------------------------------------------
    def on_flag(self, flag: LockstepFlag) -> None:
        self.flags[flag.agent] = flag

    def on_watermark(self, wm: ObserverWatermark, listening: bool) -> bool:
        """The observer's progress. ``listening``: it was listening before the twin
        published anything. Returns True when it registered after observations were
        published (it is not held to those)."""
        late = False
        if (self.watermark is None or self.watermark.observer != wm.observer) and not listening:
            # An observer that started after this twin cannot have what was published
            # before it listened: it is held to what follows only.
            late = wm.tseq < self.published_tseq
            self._forgiven_tseq = self.published_tseq if late else -1
            self._forgiven_clock = self.published_clock
            managers = self._managers()
            self._forgiven_tasks = sum(f.tasks or 0 for f in managers) - wm.tasks
            self._forgiven_statuses = sum(f.statuses or 0 for f in managers) - wm.statuses
        self.watermark = wm
        return late

    def on_task(self) -> None:
        """The twin received a task assignment."""
        self.tasks_seen += 1

    def on_published(self, tseq: int | None = None, clock: float | None = None) -> None:
        """Observations up to ``tseq`` and / or the clock at ``clock`` were sent to the observer."""
        if tseq is not None:
            self.published_tseq = max(self.published_tseq, tseq)
        if clock is not None:
            self.published_clock = clock if self.published_clock is None else max(self.published_clock, clock)

    def leave(self, service: str) -> list[str]:
        """Participant ``service`` (``kind/name``) went away; returns who left the barrier."""
        gone = [a for a, f in self.flags.items() if f.service == service]
        for a in gone:
            del self.flags[a]
        if self.turn is not None and self.turn.agent in gone:
            self.turn = None
        if self.watermark is not None and service == f"observer/{self.watermark.observer}":
            self.watermark = None
            gone.append(service)
        return gone

    # --- state ------------------------------------------------------------------------
    def step_open(self, sim_t: float) -> bool:
        """A stepping client lets time advance now: some plain flag's ``until_t`` is ahead of ``sim_t``."""
        return any(f.role is None and f.until_t is not None and sim_t < f.until_t - 1e-9 for f in self.flags.values())

    def step_reached(self, sim_t: float) -> bool:
        """A stepping client's step ended at ``sim_t`` (it is told: the clock is published)."""
        return self.stepped and not self.step_open(sim_t)

    def holding(self) -> bool:
        """Some flag says a decision is pending (time is held)."""
        return any(f.pending for f in self.flags.values())

    def _managers(self) -> list[LockstepFlag]:
        return [f for f in self.flags.values() if f.role == "manager"]

    def blockers(self) -> list[str]:
        """What the barrier waits for now (empty: settled). Forgets a turn that was answered."""
        out: list[str] = []
        flags = self.flags
        turn = self.turn
        if turn is not None:
            f = flags.get(turn.agent)
            if f is None or (f.turn is not None and f.turn >= turn.turn):
                self.turn = None  # answered (or its agent left)
            else:
                out.append(f"{turn.agent} to take turn {turn.turn}")
        managers = self._managers()
        out += [f"{f.agent} to plan" for f in managers if f.pending]
        tasks = sum(f.tasks or 0 for f in managers)
        statuses = sum(f.statuses or 0 for f in managers)
        if self.tasks_seen < tasks:
            out.append(f"the twin to receive {tasks - self.tasks_seen} task(s)")
        wm = self.watermark
        if wm is None:
            return out
        if wm.tseq < self.published_tseq and self.published_tseq > self._forgiven_tseq:
            out.append(f"observer at tseq {wm.tseq} < {self.published_tseq}")
        if (
            self.published_clock is not None
            and self.published_clock != self._forgiven_clock
            and (wm.clock_t is None or wm.clock_t < self.published_clock)
        ):
            out.append(f"observer at clock {wm.clock_t} < {self.published_clock}")
        tasks -= self._forgiven_tasks
        statuses -= self._forgiven_statuses
        if wm.tasks < tasks or wm.statuses < statuses:
            out.append(f"observer at {wm.tasks}/{tasks} tasks, {wm.statuses}/{statuses} order statuses")
        for f in flags.values():
            if f.role is not None and (f.answers_seq if f.answers_seq is not None else -1) < wm.seq:
                out.append(f"{f.agent} at seq {f.answers_seq} < {wm.seq}")
        return out

    def busy(self) -> bool:
        """Someone reports working (planning, deciding its turn): no timeout then."""
        turn = self.turn
        if turn is not None:
            f = self.flags.get(turn.agent)
            if f is not None and f.pending and f.deciding == turn.turn:
                return True
        return any(f.role == "manager" and f.pending for f in self.flags.values())

    def order(self) -> list[str]:
        """The operators with a flag: the plant's in plant order, then any others sorted."""
        flags = self.flags
        out = [a for a in self.operators if flags.get(a) is not None and flags[a].role == "operator"]
        out += sorted(a for a, f in flags.items() if f.role == "operator" and a not in self.operators)
        return out

    # --- the rule ---------------------------------------------------------------------
    def gate(self, wall: float, sim_t: float) -> Verdict:
        """What to do now, at wall-clock time ``wall`` (monotonic seconds) and simulated
        time ``sim_t``: ``advance``, ``turn`` (with the grant to publish), ``again`` or ``wait``."""
        flags = self.flags
        if any(f.role is None and f.pending for f in flags.values()):
            self._wait_since = None
            return WAIT  # a plain hold flag
        if self.stepped and not self.step_open(sim_t):
            self._wait_since = None
            return WAIT  # a stepping client holds time
        if not self.started:
            managers = self._managers()
            self.started = any((f.tasks or 0) > 0 for f in managers) if managers else self.tasks_seen > 0
            if not self.started:
                return WAIT
        blockers = self.blockers()
        if blockers:
            if self.busy() or self._wait_since is None:
                self._wait_since = wall
            elif wall - self._wait_since >= self.timeout:
                self.timeouts += 1
                waited = wall - self._wait_since
                self._wait_since = None
                self.turn = None
                self.scheduler.reset()
                return Verdict("advance", timed_out=waited, waiting_for=tuple(blockers))
            return WAIT
        self._wait_since = None
        order = self.order()
        verdict = self.scheduler.next(order, {a for a in order if flags[a].pending})
        if verdict.kind == "turn":
            assert verdict.agent is not None
            return Verdict("turn", agent=verdict.agent, turn=self._grant(verdict.agent, sim_t))
        if verdict.capped:
            self.stats["decision_cap_steps"] += 1
        return verdict

    def _grant(self, agent: str, sim_t: float) -> LockstepTurn:
        self.turns += 1
        self.turn = LockstepTurn(
            agent=agent, turn=self.turns, seq=self.watermark.seq if self.watermark else -1, t=sim_t
        )
        self.stats["turns"] += 1
        return self.turn
