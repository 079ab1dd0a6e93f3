"""The trials behind the contact fits: forces and ratios per trial, their mean (thesis 3.2.3-3.2.4).

Pure functions on tables and numbers, no I/O (the ``contact`` stage reads the files):

* ``check_chair_force`` / ``trial_contact``: from one sagittal table, the measured chair
  reaction on the body F_bx, F_by and the stretch and displacement ratios lambda, eta
  with their rates from the (low-passed) link angles, plus the trial's COP shift; a
  trial that cannot contribute raises ``TrialSkipped`` with the reason;
* ``seat_off_mean``: every trial resampled on a common grid of time from seat-off,
  mean and standard deviation over trials (thesis 3.2.4: "mean values over five
  STS-measurements form the basis");
* ``cop_shift`` / ``cop_summary``: Delta r_x = s F_x / F_y between plate and seat
  surface (thesis 3.2.3, fig. 3.6).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from sts_pipeline.io.contracts import table_contract
from sts_pipeline.model.contact_geometry import ContactGeometry
from sts_pipeline.model.contact_ratios import displacement_ratio, ratio_rates, stretch_ratio
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import phi_cols
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ, smooth_trial

ANGLE_COLUMNS = phi_cols()
RATE_COLUMNS = phi_cols(1)
CHAIR_COLUMNS = ["chair_Fx_N", "chair_Fy_N"]


class TrialSkipped(Exception):
    """The trial cannot contribute to the contact fits; the message says why."""


@dataclass(frozen=True)
class TrialContact:
    """One trial's chair forces and contact ratios, at the marker rate.

    Attributes
    ----------
    name : trial name (for logs and the JSON)
    time_s : trial clock, shape (n,), [s]
    seat_off_s : seat-off time on that clock [s]
    Fbx_N, Fby_N : chair reaction on the body, horizontal and vertical, shape (n,), [N]
    lam, eta : stretch ratio lambda (eq. 3.3) and displacement ratio eta (eq. 3.5), [-]
    dlam, deta : their time derivatives, [1/s]
    """

    name: str
    time_s: np.ndarray
    seat_off_s: float
    Fbx_N: np.ndarray
    Fby_N: np.ndarray
    lam: np.ndarray
    eta: np.ndarray
    dlam: np.ndarray
    deta: np.ndarray


@dataclass(frozen=True)
class MeanForces:
    """Seat-off-aligned mean and SD over trials (``mean_forces.parquet``).

    Arrays have shape (m,) on the grid ``time_from_seat_off_s`` [s] (0 at seat-off).
    Standard deviations use ddof = 1 (0 when only one trial).
    """

    time_from_seat_off_s: np.ndarray
    Fbx_mean_N: np.ndarray
    Fbx_std_N: np.ndarray
    Fby_mean_N: np.ndarray
    Fby_std_N: np.ndarray
    lambda_mean: np.ndarray
    eta_mean: np.ndarray
    dlambda_mean_1_s: np.ndarray
    deta_mean_1_s: np.ndarray
    n_trials: int
    trials: tuple[str, ...]

    COLUMNS = tuple(table_contract("contact").required())  # mean_forces.parquet

    def columns(self) -> dict[str, np.ndarray]:
        """The contract's columns, in order."""
        return {name: getattr(self, name) for name in self.COLUMNS}

    def until_seat_off(self) -> np.ndarray:
        """Boolean mask of the grid samples at or before seat-off."""
        return self.time_from_seat_off_s <= 1e-12


def seat_off_mean(
    trials: Sequence[TrialContact], *, dt_s: float | None = None, after_s: float = 0.5
) -> MeanForces:
    """Mean and SD over trials on a common grid of time from seat-off.

    Parameters
    ----------
    trials : one or more trials
    dt_s : grid step [s]; default the smallest median sample interval of the trials
    after_s : how far past seat-off the grid extends (for the figures) [s]

    Returns
    -------
    MeanForces on the grid ``k * dt_s`` (so 0 is a grid point) covering the time
    span that every trial has, from the latest common start to
    ``min(after_s, earliest common end)``.
    """
    if not trials:
        raise ValueError("seat_off_mean needs at least one trial")
    if dt_s is None:
        dt_s = min(float(np.median(np.diff(t.time_s))) for t in trials)
    start = max(float(t.time_s[0]) - t.seat_off_s for t in trials)
    end = min(min(float(t.time_s[-1]) - t.seat_off_s for t in trials), after_s)
    k0 = int(np.ceil(start / dt_s - 1e-9))
    k1 = int(np.floor(end / dt_s + 1e-9))
    if k1 - k0 < 2 or k0 > 0:
        raise ValueError("the trials share no time span around seat-off")
    grid = np.arange(k0, k1 + 1) * dt_s
    names = ("Fbx_N", "Fby_N", "lam", "eta", "dlam", "deta")
    stack = {
        n: np.vstack([np.interp(grid, t.time_s - t.seat_off_s, getattr(t, n)) for t in trials])
        for n in names
    }
    ddof = 1 if len(trials) > 1 else 0
    return MeanForces(
        time_from_seat_off_s=grid,
        Fbx_mean_N=stack["Fbx_N"].mean(axis=0),
        Fbx_std_N=stack["Fbx_N"].std(axis=0, ddof=ddof),
        Fby_mean_N=stack["Fby_N"].mean(axis=0),
        Fby_std_N=stack["Fby_N"].std(axis=0, ddof=ddof),
        lambda_mean=stack["lam"].mean(axis=0),
        eta_mean=stack["eta"].mean(axis=0),
        dlambda_mean_1_s=stack["dlam"].mean(axis=0),
        deta_mean_1_s=stack["deta"].mean(axis=0),
        n_trials=len(trials),
        trials=tuple(t.name for t in trials),
    )


