"""OpenSim's inverse dynamics on exported files: the independent-engine check of ``sts invdyn``.

Needs the optional ``opensim`` package (imported here, on call). Two runs:

* ``inverse_dynamics_tool``: OpenSim's ``InverseDynamicsTool`` on the ``.osim``, the
  coordinates ``.mot`` and the ExternalLoads ``.xml``, as a lab would run it (OpenSim
  splines the coordinates itself and differentiates the spline; its own low-pass is off,
  ``lowpass_cutoff_frequency_for_coordinates = -1``, since the ``.mot`` holds the angles
  already filtered as ``sts invdyn`` filters them);
* ``inverse_dynamics_solver``: OpenSim's ``InverseDynamicsSolver`` on our own q, q', q''
  and the same loads, which isolates the model and loads from the differentiation.
"""

from __future__ import annotations

import re
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.opensim.export import OpenSimTrial, agreement
from sts_pipeline.opensim.mapping import COORDINATES


def _opensim():
    """The opensim module, quiet: warnings only, and no ``opensim.log`` in the working folder."""
    import opensim

    opensim.Logger.setLevelString("warn")
    opensim.Logger.removeFileSink()
    return opensim


def simtk_reason(exc: BaseException) -> str:
    """The one-line core of an OpenSim/SimTK exception text (several lines, C++ frames)."""
    text = str(exc)
    found = re.search(r"with error '([^']*)'", text)
    if found:
        return found.group(1)
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    detail = [ln for ln in lines if not ln.startswith(("std::exception", "SimTK Exception"))]
    return " ".join((detail or lines or [type(exc).__name__])[:2])


def load_model(osim: str | Path):
    """``opensim.Model`` of the file ``osim`` with the four coordinates of the export; an
    unreadable file (truncated, not XML, not a model) or another model is an InputError."""
    if not Path(osim).is_file():  # OpenSim reads a folder as std::bad_alloc
        raise InputError(osim, "is a folder, not a model file" if Path(osim).is_dir()
                         else "file not found")  # fmt: skip
    osim_mod = _opensim()
    try:
        model = osim_mod.Model(str(osim))
    except RuntimeError as exc:
        raise InputError(osim, f"not a readable OpenSim model ({simtk_reason(exc)})") from None
    names = {model.getCoordinateSet().get(k).getName()
             for k in range(model.getCoordinateSet().getSize())}  # fmt: skip
    missing = [c for c in COORDINATES if c not in names]
    if missing:
        raise InputError(osim, f"not a model of the export: no coordinate(s) {', '.join(missing)}")
    return model


def inverse_dynamics_tool(
    osim: str | Path, coordinates_mot: str | Path, loads_xml: str | Path | None
) -> tuple[np.ndarray, np.ndarray]:
    """Run InverseDynamicsTool; (time (n,) [s], generalised forces (n, 4) [N m]) in
    ``COORDINATES`` order (columns ``<coordinate>_moment``)."""
    osim_mod = _opensim()
    coords = osim_mod.TimeSeriesTable(str(coordinates_mot))
    times = np.asarray(coords.getIndependentColumn(), dtype=float)
    with tempfile.TemporaryDirectory() as tmp:
        model = load_model(osim)  # referenced here: the tool does not own it
        tool = osim_mod.InverseDynamicsTool()
        tool.setModel(model)
        tool.setCoordinatesFileName(str(coordinates_mot))
        if loads_xml is not None:
            tool.setExternalLoadsFileName(str(loads_xml))
        tool.setLowpassCutoffFrequency(-1.0)
        tool.setStartTime(float(times[0]))
        tool.setEndTime(float(times[-1]))
        tool.setResultsDir(tmp)
        tool.setOutputGenForceFileName("id.sto")
        if not tool.run():
            raise RuntimeError("InverseDynamicsTool.run() returned false")
        out = osim_mod.TimeSeriesTable(str(Path(tmp) / "id.sto"))
        t = np.asarray(out.getIndependentColumn(), dtype=float)
        cols = np.column_stack(
            [out.getDependentColumn(f"{c}_moment").to_numpy() for c in COORDINATES]
        )
    return t, cols


