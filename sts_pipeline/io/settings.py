"""The ingest stage's options (``IngestSettings``: config ``ingest.``), apart from the reader
that uses them: the standard library only, so that the workflow reads the declarations
without loading numpy or ezc3d (``benchmarks/dryrun_time.py``); ``io.recording`` takes its
defaults from here.
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.settings import Range, option

_REC = "sts_pipeline.io.recording:ingest_recording"


@dataclass(frozen=True, kw_only=True)
class IngestSettings:
    """Attributes
    ----------
    max_gap_s : longest interior marker gap filled by cubic interpolation [s]
    cop_min_force_n : vertical plate force below which the COP is NaN [N]
    cop_margin_m : COP farther than this outside its plate is NaN [m]
    """

    max_gap_s: float = option(
        0.1, unit="s", config="ingest.",
        range=Range(0, 1, "longer gaps filled by a cubic would invent motion"),
        core=(f"{_REC}.max_gap_s", "sts_pipeline.io.gaps:fill_gaps.max_gap_s"),
        help="longest marker gap filled by cubic interpolation [s] (default %(default)s)",
    )  # fmt: skip
    cop_min_force_n: float = option(
        20.0, unit="N", config="ingest.cop_min_force_N",
        range=Range(0, 1000, "above body weight no COP would be defined"),
        core=(f"{_REC}.cop_min_force_n",),
        help="COP is NaN where the vertical plate force is below this [N] (default %(default)s)",
    )  # fmt: skip
    cop_margin_m: float = option(
        0.05, unit="m", range=Range(0, 1, "margin around a force plate [m]"),
        core=(f"{_REC}.cop_margin_m",),
        help="COP is NaN farther than this outside its plate [m] (default %(default)s)",
    )  # fmt: skip
