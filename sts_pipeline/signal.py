"""Filtering, differentiation and resampling: the one bandwidth every stage uses.

The dynamics stages (contact, invdyn, simulate, baseline) differentiate the measured
link angles; they all low-pass them at ``KINEMATICS_LOWPASS_HZ`` unless told otherwise,
so that simulated, optimised and inverse-dynamics torques share one bandwidth
(docs/contact.md has the trade-off; the workflow passes config ``kinematics.lowpass_hz``
to every one of them through :func:`add_lowpass_argument`).
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass

import numpy as np

from sts_pipeline.settings import KEY, Range, option
from sts_pipeline.splines import make_interp_spline

# [Hz] zero-lag Butterworth cut-off on the link angles before they are differentiated.
KINEMATICS_LOWPASS_HZ = 3.5


def lowpass(y: np.ndarray, rate_hz: float, cutoff_hz: float) -> np.ndarray:
    """4th-order zero-lag Butterworth low-pass along axis 0.

    A 2nd-order digital Butterworth (``butter_coefficients``) run forward and backward
    (``filtfilt``): the result equals ``scipy.signal.filtfilt(*scipy.signal.butter(2, Wn), y,
    axis=0, padlen=min(9, n - 1))`` bit for bit (tests/test_signal.py), without importing
    scipy.signal (~0.2 s of every job's start-up, issue 30).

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
    b, a = butter_coefficients(cutoff_hz / (0.5 * rate_hz))  # twice by filtfilt: 4th order
    return filtfilt(b, a, y, padlen=min(3 * max(len(a), len(b)), len(y) - 1))


def butter_coefficients(wn: float) -> tuple[np.ndarray, np.ndarray]:
    """Numerator b and denominator a of the 2nd-order digital Butterworth low-pass.

    The analog prototype's poles ``-exp(i pi m / 4)``, m = -1, 1, scaled to the cut-off
    pre-warped for the bilinear transform (fs = 2: ``4 tan(pi wn / 2)``), mapped by
    ``(4 + p) / (4 - p)`` with both zeros at z = -1, gain ``w^2 / prod(4 - p)``; b and a
    are the polynomials of zeros and poles. These are the steps and the operation order of
    ``scipy.signal.butter(2, wn)`` (zpk design, ``bilinear_zpk``, ``zpk2tf``), so the
    coefficients are the same doubles.

    Parameters
    ----------
    wn : cut-off as a fraction of the Nyquist frequency, 0 < wn < 1
    """
    if not 0.0 < wn < 1.0:
        raise ValueError(f"Butterworth cut-off {wn!r} must be inside (0, 1) of Nyquist")
    order = 2
    m = np.arange(-order + 1, order, 2, dtype=np.float64)
    p = -np.exp(1j * np.pi * m / (2 * order))  # analog prototype, gain 1, no zeros
    fs = 2.0
    warped = float(2 * fs * np.tan(np.pi * np.asarray(wn, dtype=np.float64) / fs))
    p = warped * p
    k = 1.0 * warped**order
    fs2 = 2.0 * fs
    p_z = (fs2 + p) / (fs2 - p)
    z_z = -np.ones(order)  # the zeros at infinity go to Nyquist
    k_z = k * np.real(np.prod(fs2 - np.zeros(0)) / np.prod(fs2 - p))
    b = np.multiply(np.asarray(k_z, dtype=np.float64), _poly(z_z))
    a = _poly(p_z)
    if np.all(np.sort(np.imag(p_z)) == np.sort(np.imag(np.conj(p_z)))):
        a = np.real(a).copy()  # conjugate pole pairs: a real polynomial
    return b, a


def _poly(roots: np.ndarray) -> np.ndarray:
    """Coefficients of prod (x - r), highest power first (``np.poly``'s convolutions)."""
    c = np.ones((1,), dtype=roots.dtype)
    one = np.ones_like(roots[0])
    for r in roots:
        c = np.convolve(c, np.stack((one, -r)), mode="full")
    return c


def filtfilt(b: np.ndarray, a: np.ndarray, y: np.ndarray, *, padlen: int) -> np.ndarray:
    """Zero-phase filtering of ``y`` along axis 0 by the biquad (b, a), forward and backward.

    ``scipy.signal.filtfilt``'s default "pad" method, step for step: an odd extension of
    ``padlen`` samples at each end (``2 y[0] - y[padlen:0:-1]``), the filter started in the
    steady state of its step response (``lfilter_zi``) times the first sample, run forward,
    restarted the same way from the last output, run backward, the padding cut off.

    Parameters
    ----------
    b, a : numerator and denominator, shape (3,) each, a[0] == 1
    y : samples, shape (n,) or (n, k), n > padlen
    padlen : extension at each end [samples]
    """
    y = np.asarray(y, dtype=float)
    if len(b) != 3 or len(a) != 3 or a[0] != 1.0:
        raise ValueError("filtfilt here takes a normalised biquad (3 + 3 coefficients)")
    if not 0 <= padlen < len(y):
        raise ValueError(f"padlen {padlen} must be in [0, {len(y)})")
    if padlen > 0:
        ext = np.concatenate(
            (2 * y[0:1] - y[padlen:0:-1], y, 2 * y[-1:] - y[-2 : -(padlen + 2) : -1]), axis=0
        )
    else:
        ext = y
    zi = lfilter_zi(b, a)
    lanes = ext.reshape(len(ext), -1)
    out = np.empty_like(lanes)
    for j in range(lanes.shape[1]):
        x = lanes[:, j].tolist()
        forward = _biquad(b, a, x, zi * x[0])
        backward = _biquad(b, a, forward[::-1], zi * forward[-1])
        out[:, j] = backward[::-1]
    out = out.reshape(ext.shape)
    return out[padlen : len(out) - padlen] if padlen > 0 else out


def lfilter_zi(b: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The filter's delays in the steady state of its unit step response, shape (2,).

    Solves ``zi = C^T zi + (b[1:] - a[1:] b[0])`` with C the companion matrix of a
    (``scipy.signal.lfilter_zi``'s linear system, solved by ``np.linalg.solve`` as there).
    """
    n = len(a)
    companion = np.zeros((n - 1, n - 1))
    companion[0, :] = -a[1:] / (1.0 * a[0:1])
    companion[np.arange(1, n - 1), np.arange(0, n - 2)] = 1
    return np.linalg.solve(np.eye(n - 1) - companion.T, b[1:] - a[1:] * b[0])


def _biquad(b: np.ndarray, a: np.ndarray, x: list[float], zi: np.ndarray) -> list[float]:
    """Direct form II transposed over the samples ``x`` from the delays ``zi``.

    y = z0 + b0 x; z0 <- z1 + x b1 - y a1; z1 <- x b2 - y a2: the recursion and the
    operation order of scipy's ``lfilter`` (Python floats: the same IEEE doubles).
    """
    b0, b1, b2 = (float(v) for v in b)
    a1, a2 = float(a[1]), float(a[2])
    z0, z1 = float(zi[0]), float(zi[1])
    out = [0.0] * len(x)
    for i, xn in enumerate(x):
        yn = z0 + b0 * xn
        z0 = z1 + xn * b1 - yn * a1
        z1 = xn * b2 - yn * a2
        out[i] = yn
    return out


def quintic_derivatives(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives of an interpolating quintic spline (no smoothing).

    Thesis 3.2.2: the angles are "interpolated using splines of order five
    without any smoothing factor". ``make_interp_spline(t, y, k=5)`` with the
    default not-a-knot conditions; ``splines.make_interp_spline`` gives scipy's doubles
    without importing scipy.interpolate (issue 30).
    """
    spl = make_interp_spline(t, y, k=5)
    return spl.derivative(1)(t), spl.derivative(2)(t)


def joint_samples(
    time_s: np.ndarray,
    phi: np.ndarray,
    dphi: np.ndarray | None = None,
    ddphi: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angles, rates and accelerations at the samples.

    When rates/accelerations are not given (or not finite), they come from an
    interpolating quintic spline of phi.
    """
    phi = np.asarray(phi, dtype=float)
    if (
        dphi is None
        or ddphi is None
        or not (np.all(np.isfinite(dphi)) and np.all(np.isfinite(ddphi)))
    ):
        spl = make_interp_spline(time_s, phi, k=5)
        dphi, ddphi = spl(time_s, 1), spl(time_s, 2)
    return phi, np.asarray(dphi, dtype=float), np.asarray(ddphi, dtype=float)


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


@dataclass(frozen=True)
class Lowpass:
    """The one low-pass option of every dynamics stage (``--lowpass-hz``, config
    ``kinematics.lowpass_hz``); its help is completed per stage by :func:`add_lowpass_argument`."""

    lowpass_hz: float = option(
        KINEMATICS_LOWPASS_HZ, unit="Hz", config="kinematics.lowpass_hz",
        range=Range(0, 100, "Butterworth cut-off; 0 = no filter; STS kinematics are < 10 Hz"),
        core=("sts_pipeline.contact.trials:trial_contact.lowpass_hz",
              "sts_pipeline.baseline.run:trial_reference.lowpass_hz",
              "sts_pipeline.predict.rises:measured_rise.lowpass_hz",
              "sts_pipeline.predict.prediction:predicted_reference.lowpass_hz"),
        help="zero-lag Butterworth cut-off on the measured link angles (rates re-derived by "
        "quintic spline) before {what} [Hz]; 0 uses the sagittal table's unsmoothed spline "
        "rates unchanged (default %(default)s, the same for every dynamics stage)",
    )  # fmt: skip


def add_lowpass_argument(parser: argparse._ActionsContainer, *, what: str) -> None:
    """The ``--lowpass-hz`` option (``Lowpass``), one declaration for every dynamics stage.

    ``what`` completes the sentence "zero-lag Butterworth cut-off on the measured link
    angles (rates re-derived by quintic spline) before ..." for the stage's help.
    """
    f = dataclasses.fields(Lowpass)[0]
    opt = f.metadata[KEY]
    action = parser.add_argument(
        "--lowpass-hz", type=float, default=f.default, help=opt.help.replace("{what}", what)
    )
    action.range, action.declared = opt.range, (Lowpass, f.name)


def smoothstep7(u) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """C3 smooth step S(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7 on [0, 1], clamped outside.

    Returns
    -------
    S, dS/du, d2S/du2, d3S/du3 : arrays of the shape of ``u``
    """
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    u2, u3 = u * u, u * u * u
    s = u2 * u2 * (35.0 - 84.0 * u + 70.0 * u2 - 20.0 * u3)
    ds = 140.0 * u3 * (1.0 - u) ** 3
    dds = 420.0 * u2 * (1.0 - u) ** 2 * (1.0 - 2.0 * u)
    ddds = 840.0 * u * (1.0 - u) * (1.0 - 5.0 * u + 5.0 * u2)
    return s, ds, dds, ddds
