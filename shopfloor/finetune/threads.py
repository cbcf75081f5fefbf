"""How many CPU threads training uses, chosen from what other processes leave free, again
and again while it runs.

Measured here (2 cores): with another process busy on a core, one torch thread runs a LoRA
step about 3x faster than two (each parallel region waits for the thread whose core is
taken); on an idle machine two are about 1.8x faster than one. A choice made once at the
start is wrong for the rest of a run as soon as the machine changes: a type check that ran
for the first second of a 35-minute training left it on one thread throughout (session 15).
:class:`ThreadGovernor` looks again every ``every_s`` seconds, over the whole interval since
its last look, and changes torch's thread count when the answer changes.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

#: (total CPU ticks, idle ticks) of the whole machine, from /proc/stat's first line.
CpuSample = tuple[float, float]


def cpu_sample() -> CpuSample | None:
    """The machine's CPU ticks so far (all, idle); None where ``/proc/stat`` cannot be read."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            parts = [float(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    if len(parts) < 4:
        return None
    return sum(parts), parts[3] + (parts[4] if len(parts) > 4 else 0.0)


def own_cpu_seconds() -> float:
    """CPU seconds this process has used (user + system)."""
    return float(sum(os.times()[:2]))


def others_busy(before: CpuSample, after: CpuSample, own_s: float, wall_s: float, cores: int) -> float | None:
    """Cores other processes kept busy between two samples: the machine's busy share of the
    interval times ``cores``, less this process's own CPU seconds over the wall time."""
    ticks = after[0] - before[0]
    if ticks <= 0 or wall_s <= 0:
        return None
    busy = (ticks - (after[1] - before[1])) / ticks * cores
    return max(0.0, busy - own_s / wall_s)


def others_busy_cores(window_s: float = 1.0) -> float | None:
    """How many cores other processes keep busy now, over ``window_s`` (it sleeps that long).
    None where ``/proc/stat`` cannot be read.

    Not the load average: it trails by a minute, so right after a stage of this very process
    (an on-policy round) it reads as if the cores were taken."""
    s0, own0, t0 = cpu_sample(), own_cpu_seconds(), time.monotonic()
    time.sleep(window_s)
    s1, own1, t1 = cpu_sample(), own_cpu_seconds(), time.monotonic()
    if s0 is None or s1 is None:
        return None
    return others_busy(s0, s1, own1 - own0, t1 - t0, os.cpu_count() or 1)


def choose_threads(cores: int, others: float) -> int:
    """One thread when other processes keep half a core or more busy, else every core."""
    return 1 if cores > 1 and others >= 0.5 else cores


@dataclass
class ThreadGovernor:
    """Re-chooses the thread count every ``every_s`` seconds of wall time, from what other
    processes used over that interval; :meth:`poll` is called between training steps (cheap:
    two reads of /proc/stat a minute). ``apply`` sets the count (``torch.set_num_threads``)."""

    cores: int
    threads: int
    apply: Callable[[int], None]
    log: Callable[[str], None] = lambda msg: None
    every_s: float = 60.0
    sample: Callable[[], CpuSample | None] = cpu_sample
    own: Callable[[], float] = own_cpu_seconds
    clock: Callable[[], float] = time.monotonic
    changes: list[dict] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._mark()
        self._start = self._t

    def _mark(self) -> None:
        self._t, self._s, self._own = self.clock(), self.sample(), self.own()

    def poll(self) -> int:
        """The thread count now (changed and applied when the last interval says so)."""
        now = self.clock()
        if now - self._t < self.every_s:
            return self.threads
        t0, s0, own0 = self._t, self._s, self._own
        self._mark()
        if s0 is None or self._s is None:
            return self.threads
        others = others_busy(s0, self._s, self._own - own0, now - t0, self.cores)
        if others is None:
            return self.threads
        wanted = choose_threads(self.cores, others)
        if wanted != self.threads:
            self.log(
                f"torch threads: {self.threads} -> {wanted} (other processes busy on {others:.1f} "
                f"of {self.cores} cores over the last {now - t0:.0f} s)"
            )
            self.changes.append(
                {"after_s": round(now - self._start, 1), "threads": wanted, "others_busy": round(others, 2)}
            )
            self.threads = wanted
            self.apply(wanted)
        return self.threads


#: CPU flags (``/proc/cpuinfo``) under which torch computes bf16 matrix products natively.
BF16_CPU_FLAGS = ("amx_bf16", "avx512_bf16")


def cpu_flags() -> set[str]:
    """The first CPU's feature flags (empty where ``/proc/cpuinfo`` cannot be read)."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def auto_precision(device: str, flags: set[str] | None = None) -> tuple[str, str]:
    """(precision, why) for ``precision='auto'``: bf16 on a GPU and on a CPU with native bf16
    (AMX or AVX-512 BF16: about 2x fp32 there), fp32 elsewhere. Measured on an AVX2-only
    AMD EPYC (two cores): a bf16 matrix product 5x slower than fp32, a LoRA step at 1,162
    tokens 17.5 s in fp32 and over 100 s in bf16."""
    if device != "cpu":
        return "bf16", f"device {device}"
    flags = cpu_flags() if flags is None else flags
    native = [f for f in BF16_CPU_FLAGS if f in flags]
    if native:
        return "bf16", f"the CPU computes bf16 natively ({', '.join(native)})"
    return (
        "fp32",
        "the CPU has no native bf16 (no amx_bf16 or avx512_bf16 flag): bf16 would be emulated, several times slower",
    )
