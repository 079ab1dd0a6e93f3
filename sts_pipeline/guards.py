"""Guards around one ``sts`` job: it stops when the workflow that started it is gone, and
when it runs longer or grows larger than its limits (the long stages).

Snakemake runs each job as ``bash -c "... sts <stage> ..."``; killing the snakemake process
alone (``kill <pid>``, a lost terminal, an out-of-memory kill) used to leave those jobs
running, writing outputs nobody waits for. The workflow names itself in the environment
(``STS_WORKFLOW_PID=<pid>:<start time>``, set by workflow/rules/common.smk); ``cli.main``
starts ``watch_workflow()``, a daemon thread that checks once a second that this process
still exists. When it is gone the job is interrupted (SIGINT to itself, KeyboardInterrupt:
staged outputs are discarded, nothing partial is left, exit 130, one line); if the main
thread is inside compiled code and does not return within ``grace_s`` the process exits
at once (exit 143; staged temporaries may remain as hidden litter, never read).

The start time (from /proc, Linux) tells a reused pid from the workflow. The token also
names the process space the pid belongs to (``<pid>:<start>:<boot id>/<pid namespace>``):
a job in the same one whose workflow is already gone when it starts (killed in the job's
first second) stops at once, before the stage runs, with the same line and exit 130; a job
in another (another host, a container: a cluster executor) cannot see the workflow and
starts no watch, nor does one with an older two-field token whose pid does not exist.
"""

from __future__ import annotations

import argparse
import codecs
import contextlib
import ctypes
import io
import logging
import os
import select
import shutil
import signal
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from sts_pipeline.settings import Range, add_options, option

WORKFLOW_ENV = "STS_WORKFLOW_PID"
INTERVAL_ENV = "STS_WATCH_INTERVAL_S"  # tests shorten the poll
stopped = threading.Event()  # set when the watch interrupted the job (cli prints no more)


def start_time(pid: int) -> str | None:
    """The start time of process ``pid`` (clock ticks since boot, /proc), or None if it
    does not exist; "" where /proc is not available but the process exists."""
    stat = Path(f"/proc/{pid}/stat")
    try:
        text = stat.read_text()
    except FileNotFoundError:
        return None
    except OSError:
        text = ""
    if text:  # fields 3 (state) and 22; the name (field 2) may hold spaces: split after ')'
        fields = text.rsplit(")", 1)[1].split()
        return None if fields[0] in ("Z", "X") else fields[19]  # a zombie is gone too
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        pass
    return ""


def process_space() -> str:
    """Where a pid means this process: the kernel's boot id and this process's pid
    namespace (Linux /proc), or "" where they cannot be read."""
    try:
        boot = Path("/proc/sys/kernel/random/boot_id").read_text().strip()
        namespace = os.readlink("/proc/self/ns/pid")
    except OSError:
        return ""
    return f"{boot}/{namespace}"


def workflow_token() -> str:
    """What the workflow puts into ``STS_WORKFLOW_PID`` for its jobs:
    ``<pid>:<start>:<process space>``."""
    pid = os.getpid()
    return f"{pid}:{start_time(pid) or ''}:{process_space()}"


class WorkflowGone(KeyboardInterrupt):
    """The workflow that started this job was gone when the job started (cli: exit 130)."""


def _alive(pid: int, started: str) -> bool:
    now = start_time(pid)
    return now is not None and (not started or now == started)


def watch_workflow(stage: str, grace_s: float = 10.0) -> threading.Event | None:
    """Start the watch described above, if ``STS_WORKFLOW_PID`` names a live process.

    Returns the event that ends the watch (set it when the job is over), or None; raises
    ``WorkflowGone`` (after its one line) when the workflow is gone already."""
    token = os.environ.get(WORKFLOW_ENV, "")
    pid_text, _, rest = token.partition(":")
    started, _, space = rest.partition(":")
    if not pid_text.isdigit() or int(pid_text) == os.getpid():
        return None
    pid = int(pid_text)
    if not _alive(pid, started):
        if space and space == process_space():  # ours to see, and gone before we started
            print(_gone_line(stage, pid), file=sys.stderr, flush=True)
            stopped.set()
            raise WorkflowGone
        return None  # not on this host (or an older token): no watch
    interval = float(os.environ.get(INTERVAL_ENV, "1") or 1)
    if threading.current_thread() is threading.main_thread():  # SIGINT may be ignored in jobs
        signal.signal(signal.SIGINT, signal.default_int_handler)

    done = threading.Event()

    def watch() -> None:
        while _alive(pid, started):
            if done.wait(interval):
                return
        if done.is_set():  # the job ended meanwhile
            return
        print(_gone_line(stage, pid), file=sys.stderr, flush=True)
        stopped.set()
        os.kill(os.getpid(), signal.SIGINT)  # a real signal: it ends a blocking wait too
        if not done.wait(grace_s):  # compiled code that does not return: stop at once
            os._exit(143)

    threading.Thread(target=watch, name="sts-workflow-watch", daemon=True).start()
    return done


