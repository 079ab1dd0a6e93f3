"""Timing of the four-link model core (not a test; run ``python benchmarks/bench_model.py``).

Prints the time of one evaluation of (A, b, g, task Jacobian, J-dot q-dot) at one
state on the numba fast path and on the numpy path, the numba forward dynamics
(what an ODE right-hand side calls), and inverse dynamics of a 1000-frame trial
(vectorised numpy and a numba per-frame loop).
"""

from __future__ import annotations

import timeit

import numpy as np

from sts_pipeline.model import FourLinkModel, kernels, winter_segments


def best_us(fn, number: int, repeat: int = 5) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def main() -> None:
    table = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=(0.17, 0.3717, 0.3771, 0.7742))
    model = FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403)
    rng = np.random.default_rng(0)
    q = np.array([4.26, 3.05, 4.70, 3.30])
    dq = rng.normal(0, 1, 4)
    p = model.params
    kernels.dynamics_terms(p, q, dq)  # compile / load cache
    kernels.forward_dynamics(p, q, dq, np.zeros(4), 10.0, 300.0)

    def numpy_terms():
        model.mass_matrix(q)
        model.bias_forces(q, dq)
        model.gravity_forces(q)
        model.task_jacobian(q, "one")
        model.task_bias(q, dq, "one")

    t_fast = best_us(lambda: kernels.dynamics_terms(p, q, dq), 20000)
    t_fd = best_us(lambda: kernels.forward_dynamics(p, q, dq, np.zeros(4), 10.0, 300.0), 20000)
    t_np = best_us(numpy_terms, 2000)

    n = 1000
    Q = q + rng.normal(0, 0.3, (n, 4))
    dQ, ddQ = rng.normal(0, 1, (n, 4)), rng.normal(0, 5, (n, 4))
    fx, fy = rng.normal(0, 50, n), rng.uniform(0, 400, n)
    t_id = best_us(lambda: model.inverse_dynamics(Q, dQ, ddQ, fx, fy), 50) / 1e3

    def id_loop():
        for i in range(n):
            kernels.inverse_dynamics(p, Q[i], dQ[i], ddQ[i], fx[i], fy[i])

    t_id_loop = best_us(id_loop, 5) / 1e3
    print("four-link model core timings (best of 5)")
    print(
        f"  one state, (A, b, g, J_t, Jdot qdot), numba kernels.dynamics_terms : {t_fast:8.2f} us"
    )
    print(f"  one state, (A, b, g, J_t, Jdot qdot), numpy FourLinkModel methods  : {t_np:8.2f} us")
    print(f"  one state, forward dynamics, numba kernels.forward_dynamics      : {t_fd:8.2f} us")
    print(f"  inverse dynamics, {n} frames, numpy vectorised                   : {t_id:8.3f} ms")
    print(
        f"  inverse dynamics, {n} frames, numba per-frame loop               : {t_id_loop:8.3f} ms"
    )


if __name__ == "__main__":
    main()
