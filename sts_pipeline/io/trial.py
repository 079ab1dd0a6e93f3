"""One reader of a trial: the sagittal table plus its events JSON (docs/contracts.md,
"sagittal"), with one set of checks, and pure functions that smooth and window a read trial.

Every stage that works on a measured trial (model, contact, invdyn, simulate, what-if,
baseline, template, predict, validate-prediction) reads it with :func:`read_trial`, so a
bad file fails the same way whichever stage reads it first: one ``InputError`` line naming
the table or the events file and the problem (docs/cli_errors.md, "Trial files"). The
checks are the strictest that every table and events file the sagittal stage writes pass:

- the table: readable, numeric, ``time_s`` finite and strictly increasing
  (``io.files.read_parquet``), at least ``MIN_FRAMES`` samples, the link angles
  ``phi1_rad .. phi4_rad`` finite at every sample, and every further column the caller
  needs present with at least one finite value;
- the events: a JSON object whose event times lie on the table's clock
  (``io.plausibility.check_events``), ``rises`` (when given) a list of rises each with
  numeric ``start_s`` before ``standing_s``, and a ``selected_rise`` that indexes it.
  A stage that needs a rise (baseline, contact, template) says so when it has none.

:func:`smoothed` low-passes the angles and re-derives their rates (``signal.smooth_trial``,
the bandwidth every dynamics stage shares); :func:`trial_window` is the simulated window
of ``kinematics.windows`` for the trial and :func:`cut` keeps its samples. They take a
``Trial`` (data), never a path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_json, read_parquet
from sts_pipeline.io.layout import events_path as events_beside
from sts_pipeline.io.plausibility import MIN_FRAMES, check_events
from sts_pipeline.kinematics.windows import (
    WINDOW_POST_S,
    WINDOW_PRE_S,
    SimulationWindow,
    simulation_window,
)
from sts_pipeline.model.joints import phi_cols
from sts_pipeline.signal import smooth_trial


@dataclass(frozen=True, kw_only=True, eq=False)
class Trial:
    """A sagittal table and its events, checked (module docstring).

    Attributes
    ----------
    path : the sagittal table
    events_path : the events JSON read with it, or None when none was read
    table : the table (every column of the file)
    time_s : sample times, (n,) [s]
    phi : link angles phi1..phi4, (n, 4) [rad]
    dphi, ddphi : their rates and accelerations, (n, 4) [rad/s, rad/s^2]: the table's
        quintic-spline ones (None when the table has none) or, after :func:`smoothed`,
        those of the low-passed angles
    events : the events JSON ({} when none was read)
    rises : the events' rises (empty when none was read or the events have none)
    selected_rise : index of the selected rise in ``rises``, None without rises
    lowpass_hz : the cut-off the angles were low-passed at [Hz], 0 for the table's own
    """

    path: Path
    events_path: Path | None
    table: pd.DataFrame
    time_s: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray | None
    ddphi: np.ndarray | None
    events: Mapping[str, Any]
    rises: tuple[Mapping[str, Any], ...]
    selected_rise: int | None
    lowpass_hz: float = 0.0

    @property
    def name(self) -> str:
        """The trial's name: the table's file stem."""
        return self.path.stem

    @property
    def rise(self) -> Mapping[str, Any] | None:
        """The selected rise of the events (None when no events were read)."""
        return None if self.selected_rise is None else self.rises[self.selected_rise]

    def column(self, name: str) -> np.ndarray | None:
        """A column of the table as floats, or None when the table has none."""
        return self.table[name].to_numpy(float) if name in self.table.columns else None

    def files(self) -> list[Path]:
        """The files read: the table and, when read, its events (for the provenance)."""
        return [self.path] + ([self.events_path] if self.events_path is not None else [])


def read_trial(
    sagittal: str | Path,
    *,
    events: str | Path | None = None,
    columns: Sequence[str] = (),
    events_optional: bool = False,
) -> Trial:
    """Read and check a sagittal table and its events JSON (module docstring).

    Parameters
    ----------
    sagittal : the sagittal table
    events : its events JSON (default: beside the table, ``io.layout.events_path``)
    columns : further columns the caller needs: present, each with a finite value
    events_optional : a missing events file beside the table is no error (``events`` not
        given): the trial then has no events (``events_path`` None)

    Raises
    ------
    InputError : one line naming the table or the events file and the problem
    """
    path = Path(sagittal)
    angles, rates, accels = phi_cols(0), phi_cols(1), phi_cols(2)
    extra = [c for c in columns if c not in ("time_s", *angles)]
    table = read_parquet(path, columns=["time_s", *angles, *extra])
    t = table["time_s"].to_numpy(float)
    if len(t) < MIN_FRAMES:
        raise InputError(
            path, f"{len(t)} sample(s): a trial needs at least {MIN_FRAMES} (the angle "
            "smoothing and the low-pass filter need them)",
        )  # fmt: skip
    phi = table[angles].to_numpy(float)
    if not np.isfinite(phi).all():
        raise InputError(path, "phi1..phi4 are not finite at every sample")
    empty = [c for c in extra if not np.isfinite(table[c].to_numpy(float)).any()]
    if empty:
        raise InputError(path, f"no finite value in column(s) {', '.join(empty)}")
    has_rates = all(c in table.columns for c in rates + accels)
    trial = Trial(
        path=path, events_path=None, table=table, time_s=t, phi=phi,
        dphi=table[rates].to_numpy(float) if has_rates else None,
        ddphi=table[accels].to_numpy(float) if has_rates else None,
        events={}, rises=(), selected_rise=None,
    )  # fmt: skip
    ev_path = Path(events) if events is not None else events_beside(path)
    if events is None and events_optional and not ev_path.is_file():
        return trial
    doc = read_json(ev_path)
    check_events(ev_path, doc, path, t)
    rises, selected = _checked_rises(ev_path, doc)
    return replace(trial, events_path=ev_path, events=doc, rises=rises, selected_rise=selected)


def _number(value: Any) -> float | None:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    return float(value) if ok and math.isfinite(value) else None


def _checked_rises(path: Path, events: Mapping[str, Any]) -> tuple[tuple, int | None]:
    """The events' rises and the selected one's index, checked (module docstring)."""
    rises = events.get("rises")
    if rises is None or rises == []:  # events without rises (invdyn): no selected rise
        return (), None
    if not isinstance(rises, list):
        raise InputError(path, f"'rises' must be a list of rises, got {rises!r:.60}")
    for k, rise in enumerate(rises):
        start = _number(rise.get("start_s")) if isinstance(rise, Mapping) else None
        standing = _number(rise.get("standing_s")) if isinstance(rise, Mapping) else None
        if start is None or standing is None or not start < standing:
            raise InputError(
                path, f"rises[{k}] needs numeric start_s before standing_s: {rise!r:.60}"
            )
    selected = events.get("selected_rise", 0)
    if isinstance(selected, bool) or not isinstance(selected, int):
        raise InputError(path, f"selected_rise {selected!r} is not one of the {len(rises)} rise(s)")
    if not 0 <= selected < len(rises):
        raise InputError(path, f"selected_rise {selected!r} is not one of the {len(rises)} rise(s)")
    return tuple(rises), selected


def smoothed(trial: Trial, cutoff_hz: float) -> Trial:
    """The trial with its link angles low-passed at ``cutoff_hz`` over the whole trial and
    their rates and accelerations re-derived (``signal.smooth_trial``, as ``sts invdyn``);
    0 keeps the table's angles and rates.

    Raises ``InputError`` naming the table when the low-pass is impossible on it (cut-off
    not below the Nyquist frequency).
    """
    if not cutoff_hz > 0:
        return trial
    try:
        phi, dphi, ddphi, _ = smooth_trial(trial.time_s, trial.phi, {}, cutoff_hz=cutoff_hz)
    except ValueError as exc:
        raise InputError(trial.path, str(exc)) from None
    return replace(trial, phi=phi, dphi=dphi, ddphi=ddphi, lowpass_hz=float(cutoff_hz))


def trial_window(
    trial: Trial,
    *,
    chair_force: str,
    t_end_s: float = math.inf,
    pre_s: float = WINDOW_PRE_S,
    post_s: float = WINDOW_POST_S,
    whole: bool = False,
) -> SimulationWindow:
    """The simulated window of the trial (``kinematics.windows.simulation_window`` on its
    rises, selected rise and hip height); an impossible window is an ``InputError`` naming
    the events file (the table without events)."""
    try:
        return simulation_window(
            time_s=trial.time_s, rises=list(trial.rises) or None,
            selected=trial.selected_rise, t_end_s=t_end_s, chair_force=chair_force,
            pre_s=pre_s, post_s=post_s, hip_y_m=trial.column("hip_y_m"), whole=whole,
        )  # fmt: skip
    except ValueError as exc:
        raise InputError(trial.events_path or trial.path, str(exc)) from None


def in_window(window: SimulationWindow, t: np.ndarray, *series: np.ndarray) -> list[np.ndarray]:
    """t and each of ``series`` (rows = samples of t) restricted to the window."""
    keep = (t >= window.start_s - 1e-9) & (t <= window.end_s + 1e-9)
    return [t[keep], *(x[keep] for x in series)]


def cut(trial: Trial, window: SimulationWindow) -> Trial:
    """The trial's samples inside ``window`` (its table rows, angles and rates)."""
    t = trial.time_s
    keep = (t >= window.start_s - 1e-9) & (t <= window.end_s + 1e-9)
    return replace(
        trial, table=trial.table[keep].reset_index(drop=True), time_s=t[keep],
        phi=trial.phi[keep], dphi=None if trial.dphi is None else trial.dphi[keep],
        ddphi=None if trial.ddphi is None else trial.ddphi[keep],
    )  # fmt: skip


def seat_off_s(trial: Trial) -> float:
    """The trial's seat-off [s]: the events' ``seat_off_s`` (the selected rise's when absent),
    on the table's clock; otherwise an ``InputError`` naming the events file (what ``sts
    model`` builds on)."""
    rise = trial.rise or {}
    so = trial.events.get("seat_off_s", rise.get("seat_off_s"))
    where = trial.events_path or trial.path
    if _number(so) is None:
        raise InputError(where, f"seat_off_s {so!r} is not a number")
    t = trial.time_s
    if not t[0] <= so <= t[-1]:
        span = f"{t[0]:g}..{t[-1]:g} s"
        raise InputError(where, f"seat_off_s {so:.4g} s is outside {trial.path}'s time span {span}")
    return float(so)


def need_rise(trial: Trial) -> Mapping[str, Any]:
    """The selected rise of a trial whose events were read; an ``InputError`` naming the
    events file when they hold no rises (every stage but ``sts invdyn`` needs one)."""
    if trial.rise is None:
        raise InputError(trial.events_path or trial.path, "no rises in the events file")
    return trial.rise
