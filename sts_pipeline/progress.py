"""Progress lines of long loops, so that a silent job is a stuck one (issue 30).

A QP run, a what-if sweep, a baseline optimisation or a prediction logs "step k of n" (or
the evaluation count and the best cost) at most every ``every_s`` seconds: cheap enough to
call on every step (one clock read), frequent enough that no job of the demo is silent in
its log for more than 15 s (``benchmarks/log_silence.py`` checks it).
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

#: [s] at most one progress line per this interval (the acceptance: no silence > 15 s).
EVERY_S = 5.0


class Progress:
    """``progress(k, detail)`` logs "<what> k of n (detail)" once ``every_s`` have passed.

    Parameters
    ----------
    log : the calling module's logger
    what : what is counted ("QP control step", "baseline cost evaluation")
    total : the number of steps, or None when it is not known in advance
    every_s : least time between two lines [s]
    """

    def __init__(
        self, log: logging.Logger, what: str, total: int | None = None, every_s: float = EVERY_S
    ) -> None:
        self.log, self.what, self.total, self.every_s = log, what, total, every_s
        self.start = self._last = time.monotonic()

    def __call__(self, k: int, detail: str = "") -> None:
        now = time.monotonic()
        if now - self._last < self.every_s:
            return
        self._last = now
        of = "" if self.total is None else f" of {self.total}"
        extra = f", {detail}" if detail else ""
        self.log.info("%s %d%s (%.0f s%s)", self.what, k, of, now - self.start, extra)


@contextmanager
def heartbeat(
    log: logging.Logger, what: str, every_s: float = EVERY_S, first_s: float | None = None
) -> Iterator[None]:
    """Log "<what>: N s" every ``every_s`` (the first after ``first_s``, default ``every_s``)
    from a thread while the block runs.

    Only for work that makes progress by construction but cannot report it, such as numba
    compiling a kernel (Python code: the thread gets the interpreter between its steps).
    A loop that can count its steps uses :class:`Progress` instead.
    """
    done = threading.Event()
    start = time.monotonic()

    def beat() -> None:
        wait = every_s if first_s is None else first_s
        while not done.wait(wait):
            log.info("%s: %.0f s", what, time.monotonic() - start)
            wait = every_s

    thread = threading.Thread(target=beat, daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join()


# The child that stamps each line of a C library's output with the log's time format.
_STAMPER = (
    "import sys, time\n"
    "for line in sys.stdin:\n"
    "    sys.stdout.write(time.strftime('%H:%M:%S ') + sys.argv[1] + line)\n"
    "    sys.stdout.flush()\n"
)


@contextmanager
def timestamped_stdout(prefix: str) -> Iterator[None]:
    """Lines a C/C++ library prints on fd 1 in the block (IPOPT's iteration and cost) get the
    log's ``HH:MM:SS`` prefix, line by line, from a small child process.

    The solver holds the interpreter while it runs, so no Python thread could stamp them;
    the child needs none of this process. libc's stdout is made line-buffered meanwhile.
    """
    import ctypes
    import os
    import subprocess
    import sys

    libc = ctypes.CDLL(None)
    c_stdout = ctypes.c_void_p.in_dll(libc, "stdout")
    sys.stdout.flush()
    libc.fflush(None)
    stamper = subprocess.Popen([sys.executable, "-c", _STAMPER, prefix], stdin=subprocess.PIPE)
    saved = os.dup(1)
    os.dup2(stamper.stdin.fileno(), 1)
    libc.setvbuf(c_stdout, None, 1, 0)  # _IOLBF: every line reaches the stamper at once
    try:
        yield
    finally:
        sys.stdout.flush()
        libc.fflush(None)
        os.dup2(saved, 1)
        os.close(saved)
        stamper.stdin.close()
        stamper.wait()
