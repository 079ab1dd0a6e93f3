"""Stage-like jobs that no thread of their own process can interrupt, run through the real
``sts whatif`` command line (its ``run`` replaced), for tests/stages/test_guards.py.

    python limit_targets.py <target> <out.parquet> [sts options...]

Each target stages ``<out.parquet>`` (a partial file, as a stage writing its table would)
and then, for about 30 s:

* ``gil``: sleeps inside C with the GIL held (``ctypes.PyDLL``: the call never releases
  it), as Ipopt does inside ``sts moco``;
* ``numba``: spins in a numba-jitted loop (a SIGINT landing there was a SystemError);
* ``memory``: holds 0.6 GB of touched memory, then sleeps with the GIL held.

A finished target commits the file and exits 0: a limit that does not hold shows as a
late exit, a written output, or both.
"""

from __future__ import annotations

import ctypes
import math
import sys
import time
from pathlib import Path

HOLD_S = 30


def _gil_sleep(seconds: int) -> None:
    ctypes.PyDLL(None).sleep(seconds)  # PyDLL: the GIL stays held for the whole call


def _spin(seconds: float) -> float:
    import numba

    @numba.njit(cache=False)
    def spin(n: int) -> float:
        x = 0.0
        for i in range(n):
            x += math.sin(i * 1e-9)
        return x

    spin(10)  # compile first
    start = time.monotonic()
    spin(10_000_000)
    per_call = max(time.monotonic() - start, 1e-4)
    return spin(int(10_000_000 * seconds / per_call))


def hold(target: str) -> None:
    if target == "gil":
        _gil_sleep(HOLD_S)
    elif target == "numba":
        _spin(HOLD_S)
    elif target == "memory":
        import numpy as np

        block = np.ones(75_000_000)  # 0.6 GB, every page written
        _gil_sleep(HOLD_S)
        del block
    else:
        raise SystemExit(f"unknown target {target}")


def main(target: str, out: Path, options: list[str]) -> int:
    from sts_pipeline import cli
    from sts_pipeline.io.files import AtomicGroup
    from sts_pipeline.stages import whatif

    def run(args: object) -> int:
        with AtomicGroup() as group:
            group.path(out).write_text("partial table\n")
            hold(target)
        return 0

    whatif.run = run
    # -q, as the simulate and moco limit tests: the tests count the job's error lines, and
    # a long stage's log now starts with a line of its own (cli.ANNOUNCED_STAGES)
    argv = ["-q", "whatif", *"--sagittal s.parquet --events e.json --model m.json".split()]
    argv += [*"--contact c.json --out".split(), str(out), *options]
    return cli.main(argv)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], Path(sys.argv[2]), sys.argv[3:]))
