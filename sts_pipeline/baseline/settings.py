"""The Bezier baseline's settings (``BaselineSettings``), apart from the optimiser that uses
them: the standard library only, so that the workflow (``workflow/rules/common.smk``) reads
their declarations without loading scipy (``benchmarks/dryrun_time.py``);
``baseline.problem`` imports them from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from sts_pipeline.settings import Range, option

#: scipy.optimize.minimize methods (the fmincon analogues); not ``methods.Method``
OptimiserMethod = Literal["SLSQP", "trust-constr"]


Init = Literal["thesis", "measured"]


@dataclass(frozen=True, kw_only=True)
class BaselineSettings:
    """Options of the iterative dynamic optimisation (thesis 6.2).

    Parameters
    ----------
    max_iterations : number of optimise / degree-elevate rounds (thesis: 32 until converged)
    tol : stop when an iteration lowers the cost by less than this fraction
    init : "thesis" (fig. 6.2: two sitting-value and two standing-value motion points)
        or "measured" (fig. 6.8: four intermediate points fitted to the measurement)
    method : "SLSQP" or "trust-constr" (the fmincon analogues)
    maxiter : iterations per optimisation
    maxfev : cap on objective evaluations per optimisation (trajectory evaluations
        including finite-difference perturbations; stops the optimiser early)
    ftol : SLSQP tolerance on the objective, which is normalised by the initial cost
    grid_hz : time grid of the cost integrals [Hz]
    w_h, w_l : weights of eq. 6.8 [N^2/m^2 ... as printed: 1]
    min_dt_du_fraction : lower bound on dt/du of every motion curve as a fraction of
        the motion duration (time-ordering margin, eq. 6.5); raised where needed to
        ``samples_per_gap`` grid steps per control-time gap at the highest degree
    use_chair : include the chair force (contact law) in the inverse dynamics
    fd_step : relative central-difference step for the gradient
    reach_ks_rho : sharpness of the aggregated reach constraint [1/m] (None: one
        constraint per grid sample)
    samples_per_gap : grid samples per control-time gap at the highest degree (sets
        the lower bound of dt/du together with ``min_dt_du_fraction``)
    scale_variables : optimise in variables scaled by the square root of the
        diagonal of the Hessian (finite differences of the gradient, once per round)
    gradient : "chain" (sample-wise differences chained with the Bezier
        sensitivities; cost independent of the number of control points) or "fd"
        (central differences of the whole cost per control-point coordinate)
    """

    # a 0.39 s rise at 100 Hz has room for 6 (config/real.yaml)
    max_iterations: int = option(
        6, config="baseline.max_iterations",
        range=Range(1, 50, "degree-elevation rounds, each a full optimisation"),
        help="degree-elevation rounds (default %(default)s)",
    )  # fmt: skip
    tol: float = option(
        1e-4, unit="1", range=Range(0, 1, "relative cost decrease", hi_open=True),
        help="stop below this relative cost decrease (%(default)g)",
    )  # fmt: skip
    init: Init = option(
        "thesis", choices=("thesis", "measured"), config="baseline.init",
        help="initial curves: fig. 6.2 (thesis, the default) or fitted (measured, fig. 6.8)",
    )  # fmt: skip
    method: OptimiserMethod = option(
        "SLSQP", choices=("SLSQP", "trust-constr"),
        help="scipy.optimize.minimize method (default %(default)s)",
    )  # fmt: skip
    maxiter: int = option(
        200, range=Range(1, 1e5, "optimiser iterations per round"),
        help="optimiser iterations per round (%(default)s)",
    )  # fmt: skip
    maxfev: int = option(
        200_000, range=Range(1, 1e8, "cost evaluations per round"),
        help="cap on trajectory evaluations per round (%(default)s)",
    )  # fmt: skip
    ftol: float = option(
        1e-10, range=Range(0, 1, "optimiser tolerance", lo_open=True, hi_open=True),
        help="SLSQP ftol on the normalised cost (%(default)g)",
    )  # fmt: skip
    grid_hz: float = option(
        100.0, unit="Hz", range=Range(1, 1000, "cost grid: at 1 MHz the grid runs out of memory"),
        help="cost integration grid (%(default)g Hz)",
    )  # fmt: skip
    w_h: float = 1.0
    w_l: float = 1.0
    min_dt_du_fraction: float = option(
        0.02, unit="1", range=Range(0, 1, "time-ordering margin", hi_open=True),
        help="time-ordering margin: dt/du >= this x motion duration (%(default)g)",
    )  # fmt: skip
    samples_per_gap: float = option(
        4.0, range=Range(1, 100, "grid samples per control-time gap"),
        help="grid samples per control-time gap at the highest degree (%(default)g)",
    )  # fmt: skip
    use_chair: bool = True
    fd_step: float = 6e-6
    gradient: Literal["chain", "fd"] = option(
        "chain", choices=("chain", "fd"),
        help="chain: sample-wise differences x analytic Bezier sensitivities; fd: full",
    )  # fmt: skip
    reach_ks_rho: float | None = 2000.0
    scale_variables: bool = True