def _gone_line(stage: str, pid: int) -> str:
    return f"sts {stage}: stopped: the workflow that started this job (pid {pid}) is gone"


# --------------------------------------------------------------------------- job limits
# The long stages (fits, simulations, optimisations) run under a wall-clock and a memory
# limit (docs/cli_errors.md, "Job limits"). A thread of the job cannot enforce them: it does
# not run while a solver holds the GIL (Ipopt in ``sts moco``), and an interruption that
# lands in numba code is a SystemError. So the stage runs in a forked child and this process
# supervises it from outside: beyond a limit the child is terminated (SIGTERM, SIGKILL after
# a grace period), what it staged is removed, and the job exits 2 with one line naming the
# option. 0 switches a limit off; with both off the stage runs here, in this process.
GUARDED_STAGES = ("contact", "simulate", "whatif", "baseline", "moco")
KILL_GRACE_S = 5.0  # between SIGTERM and SIGKILL of a child past its limit


@dataclass(frozen=True, kw_only=True)
class JobLimits:
    """The limits of one long job (config ``limits:``; 0 switches a limit off).

    Attributes
    ----------
    wall_s : wall-clock limit [s] (default: the demo's longest job, baseline, takes minutes)
    memory_gb : resident-memory limit [GB] (a simulation needs < 1 GB; the campaign's
        runaway grid took 5.8 GB)
    """

    wall_s: float = option(
        7200, unit="s", type=float, flag="--max-wall-s", metavar="S", config="limits.",
        range=Range(0, 604800, "wall-clock limit of one job [s]: a week"),
        help="stop the job after this wall-clock time [s]; 0: no limit (default %(default)g)",
    )  # fmt: skip
    memory_gb: float = option(
        8, unit="GB", type=float, flag="--max-memory-gb", metavar="GB", config="limits.",
        range=Range(0, 1024, "resident-memory limit of one job [GB]"),
        help="stop the job when its resident memory exceeds this [GB]; 0: no limit "
        "(default %(default)g)",
    )  # fmt: skip


def add_limit_arguments(parser: argparse.ArgumentParser) -> None:
    """``--max-wall-s`` and ``--max-memory-gb`` (``JobLimits``, config ``limits:``) of a
    long stage."""
    g = parser.add_argument_group("job limits (docs/cli_errors.md, 'Job limits')")
    add_options(g, JobLimits)


class _Terminated(Exception):
    """SIGTERM reached the supervising process."""


def _raise_terminated(signum: int, frame: object) -> None:
    raise _Terminated


