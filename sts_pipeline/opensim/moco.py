"""MocoTrack of a measured rise on the exported model: OpenSim Moco as a peer method.

Needs the optional ``opensim`` package (imported on call). The problem: the subject's
``.osim`` with one CoordinateActuator per coordinate (``model_xml.coordinate_actuators``),
the chair force as a prescribed external load (ExternalLoads, ``loads``), states tracking
of the measured coordinates and speeds (the low-passed link angles ``sts invdyn`` uses)
plus a control-effort cost, on the same window as the OSC run. Solver settings are
:class:`MocoSettings`; ``MocoTrack.initialize()`` quietly sets tolerances to 1e-2, which
leaves torques off by up to ~100 N m, so they are set again after it (docs/opensim.md).
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sts_pipeline.opensim.mapping import COORDINATES
from sts_pipeline.opensim.settings import MocoSettings  # declared there
from sts_pipeline.progress import timestamped_stdout


@dataclass(frozen=True)
class MocoResult:
    """The MocoTrack solution on its mesh.

    time_s (k,), coordinates_rad, speeds_rad_s (k, 4) in ``COORDINATES`` order,
    torques_Nm (k, 4) actuator torques (control x optimal force, both sides), and the
    solver's report in scipy's words (``success``, ``status``, ``message``, ``nit``).
    """

    time_s: np.ndarray
    coordinates_rad: np.ndarray
    speeds_rad_s: np.ndarray
    torques_Nm: np.ndarray
    success: bool
    status: str
    message: str
    nit: int
    solver_time_s: float
    wall_time_s: float
    n_mesh_intervals: int


def _state(coord: str, kind: str) -> str:
    return f"/jointset/{coord}/{coord}/{kind}"


def moco_track(
    osim_with_actuators: str | Path,
    loads_xml: str | Path | None,
    reference_sto: str | Path,
    *,
    t_start_s: float,
    t_end_s: float,
    bounds_rad: np.ndarray,
    settings: MocoSettings,
    workdir: str | Path,
) -> MocoResult:
    """Solve the tracking problem.

    Parameters
    ----------
    osim_with_actuators : ``.osim`` with CoordinateActuators ``tau_<coordinate>``
    loads_xml : ExternalLoads of the chair force, or None
    reference_sto : states reference in radians, columns ``/jointset/<c>/<c>/value`` and
        ``/speed`` (``reference_columns``)
    t_start_s, t_end_s : window [s]
    bounds_rad : (4, 2) coordinate bounds [rad]
    settings : solver settings
    workdir : folder where Moco writes its files (``MocoTrack`` writes the tracked states
        into the working folder, so the solve runs there)
    """
    with contextlib.chdir(workdir):
        return _solve(
            osim_with_actuators, loads_xml, reference_sto, t_start_s, t_end_s, bounds_rad, settings
        )


def _solve(
    osim_with_actuators,
    loads_xml,
    reference_sto,
    t_start_s,
    t_end_s,
    bounds_rad,
    settings: MocoSettings,
) -> MocoResult:
    import opensim as osim

    osim.Logger.setLevelString("warn")
    osim.Logger.removeFileSink()
    t0 = time.perf_counter()
    processor = osim.ModelProcessor(str(Path(osim_with_actuators).resolve()))
    if loads_xml is not None:
        processor.append(osim.ModOpAddExternalLoads(str(Path(loads_xml).resolve())))
    track = osim.MocoTrack()
    track.setName("sts_moco")
    track.setModel(processor)
    track.setStatesReference(osim.TableProcessor(str(Path(reference_sto).resolve())))
    track.set_states_global_tracking_weight(settings.tracking_weight)
    track.set_allow_unused_references(True)
    track.set_track_reference_position_derivatives(False)
    track.set_apply_tracked_states_to_guess(True)
    track.set_initial_time(float(t_start_s))
    track.set_final_time(float(t_end_s))
    track.set_mesh_interval(settings.mesh_interval_s)
    study = track.initialize()
    problem = study.updProblem()
    effort = osim.MocoControlGoal.safeDownCast(problem.updGoal("control_effort"))
    effort.setWeight(settings.effort_weight)
    for j, c in enumerate(COORDINATES):
        lo, hi = (float(v) for v in bounds_rad[j])
        problem.setStateInfo(_state(c, "value"), [lo, hi])
        problem.setStateInfo(_state(c, "speed"), [-20.0, 20.0])
    solver = osim.MocoCasADiSolver.safeDownCast(study.updSolver())
    # initialize() set 1e-2; the tolerances that make the torques usable (docs/opensim.md)
    solver.set_optim_convergence_tolerance(settings.tolerance)
    solver.set_optim_constraint_tolerance(settings.tolerance)
    solver.set_optim_max_iterations(settings.max_iterations)
    solver.set_transcription_scheme(settings.transcription)
    solver.set_parallel(settings.threads)
    n_mesh = int(solver.get_num_mesh_intervals())
    with timestamped_stdout("INFO moco.ipopt: "):  # IPOPT's iteration and cost, timed
        solution = study.solve()
    wall = time.perf_counter() - t0
    solution.unseal()
    t = np.asarray(solution.getTimeMat(), dtype=float).ravel()
    q = np.column_stack([solution.getStateMat(_state(c, "value")) for c in COORDINATES])
    u = np.column_stack([solution.getStateMat(_state(c, "speed")) for c in COORDINATES])
    ctrl = np.column_stack([solution.getControlMat(f"/forceset/tau_{c}") for c in COORDINATES])
    return MocoResult(
        time_s=t,
        coordinates_rad=q,
        speeds_rad_s=u,
        torques_Nm=ctrl * settings.optimal_force_Nm,
        success=bool(solution.success()),
        status=str(solution.getStatus()),
        message=f"Ipopt: {solution.getStatus()}",
        nit=int(solution.getNumIterations()),
        solver_time_s=float(solution.getSolverDuration()),
        wall_time_s=wall,
        n_mesh_intervals=n_mesh,
    )


def reference_columns(coords_rad: np.ndarray, speeds_rad_s: np.ndarray) -> dict[str, np.ndarray]:
    """Columns of the states reference table (radians, absolute state names)."""
    cols = {}
    for j, c in enumerate(COORDINATES):
        cols[_state(c, "value")] = coords_rad[:, j]
        cols[_state(c, "speed")] = speeds_rad_s[:, j]
    return cols
