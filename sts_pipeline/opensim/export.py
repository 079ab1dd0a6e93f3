"""One trial in OpenSim's terms: coordinates, loads and our inverse dynamics (pure core).

Data in, data out (tables, no paths): :func:`export_trial` takes a sagittal table and the
``sts invdyn`` table of the same trial and returns what ``sts export-opensim`` writes.

Choices (docs/opensim.md):

* The coordinates are the link angles low-passed exactly as ``sts invdyn`` low-passes
  them (``signal.smooth_trial`` at the same cut-off), so OpenSim and ``sts invdyn`` see
  the same motion; the foot-plate signals get the same filter.
* The chair force is the one ``sts invdyn`` used for its ``measured`` torques
  (``Fb{x,y}_measured_N``, already filtered); without a chair plate it is the modelled
  force (``Fb{x,y}_model_N``). Frames where it is unknown (NaN: before seat-off without a
  chair plate) carry zero in the loads table and are left out of the comparison. The
  measured force also carries invdyn's chair couple (``chair_couple_measured_Nm``, the
  force at its measured COP; zero with ``--chair-point model``) as a torque on the thigh.
* Our torques in OpenSim's terms (the ``.sto``): the generalised forces of OpenSim's
  coordinates with these loads, i.e. the both-sides joint torques of ``sts invdyn``;
  with a foot plate the toe moment includes the foot-plate reaction, which is the eq. 5.4
  toe torque ``2 * tau_toe_post_Nm_per_side``. Frames without a foot moment (vertical
  force below the COP threshold) carry zero moment and are left out of the toe
  comparison.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.trial import Trial
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import phi_cols
from sts_pipeline.opensim.loads import external_loads_document, loads_columns
from sts_pipeline.opensim.mapping import COORDINATES, coordinates_from_phi
from sts_pipeline.opensim.storage import write_table
from sts_pipeline.signal import smooth_trial

ANGLES = phi_cols()
#: The columns of the ``sts invdyn`` table that ``export_trial`` reads.
INVDYN_COLUMNS = ["time_s", "Fbx_measured_N", "Fby_measured_N", "Fbx_model_N", "Fby_model_N"]
INVDYN_COLUMNS += [f"tau_{j}_{s}_Nm_per_side" for s in ("measured", "model") for j in COORDINATES]
FEET = ("feet_Fx_N", "feet_Fy_N", "feet_Mz_Nm")
#: Frames at each end left out of the agreement figure: OpenSim's GCV quintic spline and
#: our not-a-knot quintic spline differ in their end conditions; the difference in the
#: accelerations decays by a factor ~2.3 per frame from each end (demo: 4.7 N m at the
#: first frame, 0.04 N m at the fifth, < 3e-4 N m from the tenth; docs/opensim.md).
EDGE_FRAMES = 5


@dataclass(frozen=True)
class OpenSimTrial:
    """One trial ready for OpenSim.

    Attributes
    ----------
    time_s : (n,) [s]
    coordinates_rad : OpenSim coordinates (toe, ankle, knee, hip), (n, 4) [rad]
    speeds_rad_s, accelerations_rad_s2 : their rates from the same quintic spline as
        ``sts invdyn`` (for ``InverseDynamicsSolver``), (n, 4)
    loads : columns of the ExternalLoads table (``loads.loads_columns``)
    has_feet : whether the loads include the foot plate
    moments_Nm : our generalised forces of the coordinates, (n, 4) [N m] (NaN where
        ``sts invdyn`` has none)
    compare_mask : (n, 4) bool, where the comparison is meaningful
    chair_source : "measured" | "model"
    notes : what was filled or left out
    """

    time_s: np.ndarray
    coordinates_rad: np.ndarray
    speeds_rad_s: np.ndarray
    accelerations_rad_s2: np.ndarray
    loads: dict[str, np.ndarray]
    has_feet: bool
    moments_Nm: np.ndarray
    compare_mask: np.ndarray
    chair_source: str
    notes: tuple[str, ...]

    def moment_columns(self) -> dict[str, np.ndarray]:
        """The ``.sto`` columns, named as InverseDynamicsTool names its output."""
        return {f"{c}_moment": self.moments_Nm[:, j] for j, c in enumerate(COORDINATES)}


def export_trial(
    model: FourLinkModel, sagittal: pd.DataFrame, invdyn: pd.DataFrame, *, lowpass_hz: float
) -> OpenSimTrial:
    """The OpenSim view of one trial (see the module docstring).

    Parameters
    ----------
    model : the subject model
    sagittal : the trial's sagittal table (``time_s``, ``phi{i}_rad``, optional ``feet_*``)
    invdyn : the trial's ``sts invdyn`` table (same frames)
    lowpass_hz : the cut-off ``sts invdyn`` used (0: none, the sagittal table's rates)

    Raises
    ------
    ValueError : tables of different lengths or times, NaN angles, a bad cut-off
    """
    t = sagittal["time_s"].to_numpy(float)
    if len(invdyn) != t.size or not np.allclose(invdyn["time_s"].to_numpy(float), t):
        raise ValueError("the invdyn table is not on the sagittal table's frames")
    q = sagittal[ANGLES].to_numpy(float)
    if not np.isfinite(q).all():
        raise ValueError("link angles contain NaN")
    has_feet = {"feet_Fx_N", "feet_Fy_N"} <= set(sagittal.columns)
    signals = {c: sagittal[c].to_numpy(float) for c in FEET if c in sagittal.columns}
    if has_feet and "feet_Mz_Nm" not in signals and "feet_COPx_m" in sagittal.columns:
        signals["feet_Mz_Nm"] = sagittal["feet_COPx_m"].to_numpy(float) * signals["feet_Fy_N"]
    if lowpass_hz > 0:
        q, dq, ddq, signals = smooth_trial(t, q, signals, cutoff_hz=lowpass_hz)
    else:
        dq = sagittal[phi_cols(1)].to_numpy(float)
        ddq = sagittal[phi_cols(2)].to_numpy(float)
    notes: list[str] = []

    measured = invdyn[["Fbx_measured_N", "Fby_measured_N"]].to_numpy(float)
    source = "measured" if np.isfinite(measured).any() else "model"
    chair = (
        measured if source == "measured" else invdyn[["Fbx_model_N", "Fby_model_N"]].to_numpy(float)
    )
    chair_known = np.isfinite(chair).all(axis=1)
    if not chair_known.all():
        notes.append(
            f"chair force unknown on {int((~chair_known).sum())} frames: "
            "zero in the loads, not compared"
        )

    n = t.size
    moments = np.column_stack(
        [
            2.0 * invdyn[f"tau_{j}_{source}_Nm_per_side"].to_numpy(float)
            for j in ("toe", "ankle", "knee", "hip")
        ]
    )
    mask = np.repeat(chair_known[:, None], 4, axis=1)
    feet_N = mz = None
    if has_feet:
        feet_N = np.column_stack([signals["feet_Fx_N"], signals["feet_Fy_N"]])
        mz = signals.get("feet_Mz_Nm", np.full(n, np.nan))
        mz_known = np.isfinite(mz)
        if not mz_known.all():
            notes.append(
                f"foot moment unknown on {int((~mz_known).sum())} frames: zero, toe not compared"
            )
        moments[:, 0] = 2.0 * invdyn["tau_toe_post_Nm_per_side"].to_numpy(float)
        mask[:, 0] &= mz_known
        mz = np.where(mz_known, mz, 0.0)
    mask &= np.isfinite(moments)
    # the couple that puts the measured chair force at its measured COP (invdyn --chair-point)
    couple = np.zeros(n)
    if source == "measured" and "chair_couple_measured_Nm" in invdyn.columns:
        couple = np.nan_to_num(invdyn["chair_couple_measured_Nm"].to_numpy(float))
    chair_N = np.where(chair_known[:, None], chair, 0.0)
    loads = loads_columns(model, chair_N, feet_N, mz, chair_couple_Nm=couple)
    return OpenSimTrial(
        time_s=t,
        coordinates_rad=coordinates_from_phi(q),
        speeds_rad_s=coordinates_from_phi(dq),
        accelerations_rad_s2=coordinates_from_phi(ddq),
        loads=loads,
        has_feet=has_feet,
        moments_Nm=moments,
        compare_mask=mask,
        chair_source=source,
        notes=tuple(notes),
    )


def opensim_trial(
    model: FourLinkModel,
    trial: Trial,
    invdyn: pd.DataFrame,
    *,
    lowpass_hz: float,
    invdyn_file: str | Path = "the invdyn table",
) -> OpenSimTrial:
    """``export_trial`` on a read trial (``io.trial.read_trial``) and its invdyn table (the
    stages' shared step; ``invdyn_file`` names that table in the messages).

    Raises ``InputError`` naming the file for a mismatch or an impossible low-pass.
    """
    sag = trial.table
    if len(invdyn) != len(sag) or not np.allclose(invdyn["time_s"], sag["time_s"]):
        raise InputError(invdyn_file, f"not on the frames of {trial.path}")
    try:
        return export_trial(model, sag, invdyn, lowpass_hz=float(lowpass_hz or 0.0))
    except ValueError as exc:
        raise InputError(trial.path, str(exc)) from None


def write_trial_files(ex: OpenSimTrial, files: dict[str, Path], *, trial: str) -> None:
    """Write the trial's OpenSim files: ``files`` maps the kinds ``coordinates`` (``.mot``,
    degrees), ``loads_table`` (``.mot``), ``loads`` (ExternalLoads ``.xml``, which names the
    loads table by its file name, so the files keep their final names) and ``invdyn``
    (our torques, ``.sto``) to their paths (``io.layout.OPENSIM_TRIAL_FILES``)."""
    deg = {c: np.degrees(ex.coordinates_rad[:, j]) for j, c in enumerate(COORDINATES)}
    write_table(files["coordinates"], ex.time_s, deg, name=trial, in_degrees=True)
    write_table(files["loads_table"], ex.time_s, ex.loads, name=f"{trial}_loads", in_degrees=False)
    external_loads_document(files["loads_table"].name, feet=ex.has_feet, chair_torque=True).write(
        files["loads"], xml_declaration=True, encoding="UTF-8"
    )
    write_table(
        files["invdyn"],
        ex.time_s,
        ex.moment_columns(),
        name=f"{trial}_invdyn",
        in_degrees=False,
        allow_nan=True,
    )


def agreement(
    ours_Nm: np.ndarray, theirs_Nm: np.ndarray, mask: np.ndarray, *, edge_frames: int = EDGE_FRAMES
) -> dict[str, object]:
    """Max and RMS |theirs - ours| per coordinate [N m], inside and over the whole trial.

    ``interior`` leaves out ``edge_frames`` frames at each end (spline end conditions);
    entries are None for a coordinate without compared frames.
    """
    d = np.where(mask, np.asarray(theirs_Nm, float) - np.asarray(ours_Nm, float), np.nan)
    inner = d.copy()
    inner[:edge_frames] = np.nan
    inner[d.shape[0] - edge_frames :] = np.nan

    def stats(x: np.ndarray) -> tuple[dict, dict]:
        peak, rms = {}, {}
        for j, c in enumerate(COORDINATES):
            col = x[:, j][np.isfinite(x[:, j])]
            peak[c] = float(np.abs(col).max()) if col.size else None
            rms[c] = float(np.sqrt(np.mean(col**2))) if col.size else None
        return peak, rms

    peak_in, rms_in = stats(inner)
    peak_all, rms_all = stats(d)
    worst = [v for v in peak_in.values() if v is not None]
    return {
        "max_abs_diff_Nm": peak_in,
        "rms_diff_Nm": rms_in,
        "max_abs_diff_all_frames_Nm": peak_all,
        "rms_diff_all_frames_Nm": rms_all,
        "worst_interior_Nm": max(worst) if worst else None,
        "edge_frames_left_out": edge_frames,
        "n_frames_compared": {
            c: int(np.isfinite(inner[:, j]).sum()) for j, c in enumerate(COORDINATES)
        },
    }
