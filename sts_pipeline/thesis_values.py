"""The thesis subject's values (reference/thesis.txt) the pipeline falls back on, and the
warning a stage writes when one of them reaches another subject's results.

A value a recording cannot give is required, or is used with a warning that names the
assumption and its source (issue 28): the sagittal stage checks the head offset and the chair
height (events JSON ``warnings``), the model stage b_x and b_y (model JSON ``warnings``), and
the report shows both.
"""

from __future__ import annotations

from collections.abc import Mapping

#: Shift of the Plug-in Gait head origin HEDO toward the hip, into the head's middle [m].
THESIS_HEAD_OFFSET_M = 0.1536
#: Seat height of the thesis's chair [m].
THESIS_CHAIR_HEIGHT_M = 0.45
#: Chair-force points from the hip along and across the thigh, from quiet sitting [m].
THESIS_B_X_M = 0.3156
THESIS_B_Y_M = 0.0403

#: Each value: (the thesis's number, what it is and where the thesis gives it).
THESIS_VALUES: dict[str, tuple[float, str]] = {
    "head_offset_m": (THESIS_HEAD_OFFSET_M, "HEDO to the head's middle, thesis 3.2.2"),
    "chair_height_m": (THESIS_CHAIR_HEIGHT_M, "the thesis's chair, thesis 3.2.3"),
    "b_x_m": (THESIS_B_X_M, "chair-force point along the thigh, thesis 3.2.3"),
    "b_y_m": (THESIS_B_Y_M, "chair-force point across the thigh, thesis 3.2.3"),
}


def thesis_value_warnings(values: Mapping[str, float | None]) -> list[str]:
    """One warning per value of ``values`` (keys of :data:`THESIS_VALUES`) equal to the
    thesis subject's, within 0.05 mm: it was not measured for this subject (the schema's
    default, or copied from the thesis), so the results rest on the thesis subject's body
    or chair. None (not used) gives no warning."""
    out = []
    for key, value in values.items():
        thesis, what = THESIS_VALUES[key]
        if value is not None and abs(float(value) - thesis) < 5e-5:
            out.append(
                f"{key} {thesis:g} m is the thesis subject's value ({what}), not measured for "
                "this subject: an assumption (measure it, or set the subject's own value)"
            )
    return out
