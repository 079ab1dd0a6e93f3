"""Progress lines of long jobs: throttled counts, a heartbeat, a C library's lines timed."""

from __future__ import annotations

import logging
import re
import subprocess
import sys
import time

from sts_pipeline.progress import Progress, heartbeat

log = logging.getLogger("tests.progress")


def test_progress_logs_once_per_interval(caplog):
    caplog.set_level(logging.INFO, logger="tests.progress")
    quiet = Progress(log, "step", 10, every_s=1e9)
    for k in range(10):
        quiet(k)
    assert caplog.messages == []
    loud = Progress(log, "step", 10, every_s=0.0)
    loud(3, "cost 1.5")
    assert re.fullmatch(r"step 3 of 10 \(\d+ s, cost 1\.5\)", caplog.messages[0])


def test_heartbeat_beats_while_the_block_runs_and_stops_after(caplog):
    caplog.set_level(logging.INFO, logger="tests.progress")
    with heartbeat(log, "compiling", every_s=0.02):
        time.sleep(0.2)
    n = len(caplog.messages)
    assert n >= 3 and all(m.startswith("compiling: ") for m in caplog.messages)
    time.sleep(0.1)
    assert len(caplog.messages) == n


def test_timestamped_stdout_stamps_what_c_code_prints():
    code = (
        "import ctypes, os\n"
        "from sts_pipeline.progress import timestamped_stdout\n"
        "libc = ctypes.CDLL(None)\n"
        "os.write(1, b'before\\n')\n"
        "with timestamped_stdout('INFO solver: '):\n"
        "    libc.printf(b'iter 1 cost 2.5\\n')\n"
        "    os.write(1, b'iter 2 cost 1.5\\n')\n"
        "os.write(1, b'after\\n')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "before" and lines[-1] == "after"
    stamped = lines[1:-1]
    assert [line[9:] for line in stamped] == [
        "INFO solver: iter 1 cost 2.5",
        "INFO solver: iter 2 cost 1.5",
    ]
    assert all(re.match(r"\d\d:\d\d:\d\d $", line[:9]) for line in stamped)
