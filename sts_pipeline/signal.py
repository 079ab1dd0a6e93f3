"""Filtering, differentiation and resampling: the one bandwidth every stage uses.

The dynamics stages (contact, invdyn, simulate, baseline) differentiate the measured
link angles; they all low-pass them at ``KINEMATICS_LOWPASS_HZ`` unless told otherwise,
so that simulated, optimised and inverse-dynamics torques share one bandwidth
(docs/contact.md has the trade-off; the workflow passes config ``kinematics.lowpass_hz``
to every one of them through :func:`add_lowpass_argument`).
"""

from __future__ import annotations

import argparse

import numpy as np

# [Hz] zero-lag Butterworth cut-off on the link angles before they are differentiated.
KINEMATICS_LOWPASS_HZ = 3.5


def lowpass(y: np.ndarray, rate_hz: float, cutoff_hz: float) -> np.ndarray:
    """4th-order zero-lag Butterworth low-pass along axis 0.

    Parameters
    ----------
    y : samples, shape (n,) or (n, k)
    rate_hz : sample rate [Hz]
    cutoff_hz : cut-off [Hz]; at or above Nyquist, or with fewer than 16 samples,
        ``y`` is returned unchanged (a copy)
    """
    y = np.asarray(y, dtype=float)
    if len(y) < 16 or cutoff_hz >= 0.5 * rate_hz:
        return y.copy()
    from scipy.signal import butter, filtfilt  # here: importing scipy.signal costs ~0.4 s

    b, a = butter(2, cutoff_hz / (0.5 * rate_hz))  # applied twice by filtfilt: 4th order
    return filtfilt(b, a, y, axis=0, padlen=min(3 * max(len(a), len(b)), len(y) - 1))


def quintic_derivatives(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives of an interpolating quintic spline (no smoothing).

    Thesis 3.2.2: the angles are "interpolated using splines of order five
    without any smoothing factor". ``make_interp_spline(t, y, k=5)`` with the
    default not-a-knot conditions.
    """
    from scipy.interpolate import make_interp_spline  # here: only stages that differentiate

    spl = make_interp_spline(t, y, k=5)
    return spl.derivative(1)(t), spl.derivative(2)(t)


def resample_to_frames(t_a: np.ndarray, y: np.ndarray, t_m: np.ndarray, rate_m: float):
    """Mean of the analog samples in each marker frame's interval [t - dt/2, t + dt/2].

    Samples on an interval boundary count half to each side, so the window is
    centred on the frame time (no half-frame lag). NaN samples are ignored; an
    interval with no finite sample gives NaN.
    """
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    c_val = np.concatenate([[0.0], np.cumsum(np.where(ok, y, 0.0))])
    c_cnt = np.concatenate([[0.0], np.cumsum(ok.astype(float))])
    dt = 1.0 / rate_m
    tol = 0.25 * np.median(np.diff(t_a)) if len(t_a) > 1 else 1e-9
    lo, hi = t_m - dt / 2, t_m + dt / 2
    i0 = np.searchsorted(t_a, lo - tol, "left")
    i1 = np.searchsorted(t_a, lo + tol, "right")
    j0 = np.searchsorted(t_a, hi - tol, "left")
    j1 = np.searchsorted(t_a, hi + tol, "right")

    def window(c):
        return c[j1] - c[i0] - 0.5 * (c[i1] - c[i0]) - 0.5 * (c[j1] - c[j0])

    s, n = window(c_val), window(c_cnt)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, s / n, np.nan)


def smooth_trial(
    time_s: np.ndarray,
    phi: np.ndarray,
    forces: dict[str, np.ndarray],
    *,
    cutoff_hz: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Low-pass the link angles and the plate signals, then re-derive rates and accelerations.

    The sagittal table's rates come from an interpolating quintic spline without
    smoothing (thesis 3.2.2); on recorded (noisy) markers its second derivative is
    dominated by noise amplified by (sample rate)^2, which makes joint torques
    unusable (hundreds of N m). Here: 4th-order zero-lag Butterworth
    (``lowpass``) at ``cutoff_hz`` on phi_i, then the same quintic spline
    (``quintic_derivatives``) for dphi, ddphi; the force signals get the
    same filter so kinematics and kinetics keep the same bandwidth (the usual
    recommendation for inverse dynamics, e.g. Bisseling and Hof 2006).

    Parameters
    ----------
    time_s : (n,) [s], uniform
    phi : (n, 4) [rad]
    forces : name -> (n,) plate signals [N or N m]; NaN-containing ones are left alone
    cutoff_hz : [Hz]

    Returns
    -------
    phi, dphi, ddphi (each (n, 4)) and the filtered forces

    Raises
    ------
    ValueError : fewer than 16 samples, or ``cutoff_hz`` not inside (0, Nyquist)
    """
    if len(time_s) < 16:  # lowpass leaves shorter signals unfiltered
        raise ValueError(f"{len(time_s)} samples: too few to low-pass (need 16)")
    rate = 1.0 / float(np.median(np.diff(time_s)))
    if not 0 < cutoff_hz < 0.5 * rate:  # lowpass would not filter at all
        raise ValueError(
            f"low-pass cut-off {cutoff_hz:g} Hz is not below the Nyquist frequency "
            f"{0.5 * rate:g} Hz of the {rate:g} Hz samples (--lowpass-hz)"
        )
    phi_f = np.column_stack([lowpass(phi[:, i], rate, cutoff_hz) for i in range(phi.shape[1])])
    dphi = np.empty_like(phi_f)
    ddphi = np.empty_like(phi_f)
    for i in range(phi.shape[1]):
        dphi[:, i], ddphi[:, i] = quintic_derivatives(time_s, phi_f[:, i])
    out = {
        k: (lowpass(v, rate, cutoff_hz) if np.isfinite(v).all() else v) for k, v in forces.items()
    }
    return phi_f, dphi, ddphi, out


def interp_within(t_new: np.ndarray, t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``y(t)`` at ``t_new``; NaN outside [t[0], t[-1]]."""
    out = np.interp(t_new, t, y)
    out[(t_new < t[0] - 1e-12) | (t_new > t[-1] + 1e-12)] = np.nan
    return out


def add_lowpass_argument(parser: argparse._ActionsContainer, *, what: str) -> None:
    """The ``--lowpass-hz`` option, one definition for every dynamics stage.

    ``what`` completes the sentence "zero-lag Butterworth cut-off on the measured link
    angles (rates re-derived by quintic spline) before ..." for the stage's help.
    """
    parser.add_argument(
        "--lowpass-hz",
        type=float,
        default=KINEMATICS_LOWPASS_HZ,
        help="zero-lag Butterworth cut-off on the measured link angles (rates re-derived by "
        f"quintic spline) before {what} [Hz]; 0 uses the sagittal table's unsmoothed spline "
        "rates unchanged (default %(default)s, the same for every dynamics stage)",
    )
