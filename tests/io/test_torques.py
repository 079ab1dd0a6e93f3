"""The e2/e3 reference torques read from an invdyn table (sts_pipeline.io.torques)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from sts_pipeline.errors import InputError
from sts_pipeline.io.torques import read_torque_reference
from sts_pipeline.model.joints import JOINT_NAMES


def test_read_torque_reference(tmp_path):
    """e2 needs the modelled-force torques; e3 is skipped, with the reason, without measured."""
    t = np.linspace(0.0, 1.0, 11)
    cols = {f"tau_{j}_model_Nm_per_side": t * k for k, j in enumerate(JOINT_NAMES)}
    path = tmp_path / "inv.parquet"
    pd.DataFrame({"time_s": t, **cols}).to_parquet(path)
    ref = read_torque_reference(path)
    assert ref.measured is None and "no chair plate" in ref.e3_skip_reason
    np.testing.assert_array_equal(ref.model[1][:, 2], t * 2)
    pd.DataFrame(
        {"time_s": t, **{k.replace("model", "measured"): v for k, v in cols.items()}, **cols}
    ).to_parquet(path)
    assert read_torque_reference(path).e3_skip_reason is None
    pd.DataFrame({"time_s": t}).to_parquet(path)
    with pytest.raises(InputError, match="missing column"):
        read_torque_reference(path)
