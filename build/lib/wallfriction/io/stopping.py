"""Stop a long run promptly on SIGINT or SIGTERM, with its checkpoint written.

SLURM sends SIGTERM at a job's time limit (then SIGKILL after KillWait, 30 s by default), and
Ctrl-C or Snakemake send SIGINT. Python's default would end the run at once and lose the work
since the last checkpoint. Inside :func:`stop_requests`, a signal only sets a flag; the run
checks it after each step, writes its checkpoint and raises :class:`StopRequested`. The
command line turns that into exit status 128 + the signal number, as a shell does.
"""

from __future__ import annotations

import contextlib
import signal
import threading


class StopRequested(Exception):
    """A signal asked the run to stop; its checkpoint (if any) has been written."""

    def __init__(self, signum: int, message: str = ""):
        super().__init__(message or f"stopped by {signal.Signals(signum).name}")
        self.signum = signum

    @property
    def exit_status(self) -> int:
        return 128 + self.signum


class StopFlag:
    def __init__(self):
        self.signum: int | None = None

    @property
    def requested(self) -> bool:
        return self.signum is not None


@contextlib.contextmanager
def stop_requests(signals=(signal.SIGINT, signal.SIGTERM)):
    """Within the block, SIGINT and SIGTERM set the yielded flag instead of ending the process
    (only in the main thread, where Python delivers signals; elsewhere the flag never sets).
    A second signal of the same kind ends the process the usual way."""
    flag = StopFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return
    previous = {s: signal.getsignal(s) for s in signals}

    def handler(signum, frame):
        if flag.requested:  # asked twice: give up waiting for the step
            signal.signal(signum, previous[signum])
            signal.raise_signal(signum)
        flag.signum = signum

    for s in signals:
        signal.signal(s, handler)
    try:
        yield flag
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
