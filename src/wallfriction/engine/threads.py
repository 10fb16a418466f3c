"""One thread or all of them: the solve runs on whichever is measured faster now.

The slab-parallel sweep meets its threads at a barrier several times per sweep (hundreds of
sweeps per step). On a machine where another process holds a core, a thread that the system
has descheduled holds every barrier up by a scheduler time slice: two threads were measured
8-200x slower than one (docs/engine.md, "Threads on a busy machine"). The results do not depend on the
thread count (the slabs fix the arithmetic), so the choice can be made at run time, from the
measured solve time per sweep:

- the solve runs in the current mode (all threads, or one) and its time per sweep is kept;
- every ``interval`` steps, one step runs in the other mode (a probe); if it was faster per
  sweep than the current mode's recent median (by ``margin``), the modes swap;
- the first probe comes after ``first_interval`` solves (a busy machine is found at once);
  after a probe that loses, ``interval`` doubles (up to ``max_interval``), so that a slow mode
  costs little once known; after a swap it starts again from ``swap_interval``;
- when the current mode slows down (the median of its last 3 solves per sweep more than
  ``slowdown`` times its median when last chosen: a busy process arrived), the next solve is
  a probe.

A probe of a slow mode costs one slow step, so the overhead is at most (slowdown /
interval): with the defaults, under 1 % on an idle machine and about 200 / 4096 = 5 % in the
worst case measured (200x), once the interval has grown.
"""

from __future__ import annotations

import statistics
from collections import deque

import numba


class ThreadChoice:
    """Chooses numba's thread count for each solve: ``threads`` (all) or 1."""

    def __init__(self, threads: int | None = None, first_interval: int = 2, swap_interval: int = 16,
                 max_interval: int = 4096, margin: float = 0.05, history: int = 8,
                 slowdown: float = 2.0):
        self.threads = int(threads or numba.get_num_threads())
        self.first_interval = first_interval
        self.swap_interval = swap_interval
        self.max_interval = max_interval
        self.margin = margin
        self.mode = self.threads  # start on every thread: what an idle machine wants
        self.interval = first_interval
        self.countdown = first_interval
        self.recent = deque(maxlen=history)  # seconds per sweep in the current mode
        self.probing = False
        self.swaps = 0
        self.slowdown = slowdown
        self.baseline = None  # the current mode's median per sweep when it was last chosen

    @property
    def active(self) -> bool:
        return self.threads > 1

    def next_threads(self) -> int:
        """The thread count for the coming solve."""
        if not self.active:
            return 1
        self.probing = self.countdown <= 0 and len(self.recent) > 0
        if self.probing:
            return 1 if self.mode > 1 else self.threads
        return self.mode

    def record(self, seconds: float, sweeps: int) -> None:
        """The solve just done took ``seconds`` for ``sweeps`` sweeps."""
        if not self.active:
            return
        per_sweep = seconds / max(int(sweeps), 1)
        if not self.probing:
            self.recent.append(per_sweep)
            self.countdown -= 1
            if self.baseline is None and len(self.recent) >= 3:
                self.baseline = statistics.median(self.recent)
            last = list(self.recent)[-3:]
            if self.baseline is not None and len(last) == 3 \
                    and statistics.median(last) > self.slowdown * self.baseline:
                self.countdown, self.interval = 0, self.first_interval
            return
        self.probing = False
        current = statistics.median(self.recent)
        if per_sweep < (1.0 - self.margin) * current:
            self.mode = 1 if self.mode > 1 else self.threads
            self.recent.clear()
            self.recent.append(per_sweep)
            self.interval = self.swap_interval
            self.swaps += 1
            self.baseline = None  # set again once the new mode has a history
        else:
            self.interval = min(2 * self.interval, self.max_interval)
            self.baseline = current
        self.countdown = self.interval
