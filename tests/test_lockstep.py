"""The lockstep rule on its own (shopfloor.lockstep): passes, the cap, the barrier."""

from __future__ import annotations

import random

import pytest

from shopfloor.bus.payloads import LockstepFlag, ObserverWatermark
from shopfloor.lockstep import LockstepBarrier, TurnScheduler

ORDER = ["op_a", "op_b", "op_c"]


# --- TurnScheduler ------------------------------------------------------------------------


def test_no_one_pending_advances():
    s = TurnScheduler()
    v = s.next(ORDER, set())
    assert v.kind == "advance" and not v.capped


def test_a_pass_visits_the_pending_in_plant_order():
    s = TurnScheduler()
    pending = {"op_c", "op_a"}
    seen = []
    v = s.next(ORDER, pending)
    while v.kind == "turn":
        seen.append(v.agent)
        pending.discard(v.agent)
        v = s.next(ORDER, pending)
    assert seen == ["op_a", "op_c"]
    assert v.kind == "advance"


def test_pending_after_the_cursor_joins_the_pass_before_it_waits_for_the_next():
    s = TurnScheduler()
    assert s.next(ORDER, {"op_b"}).agent == "op_b"
    # op_b's decision made op_a (before the cursor) and op_c (after it) pending.
    assert s.next(ORDER, {"op_a", "op_c"}).agent == "op_c"
    assert s.next(ORDER, {"op_a"}).kind == "again"  # the pass is over; another follows
    assert s.next(ORDER, {"op_a"}).agent == "op_a"
    assert s.next(ORDER, set()).kind == "advance"


def test_the_cap_ends_the_time_after_the_pass_and_counts_again_from_zero():
    s = TurnScheduler(max_decisions=3)
    always = set(ORDER[:2])
    kinds = []
    for _ in range(6):
        v = s.next(ORDER, always)
        kinds.append(v.agent or v.kind)
    # Two passes of two: the second pass is finished although it passes the cap.
    assert kinds == ["op_a", "op_b", "again", "op_a", "op_b", "advance"]
    assert s.at_once == 0
    assert s.next(ORDER, always).agent == "op_a"


def test_a_capped_advance_says_so():
    s = TurnScheduler(max_decisions=1)
    assert s.next(ORDER, {"op_a"}).kind == "turn"
    v = s.next(ORDER, {"op_a"})
    assert v.kind == "advance" and v.capped


def _reference_episode(agents: list[str], pending: set[str], decide, cap: int, steps: int) -> list[str]:
    """The in-process episode's loop as it was written before the rule moved to shopfloor.lockstep."""
    log = []
    for _ in range(steps):
        at_once = 0
        while any(a in pending for a in agents) and at_once < cap:
            for a in agents:
                if a not in pending:
                    continue
                log.append(a)
                decide(a)
                at_once += 1
        log.append("step")
        decide(None)
    return log


def _scheduled_episode(agents: list[str], pending: set[str], decide, cap: int, steps: int) -> list[str]:
    log = []
    s = TurnScheduler(cap)
    done = 0
    while done < steps:
        v = s.next(agents, pending)
        while v.kind == "turn":
            log.append(v.agent)
            decide(v.agent)
            v = s.next(agents, pending)
        if v.kind != "advance":
            continue
        log.append("step")
        decide(None)
        done += 1
    return log


@pytest.mark.parametrize("seed", range(40))
def test_the_scheduler_gives_the_episode_loop_it_replaced(seed):
    agents = [f"op{i}" for i in range(random.Random(seed).randint(1, 5))]
    cap = random.Random(seed).choice([1, 2, 3, 12])

    def run(loop):
        rng = random.Random(seed)
        pending: set[str] = set()

        def decide(agent):
            if agent is not None:
                pending.discard(agent)
            for a in agents:  # a decision (or a step) makes some operators pending
                if rng.random() < 0.35:
                    pending.add(a)

        return loop(agents, pending, decide, cap, 60)

    assert run(_scheduled_episode) == run(_reference_episode)


# --- LockstepBarrier ------------------------------------------------------------------------


def flag(agent, role="operator", **kw):
    kw.setdefault("answers_seq", 0)
    kw.setdefault("pending", False)
    return LockstepFlag(agent=agent, role=role, service=f"runner/{agent}", **kw)


def wm(**kw):
    kw.setdefault("observer", "obs")
    kw.setdefault("tseq", 0)
    kw.setdefault("seq", 0)
    return ObserverWatermark(**kw)


