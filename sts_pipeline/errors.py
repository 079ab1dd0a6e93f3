"""Exceptions that the command line turns into exit codes.

``InputError`` means the user's input is bad (exit code 2): the message names
the file and the problem in one line. Anything else escaping a stage is an
internal error (exit code 1).
"""

from __future__ import annotations

import errno
from pathlib import Path

#: The errors of a disk or a folder that refuses a write (full, quota, read-only, denied,
#: failing): a fault of the system, not of the code, reported as one line (exit 2).
WRITE_ERRNOS = frozenset(
    {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.EIO, errno.EFBIG}
)


def is_write_fault(exc: BaseException) -> bool:
    """Whether ``exc`` is an OSError of ``WRITE_ERRNOS`` (pyarrow's carry the errno too)."""
    return isinstance(exc, OSError) and exc.errno in WRITE_ERRNOS


class InputError(Exception):
    """Bad input: an unreadable file, a missing marker, a singular configuration...

    Parameters
    ----------
    path : the offending file, or None when the problem is not tied to one file
    message : what is wrong, one line, no trailing full stop needed
    """

    def __init__(self, path: str | Path | None, message: str) -> None:
        self.path = None if path is None else str(path)
        self.message = message
        super().__init__(self.__str__())

    def __str__(self) -> str:
        return f"{self.path}: {self.message}" if self.path else self.message


class DataError(ValueError):
    """Bad input data found by a core function, which knows no paths.

    ``source`` names the input at fault with a key the stage maps to its file (for
    example "sagittal", "events", "contact"), or is None when no one file is at fault;
    the stage raises ``InputError(path, message)`` from it.
    """

    def __init__(self, source: str | None, message: str) -> None:
        self.source = source
        self.message = message
        super().__init__(message)


class SimulationError(InputError):
    """A simulation that diverged, hit a singular configuration or went non-finite.

    ``time_s`` is the simulation time at which it happened.
    """

    def __init__(self, path: str | Path | None, message: str, time_s: float | None = None):
        self.time_s = time_s
        if time_s is not None:
            message = f"{message} (at t = {time_s:.4f} s)"
        super().__init__(path, message)

    def naming(self, path: str | Path | None) -> SimulationError:
        """The same error naming ``path`` (a core's error, raised by the stage for its input)."""
        return SimulationError(path, self.message.split(" (at t =")[0], self.time_s)


def check_options(
    args: object, *, positive: tuple[str, ...] = (), non_negative: tuple[str, ...] = ()
) -> None:
    """Raise ``InputError`` naming the first option of ``args`` whose value is out of range.

    ``positive`` and ``non_negative`` are argparse destinations (``t_end_s`` for
    ``--t-end-s``); None (an option left at a None default) passes, NaN never does.
    A list value (``nargs``) must hold only valid numbers.
    """
    for names, ok, what in (
        (positive, lambda v: v > 0, "positive"),
        (non_negative, lambda v: v >= 0, "zero or positive"),
    ):
        for name in names:
            value = getattr(args, name)
            values = value if isinstance(value, list | tuple) else [value]
            if not all(v is None or ok(v) for v in values):
                flag = "--" + name.replace("_", "-")
                raise InputError(None, f"{flag} must be {what}, got {value}")
