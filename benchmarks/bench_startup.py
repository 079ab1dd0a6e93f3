"""What a job costs besides its work: process walls of two checkouts side by side (issue 30).

Times fresh processes, interleaved (A, B, bare, A, B, bare, ...; medians), of:

* the bare ``python -c "import numpy, pandas, scipy.linalg"``;
* ``import sts_pipeline.cli`` and ``sts simulate --help``;
* one ``sts simulate`` job (approach one, posture inertia, the analytic controller) on a
  results tree's trial, with the checkout's numba cache warm;
* the same job with an empty numba cache (``NUMBA_CACHE_DIR`` a new folder: numba
  compiles what the job calls; ``--cold-repeats`` runs, default 1);
* with ``--predict-template``: one ``sts predict --controller qp`` process.

Each checkout runs with ``PYTHONPATH=<checkout>`` (the venv's packages are shared). Prints
the medians, the ratios to the bare import and B / A, and the acceptance targets of issue
30 (warm simulate <= 2x the bare import, empty cache <= 10x), plus the load average. Usage:

    python benchmarks/bench_startup.py --a /path/to/main --b . --results results/ci \\
        [--subject ci --trial trial02] [--repeats 5] [--cold-repeats 1] [--predict-template T]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BARE = [sys.executable, "-c", "import numpy, pandas, scipy.linalg"]
STS = [sys.executable, "-c", "import sys; from sts_pipeline.cli import main; sys.exit(main())"]


def simulate_argv(results: Path, subject: str, trial: str, out: Path) -> list[str]:
    """The workflow's analytic simulate job on ``results`` (config/ci.yaml options)."""
    r = results
    return [
        *STS, "simulate", "--sagittal", f"{r}/sagittal/{subject}/{trial}.parquet",
        "--events", f"{r}/sagittal/{subject}/{trial}.events.json",
        "--model", f"{r}/model/{subject}.json", "--contact", f"{r}/contact/{subject}/gaussian.json",
        "--invdyn", f"{r}/invdyn/{subject}/{trial}.parquet", "--approach", "one",
        "--posture", "inertia", "--controller", "analytic", "--t-end-s", "7.0",
        "--lowpass-hz", "3.5", "--record-failure", "--out", str(out),
    ]  # fmt: skip


def timed(argv: list[str], env: dict[str, str], cwd: Path) -> float:
    """Wall time of one process [s]; it must succeed."""
    start = time.perf_counter()
    done = subprocess.run(argv, env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(argv[3:6])} failed:\n{done.stderr[-2000:]}")
    return wall


def env_for(checkout: Path, **extra: str) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(checkout.resolve()), **extra}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--a", type=Path, required=True, help="checkout A (e.g. main)")
    parser.add_argument("--b", type=Path, required=True, help="checkout B (e.g. this branch)")
    parser.add_argument("--results", type=Path, required=True, help="a results tree")
    parser.add_argument("--subject", default="ci")
    parser.add_argument("--trial", default="trial02")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--cold-repeats", type=int, default=1)
    parser.add_argument("--predict-template", type=Path, default=None)
    args = parser.parse_args(argv)
    results = args.results.resolve()
    tmp = Path(tempfile.mkdtemp(prefix="bench_startup_"))
    sim = simulate_argv(results, args.subject, args.trial, tmp / "sim.parquet")
    cases = {
        "import sts_pipeline.cli": [sys.executable, "-c", "import sts_pipeline.cli"],
        "sts simulate --help": [*STS, "simulate", "--help"],
        "sts simulate (warm numba cache)": sim,
    }
    if args.predict_template is not None:
        cases["sts predict --controller qp"] = [
            *STS, "predict", "--template", str(args.predict_template.resolve()),
            "--height-m", "1.70", "--mass-kg", "65", "--chair-height-m", "0.45",
            "--controller", "qp", "--out", str(tmp / "pred.parquet"),
        ]  # fmt: skip
    checkouts = {"A": args.a, "B": args.b}
    for name in ("A", "B"):  # warm each checkout's numba cache (and the file cache)
        timed(sim, env_for(checkouts[name]), tmp)
    walls: dict[tuple[str, str], list[float]] = {}
    bare: list[float] = []
    for _ in range(args.repeats):
        for case, cmd in cases.items():
            for name, checkout in checkouts.items():
                walls.setdefault((case, name), []).append(timed(cmd, env_for(checkout), tmp))
        bare.append(timed(BARE, dict(os.environ), tmp))
    for _ in range(args.cold_repeats):
        for name, checkout in checkouts.items():
            cache = tempfile.mkdtemp(prefix="numba_", dir=tmp)
            wall = timed(sim, env_for(checkout, NUMBA_CACHE_DIR=cache), tmp)
            walls.setdefault(("sts simulate (empty numba cache)", name), []).append(wall)
    b0 = statistics.median(bare)
    load = os.getloadavg()
    print(f"load average {load[0]:.1f} {load[1]:.1f}; A = {args.a}, B = {args.b}; "
          f"medians of {args.repeats} (empty cache: {args.cold_repeats})")  # fmt: skip
    print(f"{'bare import numpy, pandas, scipy.linalg':42s} {b0:6.2f} s")
    print(f"{'':42s} {'A [s]':>7} {'B [s]':>7} {'A/bare':>7} {'B/bare':>7} {'B/A':>6}")
    for case in dict.fromkeys(c for c, _ in walls):
        a, b = (statistics.median(walls[(case, n)]) for n in ("A", "B"))
        print(f"{case:42s} {a:7.2f} {b:7.2f} {a / b0:7.2f} {b / b0:7.2f} {b / a:6.2f}")
    warm = statistics.median(walls[("sts simulate (warm numba cache)", "B")]) / b0
    cold = statistics.median(walls[("sts simulate (empty numba cache)", "B")]) / b0
    print(f"target: warm simulate <= 2x bare: B {warm:.1f}x {'met' if warm <= 2 else 'NOT met'}")
    print(f"target: empty-cache simulate <= 10x bare: B {cold:.1f}x "
          f"{'met' if cold <= 10 else 'NOT met'}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