@dataclass(frozen=True)
class CopShift:
    """COP shift Delta r_x = s F_bx / F_by between plate and seat surface (thesis 3.2.3).

    Attributes
    ----------
    seated_m : median |Delta r_x| during quiet sitting [m] (thesis: 0.007 m)
    max_before_seat_off_m : max |Delta r_x| before seat-off while F_by >= ``min_load_bw``
        of body weight [m] (thesis: 0.08 m "shortly before seat-off")
    time_of_max_from_seat_off_s : when that maximum occurs, relative to seat-off [s]
    """

    seated_m: float
    max_before_seat_off_m: float
    time_of_max_from_seat_off_s: float


def cop_shift(
    *,
    time_s: np.ndarray,
    delta_r_m: np.ndarray,
    Fby_N: np.ndarray,
    seat_off_s: float,
    rise_start_s: float,
    body_weight_N: float,
    min_load_bw: float = 0.1,
) -> CopShift:
    """Statistics of the COP shift of one trial.

    Parameters
    ----------
    time_s : trial clock, shape (n,), [s]
    delta_r_m : seat COP minus plate COP (= s F_x / F_y), shape (n,), [m]
    Fby_N : vertical chair force on the body, shape (n,), [N]
    seat_off_s, rise_start_s : events [s]; quiet sitting is before ``rise_start_s``
    body_weight_N : m g [N]
    min_load_bw : the shift is only meaningful while the seat carries load; samples
        with F_by below this fraction of body weight are ignored (the ratio F_x / F_y
        is undefined at seat-off)
    """
    loaded = (Fby_N >= min_load_bw * body_weight_N) & np.isfinite(delta_r_m)
    seated = loaded & (time_s < rise_start_s)
    if not seated.any():
        seated = loaded & (time_s < seat_off_s)
    before = loaded & (time_s < seat_off_s)
    if not before.any():
        return CopShift(float("nan"), float("nan"), float("nan"))
    abs_dr = np.abs(delta_r_m)
    i_max = np.flatnonzero(before)[np.argmax(abs_dr[before])]
    return CopShift(
        seated_m=float(np.median(abs_dr[seated])) if seated.any() else float("nan"),
        max_before_seat_off_m=float(abs_dr[i_max]),
        time_of_max_from_seat_off_s=float(time_s[i_max] - seat_off_s),
    )


@dataclass(frozen=True)
class LoadedTrial:
    """What one trial contributes: its forces and ratios, its COP shift and how it was got."""

    contact: TrialContact
    cop_shift: CopShift
    cop_source: str


def check_chair_force(table: pd.DataFrame, *, body_weight_N: float) -> None:
    """Raise ``TrialSkipped`` unless the table has a loaded chair plate.

    Parameters
    ----------
    table : sagittal table, optionally with ``chair_Fx_N``, ``chair_Fy_N`` [N]
    body_weight_N : m g [N]; the chair force must exceed 5 % of it somewhere
    """
    if not all(c in table.columns for c in CHAIR_COLUMNS):
        raise TrialSkipped("no chair plate (no chair_Fx_N / chair_Fy_N column)")
    Fx = table["chair_Fx_N"].to_numpy(float)
    Fy = table["chair_Fy_N"].to_numpy(float)
    if not (np.isfinite(Fx).any() and np.isfinite(Fy).any()):
        raise TrialSkipped("chair force columns hold no finite value")
    if not (np.nanmax(Fy) > 0.05 * body_weight_N):
        raise TrialSkipped("chair force never exceeds 5 % of body weight (chair not on the plate?)")


