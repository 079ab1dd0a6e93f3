"""Fitting core of the chair-contact models (thesis 3.2.4): pure functions, no I/O.

``fit_contact`` fits both laws to the seat-off-aligned mean of the trials
(:func:`sts_pipeline.contact.trials.seat_off_mean`) and scores the thesis's own
parameters on it; its steps, each on plain arrays:

1. ``fit_gauss5``: the Gaussian-sum law of eq. 3.7 in the MATLAB ``gauss5``
   form ``F = sum_i a_i exp(-((x - b_i) / c_i)^2)`` for x < 1, 0 for x >= 1,
   fitted by bounded nonlinear least squares
   (``scipy.optimize.least_squares``, method ``trf``) from several
   deterministic starts. Bounds keep it physical: |a_i| <= a few body
   weights, centres within a margin of the fitted range, widths between a
   floor and the range's span, and one heavily weighted residual asks for
   F(1) = 0 so the law is continuous at seat-off.
2. ``fit_kelvin_voigt``: the Mooney-Rivlin spring plus clamped damper of
   3.2.4.1 (eq. 3.4 and 3.6) with mu1, mu2, c >= 0.

``evaluate_gauss5`` / ``evaluate_kelvin_voigt`` score any parameter set
(ours or the thesis's Tables 3.2-3.5) on the same data, in N, % of body
weight and R^2.

Evaluation of both laws is :mod:`sts_pipeline.model.contact_laws` (``gauss5``,
``kelvin_voigt`` on plain arrays): the same code as in invdyn, simulate and synth.
Only the fit's analytic Jacobian of the Gaussian sum lives here.

References
----------
Thesis 3.2.3 (force transfer), 3.2.4.1 (Kelvin-Voigt, Tables 3.2-3.3),
3.2.4.2 (Gaussian, eq. 3.7, Tables 3.4-3.5).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares, lsq_linear

from sts_pipeline.contact.trials import MeanForces, TrialContact, seat_off_mean
from sts_pipeline.model.contact_laws import (
    THESIS_GAUSSIAN,
    THESIS_KELVIN_VOIGT,
    gauss5,
    kelvin_voigt,
)

log = logging.getLogger(__name__)

N_TERMS = 5


# ---------------------------------------------------------------------------
# fit quality
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class FitScore:
    """Agreement of a law with data: RMSE [N], RMSE [% of body weight], R^2 [-]."""

    rmse_N: float
    rmse_pct_bw: float
    r2: float
    n_samples: int

    def to_json_dict(self) -> dict[str, float | int]:
        return {
            "rmse_N": self.rmse_N,
            "rmse_pct_bw": self.rmse_pct_bw,
            "r2": self.r2,
            "n_samples": self.n_samples,
        }


def score(F_model: np.ndarray, F_data: np.ndarray, *, body_weight_N: float) -> FitScore:
    """RMSE in N and % BW and the coefficient of determination R^2."""
    F_model = np.asarray(F_model, dtype=float)
    F_data = np.asarray(F_data, dtype=float)
    err = F_model - F_data
    rmse = float(np.sqrt(np.mean(err**2)))
    ss_tot = float(np.sum((F_data - F_data.mean()) ** 2))
    r2 = 1.0 - float(np.sum(err**2)) / ss_tot if ss_tot > 0 else float("nan")
    return FitScore(rmse, 100.0 * rmse / body_weight_N, r2, int(F_data.size))


# ---------------------------------------------------------------------------
# 2. Gaussian sum (eq. 3.7, gauss5 form)
# ---------------------------------------------------------------------------


def _solver_json(fit: Gauss5Fit | KelvinVoigtFit, method: str) -> dict[str, object]:
    """The ``fit`` block of a law's JSON: the method and the best start's solver fields."""
    return {
        "method": method,
        "success": fit.success,
        "status": fit.status,
        "message": fit.message,
        "nfev": fit.nfev,
        "cost": fit.cost,
        "n_starts": fit.n_starts,
        "best_start": fit.best_start,
    }


@dataclass(frozen=True)
class Gauss5Bounds:
    """Physical bounds of a gauss5 fit, derived from the data range and body weight.

    Attributes
    ----------
    amplitude_max_N : |a_i| <= this [N]
    centre_lo, centre_hi : b_i within [centre_lo, centre_hi] [-]
    width_lo, width_hi : c_i within [width_lo, width_hi] [-]
    """

    amplitude_max_N: float
    centre_lo: float
    centre_hi: float
    width_lo: float
    width_hi: float

    @classmethod
    def for_range(
        cls,
        lo: float,
        hi: float,
        *,
        body_weight_N: float,
        amplitude_max_bw: float = 3.0,
        centre_margin: float = 0.25,
        width_min_frac: float = 0.1,
        width_max_frac: float = 1.0,
    ) -> Gauss5Bounds:
        """Bounds for data on [lo, hi]; margins and widths as fractions of the span hi - lo."""
        span = max(hi - lo, 1e-6)
        return cls(
            amplitude_max_N=amplitude_max_bw * body_weight_N,
            centre_lo=lo - centre_margin * span,
            centre_hi=hi + centre_margin * span,
            width_lo=width_min_frac * span,
            width_hi=width_max_frac * span,
        )

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) for the parameter vector [a(5), b(5), c(5)]."""
        lower = np.r_[
            np.full(N_TERMS, -self.amplitude_max_N),
            np.full(N_TERMS, self.centre_lo),
            np.full(N_TERMS, self.width_lo),
        ]
        upper = np.r_[
            np.full(N_TERMS, self.amplitude_max_N),
            np.full(N_TERMS, self.centre_hi),
            np.full(N_TERMS, self.width_hi),
        ]
        return lower, upper


