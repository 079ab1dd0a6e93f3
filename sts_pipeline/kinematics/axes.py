"""Lab axes named as the options name them (``--forward-axis +x``): light, so that the
ingest checks (``io/plausibility.py``) parse them without loading the sagittal projection."""

from __future__ import annotations

import numpy as np

from sts_pipeline.kinematics import SagittalError

_AXES = {"x": 0, "y": 1, "z": 2}


def parse_axis(label: str) -> np.ndarray:
    """``"+x"``, ``"-y"``... -> unit 3-vector in lab coordinates."""
    label = label.strip().lower()
    if len(label) == 1:
        label = "+" + label
    if len(label) != 2 or label[0] not in "+-" or label[1] not in _AXES:
        raise SagittalError(f"cannot parse axis {label!r} (expected +x, -x, +y, -y, +z, -z)")
    v = np.zeros(3)
    v[_AXES[label[1]]] = 1.0 if label[0] == "+" else -1.0
    return v
