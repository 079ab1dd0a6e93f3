"""Benchmark of ``sts simulate``'s core (prints figures; not a timed test).

    .venv/bin/python benchmarks/bench_simulate.py [--repeats 20] [--scipy-repeats 7]
        [--batch 1000] [--no-qp | --qp-only] [--sagittal S --model M --contact C
        --lowpass-hz 3.5]

On the exact-model demo trial (``demo_trial`` of ``tests/control_factory.py``,
7 s, thesis tolerances rtol 1e-5 / atol 1e-9, 1 ms output):

1. fast path (numba Dormand-Prince), approach one, inertia posture inverse:
   median wall time over ``--repeats`` runs after a warm-up (the thesis's
   target: <= 10 ms) and the maximum difference to the scipy path [rad];
2. the plain scipy path (``solve_ivp``-equivalent RK45 with the controller,
   the chair force and the forward dynamics in every call): median integration
   wall time over ``--scipy-repeats`` runs, per right-hand-side call, and a
   breakdown of one right-hand-side call into its parts (best of 3 x 2000 calls
   at one state of the run);
3. every approach (one, two) x posture inverse (none, inertia, moore_penrose,
   general), both paths;
4. (alone with ``--qp-only``) the workflow's three QP runs (no bounds; knee at 15 % of
   Schultz et al.'s strength with the foot kept on the floor; knee angle >= 0) and a
   balance-constrained one (COP inside the foot, knee >= 0) at 1 kHz zero-order hold with
   both QP backends side by side (cvxpy definition vs closed-form KKT + Clarabel's own
   API, both on the numba hold intervals), and the plain run as it was (cvxpy + scipy hold
   intervals): whole-run wall and CPU time (``simulate_trial``), per-step solve time
   (median, p99, max), the trajectories' maximum difference, and a closing table of the
   two backends with the wall and CPU ratios;
5. a batch of ``--batch`` fast-path simulations with gains perturbed by up to
   +-20 % (log-uniform), the wall time of the batch and per run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import timeit
from pathlib import Path

import numpy as np

from sts_pipeline.control import fast
from sts_pipeline.control.integrate import integrate_zoh
from sts_pipeline.control.osc import AnalyticController
from sts_pipeline.control.settings import (
    IntegratorSettings,
    OscSettings,
    QpSettings,
    SimulationSettings,
)
from sts_pipeline.control.simulate import plant_accelerations, simulate_trial, trial_reference
from sts_pipeline.errors import SimulationError

# the exact-model demo trial is a test fixture (tests/control_factory.py)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from control_factory import DemoTrial, demo_trial  # noqa: E402


def _osc(demo, approach, posture, **kw):
    return OscSettings.thesis_defaults(
        approach=approach, posture=posture, phi1_des_rad=float(demo.q[-1, 0]), **kw
    )


def _sim(demo, osc, **kw):
    return simulate_trial(
        model=demo.model, contact=demo.contact, time_s=demo.time_s, q=demo.q, dq=demo.dq,
        ddq=demo.ddq, settings=SimulationSettings(osc=osc, t_end_s=7.0, **kw),
    )  # fmt: skip


def _trial_from_files(args):
    """A recorded trial (sagittal, model, contact files) in the DemoTrial shape."""
    import pandas as pd

    from sts_pipeline.io.model_files import read_gaussian_contact, read_model
    from sts_pipeline.signal import smooth_trial

    sag = pd.read_parquet(args.sagittal)
    t = sag["time_s"].to_numpy(float)
    q = sag[[f"phi{i}_rad" for i in range(1, 5)]].to_numpy(float)
    q, dq, ddq, _ = smooth_trial(t, q, {}, cutoff_hz=args.lowpass_hz)
    return DemoTrial(model=read_model(args.model),
                     contact=read_gaussian_contact(args.contact), time_s=t - t[0], q=q,
                     dq=dq, ddq=ddq)  # fmt: skip


def _best_us(f, number=2000, repeat=3) -> float:
    f()
    return 1e6 * min(timeit.repeat(f, number=number, repeat=repeat)) / number


def _rhs_breakdown(ctl, run) -> None:
    """Time one scipy-path right-hand-side call and its parts at a mid-run state."""
    from sts_pipeline.control import osc as o

    k = len(run.t) // 2
    t, q, dq = float(run.t[k] - run.t[0]), run.q[k].copy(), run.dq[k].copy()
    A, b, g, Jb, Jt, Jd, x = ctl._dynamics(q, dq)
    A_inv = o._mass_matrix_inverse(A)
    xd, dxd, ddxd = ctl.reference.task(t)
    s = ctl.settings
    parts = {
        "whole call (closed_loop_accelerations)": lambda: ctl.closed_loop_accelerations(t, q, dq),
        "model kernels (A, b, g, J_b, J_t, dJ_t dq, head pose)": lambda: ctl._dynamics(q, dq),
        "chair force (contact law, once)": lambda: ctl._chair_force(q, dq),
        "task reference (x, dx, ddx des)": lambda: ctl.reference.task(t),
        "A^-1": lambda: o._mass_matrix_inverse(A),
        "osc_accelerations (eq. 4.19-4.31)": lambda: o.osc_accelerations(
            A=A, Jt=Jt, Jt_dot_dq=Jd, x=x, x_des=xd, dx_des=dxd, ddx_des=ddxd, dq=dq,
            phi1=q[0], settings=s, A_inv=A_inv),
        "  of which task pseudo-inverse (eq. 4.28)": lambda: o.task_pseudo_inverse(
            Jt, A, s, A_inv=A_inv),
        "  of which null-space projector (eq. 4.17)": lambda: o.null_space_projector(Jt),
        "  (scipy.linalg.null_space N N^T, for comparison)": lambda: _svd_projector(Jt),
    }  # fmt: skip
    for name, f in parts.items():
        print(f"    {name:52s} {_best_us(f):7.2f} us")


def _svd_projector(J):
    import scipy.linalg

    N = scipy.linalg.null_space(J)
    return N @ N.T


def _qp_run(demo, osc, backend, fast_hold, **qp):
    """One QP run: (result, whole simulate_trial wall [s], its CPU time [s])."""
    wall, cpu = time.perf_counter(), time.process_time()
    r = _sim(demo, osc, controller="qp", fast=fast_hold,
             qp=QpSettings(control_rate_hz=1000.0, backend=backend, **qp))  # fmt: skip
    return r, time.perf_counter() - wall, time.process_time() - cpu


def _qp_line(name, run):
    r, wall, cpu = run
    st = r.qp_stats
    solve, step = st["solve_time_per_step_s"], st["step_time_per_step_s"]
    ms = {k: 1e3 * v for k, v in solve.items()}
    ms_step = {k: 1e3 * v for k, v in step.items()}
    return (
        f"    {name:34s} whole run wall {wall:7.2f} s cpu {cpu:7.2f} s (core {r.wall_time_s:.2f}"
        f" s) | solve/step median {ms['median']:.4f} p99 {ms['p99']:.3f} max {ms['max']:.2f} ms"
        f" | whole step median {ms_step['median']:.3f} p99 {ms_step['p99']:.3f} ms | "
        f"{st['n_steps']} steps, {st['n_closed_form']} closed form, {st['n_level1']} level 1, "
        f"{st['n_torque_bound_active']} at a torque bound, {st['n_cop_bound_active']} at a COP "
        f"bound, max {st['max_iterations']} it."
    )


def _qp_runs(demo) -> dict:
    """The workflow's three QP runs and a balance-constrained one (COP 1 mm inside the
    verdict's foot: heel 5 cm behind the ankle, toes 5 cm ahead of the toe joint)."""
    from sts_pipeline.dynamics.ground import foot_support

    inf = float("inf")
    free = (-inf, inf)
    foot = ((float(demo.q[:, 0].min()) - 0.035, float(demo.q[:, 0].max()) + 0.035),)
    heel, toe = foot_support(demo.model, float(demo.q[0, 0]), heel_behind_ankle_m=0.05,
                             toes_ahead_m=0.05)  # fmt: skip
    return {
        "qp (no bounds)": {},
        "qpweak (knee 15 %)": {"torque_limits_Nm_per_side": (126.0, 24.0, inf),
                               "angle_limits_rad": foot + (free,) * 3},
        "qplimit (knee >= 0)": {"angle_limits_rad": (free, free, (0.0, inf), free)},
        "qpcop (COP in the foot, knee >= 0)": {
            "angle_limits_rad": foot + (free, (0.0, inf), free),
            "cop_limits_m": (heel + 1e-3, toe - 1e-3)},
    }  # fmt: skip


