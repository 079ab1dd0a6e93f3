"""What numba compiles for one ``sts`` command on an empty cache, and for how long (issue 30).

Runs ``sts <argv>`` in this process with ``NUMBA_CACHE_DIR`` a new folder and records
numba's ``numba:compile`` events (one per dispatcher or overload signature compiled, nested
when one is compiled while typing another) and ``numba:llvm_lock`` (the time inside LLVM:
optimisation passes and machine code). Prints one line per compile, indented by nesting
(with ``--signatures``, its argument types), with its inclusive and own CPU time [s]
(``time.process_time``: the machine is shared) and the LLVM part of its own time, then
the totals. Usage (the analytic simulate job of benchmarks/bench_startup.py):

    python benchmarks/numba_compiles.py [--min-s 0.05] [--signatures] -- simulate ... --out X

Give ``--max-wall-s 0 --max-memory-gb 0`` to the stage so that it runs in this process
(with limits it runs in a forked child, whose compiles are not seen here).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--min-s", type=float, default=0.05, help="shortest compile listed")
    parser.add_argument("--signatures", action="store_true", help="each compile's argument types")
    parser.add_argument("sts_argv", nargs=argparse.REMAINDER, help="-- then the sts command")
    args = parser.parse_args(argv)
    sts_argv = args.sts_argv[1:] if args.sts_argv[:1] == ["--"] else args.sts_argv
    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="numba_compiles_")
    from numba.core import event

    start = time.process_time()
    llvm = [0.0]
    stack: list[list] = []  # [name, start, children's time, llvm at start, children's llvm]
    rows: list[tuple[int, str, float, float, float]] = []

    class Llvm(event.Listener):
        def on_start(self, ev) -> None:
            self.t = time.process_time()

        def on_end(self, ev) -> None:
            llvm[0] += time.process_time() - self.t

    class Compile(event.Listener):
        def on_start(self, ev) -> None:
            f = ev.data["dispatcher"].py_func
            name = f"{f.__module__.rsplit('.', 1)[-1]}.{f.__qualname__}"
            if args.signatures:
                name += f"{tuple(ev.data['args'])}"[:160]
            stack.append([name, time.process_time(), 0.0, llvm[0], 0.0])

        def on_end(self, ev) -> None:
            name, t0, children, l0, l_children = stack.pop()
            incl, incl_llvm = time.process_time() - t0, llvm[0] - l0
            if stack:
                stack[-1][2] += incl
                stack[-1][4] += incl_llvm
            rows.append((len(stack), name, incl, incl - children, incl_llvm - l_children))

    event.register("numba:llvm_lock", Llvm())
    event.register("numba:compile", Compile())
    from sts_pipeline.cli import main as sts_main

    code = sts_main(sts_argv)
    total = time.process_time() - start
    print(f"{'compile (nested by indent)':58s} {'incl':>6} {'own':>6} {'LLVM':>6}")
    for depth, name, incl, own, own_llvm in rows:
        if incl >= args.min_s or depth == 0:
            print(f"{'  ' * depth + name:58s} {incl:6.2f} {own:6.2f} {own_llvm:6.2f}")
    top = sum(r[2] for r in rows if r[0] == 0)
    print(f"{len(rows)} compiles, {top:.2f} s CPU (LLVM {llvm[0]:.2f} s) of the process's "
          f"{total:.2f} s after numba's import; sts exit {code}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
