"""Training's thread count follows the machine: chosen again while training runs (no torch needed)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from shopfloor.finetune.threads import ThreadGovernor, choose_threads, cpu_sample, others_busy, others_busy_cores


def test_other_processes_are_the_machines_busy_cores_less_this_process():
    # 2 cores for 10 s = 2000 ticks at 100 Hz: 1500 busy, this process 10 CPU seconds of them.
    assert others_busy((0.0, 0.0), (2000.0, 500.0), own_s=10.0, wall_s=10.0, cores=2) == pytest.approx(0.5)
    assert others_busy((0.0, 0.0), (2000.0, 1000.0), own_s=10.0, wall_s=10.0, cores=2) == 0.0  # never negative
    assert others_busy((5.0, 0.0), (5.0, 0.0), own_s=0.0, wall_s=1.0, cores=2) is None  # no ticks: unknown
    assert choose_threads(2, 0.6) == 1 and choose_threads(2, 0.4) == 2 and choose_threads(1, 3.0) == 1


class FakeMachine:
    """A 2-core machine at 100 ticks a second whose other load changes when told."""

    def __init__(self) -> None:
        self.t = 0.0
        self.ticks = [0.0, 0.0]  # total, idle
        self.own_s = 0.0

    def run(self, seconds: float, others: float, own: float) -> None:
        self.t += seconds
        self.ticks[0] += 200 * seconds
        self.ticks[1] += 100 * seconds * max(0.0, 2 - others - own)
        self.own_s += own * seconds


def test_the_governor_changes_the_threads_when_the_others_load_changes_and_not_in_between():
    m, applied, logged = FakeMachine(), [], []
    gov = ThreadGovernor(
        cores=2,
        threads=1,  # chosen at the start while something else ran
        apply=applied.append,
        log=logged.append,
        every_s=60.0,
        sample=lambda: (m.ticks[0], m.ticks[1]),
        own=lambda: m.own_s,
        clock=lambda: m.t,
    )
    m.run(30, others=0.0, own=1.0)
    assert gov.poll() == 1 and applied == []  # not a minute yet: nothing looked at
    m.run(31, others=0.0, own=1.0)
    assert gov.poll() == 2 and applied == [2]  # the other process is gone: both cores
    m.run(61, others=1.0, own=1.0)
    assert gov.poll() == 1 and applied == [2, 1]  # a process took a core: one thread
    m.run(61, others=0.9, own=1.1)
    assert gov.poll() == 1 and applied == [2, 1]  # still there: unchanged
    assert [c["threads"] for c in gov.changes] == [2, 1] and gov.changes[0]["after_s"] == 61.0
    assert "torch threads: 1 -> 2" in logged[0]


@pytest.mark.skipif(cpu_sample() is None, reason="no /proc/stat")
def test_a_busy_process_beside_this_one_is_seen():
    spin = subprocess.Popen([sys.executable, "-c", "import time\nt = time.time()\nwhile time.time() - t < 3: pass"])
    try:
        import time

        time.sleep(0.5)  # let it start
        seen = others_busy_cores(1.0)
    finally:
        spin.wait(10)
    assert seen is not None and seen >= 0.5


def test_bf16_is_chosen_only_where_the_hardware_computes_it():
    from shopfloor.finetune.threads import auto_precision

    assert auto_precision("cpu", {"avx2", "fma", "f16c"})[0] == "fp32"  # AVX2 only: emulated bf16
    assert auto_precision("cpu", {"avx2", "avx512f", "avx512_bf16"})[0] == "bf16"
    assert auto_precision("cpu", {"avx2", "amx_bf16", "amx_tile"})[0] == "bf16"
    assert auto_precision("cuda", set())[0] == "bf16"
