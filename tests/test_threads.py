"""The run-time choice between all threads and one (engine/threads.py), on a model clock."""

import pytest

from wallfriction.engine.threads import ThreadChoice


def _run(choice, cost_per_sweep, steps, sweeps=100):
    """Drive ``choice`` for ``steps`` solves whose time per sweep is cost_per_sweep(threads,
    step); returns the total time and the thread count of each solve."""
    total, used = 0.0, []
    for s in range(steps):
        t = choice.next_threads()
        seconds = cost_per_sweep(t, s) * sweeps
        choice.record(seconds, sweeps)
        total += seconds
        used.append(t)
    return total, used


def test_idle_machine_keeps_both_threads_at_little_cost():
    """Two threads 1.8x faster: the probes of one thread double their interval each time they
    lose, so over 10,000 steps they cost under 1 % against always using both."""
    choice = ThreadChoice(2)
    total, used = _run(choice, lambda t, s: 1.0 / 1.8 if t == 2 else 1.0, 10_000)
    best = 10_000 * 100 / 1.8
    assert used[-1] == 2 and choice.swaps == 0
    assert total / best < 1.01


@pytest.mark.parametrize("slowdown", [8.0, 200.0])
def test_busy_machine_falls_back_to_one_thread(slowdown):
    """Two threads 8x or 200x slower than one (measured beside a busy process): after the first
    probe the solve runs on one thread, and the probes of two threads cost (slowdown /
    interval): over 20,000 steps the total stays within 1.3x of one thread throughout (the
    issue's target), and 1.15x for the measured 8x."""
    choice = ThreadChoice(2)
    total, used = _run(choice, lambda t, s: slowdown if t == 2 else 1.0, 20_000)
    assert used[-1] == 1
    ratio = total / (20_000 * 100)
    assert ratio < (1.3 if slowdown > 10 else 1.15)


def test_the_choice_follows_a_change_of_load():
    """Idle, then a busy process arrives at step 3000 and leaves at step 9000: the choice moves
    to one thread and back. How fast it comes back is set by the probe interval, which has grown
    to at most max_interval (4096 steps) while two threads lost."""
    choice = ThreadChoice(2)

    def cost(t, s):
        busy = 3000 <= s < 9000
        return (8.0 if busy else 1.0 / 1.8) if t == 2 else 1.0

    _, used = _run(choice, cost, 16_000)
    share_one = lambda a, b: used[a:b].count(1) / (b - a)  # noqa: E731
    assert share_one(100, 3000) < 0.01  # idle: both threads, a few one-step probes
    assert share_one(3010, 9000) > 0.99  # busy: one thread within 10 steps, a few probes
    assert share_one(9000 + 4096 + 2, 16_000) < 0.01  # idle again: back within one interval


def test_one_thread_is_never_probed():
    choice = ThreadChoice(1)
    assert not choice.active
    _, used = _run(choice, lambda t, s: 1.0, 100)
    assert set(used) == {1}