def inverse_dynamics_solver(
    osim: str | Path,
    loads_xml: str | Path | None,
    time_s: np.ndarray,
    coords: np.ndarray,
    speeds: np.ndarray,
    accelerations: np.ndarray,
) -> np.ndarray:
    """OpenSim's InverseDynamicsSolver frame by frame on given coordinates, speeds and
    accelerations (n, 4) [rad, rad/s, rad/s^2] (``COORDINATES`` order); (n, 4) [N m]."""
    osim_mod = _opensim()
    model = load_model(osim)
    if loads_xml is not None:
        # the loads file's data table, named relative to the loads file
        loads = osim_mod.ExternalLoads(str(loads_xml), True)
        data = osim_mod.Storage(str(Path(loads_xml).parent / loads.getDataFileName()))
        for k in range(loads.getSize()):
            force = loads.get(k).clone()
            force.setDataSource(data)
            model.addForce(force)
    state = model.initSystem()
    solver = osim_mod.InverseDynamicsSolver(model)
    cs = model.getCoordinateSet()
    order = [cs.getIndex(c) for c in COORDINATES]
    out = np.empty_like(np.asarray(coords, dtype=float))
    udot = osim_mod.Vector(len(COORDINATES), 0.0)
    for n, t in enumerate(time_s):
        state.setTime(float(t))
        for j, k in enumerate(order):
            cs.get(k).setValue(state, float(coords[n, j]), False)
            cs.get(k).setSpeedValue(state, float(speeds[n, j]))
        model.assemble(state)
        model.realizeVelocity(state)
        for j, k in enumerate(order):
            udot.set(k, float(accelerations[n, j]))
        tau = solver.solve(state, udot)
        out[n] = [tau.get(k) for k in order]
    return out


def check_table(
    time_s: np.ndarray, ours: np.ndarray, tool: np.ndarray, solver: np.ndarray
) -> pd.DataFrame:
    """The check's curves, (n, 4) each in ``COORDINATES`` order [N m, both sides]: ours
    (NaN where undefined), InverseDynamicsTool's and InverseDynamicsSolver's."""
    cols = {"time_s": np.asarray(time_s, float)}
    for name, x in (("sts", ours), ("opensim_tool", tool), ("opensim_solver", solver)):
        for j, c in enumerate(COORDINATES):
            cols[f"{c}_{name}_Nm"] = np.asarray(x, float)[:, j]
    return pd.DataFrame(cols)


@dataclass(frozen=True)
class IdCheck:
    """The check of one exported trial: the summary JSON's entries, the curves
    (``check_table``) and one line saying how it went (the stage logs it)."""

    summary: dict
    curves: pd.DataFrame
    message: str


def skipped_check() -> IdCheck:
    """The check without opensim: a ``skipped`` document and a table with no rows."""
    reason = "opensim not installed (pip install 'sts-pipeline[opensim]')"
    empty = np.zeros((0, len(COORDINATES)))
    return IdCheck(
        summary={"skipped": True, "reason": reason},
        curves=check_table(np.zeros(0), empty, empty, empty),
        message=f"OpenSim check skipped: {reason}",
    )


def id_check(ex: OpenSimTrial, osim_path: Path, mot: Path, loads: Path) -> IdCheck:
    """OpenSim's inverse dynamics (tool and solver) on the exported files of ``ex`` beside
    our torques. An ``InputError`` names the model if OpenSim rejects it (the files beside
    it are ours), or the ``.mot`` if the tool returns other frames."""
    t1 = time.perf_counter()
    try:
        t_tool, tool = inverse_dynamics_tool(osim_path, mot, loads)
        t2 = time.perf_counter()
        if t_tool.size != ex.time_s.size or not np.allclose(t_tool, ex.time_s, atol=1e-9):
            raise InputError(mot, "InverseDynamicsTool returned other frames than the .mot")
        solver = inverse_dynamics_solver(
            osim_path, loads, ex.time_s, ex.coordinates_rad, ex.speeds_rad_s,
            ex.accelerations_rad_s2,
        )  # fmt: skip
    except RuntimeError as exc:  # SimTK exceptions reach Python as RuntimeError
        raise InputError(
            osim_path, f"OpenSim's inverse dynamics failed on this model ({simtk_reason(exc)})"
        ) from None
    t3 = time.perf_counter()
    tool_fig = agreement(ex.moments_Nm, tool, ex.compare_mask)
    solver_fig = agreement(ex.moments_Nm, solver, ex.compare_mask, edge_frames=0)
    worst_all = max(v for v in tool_fig["max_abs_diff_all_frames_Nm"].values() if v is not None)
    message = (
        f"InverseDynamicsTool vs sts invdyn: max |diff| {tool_fig['worst_interior_Nm']:.3g} N m "
        f"(interior), {worst_all:.3g} N m (all); InverseDynamicsSolver on our rates: "
        f"{solver_fig['worst_interior_Nm']:.3g} N m"
    )
    summary = {
        "skipped": False,
        "inverse_dynamics_tool": {
            **tool_fig,
            "wall_time_s": t2 - t1,
            "lowpass_cutoff_frequency_for_coordinates": -1,
        },
        "inverse_dynamics_solver": {**solver_fig, "wall_time_s": t3 - t2},
        "units": "N m, both sides, generalised forces of the OpenSim coordinates",
    }
    return IdCheck(summary, check_table(ex.time_s, ex.moments_Nm, tool, solver), message)