def _qp_section(demo, osc, analytic, ctl, integ, t_end) -> None:
    """Section 4: the QP runs, cvxpy definition vs the fast backend, side by side."""
    print(f"[4] QP at 1 kHz zero-order hold, approach one, inertia, {t_end:.2f} s; per-step "
          "solve time = the QP levels of one step, whole step = with the model terms; whole "
          "run = simulate_trial (wall and CPU of this process)")  # fmt: skip
    before = _qp_run(demo, osc, "cvxpy", False)
    print(_qp_line("qp: cvxpy + scipy hold (was)", before))
    table = []
    for name, kw in _qp_runs(demo).items():
        try:
            ref = _qp_run(demo, osc, "cvxpy", True, **kw)
            fast_run = _qp_run(demo, osc, "clarabel", True, **kw)
        except SimulationError as exc:
            print(f"  {name}: failed: {exc}")
            continue
        print(f"  {name}")
        print(_qp_line("cvxpy + numba hold", ref))
        print(_qp_line("clarabel + numba hold (default)", fast_run))
        print(f"    max |q_clarabel - q_cvxpy| = {np.abs(fast_run[0].q - ref[0].q).max():.2e} rad")
        table.append((name, ref, fast_run))
        if not kw:
            print(
                f"    max |q_clarabel - q_(cvxpy, scipy hold)| = "
                f"{np.abs(fast_run[0].q - before[0].q).max():.2e} rad; whole run "
                f"{before[1] / fast_run[1]:.1f}x faster than before (wall); "
                f"max |q_qp - q_analytic (continuous)| = "
                f"{np.abs(fast_run[0].q - analytic.q).max():.2e} rad"
            )
    z = integrate_zoh(control=ctl.torques, plant=plant_accelerations(demo.model, demo.contact),
                      q0=demo.q[0], dq0=demo.dq[0], t_end_s=t_end, control_rate_hz=1000.0,
                      settings=integ,
                      interval=fast.held_interval(demo.model, demo.contact, integ))  # fmt: skip
    r = table[0][2][0] if table and table[0][0].startswith("qp ") else None
    if r is not None:
        print(
            f"    analytic controller under the same 1 kHz hold: {z.wall_time_s:.2f} s; "
            f"max |q_qp - q_analytic_zoh| = {np.abs(r.q - z.q).max():.2e} rad (the hold "
            f"itself moves the redundant joints by {np.abs(z.q - analytic.q).max():.2e} rad)"
        )
    print("  side by side (cvxpy | clarabel; ratio = cvxpy / clarabel):")
    print(f"    {'run':36s} {'solve median [ms]':>19s} {'solve p99 [ms]':>17s} "
          f"{'whole run wall [s]':>22s} {'whole run CPU [s]':>22s} {'ratio wall':>10s} "
          f"{'ratio CPU':>9s}")  # fmt: skip
    for name, (rc, wc, cc), (rf, wf, cf) in table:
        sc, sf = rc.qp_stats["solve_time_per_step_s"], rf.qp_stats["solve_time_per_step_s"]
        print(f"    {name:36s} {1e3 * sc['median']:8.4f} | {1e3 * sf['median']:7.4f} "
              f"{1e3 * sc['p99']:7.3f} | {1e3 * sf['p99']:7.3f} {wc:9.2f} | {wf:9.2f} "
              f"{cc:9.2f} | {cf:9.2f} {wc / wf:9.1f}x {cc / cf:8.1f}x")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--scipy-repeats", type=int, default=7)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--no-qp", action="store_true")
    ap.add_argument("--qp-only", action="store_true", help="section 4 only")
    ap.add_argument(
        "--lowpass-hz",
        type=float,
        default=6.0,
        help="low-pass of a trial from files (sts simulate: 3.5)",
    )
    ap.add_argument("--sagittal", default=None, help="use this trial instead of the demo")
    ap.add_argument("--model", default=None)
    ap.add_argument("--contact", default=None)
    args = ap.parse_args()
    demo = demo_trial(t_end_s=7.0)
    print(f"demo trial: 7 s, {len(demo.time_s)} samples; cpu count {os.cpu_count()}")
    if args.sagittal is not None:
        demo = _trial_from_files(args)
        print(f"trial from files: {args.sagittal}, {demo.time_s[-1]:.2f} s")
    t_end = min(7.0, float(demo.time_s[-1]))
    med = "median"
    integ = IntegratorSettings()

    # 1. fast path, approach one / inertia
    osc = _osc(demo, "one", "inertia")
    ref = trial_reference(model=demo.model, time_s=demo.time_s, q=demo.q, dq=demo.dq,
                          ddq=demo.ddq, osc=osc)  # fmt: skip
    if args.qp_only:
        ctl = AnalyticController(model=demo.model, reference=ref, settings=osc,
                                 contact=demo.contact)  # fmt: skip
        _qp_section(demo, osc, _sim(demo, osc, fast=True), ctl, integ, t_end)
        return
    wall = time.perf_counter()
    fast.integrate_fast(model=demo.model, reference=ref, osc=osc, q0=demo.q[0], dq0=demo.dq[0],
                        t_end_s=t_end, settings=integ)  # fmt: skip
    print(f"fast path first call (load/compile numba cache): {time.perf_counter() - wall:.3f} s")
    times = []
    for _ in range(args.repeats):
        tr = fast.integrate_fast(model=demo.model, reference=ref, osc=osc, q0=demo.q[0],
                                 dq0=demo.dq[0], t_end_s=t_end, settings=integ)  # fmt: skip
        times.append(tr.wall_time_s)
    print(
        f"[1] fast path, approach one, inertia, {t_end:.2f} s: {med} "
        f"{1e3 * statistics.median(times):.2f} ms"
        f" (min {1e3 * min(times):.2f}, max {1e3 * max(times):.2f}; {tr.nfev} rhs evaluations,"
        f" {tr.n_steps} steps)"
    )
    a = _sim(demo, osc, fast=True)
    runs = [_sim(demo, osc, fast=False) for _ in range(args.scipy_repeats)]
    plain = runs[-1]
    times = [r.trajectory.wall_time_s for r in runs]
    nfev = plain.trajectory.nfev
    print(
        f"[2] scipy path, same run: {med} {statistics.median(times):.3f} s of {len(runs)} "
        f"(min {min(times):.3f}, max {max(times):.3f}; {nfev} rhs, "
        f"{1e6 * statistics.median(times) / nfev:.1f} us per rhs incl. RK45); "
        f"max |q_fast - q_scipy| = {np.abs(a.q - plain.q).max():.2e} rad"
    )
    ctl = AnalyticController(model=demo.model, reference=ref, settings=osc,
                             contact=demo.contact)  # fmt: skip
    _rhs_breakdown(ctl, plain)

    # 3. every combination
    print(f"[3] approach x posture ({t_end:.2f} s): fast [ms] | scipy [s] | max angle err [deg] | "
          "max head err [mm] | head x dev [mm]")  # fmt: skip
    for approach in ("one", "two"):
        for posture in ("none", "inertia", "moore_penrose", "general"):
            o = _osc(demo, approach, posture)
            try:
                f = _sim(demo, o, fast=True)
                s = _sim(demo, o, fast=False)
            except SimulationError as exc:
                print(f"    {approach:4s} {posture:14s} failed: {exc}")
                continue
            rows = [1, 2] if approach == "two" else [0, 1]
            print(
                f"    {approach:4s} {posture:14s} {1e3 * f.wall_time_s:8.2f} | "
                f"{s.wall_time_s:6.3f} | {np.rad2deg(np.abs(f.q - f.q_ref).max()):7.3f} | "
                f"{1e3 * np.abs(f.head - f.head_des)[:, rows[:2]].max():8.4f} | "
                f"{1e3 * np.abs(f.head - f.head_des)[:, 0].max():8.2f}"
            )

    # 4. QP: both backends side by side
    if not args.no_qp:
        _qp_section(demo, osc, a, ctl, integ, t_end)
    # 5. batch with perturbed gains
    rng = np.random.default_rng(0)
    n_fail = 0
    wall = time.perf_counter()
    for _ in range(args.batch):
        scale = np.exp(rng.uniform(np.log(0.8), np.log(1.25), 8))
        o = _osc(demo, "one", "inertia",
                 k_task_1_s2=tuple(50.0 * scale[:3]), xi_task_1_s=tuple(20.0 * scale[3:6]),
                 k_posture_1_s2=100.0 * scale[6], xi_posture_1_s=70.0 * scale[7])  # fmt: skip
        try:
            fast.integrate_fast(model=demo.model, reference=ref, osc=o, q0=demo.q[0],
                                dq0=demo.dq[0], t_end_s=t_end, settings=integ)  # fmt: skip
        except SimulationError:
            n_fail += 1
    wall = time.perf_counter() - wall
    print(
        f"[5] batch of {args.batch} fast-path runs with gains x U_log(0.8, 1.25): {wall:.2f} s "
        f"({1e3 * wall / args.batch:.2f} ms per run, {n_fail} failed)"
    )


if __name__ == "__main__":
    main()
