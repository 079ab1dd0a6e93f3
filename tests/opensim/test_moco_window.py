"""MocoTrack's window on the written reference (issue 29): a window end that is the trial's
last time in floating point (3.9000000000000004) but past it as the ``.sto`` stores it (3.9)
made ``MocoTrack.initialize`` fail ("New final time ... cannot be less than existing final
time"); ``window_as_written`` keeps the window inside the reference as OpenSim reads it."""

from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest

from sts_pipeline.model import FourLinkModel, winter_segments
from sts_pipeline.opensim.mapping import COORDINATES, opensim_available
from sts_pipeline.opensim.storage import as_written, read_table, window_as_written, write_table

T_END_FLOAT = 0.1 * 39  # 3.9000000000000004, the window end of the labs clip


def _times() -> np.ndarray:
    t = np.arange(40) * 0.1  # the last one is 0.1 * 39 = 3.9000000000000004
    assert t[-1] == T_END_FLOAT and T_END_FLOAT != 3.9
    return t


def test_window_is_clipped_to_the_written_clock(tmp_path):
    t = _times()
    write_table(tmp_path / "r.sto", t, {"x": np.zeros_like(t)}, name="r", in_degrees=False)
    written = read_table(tmp_path / "r.sto")[0]["time"].to_numpy()
    t0, t1 = window_as_written(0.1 * 3, T_END_FLOAT, t)
    assert t1 <= written[-1] and t1 == 3.9
    assert t0 >= written[0] and math.isclose(t0, 0.3)
    assert as_written(T_END_FLOAT) == 3.9
    # inside the clock, nothing moves by more than the printing's rounding
    t0, t1 = window_as_written(1.05, 2.5, t)
    assert (t0, t1) == (1.05, 2.5)


def _track(tmp_path, t_end: float):
    import opensim as osim

    from sts_pipeline.opensim.moco import reference_columns
    from sts_pipeline.opensim.model_xml import coordinate_actuators, osim_document

    table = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=(0.17, 0.3717, 0.3771, 0.7742))
    model = FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403)
    doc = coordinate_actuators(osim_document(model, name="w"), optimal_force_Nm=250, max_control=5)
    doc.write(tmp_path / "m.osim")
    t = _times()
    q = np.tile(np.array([0.3, 0.1, -0.1, 0.05]), (t.size, 1))
    write_table(tmp_path / "ref.sto", t, reference_columns(q, 0 * q), name="ref", in_degrees=False)
    osim.Logger.setLevelString("error")
    track = osim.MocoTrack()
    track.setModel(osim.ModelProcessor(str(tmp_path / "m.osim")))
    track.setStatesReference(osim.TableProcessor(str(tmp_path / "ref.sto")))
    track.set_allow_unused_references(True)
    track.set_initial_time(0.3)
    track.set_final_time(t_end)
    track.set_mesh_interval(0.5)
    with contextlib.chdir(tmp_path):  # initialize() writes the tracked states there
        return track.initialize()


@pytest.mark.skipif(not opensim_available(), reason="needs the opensim package")
def test_moco_track_initialises_with_the_clipped_window(tmp_path):
    assert len(COORDINATES) == 4
    with pytest.raises(RuntimeError, match="final time"):
        _track(tmp_path, T_END_FLOAT)  # the window as the OSC run's JSON gives it
    _, t1 = window_as_written(0.3, T_END_FLOAT, _times())
    study = _track(tmp_path, t1)
    assert study.getProblem().createRep().getTimeFinalBounds().getLower() == pytest.approx(3.9)
