"""Table kinds that set a synthetic subject's estimates beside its truth (issue 33).

Read from a results tree (model/, sagittal/, contact/, invdyn/, truth/) and, for the two
figures the results tree does not copy (the true link angles and the true toe torque), from
the folder ``sts synth`` wrote for the subject: the block's ``synth=`` option, a folder
under the run's raw_dir holding one folder per subject (``synth=demo`` for the demo's
``raw/demo/thesis``, ...; ``sts docs-tables --raw`` gives the raw_dir).

Kinds (one row per subject that has a truth file, ``truth/S.json``):

- ``measurement``: segment lengths, masses and inertias of the model against the true
  body; link angles of the sagittal tables against the true ones; seat-off against the
  truth's (lambda = 1); b_x, b_y and the contact geometry L, R beside the truth's;
- ``contact``: the Gaussian and Kelvin-Voigt chair-law fits (contact/S/), the thesis's
  own parameters on the same data, and the seat-vs-plate COP shift while seated;
- ``invdyn``: inverse-dynamics torques (top-down with the measured chair force, and the
  reported route) against the true ones, the bottom-up - top-down difference and the
  whole-body residual (invdyn/S/T.parquet and .json).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.doctables.tables import DEG_PER_RAD, MM_PER_M, Table, _num, cell, option
from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_json, read_parquet
from sts_pipeline.io.layout import ResultsLayout
from sts_pipeline.io.torques import reported_torques
from sts_pipeline.model.joints import JOINT_NAMES

SEGMENTS = ("foot", "shank", "thigh", "hat")
LINKS = ("phi1", "phi2", "phi3", "phi4")
JOINTS4 = ("hip", "knee", "ankle", "toe")
JOINTS3 = ("hip", "knee", "ankle")
PERCENT = 100.0


def rms(x: np.ndarray) -> float:
    """Root mean square over the finite samples (NaN when there are none)."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x**2))) if x.size else math.nan


def span(values: Sequence[float], scale: float = 1.0, digits: int = 3) -> str:
    """``lo to hi`` of the finite values in display units (one value when they agree)."""
    v = [x * scale for x in values if np.isfinite(x)]
    if not v:
        return "–"
    lo, hi = cell(min(v), digits=digits), cell(max(v), digits=digits)
    return lo if lo == hi else f"{lo} to {hi}"


def slashed(values: Sequence[float], scale: float = 1.0, digits: int = 3) -> str:
    return "/".join(cell(v, scale, digits) for v in values)


def subjects_with_truth(results: Path) -> list[tuple[str, dict[str, Any]]]:
    """(subject, truth/S.json) for every synthetic subject of the tree, by name."""
    folder = results / "truth"
    if not folder.is_dir():
        raise InputError(folder, "no truth/ in the results tree (no synthetic subject)")
    out = [(p.stem, read_json(p)) for p in sorted(folder.glob("*.json"))]
    if not out:
        raise InputError(folder, "no truth/S.json (no synthetic subject)")
    return out


def truth_trials(results: Path, subject: str, truth: Mapping[str, Any]) -> list[str]:
    """The subject's true trials that the run has a sagittal table of."""
    lay = ResultsLayout(results)
    return [t for t in sorted(truth.get("trials", {})) if lay.sagittal(subject, t).is_file()]


def synth_folder(results: Path, options: Mapping[str, str], subject: str) -> Path:
    """The folder ``sts synth`` wrote for ``subject`` (``synth=`` option / subject)."""
    folder = Path(option(options, "synth", results)) / subject
    if not folder.is_dir():
        raise InputError(folder, "the synthetic subject's folder (sts synth) not found")
    return folder


def raw_truth(folder: Path, trial: str, columns: Sequence[str]) -> pd.DataFrame:
    """``T.truth.parquet`` of a synthetic trial with ``columns``."""
    return read_parquet(folder / f"{trial}.truth.parquet", columns=("time_s", *columns))


def on_clock(table: pd.DataFrame, truth: pd.DataFrame, column: str) -> np.ndarray:
    """The truth's ``column`` at the table's samples (linear between truth samples)."""
    t = table["time_s"].to_numpy(float)
    return np.interp(t, truth["time_s"].to_numpy(float), truth[column].to_numpy(float))