@dataclass(frozen=True)
class Gauss5Fit:
    """Result of ``fit_gauss5`` (scipy vocabulary for the solver fields).

    Attributes
    ----------
    variable : "lambda" or "eta"
    a_N, b, c : parameters, shape (5,) each, terms sorted by centre b; [N], [-], [-]
    score : RMSE / R^2 on the fitted samples (evaluated by ``contact_laws.gauss5``)
    fitted_range : (lo, hi) of the ratio over the fitted samples [-]
    F_at_one_N : the unclipped sum at x = 1 (continuity at seat-off) [N]
    success, status, message, nfev : of the best start's ``least_squares``
    cost : 0.5 * sum of squared residuals of the best start (incl. the x = 1 and ridge rows) [N^2]
    n_starts, best_start : starts tried, index of the best
    wall_time_s : total fitting time [s]
    bounds : the bounds used
    """

    variable: str
    a_N: np.ndarray
    b: np.ndarray
    c: np.ndarray
    score: FitScore
    fitted_range: tuple[float, float]
    F_at_one_N: float
    success: bool
    status: int
    message: str
    nfev: int
    cost: float
    n_starts: int
    best_start: int
    wall_time_s: float
    bounds: Gauss5Bounds = field(repr=False)

    def to_json_dict(self) -> dict[str, object]:
        """The block of ``gaussian.json`` (docs/contracts.md "contact")."""
        return {
            "variable": self.variable,
            "a_N": self.a_N.tolist(),
            "b": self.b.tolist(),
            "c": self.c.tolist(),
            **self.score.to_json_dict(),
            "fitted_range": list(self.fitted_range),
            "F_at_one_N": self.F_at_one_N,
            "fit": {
                **_solver_json(self, "scipy.optimize.least_squares (trf), multi-start"),
                "bounds": {
                    "amplitude_max_N": self.bounds.amplitude_max_N,
                    "centre": [self.bounds.centre_lo, self.bounds.centre_hi],
                    "width": [self.bounds.width_lo, self.bounds.width_hi],
                },
            },
        }


