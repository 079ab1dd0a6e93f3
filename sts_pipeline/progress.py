"""Progress lines of long loops, so that a silent job is a stuck one (issue 30).

A QP run, a what-if sweep, a baseline optimisation or a prediction logs "step k of n" (or
the evaluation count and the best cost) at most every ``every_s`` seconds: cheap enough to
call on every step (one clock read), frequent enough that no job of the demo is silent in
its log for more than 15 s (``benchmarks/log_silence.py`` checks it).
"""

from __future__ import annotations

import logging
import time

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
