"""``sts`` as a process ends through ``cli.end_process``: what a normal exit does is done.

The process entry (``main()`` without arguments) skips only the interpreter's teardown of the
modules: its exit code, a non-daemon thread's work, the ``atexit`` handlers and the last
buffered output must all be there, as with ``sys.exit``. In-process calls with ``argv``
return their code as before.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

from sts_pipeline import cli

ENTRY = textwrap.dedent(
    """
    import atexit, sys, threading, time
    from pathlib import Path
    out = Path(sys.argv[1])
    atexit.register(lambda: print("atexit ran", flush=False))

    def late():
        time.sleep(0.3)
        out.write_text("thread done")

    threading.Thread(target=late).start()
    sys.stdout.write("buffered, unflushed")
    sys.argv = ["sts", *sys.argv[2:]]
    from sts_pipeline.cli import main
    sys.exit(main())
    print("not reached")
    """
)


def _entry(tmp_path: Path, *argv: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", ENTRY, str(tmp_path / "late.txt"), *argv],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip


def test_the_process_entry_ends_as_a_normal_exit(tmp_path: Path) -> None:
    done = _entry(tmp_path)  # no stage: the help, exit code 0
    assert done.returncode == 0, done.stderr
    assert "usage: sts" in done.stdout and "buffered, unflushed" in done.stdout
    assert done.stdout.rstrip().endswith("atexit ran")  # handlers ran, output flushed
    assert (tmp_path / "late.txt").read_text() == "thread done"  # the thread was joined
    assert "not reached" not in done.stdout


def test_a_stage_error_keeps_its_code_and_line(tmp_path: Path) -> None:
    missing = tmp_path / "no_ingest"
    done = _entry(tmp_path, "sagittal", "--ingest-dir", str(missing), "--out", str(tmp_path / "o"))
    assert done.returncode == 2, done.stderr
    assert f"{missing}" in done.stderr and "error" in done.stderr
    assert done.stdout.rstrip().endswith("atexit ran")


def test_in_process_calls_return_their_code() -> None:
    assert cli.main([]) == 0  # the help, printed; this process goes on