def _gauss_basis(x: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """exp(-((x - b_i) / c_i)^2), shape (n, 5): the unclipped terms, for the fit's Jacobian."""
    z = (x[:, None] - b[None, :]) / c[None, :]
    return np.exp(-(z**2))


def _gauss_starts(
    lo: float, hi: float, n_starts: int, bounds: Gauss5Bounds
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Deterministic (centres, widths) starts: evenly spread centres, several widths."""
    span = hi - lo
    widths = np.geomspace(0.08, 0.5, max(n_starts, 1))
    starts = []
    for k in range(n_starts):
        # alternate between centres spread over the range and centres crowded towards
        # seat-off, where the force changes fastest
        frac = (np.arange(N_TERMS) + 0.5) / N_TERMS
        if k % 2:
            frac = 1.0 - (1.0 - frac) ** 1.5
        b0 = np.clip(lo + span * frac, bounds.centre_lo, bounds.centre_hi)
        c0 = np.clip(np.full(N_TERMS, widths[k] * span), bounds.width_lo, bounds.width_hi)
        starts.append((b0, c0))
    return starts


def fit_gauss5(
    x: np.ndarray,
    F: np.ndarray,
    *,
    variable: str,
    body_weight_N: float,
    n_starts: int = 8,
    bounds: Gauss5Bounds | None = None,
    continuity_weight: float | None = None,
    amplitude_ridge: float = 1e-3,
    max_nfev: int = 3000,
) -> Gauss5Fit:
    """Fit the gauss5 law of eq. 3.7 to (x, F) samples before seat-off.

    Parameters
    ----------
    x : ratio samples (lambda or eta), shape (n,), all < 1 or at 1 [-]
    F : force samples, shape (n,), [N]
    variable : "lambda" or "eta" (recorded only)
    body_weight_N : m g [N], for the bounds and the % BW score
    n_starts : number of deterministic starts
    bounds : default ``Gauss5Bounds.for_range(min(x), 1, ...)``
    continuity_weight : weight of the residual F(1) = 0; default sqrt(n), i.e. the
        seat-off sample counts like all data samples together
    amplitude_ridge : Tikhonov weight on the amplitudes: rows ``sqrt(n) * ridge * a_i``
        join the residuals, so an amplitude of 1 BW costs like an error of
        ``ridge`` BW at every sample. It removes the near-cancelling pairs of large
        Gaussians that gauss5 otherwise uses to chase noise (0 disables it).
    max_nfev : per start

    Returns
    -------
    Gauss5Fit, terms sorted by centre. The same inputs give the same result
    (fixed starts, no randomness).
    """
    t_start = time.perf_counter()
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    keep = np.isfinite(x) & np.isfinite(F) & (x < 1.0)
    x, F = x[keep], F[keep]
    if x.size < 3 * N_TERMS:
        raise ValueError(f"gauss5 fit needs at least {3 * N_TERMS} samples before seat-off")
    lo = float(x.min())
    hi = 1.0
    if bounds is None:
        bounds = Gauss5Bounds.for_range(lo, hi, body_weight_N=body_weight_N)
    lower, upper = bounds.arrays()
    w1 = float(np.sqrt(x.size)) if continuity_weight is None else float(continuity_weight)
    xs = np.r_[x, 1.0]
    weights = np.r_[np.ones(x.size), w1]
    target = np.r_[F, 0.0]
    scale_N = max(float(np.max(np.abs(F))), 1e-3 * body_weight_N)
    ridge = float(np.sqrt(x.size)) * amplitude_ridge
    ridge_jac = np.hstack([ridge * np.eye(N_TERMS), np.zeros((N_TERMS, 2 * N_TERMS))])

    # residuals in units of scale_N, so tolerances mean the same for any subject
    def residuals(p: np.ndarray) -> np.ndarray:
        a, b, c = p[:N_TERMS], p[N_TERMS : 2 * N_TERMS], p[2 * N_TERMS :]
        data = weights * (_gauss_basis(xs, b, c) @ a - target)
        return np.r_[data, ridge * a] / scale_N

    def jacobian(p: np.ndarray) -> np.ndarray:
        a, b, c = p[:N_TERMS], p[N_TERMS : 2 * N_TERMS], p[2 * N_TERMS :]
        E = _gauss_basis(xs, b, c)
        d = xs[:, None] - b[None, :]
        dF_db = E * a * 2.0 * d / c**2
        dF_dc = E * a * 2.0 * d**2 / c**3
        data = weights[:, None] * np.hstack([E, dF_db, dF_dc])
        return np.vstack([data, ridge_jac]) / scale_N

    best = None
    best_k = -1
    total_nfev = 0
    for k, (b0, c0) in enumerate(_gauss_starts(lo, hi, n_starts, bounds)):
        # amplitudes of the start by bounded linear least squares (the model is linear in a)
        E0 = np.vstack([weights[:, None] * _gauss_basis(xs, b0, c0), ridge * np.eye(N_TERMS)])
        lin = lsq_linear(
            E0 / scale_N,
            np.r_[weights * target, np.zeros(N_TERMS)] / scale_N,
            bounds=(lower[:N_TERMS], upper[:N_TERMS]),
        )
        p0 = np.clip(np.r_[lin.x, b0, c0], lower, upper)
        res = least_squares(
            residuals,
            p0,
            jac=jacobian,
            bounds=(lower, upper),
            method="trf",
            x_scale="jac",
            max_nfev=max_nfev,
        )
        total_nfev += int(res.nfev)
        log.debug("gauss5 %s start %d: cost %.6g status %d", variable, k, res.cost, res.status)
        if best is None or res.cost < best.cost - 1e-12 * max(best.cost, 1.0):
            best, best_k = res, k
    assert best is not None
    a, b, c = best.x[:N_TERMS], best.x[N_TERMS : 2 * N_TERMS], best.x[2 * N_TERMS :]
    order = np.lexsort((c, a, b))
    a, b, c = a[order].copy(), b[order].copy(), c[order].copy()
    F_fit = gauss5(x, a, b, c)
    F_one = float((_gauss_basis(np.array([1.0]), b, c) @ a)[0])
    wall = time.perf_counter() - t_start
    fit = Gauss5Fit(
        variable=variable,
        a_N=a,
        b=b,
        c=c,
        score=score(F_fit, F, body_weight_N=body_weight_N),
        fitted_range=(lo, float(x.max())),
        F_at_one_N=F_one,
        success=bool(best.success),
        status=int(best.status),
        message=str(best.message),
        nfev=total_nfev,
        cost=float(best.cost) * scale_N**2,
        n_starts=n_starts,
        best_start=best_k,
        wall_time_s=wall,
        bounds=bounds,
    )
    log.info(
        "gauss5 %s: RMSE %.2f N (%.2f %% BW), R^2 %.4f, F(1) = %.3g N, best start %d/%d, %.2f s",
        variable,
        fit.score.rmse_N,
        fit.score.rmse_pct_bw,
        fit.score.r2,
        F_one,
        best_k,
        n_starts,
        wall,
    )
    return fit


def evaluate_gauss5(
    x: np.ndarray,
    F: np.ndarray,
    *,
    a: Sequence[float],
    b: Sequence[float],
    c: Sequence[float],
    body_weight_N: float,
) -> FitScore:
    """Score a gauss5 parameter set (e.g. thesis Tables 3.4-3.5) on samples x < 1."""
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    keep = np.isfinite(x) & np.isfinite(F) & (x < 1.0)
    F_model = gauss5(x[keep], np.asarray(a, float), np.asarray(b, float), np.asarray(c, float))
    return score(F_model, F[keep], body_weight_N=body_weight_N)


# ---------------------------------------------------------------------------
# 3. Kelvin-Voigt with Mooney-Rivlin spring and clamped damper (3.2.4.1)
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class KelvinVoigtFit:
    """Result of ``fit_kelvin_voigt``.

    Attributes
    ----------
    variable : "lambda" or "eta"
    mu1_N, mu2_N : Mooney-Rivlin constants [N]
    c_N_s_m : damping constant [N s/m] (= kg/s, the thesis's unit)
    length_m : L or R used for F_d = c L d(ratio)/dt [m]
    score, fitted_range, success, status, message, nfev, cost, n_starts, best_start,
    wall_time_s : as for ``Gauss5Fit``
    """

    variable: str
    mu1_N: float
    mu2_N: float
    c_N_s_m: float
    length_m: float
    score: FitScore
    fitted_range: tuple[float, float]
    success: bool
    status: int
    message: str
    nfev: int
    cost: float
    n_starts: int
    best_start: int
    wall_time_s: float

    def to_json_dict(self) -> dict[str, object]:
        """The block of ``kelvin_voigt.json`` (docs/contracts.md "contact")."""
        return {
            "variable": self.variable,
            "mu1_N": self.mu1_N,
            "mu2_N": self.mu2_N,
            "c_N_s_m": self.c_N_s_m,
            "length_m": self.length_m,
            **self.score.to_json_dict(),
            "fitted_range": list(self.fitted_range),
            "fit": _solver_json(self, "scipy.optimize.least_squares (trf), z >= 0, multi-start"),
        }


def _kv_starts(body_weight_N: float, length_m: float) -> list[np.ndarray]:
    """Deterministic starts (mu1, mu2, c): the thesis's z0 and a grid scaled by body weight."""
    W = body_weight_N
    starts = [np.array([1.0, 20.0, 500.0]), np.array([60.0, 50.0, 30.0])]
    for mu1 in (0.2 * W, 1.0 * W):
        for mu2 in (0.05 * W, 0.5 * W):
            for c_scale in (0.2, 2.0):
                starts.append(np.array([mu1, mu2, c_scale * W / max(length_m, 1e-3)]))
    return starts


def fit_kelvin_voigt(
    ratio: np.ndarray,
    ratio_rate: np.ndarray,
    F: np.ndarray,
    *,
    variable: str,
    length_m: float,
    body_weight_N: float,
    max_nfev: int = 2000,
) -> KelvinVoigtFit:
    """Fit mu1, mu2, c >= 0 of the Kelvin-Voigt law to samples before seat-off.

    The thesis used MATLAB ``fmincon`` on the squared force difference with z >= 0;
    here ``least_squares`` (trf, bounds [0, inf), finite-difference Jacobian: the
    clamp makes the residual only piecewise smooth) from the thesis's two initial
    values and a body-weight-scaled grid; the lowest cost wins.

    Parameters
    ----------
    ratio, ratio_rate : lambda (or eta) and its rate, shape (n,), [-], [1/s]
    F : force, shape (n,), [N]
    variable : "lambda" or "eta"
    length_m : L (or R) [m]
    body_weight_N : m g [N]
    """
    t_start = time.perf_counter()
    x = np.asarray(ratio, dtype=float)
    dx = np.asarray(ratio_rate, dtype=float)
    F = np.asarray(F, dtype=float)
    keep = np.isfinite(x) & np.isfinite(dx) & np.isfinite(F) & (x < 1.0)
    x, dx, F = x[keep], dx[keep], F[keep]
    if x.size < 3:
        raise ValueError("Kelvin-Voigt fit needs at least 3 samples before seat-off")
    scale_N = max(float(np.max(np.abs(F))), 1e-3 * body_weight_N)

    def residuals(z: np.ndarray) -> np.ndarray:
        return (kelvin_voigt(x, dx, z[0], z[1], z[2], length_m) - F) / scale_N

    best = None
    best_k = -1
    total_nfev = 0
    starts = _kv_starts(body_weight_N, length_m)
    for k, z0 in enumerate(starts):
        res = least_squares(
            residuals,
            z0,
            bounds=(np.zeros(3), np.full(3, np.inf)),
            method="trf",
            x_scale=np.maximum(np.abs(z0), 1.0),
            max_nfev=max_nfev,
        )
        total_nfev += int(res.nfev)
        if best is None or res.cost < best.cost - 1e-12 * max(best.cost, 1.0):
            best, best_k = res, k
    assert best is not None
    mu1, mu2, c = (float(v) for v in best.x)
    F_fit = kelvin_voigt(x, dx, mu1, mu2, c, length_m)
    wall = time.perf_counter() - t_start
    fit = KelvinVoigtFit(
        variable=variable,
        mu1_N=mu1,
        mu2_N=mu2,
        c_N_s_m=c,
        length_m=float(length_m),
        score=score(F_fit, F, body_weight_N=body_weight_N),
        fitted_range=(float(x.min()), float(x.max())),
        success=bool(best.success),
        status=int(best.status),
        message=str(best.message),
        nfev=total_nfev,
        cost=float(best.cost) * scale_N**2,
        n_starts=len(starts),
        best_start=best_k,
        wall_time_s=wall,
    )
    log.info(
        "Kelvin-Voigt %s: mu1 %.4g N, mu2 %.4g N, c %.4g N s/m, RMSE %.2f N (%.2f %% BW), "
        "R^2 %.4f, %.2f s",
        variable,
        mu1,
        mu2,
        c,
        fit.score.rmse_N,
        fit.score.rmse_pct_bw,
        fit.score.r2,
        wall,
    )
    return fit


def evaluate_kelvin_voigt(
    ratio: np.ndarray,
    ratio_rate: np.ndarray,
    F: np.ndarray,
    *,
    mu1_N: float,
    mu2_N: float,
    c_N_s_m: float,
    length_m: float,
    body_weight_N: float,
) -> FitScore:
    """Score a Kelvin-Voigt parameter set (e.g. thesis Tables 3.2-3.3) on samples x < 1."""
    x = np.asarray(ratio, dtype=float)
    dx = np.asarray(ratio_rate, dtype=float)
    F = np.asarray(F, dtype=float)
    keep = np.isfinite(x) & np.isfinite(dx) & np.isfinite(F) & (x < 1.0)
    F_model = kelvin_voigt(x[keep], dx[keep], mu1_N, mu2_N, c_N_s_m, length_m)
    return score(F_model, F[keep], body_weight_N=body_weight_N)


# ---------------------------------------------------------------------------
# both laws on the mean of a subject's trials
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ContactFits:
    """Everything the stage computes for one subject.

    Attributes
    ----------
    mean : seat-off-aligned mean and SD
    gauss_vertical, gauss_horizontal : gauss5 fits of F_by(lambda), F_bx(eta)
    kv_vertical, kv_horizontal : Kelvin-Voigt fits
    thesis_gauss, thesis_kv : scores of the thesis's Tables 3.4-3.5 / 3.2-3.3 on our data,
        keyed "vertical", "horizontal"
    body_weight_N : m g [N]
    """

    mean: MeanForces
    gauss_vertical: Gauss5Fit
    gauss_horizontal: Gauss5Fit
    kv_vertical: KelvinVoigtFit
    kv_horizontal: KelvinVoigtFit
    thesis_gauss: dict[str, FitScore]
    thesis_kv: dict[str, FitScore]
    body_weight_N: float


def fit_contact(
    trials: list[TrialContact],
    *,
    body_weight_N: float,
    L_m: float,
    R_m: float,
    n_starts: int = 8,
) -> ContactFits:
    """Mean over trials, Gaussian and Kelvin-Voigt fits, thesis reference scores.

    Parameters
    ----------
    trials : trials with chair force (at least one)
    body_weight_N : m g [N]
    L_m, R_m : reference lengths of the damper terms F_d = c L dlambda/dt, c R deta/dt [m]
    n_starts : deterministic starts of each gauss5 fit
    """
    mean = seat_off_mean(trials)
    m = mean.until_seat_off()
    lam, eta = mean.lambda_mean[m], mean.eta_mean[m]
    dlam, deta = mean.dlambda_mean_1_s[m], mean.deta_mean_1_s[m]
    Fx, Fy = mean.Fbx_mean_N[m], mean.Fby_mean_N[m]
    W = body_weight_N
    g_v = fit_gauss5(lam, Fy, variable="lambda", body_weight_N=W, n_starts=n_starts)
    g_h = fit_gauss5(eta, Fx, variable="eta", body_weight_N=W, n_starts=n_starts)
    kv_v = fit_kelvin_voigt(lam, dlam, Fy, variable="lambda", length_m=L_m, body_weight_N=W)
    kv_h = fit_kelvin_voigt(eta, deta, Fx, variable="eta", length_m=R_m, body_weight_N=W)
    thesis_gauss, thesis_kv = {}, {}
    for key, x, dx, F, length in (
        ("vertical", lam, dlam, Fy, L_m),
        ("horizontal", eta, deta, Fx, R_m),
    ):
        tg, tk = getattr(THESIS_GAUSSIAN, key), getattr(THESIS_KELVIN_VOIGT, key)
        thesis_gauss[key] = evaluate_gauss5(x, F, a=tg.a, b=tg.b, c=tg.c, body_weight_N=W)
        thesis_kv[key] = evaluate_kelvin_voigt(
            x,
            dx,
            F,
            mu1_N=tk.mu1_N,
            mu2_N=tk.mu2_N,
            c_N_s_m=tk.c_N_s_m,
            length_m=length,
            body_weight_N=W,
        )
    return ContactFits(mean, g_v, g_h, kv_v, kv_h, thesis_gauss, thesis_kv, W)