def run_limited(stage: str, run: Callable[[], int], *, wall_s: float, memory_gb: float) -> int:
    """Run ``run()`` (the stage, returning its exit code) under the job limits.

    With a limit set (``wall_s`` [s], ``memory_gb`` [GB resident], 0: off) ``run`` runs in a
    forked child whose output goes to this process's stdout and stderr, and this process
    returns the child's exit code; or, past a limit, stops it, removes what it staged, prints
    ``sts <stage>: error: --max-wall-s: stopped after ...`` and returns 2. Interrupted here
    (Ctrl-C, the workflow watch) it stops the child first, then raises KeyboardInterrupt;
    terminated (SIGTERM) it stops the child and returns 143. A child killed by another hand
    (``kill -9``, the kernel's out-of-memory killer) is one line and 128 + the signal.
    Without limits, or without ``os.fork`` (a warning), ``run()`` is called here."""
    if not (wall_s or memory_gb):
        return run()
    if not hasattr(os, "fork"):  # Windows: no child to supervise
        logging.getLogger(__name__).warning(
            "--max-wall-s / --max-memory-gb are not enforced here (no os.fork)"
        )
        return run()
    from sts_pipeline.io.files import discard_staged  # numpy, pandas: not for `sts --help`

    interval = min(0.5, float(os.environ.get(INTERVAL_ENV, "0.5") or 0.5))
    scratch = Path(tempfile.mkdtemp(prefix=f"sts-{stage}-"))
    relays = _Relays()
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: never returns
        _child(run, parent, scratch, relays)
    relays.parent_side(pid)
    started = time.monotonic()
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if main else None
    try:
        while (status := _reap(pid)) is None:
            elapsed = time.monotonic() - started
            reason = _over(pid, elapsed, wall_s, memory_gb)
            if reason is not None:
                _stop(pid, relays, scratch)
                print(f"sts {stage}: error: {reason}", file=sys.stderr, flush=True)
                return 2
            to_limit = wall_s - elapsed + 0.01 if wall_s else interval  # stop at the limit
            relays.copy(wait_s=min(interval, max(to_limit, 0.01)))
        relays.copy(wait_s=0.0)  # what the child wrote last
        code = os.waitstatus_to_exitcode(status)
        if code < 0:  # killed by a signal nobody here sent
            written = discard_staged(scratch / STAGED_LOG, pid)
            what = "its complete outputs are in place" if written else "nothing was written"
            print(f"sts {stage}: stopped: the stage's process was killed by "
                  f"{signal.Signals(-code).name}; {what}", file=sys.stderr, flush=True)  # fmt: skip
            return 128 - code
        return code
    except _Terminated:
        _stop(pid, relays, scratch)
        print(f"sts {stage}: terminated", file=sys.stderr, flush=True)
        return 143
    except BaseException:  # KeyboardInterrupt (the watch, Ctrl-C) or a fault here
        _stop(pid, relays, scratch)
        raise
    finally:
        if main:
            signal.signal(signal.SIGTERM, previous)
        relays.close()
        shutil.rmtree(scratch, ignore_errors=True)


STAGED_LOG = "staged"  # in the child's scratch folder: the targets it staged


def _child(run: Callable[[], int], parent: int, scratch: Path, relays: _Relays) -> None:
    """The forked child: run the stage and exit with its code (never returns)."""
    code = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the supervisor answers Ctrl-C
        signal.signal(signal.SIGTERM, signal.SIG_DFL)  # ends it wherever it is
        _die_with(parent)
        from sts_pipeline.io.files import STAGING_LOG_ENV  # numpy, pandas: not for `sts --help`

        tempfile.tempdir = str(scratch)  # a solver's temporary folders go with the job
        os.environ["TMPDIR"] = str(scratch)
        os.environ[STAGING_LOG_ENV] = str(scratch / STAGED_LOG)
        relays.child_side()
        _line_buffered_c_stdout()
        code = run()
    except BaseException:  # run() reports its own errors; this is a fault of the fork
        traceback.print_exc()
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(code)


def _line_buffered_c_stdout() -> None:
    """Make C's stdout line-buffered (glibc): a solver's progress lines (Ipopt's iterations)
    reach a log or a pipe as they are printed, not in 4 kB blocks that a stopped child
    never flushes."""
    with contextlib.suppress(OSError, AttributeError, ValueError):
        libc = ctypes.CDLL(None)
        libc.setvbuf(ctypes.c_void_p.in_dll(libc, "stdout"), None, 1, 0)  # 1: _IOLBF


