"""What planning the workflow costs: ``snakemake -n`` walls of two checkouts side by side.

Times fresh ``snakemake -n --forceall --configfile <config>`` processes, interleaved
(A, B, A, B, ...; medians), each in its own checkout with ``PYTHONPATH=<checkout>`` (the
venv's packages are shared), and prints the medians and B / A. Issue 27: the rules' flags
come from the settings classes' declarations, so ``common.smk`` imports the modules that
declare them; those (``control.settings``, ``baseline.settings``, ``dynamics.settings``,
``signal``, ``verdict``) load numpy and the standard library only, not numba, scipy or
pandas (measured against the parent of the options merge: 2.29 s against 2.24 s, 1.02x).
Usage:

    python benchmarks/dryrun_time.py --a /path/to/main --b . [--config config/ci.yaml]
        [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import time
from pathlib import Path


def wall(checkout: Path, config: str) -> float:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    argv = [shutil.which("snakemake") or "snakemake", "-n", "--forceall", "--configfile", config]
    t0 = time.perf_counter()
    subprocess.run(argv, cwd=checkout, env=env, check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--a", type=Path, required=True, help="reference checkout")
    parser.add_argument("--b", type=Path, required=True, help="checkout to compare")
    parser.add_argument("--config", default="config/ci.yaml")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    times: dict[str, list[float]] = {"a": [], "b": []}
    for _ in range(args.repeats):
        for key in ("a", "b"):
            times[key].append(wall(getattr(args, key).resolve(), args.config))
    a, b = (statistics.median(times[k]) for k in ("a", "b"))
    print(f"snakemake -n --forceall --configfile {args.config}, {args.repeats} runs each")
    print(f"A {args.a}: median {a:.2f} s ({', '.join(f'{t:.2f}' for t in times['a'])})")
    print(f"B {args.b}: median {b:.2f} s ({', '.join(f'{t:.2f}' for t in times['b'])})")
    print(f"B / A = {b / a:.2f}; load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