def trial_contact(
    table: pd.DataFrame,
    *,
    name: str,
    seat_off_s: float,
    rise_start_s: float | None,
    model: FourLinkModel,
    geometry: ContactGeometry,
    body_weight_N: float,
    lowpass_hz: float = KINEMATICS_LOWPASS_HZ,
) -> LoadedTrial:
    """Chair forces, contact ratios and COP shift of one trial with a chair plate.

    Parameters
    ----------
    table : sagittal table with ``time_s``, phi1..4 [rad], dphi1..4 [rad/s] and the chair
        force (``check_chair_force``); ``chair_COPx_m`` and ``chair_seat_COPx_m`` [m] used
        for the COP shift when present
    name : the trial's name
    seat_off_s : seat-off on the table's clock [s]
    rise_start_s : start of the selected rise [s] (quiet sitting is before it), or None
        (then 1 s before seat-off)
    model, geometry : the subject's model and contact reference lengths
    body_weight_N : m g [N]
    lowpass_hz : cut-off of ``smooth_trial`` on the link angles [Hz]; 0 uses the table's
        angles and rates as they are

    Raises
    ------
    TrialSkipped : seat-off outside the table's time span, NaN angles with a low-pass
    ValueError : the low-pass is impossible (``smooth_trial``)
    """
    check_chair_force(table, body_weight_N=body_weight_N)
    Fx = table["chair_Fx_N"].to_numpy(float)
    Fy = table["chair_Fy_N"].to_numpy(float)
    t = table["time_s"].to_numpy(float)
    if not (t[0] < seat_off_s <= t[-1]):
        raise TrialSkipped(f"seat-off {seat_off_s:.3f} s outside the table's time span")
    q = table[ANGLE_COLUMNS].to_numpy(float)
    dq = table[RATE_COLUMNS].to_numpy(float)
    if lowpass_hz > 0:
        if not np.isfinite(q).all():
            raise TrialSkipped("link angles contain NaN (cannot low-pass them)")
        q, dq, _, _ = smooth_trial(t, q, {}, cutoff_hz=lowpass_hz)
    lam = stretch_ratio(model, q, geometry)
    eta = displacement_ratio(model, q, geometry)
    dlam, deta = ratio_rates(model, q, dq, geometry)
    # missing force samples (NaN) are treated as no information: interpolate over them
    good = np.isfinite(Fx) & np.isfinite(Fy)
    if not good.all():
        Fx = np.interp(t, t[good], Fx[good])
        Fy = np.interp(t, t[good], Fy[good])
    trial = TrialContact(
        name=name,
        time_s=t,
        seat_off_s=float(seat_off_s),
        Fbx_N=Fx,
        Fby_N=Fy,
        lam=lam,
        eta=eta,
        dlam=dlam,
        deta=deta,
    )
    if "chair_COPx_m" in table.columns and "chair_seat_COPx_m" in table.columns:
        dr = table["chair_seat_COPx_m"].to_numpy(float) - table["chair_COPx_m"].to_numpy(float)
        dr_source = "chair_seat_COPx_m - chair_COPx_m"
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            dr = geometry.seat_height_m * Fx / Fy
        dr_source = "seat_height * Fx / Fy"
    shift = cop_shift(
        time_s=t,
        delta_r_m=dr,
        Fby_N=Fy,
        seat_off_s=float(seat_off_s),
        rise_start_s=rise_start_s if rise_start_s is not None else float(seat_off_s) - 1.0,
        body_weight_N=body_weight_N,
    )
    return LoadedTrial(contact=trial, cop_shift=shift, cop_source=dr_source)


def cop_summary(shifts: Sequence[tuple[str, CopShift]], source: str) -> dict:
    """The ``cop_shift`` block of the contact JSONs: means over trials and per trial."""
    seated = np.array([s.seated_m for _, s in shifts])
    peak = np.array([s.max_before_seat_off_m for _, s in shifts])
    return {
        "definition": "Delta r_x = seat COP - plate COP = s F_x / F_y (thesis 3.2.3), "
        f"from {source}; statistics while F_by >= 10 % BW",
        "seated_median_abs_m": float(np.nanmean(seated)),
        "max_abs_before_seat_off_m": float(np.nanmean(peak)),
        "max_abs_before_seat_off_max_m": float(np.nanmax(peak)),
        "thesis_seated_m": 0.007,
        "thesis_max_before_seat_off_m": 0.08,
        "per_trial": [
            {
                "trial": name,
                "seated_m": s.seated_m,
                "max_before_seat_off_m": s.max_before_seat_off_m,
                "time_of_max_from_seat_off_s": s.time_of_max_from_seat_off_s,
            }
            for name, s in shifts
        ],
    }
