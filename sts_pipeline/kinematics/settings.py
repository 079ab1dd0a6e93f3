"""The sagittal stage's options (``SagittalOptions``; the declared fields: config
``sagittal.``), apart from the projection that uses them: light imports only, so that the
workflow reads the declarations without loading numpy or pandas
(``benchmarks/dryrun_time.py``); ``kinematics.sagittal`` imports them from here. The
subject's fields (foot length, head offset, plates, chair, rise, forward axis) are the
config's subject entries (``subjects.*``), passed by ``workflow.params.sagittal_params``.
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.person import CHAIR_RANGE, FOOT_RANGE, HEIGHT_RANGE, MASS_RANGE
from sts_pipeline.settings import Range, option, optional_float
from sts_pipeline.thesis_values import THESIS_CHAIR_HEIGHT_M, THESIS_HEAD_OFFSET_M

#: kinematic seat-off rules (no chair plate): the peak forward velocity of the whole-body
#: centre of mass (default) or the hip's vertical velocity rising above a fraction of its peak
KINEMATIC_SEAT_OFF_RULES = ("com_velocity", "hip_velocity")

_SAG = "sagittal."


@dataclass(frozen=True)
class SagittalOptions:
    """Options of the sagittal stage (CLI flags; see ``sts sagittal --help``).

    Attributes
    ----------
    foot_length_m : l1 [m]; head_offset_m : HEDO shift toward the hip [m]
    chair_plate, feet_plate : 1-based plate indices (a tuple: summed) or None
    chair_height_m : seat surface above the floor [m] (COP transfer, thesis 3.2.3)
    body_mass_kg : None -> meta subject_data
    height_m : body height [m] (joint widths, the head stand-in); None -> meta subject_data
    rise : ``"first_complete"`` or a 0-based rise index
    seat_off_threshold_bw : chair-force threshold, fraction of body weight
    kinematic_seat_off : seat-off rule without a chair plate (``KINEMATIC_SEAT_OFF_RULES``:
        ``com_velocity``, the peak forward velocity of the body's centre of mass, or
        ``hip_velocity``, the hip's vertical velocity above 10 % of its peak)
    forward_axis : ``"auto"`` (meta.json) or ``"+x"``, ``"-y"``...
    mass_check_pct : warn above this plates-vs-given body-mass difference [%]
    """

    # the subject's (config subjects.*, passed by workflow.params.sagittal_params): no key here
    foot_length_m: float = option(0.17, unit="m", range=FOOT_RANGE,
                                  help="l1 [m] (default 0.17)")  # fmt: skip
    head_offset_m: float = option(
        THESIS_HEAD_OFFSET_M, unit="m",
        range=Range(0, 0.4, "head-top marker to head centre (config schema)"),
        help="shift of HEDO toward the hip [m] (thesis 3.2.2; default %(default)s, the thesis "
        "subject's: a warning names it)",
    )  # fmt: skip
    chair_plate: int | tuple[int, ...] | None = None
    feet_plate: int | tuple[int, ...] | None = None
    chair_height_m: float = option(
        THESIS_CHAIR_HEIGHT_M, unit="m", range=CHAIR_RANGE,
        help="seat surface above the floor [m], for the COP transfer (default %(default)s, the "
        "thesis's chair: a warning names it)",
    )  # fmt: skip
    body_mass_kg: float | None = option(
        None, type=optional_float, unit="kg", range=MASS_RANGE,
        help="body mass [kg] (default: meta.json subject_data)",
    )  # fmt: skip
    height_m: float | None = option(
        None, type=optional_float, unit="m", range=HEIGHT_RANGE,
        help="body height [m], for default joint widths and the head stand-in without head "
        "markers (default: meta.json subject_data, e.g. a c3d's Height)",
    )  # fmt: skip
    rise: str | int = "first_complete"
    seat_off_threshold_bw: float = option(
        0.02, unit="1", config=_SAG,
        range=Range(0, 0.5, "chair load fraction of body weight (config schema)", lo_open=True),
        help="chair vertical force threshold for seat-off, fraction of body weight "
        "(default %(default)s)",
    )  # fmt: skip
    kinematic_seat_off: str = option(
        "com_velocity", choices=KINEMATIC_SEAT_OFF_RULES, config=_SAG,
        help="seat-off without a chair plate: com_velocity (default; the peak forward "
        "velocity of the body's centre of mass) or hip_velocity (the hip's vertical "
        "velocity above 10 %% of its peak; early on a soft seat, docs/sagittal.md)",
    )  # fmt: skip
    forward_axis: str = "auto"
    mass_check_pct: float = option(
        5.0, unit="%", config=_SAG,
        range=Range(0, 100, "plates-vs-given body mass warning level [%]", lo_open=True),
        help="warn when the body mass the plates imply in quiet standing differs from "
        "the given one by more than this [%%] (default %(default)s)",
    )  # fmt: skip