def _segments(model: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    return {s["name"]: s for s in model["segments"]}


def column_max(rows: Sequence[Sequence[float]], n: int) -> list[float]:
    """The largest finite value of each of ``n`` columns over the rows (NaN where none)."""
    out = []
    for k in range(n):
        v = [r[k] for r in rows if np.isfinite(r[k])]
        out.append(max(v) if v else math.nan)
    return out


def _largest(values: Sequence[float]) -> float:
    """The value of largest magnitude (signed)."""
    finite = [v for v in values if np.isfinite(v)]
    return max(finite, key=abs) if finite else math.nan


# ------------------------------------------------------------------ measurement
MEASUREMENT_HEADER = (
    "subject (trials)",
    "shank / thigh / HAT − truth [mm]",
    "mass − truth, largest [%]",
    "inertia − truth, largest [%]",
    "link-angle RMS φ1/φ2/φ3/φ4, worst trial [deg]",
    "seat-off − truth [ms]",
    "b_x / b_y [m] (truth)",
    "L / R [m] (truth)",
)


def measurement_row(results: Path, options: Mapping[str, str], subject: str, truth) -> tuple:
    lay = ResultsLayout(results)
    model = read_json(lay.model(subject))
    true_model = truth["model"]
    seg, tseg = _segments(model), _segments(true_model)
    d_len = [seg[n]["length_m"] - tseg[n]["length_m"] for n in ("shank", "thigh", "hat")]
    d_mass = [seg[n]["mass_kg"] / tseg[n]["mass_kg"] - 1 for n in SEGMENTS]
    d_j = [seg[n]["inertia_kg_m2"] / tseg[n]["inertia_kg_m2"] - 1 for n in SEGMENTS]
    trials = truth_trials(results, subject, truth)
    folder = synth_folder(results, options, subject)
    angle_rms, seat_off = [], []
    for trial in trials:
        table = read_parquet(lay.sagittal(subject, trial), columns=[f"{p}_rad" for p in LINKS])
        true = raw_truth(folder, trial, [f"{p}_rad" for p in LINKS])
        angle_rms.append([rms(table[f"{p}_rad"] - on_clock(table, true, f"{p}_rad"))
                          for p in LINKS])  # fmt: skip
        events = read_json(lay.events(subject, trial))
        seat_off.append(_num(events.get("seat_off_s")) - _num(truth["trials"][trial]["seat_off_s"]))
    worst = column_max(angle_rms, len(LINKS))
    g, tg = model["contact_geometry"], true_model["contact_geometry"]
    return (
        f"{subject} ({len(trials)})",
        " / ".join(cell(v, MM_PER_M, 2) for v in d_len),
        cell(_largest(d_mass), PERCENT, 2),
        cell(_largest(d_j), PERCENT, 2),
        slashed(worst, DEG_PER_RAD, 2),
        span(seat_off, 1e3, 2),
        f"{cell(model['b_x_m'], digits=4)} / {cell(model['b_y_m'], digits=3)} "
        f"({cell(true_model['b_x_m'], digits=4)} / {cell(true_model['b_y_m'], digits=3)})",
        f"{cell(g['L_m'], digits=4)} / {cell(g['R_m'], digits=4)} "
        f"({cell(tg['L_m'], digits=4)} / {cell(tg['R_m'], digits=4)})",
    )


def measurement_table(results: Path, options: Mapping[str, str]) -> Table:
    """Per synthetic subject: the subject model and the sagittal tables against the truth."""
    rows = tuple(measurement_row(results, options, s, tr) for s, tr in subjects_with_truth(results))
    return Table(MEASUREMENT_HEADER, rows, _sources(results, "model", "sagittal", "truth"))


# ---------------------------------------------------------------------- contact
CONTACT_HEADER = (
    "subject",
    "Gaussian RMSE vertical / horizontal [% BW]",
    "Gaussian R² v / h",
    "Kelvin-Voigt RMSE v / h [% BW]",
    "Kelvin-Voigt R² v / h",
    "Kelvin-Voigt vertical μ1 / μ2 [N], c [N s/m]",
    "thesis Tables 3.4-3.5 (Gaussian) / 3.2-3.3 (K-V) on these data, RMSE v / h [% BW]",
    "seat - plate COP, seated [mm]",
)


def contact_row(results: Path, subject: str) -> tuple:
    lay = ResultsLayout(results)
    gauss, kv = read_json(lay.contact(subject)), read_json(lay.contact(subject, "kelvin_voigt"))
    parts = ("vertical", "horizontal")
    try:
        v = kv["vertical"]
        return (
            subject,
            " / ".join(cell(gauss[p]["rmse_pct_bw"], digits=2) for p in parts),
            " / ".join(f"{_num(gauss[p]['r2']):.4f}" for p in parts),
            " / ".join(cell(kv[p]["rmse_pct_bw"], digits=2) for p in parts),
            " / ".join(f"{_num(kv[p]['r2']):.3f}" for p in parts),
            f"{cell(v['mu1_N'])} / {cell(v['mu2_N'])}, {cell(v['c_N_s_m'])}",
            " / ".join(
                " / ".join(cell(law["reference_thesis"][p]["rmse_pct_bw"], digits=2) for p in parts)
                for law in (gauss, kv)
            ),
            cell(gauss["cop_shift"]["seated_median_abs_m"], MM_PER_M, 2),
        )
    except (KeyError, TypeError) as exc:
        raise InputError(lay.contact_dir(subject), f"not a contact fit ({exc!r} missing)") from None


def contact_table(results: Path, options: Mapping[str, str]) -> Table:
    """Per subject with contact fits (contact/S/): fit quality, parameters, COP shift."""
    folder = results / "contact"
    subjects = sorted(p.name for p in folder.iterdir() if p.is_dir()) if folder.is_dir() else []
    if not subjects:
        raise InputError(folder, "no contact fits in the results tree (the workflow's contact)")
    rows = tuple(contact_row(results, s) for s in subjects)
    return Table(CONTACT_HEADER, rows, (folder,))


# ---------------------------------------------------------------------- invdyn
INVDYN_HEADER = (
    "subject (trials)",
    "top-down − truth, hip/knee/ankle/toe [N m/side]",
    "reported − truth, hip/knee/ankle",
    "bottom-up − top-down, knee/ankle",
    "whole-body residual [% BW]",
)


def _invdyn_trial(lay: ResultsLayout, folder: Path, subject: str, trial: str) -> tuple:
    """(top-down - truth per joint, reported - truth, bottom-up - top-down knee/ankle,
    whole-body residual) of one trial, RMS over the trial."""
    inv_path = lay.invdyn(subject, trial)
    inv = read_parquet(inv_path, columns=[f"tau_{j}_measured_Nm_per_side" for j in JOINTS4])
    true = raw_truth(folder, trial, [f"tau_{j}_Nm_per_side" for j in JOINTS4])
    copied = read_parquet(lay.truth_trial(subject, trial))
    for j in JOINTS3:  # the results tree's truth is the synth's (a check on the join)
        a = on_clock(copied, true, f"tau_{j}_Nm_per_side")
        if not np.allclose(a, copied[f"tau_{j}_true_Nm_per_side"], atol=1e-9, equal_nan=True):
            where = folder / f"{trial}.truth.parquet"
            raise InputError(where, f"its {j} torque is not truth/{subject}/{trial}.parquet's")
    truth = {j: on_clock(inv, true, f"tau_{j}_Nm_per_side") for j in JOINTS4}
    top = [rms(inv[f"tau_{j}_measured_Nm_per_side"] - truth[j]) for j in JOINTS4]
    rep = reported_torques(inv)
    reported = [
        rms(rep.tau_Nm_per_side[:, JOINT_NAMES.index(j)] - truth[j])
        if rep is not None
        else math.nan
        for j in JOINTS3
    ]
    js = read_json(inv_path.with_suffix(".json"))
    diff = (js.get("bottom_up") or {}).get("difference_rms_Nm_per_side") or {}
    bottom_up = [_num(diff.get(j)) for j in ("knee", "ankle")]
    return top, reported, bottom_up, _num(js.get("residual_rms_pct_bw"))


def invdyn_row(results: Path, options: Mapping[str, str], subject: str, truth) -> tuple:
    lay = ResultsLayout(results)
    folder = synth_folder(results, options, subject)
    trials = [t for t in truth_trials(results, subject, truth) if lay.invdyn(subject, t).is_file()]
    per = [_invdyn_trial(lay, folder, subject, t) for t in trials]
    return (
        f"{subject} ({len(trials)})",
        slashed(column_max([p[0] for p in per], len(JOINTS4))),
        slashed(column_max([p[1] for p in per], len(JOINTS3))),
        slashed(column_max([p[2] for p in per], 2)),
        span([p[3] for p in per], digits=2),
    )


def invdyn_table(results: Path, options: Mapping[str, str]) -> Table:
    """Per synthetic subject: RMS of the torques against the truth, worst trial, whole trial."""
    rows = tuple(invdyn_row(results, options, s, tr) for s, tr in subjects_with_truth(results))
    return Table(INVDYN_HEADER, rows, _sources(results, "invdyn", "truth"))


def _sources(results: Path, *folders: str) -> tuple[Path, ...]:
    return tuple(results / f for f in folders)