def _die_with(parent: int) -> None:
    """Have the kernel kill this process when ``parent`` dies (Linux ``PR_SET_PDEATHSIG``),
    so a supervisor killed by SIGKILL leaves no stage running; exit if it is gone already."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
    if os.getppid() != parent:
        os._exit(143)


def _reap(pid: int) -> int | None:
    """The wait status of child ``pid`` if it has ended (reaped now), else None; 0 if it
    was reaped before."""
    try:
        done, status = os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:
        return 0
    return status if done else None


def _over(pid: int, elapsed_s: float, wall_s: float, memory_gb: float) -> str | None:
    """Why child ``pid`` is past a limit after ``elapsed_s``, or None."""
    if wall_s and elapsed_s > wall_s:
        return (
            f"--max-wall-s: stopped after {elapsed_s:.1f} s, more than the limit of "
            f"{wall_s:g} s (raise it: --max-wall-s or config limits.wall_s)"
        )
    used = resident_bytes(pid) / 1e9
    if memory_gb and used > memory_gb:
        return (
            f"--max-memory-gb: stopped at {used:.2f} GB resident, more than the limit of "
            f"{memory_gb:g} GB (raise it: --max-memory-gb or config limits.memory_gb)"
        )
    return None


def resident_bytes(pid: int) -> int:
    """Resident memory of process ``pid`` now [bytes] (/proc, else psutil if installed;
    0 when neither can tell)."""
    try:
        pages = int(Path(f"/proc/{pid}/statm").read_text().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        pass
    try:
        import psutil
    except ImportError:
        return 0
    try:
        return int(psutil.Process(pid).memory_info().rss)
    except psutil.Error:
        return 0


def _stop(pid: int, relays: _Relays, scratch: Path) -> None:
    """Terminate child ``pid`` (SIGTERM, then SIGKILL after ``KILL_GRACE_S``), reap it and
    remove what it staged."""
    from sts_pipeline.io.files import discard_staged  # numpy, pandas: not for `sts --help`

    for sig, wait_s in ((signal.SIGTERM, KILL_GRACE_S), (signal.SIGKILL, 60.0)):
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, sig)
        end = time.monotonic() + wait_s
        while time.monotonic() < end:
            if _reap(pid) is not None:
                relays.copy(wait_s=0.0)
                discard_staged(scratch / STAGED_LOG, pid)
                return
            relays.copy(wait_s=0.05)


class _Relays:
    """Pipes for the standard streams the child cannot write as file descriptors (replaced
    by in-memory objects: a test's capture, a notebook): the child writes to the pipe, the
    parent copies into its own stream. Streams that are real files the child shares as is."""

    def __init__(self) -> None:
        self.pipes: dict[str, tuple[int, int]] = {}
        for name in ("stdout", "stderr"):
            try:
                getattr(sys, name).fileno()
            except (AttributeError, OSError, ValueError):
                self.pipes[name] = os.pipe()
        self.open: dict[int, tuple[str, codecs.IncrementalDecoder]] = {}
        self.pidfd: int | None = None

    def child_side(self) -> None:
        for name, (read, write) in self.pipes.items():
            os.close(read)
            old = getattr(sys, name)
            new = io.TextIOWrapper(io.FileIO(write, "w"), encoding="utf-8", line_buffering=True)
            setattr(sys, name, new)
            for handler in logging.getLogger().handlers:  # logging.basicConfig's handler
                if isinstance(handler, logging.StreamHandler) and handler.stream is old:
                    handler.setStream(new)

    def parent_side(self, pid: int) -> None:
        for name, (read, write) in self.pipes.items():
            os.close(write)
            self.open[read] = (name, codecs.getincrementaldecoder("utf-8")("replace"))
        self.pidfd = _pidfd(pid)

    def copy(self, *, wait_s: float) -> None:
        """Copy what the child wrote, waiting up to ``wait_s`` for it or for the child to end
        (where the system can wait on a process; else up to 0.05 s)."""
        waits = [*self.open, *([] if self.pidfd is None else [self.pidfd])]
        if self.pidfd is None:
            wait_s = min(wait_s, 0.05)
        if not waits:
            time.sleep(wait_s)
            return
        ready, _, _ = select.select(waits, [], [], wait_s)
        for fd in ready:
            if fd in self.open:
                self._copy(fd)
        if wait_s == 0.0:  # the child is gone: drain the pipes
            for fd in list(self.open):
                while fd in self.open and select.select([fd], [], [], 0)[0]:
                    self._copy(fd)

    def _copy(self, fd: int) -> None:
        name, decoder = self.open[fd]
        data = os.read(fd, 65536)
        stream = getattr(sys, name)
        stream.write(decoder.decode(data, final=not data))
        stream.flush()
        if not data:
            os.close(fd)
            del self.open[fd]

    def close(self) -> None:
        for fd in [*self.open, *([] if self.pidfd is None else [self.pidfd])]:
            os.close(fd)
        self.open.clear()
        self.pidfd = None


def _pidfd(pid: int) -> int | None:
    """A file descriptor that is readable once process ``pid`` has ended (Linux >= 5.3), or
    None where there is none."""
    try:
        return os.pidfd_open(pid)
    except (AttributeError, OSError):
        return None
