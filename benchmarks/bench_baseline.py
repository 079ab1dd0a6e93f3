"""Benchmark of ``sts baseline`` on one trial: wall / CPU time and evaluations per iteration.

Usage::

    .venv/bin/python benchmarks/bench_baseline.py [--sagittal S.parquet --model M.json
        --contact gaussian.json] [--max-iterations 8] [--init thesis|measured]

Without paths it uses the first trial found under results/ (demo cohort, then the CI
cohort) and falls back to the synthetic trial of tests/baseline_factory.py. Prints, per
degree-elevation round, the degree, number of free variables, scipy iterations,
objective evaluations (nfev), trajectory evaluations (inverse-dynamics batches),
wall time and cost; then totals, and the cost of one objective / gradient
evaluation with the "chain" and the full finite-difference ("fd") gradients.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from sts_pipeline.baseline.cost import BaselineCost, trapezoid_weights
from sts_pipeline.baseline.problem import build_problem
from sts_pipeline.baseline.run import run_baseline, trial_reference
from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.baseline.solver import _RoundObjective
from sts_pipeline.io.trial import read_trial
from sts_pipeline.kinematics.windows import chair_force_of

ROOT = Path(__file__).resolve().parents[1]


def _find_trial() -> tuple[Path, Path, Path | None] | None:
    for cohort in ("", "ci/"):
        for sag in sorted((ROOT / "results" / cohort / "sagittal").glob("*/*.parquet")):
            subject = sag.parent.name
            model = ROOT / "results" / cohort / "model" / f"{subject}.json"
            contact = ROOT / "results" / cohort / "contact" / subject / "gaussian.json"
            if model.is_file():
                return sag, model, contact if contact.is_file() else None
    return None


def _load(args):
    from sts_pipeline.io.model_files import read_gaussian_contact, read_model

    paths = (args.sagittal, args.model, args.contact) if args.sagittal else _find_trial()
    if paths is None:
        sys.path.insert(0, str(ROOT / "tests"))
        from baseline_factory import synthetic_trial

        print("trial: synthetic (tests/baseline_factory.py)")
        return synthetic_trial()
    sag, model_path, contact_path = paths
    print(f"trial: {sag}")
    model = read_model(model_path)
    contact = read_gaussian_contact(contact_path) if contact_path else None
    return (
        model,
        trial_reference(read_trial(Path(sag)), chair_force=chair_force_of(contact)),
        contact,
    )


def _time(fn, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sagittal", type=Path)
    ap.add_argument("--model", type=Path)
    ap.add_argument("--contact", type=Path)
    ap.add_argument("--max-iterations", type=int, default=8)
    ap.add_argument("--init", choices=["thesis", "measured"], default="thesis")
    args = ap.parse_args()
    model, ref, contact = _load(args)
    settings = BaselineSettings(max_iterations=args.max_iterations, init=args.init)

    res = run_baseline(model=model, reference=ref, contact=contact, settings=settings)
    opt = res.optimisation
    print(f"chair force: {'on' if contact is not None else 'off'}; init: {args.init}")
    print(f"{'it':>3} {'degree':>6} {'vars':>5} {'nit':>5} {'nfev':>6} {'traj':>7} "
          f"{'wall_s':>8} {'cost':>12}  message")  # fmt: skip
    for r in opt.iterations:
        print(f"{r.iteration:>3} {r.degrees[0]:>6} {r.n_variables:>5} {r.nit:>5} {r.nfev:>6} "
              f"{r.n_trajectory_evals:>7} {r.wall_time_s:>8.2f} {r.cost_end:>12.6g}  "
              f"{r.message}")  # fmt: skip
    print(f"total: {len(opt.iterations)} rounds, nit {opt.nit}, nfev {opt.nfev}, "
          f"trajectory evaluations {opt.n_trajectory_evals}, wall {opt.wall_time_s:.2f} s, "
          f"CPU {opt.cpu_time_s:.2f} s")  # fmt: skip
    print(f"cost: {opt.cost_history[0]:.6g} -> {opt.cost:.6g} "
          f"({100 * (1 - opt.cost / opt.cost_history[0]):.1f} % lower); {opt.message}")  # fmt: skip
    err = res.extra["control_err_rms"]
    print("RMS distance of the optimum from the measured controls: "
          + ", ".join(f"{k} {v:.4g}" for k, v in err.items()))  # fmt: skip

    # one evaluation at the final degree
    prob = opt.problem
    cost = BaselineCost(
        model=model,
        contact=contact,
        phi1=res.phi1_rad,
        weights=trapezoid_weights(prob.grid_s),
    )
    theta = prob.theta()
    rng = np.random.default_rng(0)
    for mode in ("chain", "fd"):
        rnd = _RoundObjective(
            prob=prob,
            objective=cost,
            constant_cost=0.0,
            scale=1.0,
            settings=replace(settings, gradient=mode),
            l_max=float(model.l[1] + model.l[2]),
            counter={"traj": 0},
        )
        tf = _time(lambda r=rnd: r._value(theta + rng.normal(scale=1e-7, size=theta.size)), 20)
        tg = _time(
            lambda r=rnd: r._value_and_grad(theta + rng.normal(scale=1e-7, size=theta.size)), 10
        )
        print(f"{mode:>5}: {theta.size} variables, cost {1e3 * tf:.2f} ms, "
              f"cost + gradient {1e3 * tg:.2f} ms")  # fmt: skip
    prob0, _, _ = build_problem(model=model, reference=ref, settings=settings)
    print(f"grid: {prob0.grid_s.size} samples over the motion ({settings.grid_hz:g} Hz)")


if __name__ == "__main__":
    main()
