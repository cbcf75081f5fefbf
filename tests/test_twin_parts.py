"""The parts the twin and the recorder are made of, on their own: the simulated clock and
its timers, and the recording's quaternion maths (MuJoCo's)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from services.twin_mujoco.clock import SimClock
from shopfloor.recording.geometry import quat_angle, rotate, rotation_matrix, xyzw


def test_time_moves_in_ticks_from_the_start():
    c = SimClock(t0=8 * 3600.0, control_dt=0.1)
    for _ in range(25):
        c.advance()
    assert c.ticks == 25 and c.elapsed == pytest.approx(2.5) and c.now == pytest.approx(8 * 3600 + 2.5)


def test_timers_run_in_due_then_scheduling_order_and_may_schedule_for_now():
    c = SimClock(t0=0.0, control_dt=0.1)
    ran: list[str] = []
    c.schedule(0.2, lambda: ran.append("b1"))
    c.schedule(0.1, lambda: ran.append("a"))
    c.schedule(0.2, lambda: (ran.append("b2"), c.schedule(0.0, lambda: ran.append("b2-now"))))
    c.schedule(-5.0, lambda: ran.append("past"))  # a negative delay is now
    c.run_due()
    assert ran == ["past"]
    c.advance()
    c.run_due()
    c.advance()
    c.run_due()
    assert ran == ["past", "a", "b1", "b2", "b2-now"]


def test_cancelled_timers_and_a_modules_timers_do_not_run():
    c = SimClock(t0=0.0, control_dt=0.1)
    ran: list[str] = []
    t = c.schedule(0.0, lambda: ran.append("cancelled"))
    c.cancel(t)
    c.cancel(None)
    c.schedule(0.0, lambda: ran.append("m1"), module="m1")
    c.schedule(0.0, lambda: ran.append("m2"), module="m2")
    c.cancel_module("m1")
    c.run_due()
    assert ran == ["m2"]


def _old_angle(a, b):  # the formula the recorder had before it used mju_subQuat
    return 2.0 * math.acos(min(1.0, abs(sum(x * y for x, y in zip(a, b)))))


@pytest.mark.parametrize("seed", range(20))
def test_quaternion_maths_agrees_with_the_formulas_it_replaced(seed):
    rng = np.random.default_rng(seed)
    a, b = (q / np.linalg.norm(q) for q in rng.normal(size=(2, 4)))
    assert quat_angle(a, b) == pytest.approx(_old_angle(a, b), abs=1e-9)
    assert quat_angle(a, -a) == pytest.approx(0.0, abs=1e-9)  # one orientation, two quaternions
    v = rng.normal(size=3)
    w, x, y, z = a
    u = np.array([x, y, z])
    expected = v + 2.0 * np.cross(u, np.cross(u, v) + w * v)
    assert rotate(a, v) == pytest.approx(expected)
    assert rotation_matrix(a) @ v == pytest.approx(expected)
    assert xyzw(a) == pytest.approx([x, y, z, w])
