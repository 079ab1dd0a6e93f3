"""The options of ``sts synth`` that a config's synth entries set (``SynthSettings``: config
``synth.[].``, one entry per generated cohort), apart from the generator: the standard
library only, so that the workflow reads the declarations without loading numba, scipy or
pandas (``benchmarks/dryrun_time.py``; the ``synth`` package imports them on import, so the
declarations live beside it, not in it).
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.settings import Range, option

#: the recording layouts ``sts synth`` writes
LAYOUTS = ("plug-in-gait", "opensim")

#: the rises' motion: ``designed`` by hand under the physics constraints, or ``real``, fitted
#: to the real rises (``synth/real_rises.json``; a subject without a fitted rise keeps its
#: designed one); docs/synth.md, "Motion design"
MOTIONS = ("designed", "real")

_ENTRY = "synth.[]."


@dataclass(frozen=True, kw_only=True)
class SynthSettings:
    """Attributes
    ----------
    trials : number of trials (None: the cohort's)
    seed : seed of the random generator (same seed, same bytes)
    layout : the recording layout (``LAYOUTS``)
    motion : the rises' motion (``MOTIONS``)
    duration_s : every trial's duration (None: drawn; no config key)
    """

    trials: int | None = option(
        None, type=int, config=_ENTRY,
        range=Range(1, 50, "trials per generated subject (config schema)"),
        help="number of trials (default: the cohort's)",
    )  # fmt: skip
    seed: int = option(
        0, config=_ENTRY, range=Range(0, 2**32 - 1, "numpy seeds are 32-bit unsigned"),
        help="random seed (default %(default)s; same seed, same bytes)",
    )  # fmt: skip
    layout: str = option(
        "plug-in-gait", choices=LAYOUTS, config=_ENTRY,
        help="recording layout: Plug-in Gait c3d (default) or a generic OpenSim lab (trc in m "
        "with medial/lateral markers, one ground_force<k> set per foot in a .mot, a static "
        "trc)",
    )  # fmt: skip
    motion: str = option(
        "designed", choices=MOTIONS, config=_ENTRY,
        help="the designed rises (default) or the rises fitted to the real ones "
        "(sts_pipeline/synth/real_rises.json; a subject without a fitted rise keeps its "
        "designed one; docs/synth.md, 'Motion design')",
    )  # fmt: skip
    duration_s: float | None = option(
        None, unit="s", range=Range(0, 60, "a sit-to-stand trial lasts seconds", lo_open=True),
        help="total duration of every trial [s]; the quiet phases are rescaled (default: drawn)",
    )  # fmt: skip
