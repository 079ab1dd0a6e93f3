"""The numpy splines (sts_pipeline.splines) against scipy.interpolate: import and call cost.

Side by side in one run: (1) fresh processes importing, after the bare
``numpy, pandas, scipy.linalg``, either ``scipy.interpolate`` or ``sts_pipeline.splines``
(medians, interleaved); (2) in one process, what a differentiating job does per trial: the
quintic spline of 4 link angles and its first two derivatives at the samples, both ways
(``signal.quintic_derivatives`` per column and ``joint_samples`` on the 4 columns), and a
quintic reference (PPoly) evaluated with its two derivatives on a 1 kHz grid. It also
checks that both give the same doubles. Usage:

    python benchmarks/bench_splines.py [--samples 700] [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

import numpy as np

BARE = "import numpy, pandas, scipy.linalg"


def fresh_import(module: str) -> float:
    """Seconds to import ``module`` in a fresh process after the bare import."""
    code = (
        f"{BARE}; import time; t = time.perf_counter(); import {module}; "
        "print(time.perf_counter() - t)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout)


def best(fn, repeats: int) -> float:
    """Median seconds of ``repeats`` calls."""
    walls = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t)
    return statistics.median(walls)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=700, help="samples per trial (100 Hz)")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)

    walls: dict[str, list[float]] = {"scipy.interpolate": [], "sts_pipeline.splines": []}
    for _ in range(args.repeats):
        for module in walls:
            walls[module].append(fresh_import(module))
    for module, w in walls.items():
        print(f"import {module:<22} {statistics.median(w) * 1e3:7.1f} ms (after `{BARE}`)")

    import scipy.interpolate as si

    from sts_pipeline import splines

    rng = np.random.default_rng(0)
    t = np.arange(args.samples) / 100.0
    phi = rng.standard_normal((args.samples, 4)).cumsum(axis=0) * 0.01

    def per_column(make):
        out = []
        for i in range(4):
            spl = make(t, phi[:, i], k=5)
            out += [spl.derivative(1)(t), spl.derivative(2)(t)]
        return out

    def all_columns(make):
        spl = make(t, phi, k=5)
        return [spl(t, 1), spl(t, 2)]

    grid = np.linspace(t[0], t[-1], 7 * args.samples)
    c = rng.standard_normal((6, args.samples - 1, 9))

    def reference(cls, **kw):
        pp = cls(c, t, **kw)
        return [pp(grid), pp(grid, 1), pp(grid, 2)]

    cases = {
        "quintic_derivatives, 4 columns": (
            lambda: per_column(si.make_interp_spline),
            lambda: per_column(splines.make_interp_spline),
        ),
        "joint_samples, (n, 4)": (
            lambda: all_columns(si.make_interp_spline),
            lambda: all_columns(splines.make_interp_spline),
        ),
        "PPoly (6, n-1, 9) on a 7n grid, nu 0-2": (
            lambda: reference(si.PPoly, extrapolate=True),
            lambda: reference(splines.PPoly),
        ),
    }
    print(f"\n{args.samples} samples; medians of {args.repeats} calls")
    print(f"{'case':<40} {'scipy':>9} {'numpy':>9} {'numpy/scipy':>12}  same doubles")
    for name, (a, b) in cases.items():
        same = all(np.array_equal(x, y) for x, y in zip(a(), b(), strict=True))
        ta, tb = best(a, args.repeats), best(b, args.repeats)
        print(f"{name:<40} {ta * 1e3:7.2f}ms {tb * 1e3:7.2f}ms {tb / ta:12.2f}  {same}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