def barrier(**kw) -> LockstepBarrier:
    b = LockstepBarrier(ORDER, **kw)
    for a in ORDER:
        b.on_flag(flag(a))
    b.on_watermark(wm(), listening=True)
    return b


def test_settled_with_no_one_pending_advances():
    b = barrier()
    assert b.blockers() == []
    assert b.gate(0.0, 100.0).kind == "advance"


def test_waits_for_the_observer_to_handle_what_was_published():
    b = barrier()
    b.on_published(tseq=5, clock=100.1)
    assert b.gate(0.0, 100.1).kind == "wait"
    assert any("tseq 0 < 5" in x for x in b.blockers())
    b.on_watermark(wm(tseq=5, clock_t=100.1), listening=True)
    assert b.gate(0.1, 100.1).kind == "advance"


def test_waits_for_every_participant_to_react_to_every_event():
    b = barrier()
    b.on_watermark(wm(seq=7), listening=True)
    assert b.gate(0.0, 0.0).kind == "wait"
    for a in ORDER:
        b.on_flag(flag(a, answers_seq=7))
    assert b.gate(0.0, 0.0).kind == "advance"


def test_grants_one_turn_and_waits_until_it_is_answered():
    b = barrier()
    b.on_flag(flag("op_b", pending=True))
    v = b.gate(0.0, 42.0)
    assert v.kind == "turn" and v.agent == "op_b"
    assert (v.turn.agent, v.turn.turn, v.turn.t) == ("op_b", 1, 42.0)
    assert b.gate(0.1, 42.0).kind == "wait"  # turn 1 not answered yet
    b.on_flag(flag("op_b", pending=False, turn=1))
    assert b.gate(0.2, 42.0).kind == "advance"
    assert b.stats["turns"] == 1


def test_a_plain_flag_holds_time_and_a_manager_planning_blocks():
    b = barrier()
    b.on_flag(LockstepFlag(agent="person", pending=True))
    assert b.holding() and b.gate(0.0, 0.0).kind == "wait"
    b.on_flag(LockstepFlag(agent="person", pending=False))
    b.on_flag(flag("manager", role="manager", pending=True, tasks=0, statuses=0))
    assert b.gate(0.0, 0.0).kind == "wait" and b.busy()


def test_start_task_holds_time_until_a_task_was_assigned():
    b = barrier(start="task")
    b.on_flag(flag("manager", role="manager", tasks=0, statuses=0))
    assert b.gate(0.0, 0.0).kind == "wait"
    b.on_flag(flag("manager", role="manager", tasks=1, statuses=0))
    assert b.gate(0.0, 0.0).kind == "wait"  # the twin and the observer have not got it yet
    b.on_task()
    b.on_watermark(wm(tasks=1), listening=True)
    assert b.gate(0.0, 0.0).kind == "advance"


def test_an_unsettled_barrier_times_out_only_when_no_one_is_busy():
    b = barrier(timeout=10.0)
    b.on_published(tseq=3)
    assert b.gate(0.0, 0.0).kind == "wait"
    assert b.gate(9.0, 0.0).kind == "wait"
    v = b.gate(10.5, 0.0)
    assert v.kind == "advance" and v.timed_out == pytest.approx(10.5) and v.waiting_for
    assert b.timeouts == 1
    b.on_flag(flag("manager", role="manager", pending=True, tasks=0, statuses=0))
    for t in (11.0, 30.0, 60.0):
        assert b.gate(t, 0.0).kind == "wait"
    assert b.timeouts == 1


def test_a_late_observer_is_held_only_to_what_follows():
    b = LockstepBarrier(ORDER)
    b.on_published(tseq=9, clock=100.0)
    assert b.on_watermark(wm(tseq=2), listening=False)  # registered late
    assert b.blockers() == []
    b.on_published(tseq=10)
    assert b.blockers() == ["observer at tseq 2 < 10"]


def test_a_participant_that_leaves_leaves_the_barrier():
    b = barrier()
    b.on_flag(flag("op_a", pending=True))
    assert b.gate(0.0, 0.0).agent == "op_a"
    assert b.leave("runner/op_a") == ["op_a"]
    assert b.turn is None and "op_a" not in b.flags
    assert b.leave("observer/obs") == ["observer/obs"] and b.watermark is None
    assert b.gate(0.0, 0.0).kind == "advance"


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="start"):
        LockstepBarrier(ORDER, start="later")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="timeout"):
        LockstepBarrier(ORDER, timeout=0)
