"""MocoTrack's solver settings (``MocoSettings``: config ``opensim.moco.``) and the export's
check (``ExportSettings``: config ``opensim.check``), apart from the runs that use them: the
standard library only, so that the workflow reads the declarations without loading numpy or
opensim (``benchmarks/dryrun_time.py``); ``opensim.moco`` imports
them from here.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from sts_pipeline.settings import Range, option

_MOCO = "opensim.moco."

#: --check of sts export-opensim: when OpenSim's InverseDynamicsTool checks the export
CHECK_CHOICES = ("auto", "on", "off")


@dataclass(frozen=True, kw_only=True)
class ExportSettings:
    """The options of ``sts export-opensim`` that a config sets.

    Attributes
    ----------
    check : whether OpenSim's inverse dynamics checks the exported trial (``CHECK_CHOICES``)
    """

    check: str = option(
        "auto", choices=CHECK_CHOICES, config="opensim.check",
        help="run OpenSim's inverse dynamics on the export (default %(default)s): auto = when "
        "opensim is installed (else the check JSON says skipped, with the reason), on = fail "
        "without it, off = no check JSON",
    )  # fmt: skip


@dataclass(frozen=True)
class MocoSettings:
    """Solver settings of the MocoTrack run (all stated in the result JSON)."""

    mesh_interval_s: float = option(
        0.04, unit="s", config=_MOCO,  # docs/opensim.md: 0.04 s, demo trial05 160 intervals
        range=Range(0.005, 1, "Moco mesh interval: finer meshes grow the NLP"),
        help="Moco mesh interval (Hermite-Simpson) [s] (default %(default)s)",
    )  # fmt: skip
    tolerance: float = option(
        1e-4, unit="1", config=_MOCO,
        range=Range(1e-8, 1e-1, "Ipopt optimality and constraint tolerance"),
        help="Ipopt optimality and constraint tolerance (default %(default)s; MocoTrack's own "
        "1e-2 leaves torques off by up to ~100 N m, docs/opensim.md)",
    )  # fmt: skip
    tracking_weight: float = option(
        10.0, unit="1", config=_MOCO, range=Range(0, 1e6, "weight of the states-tracking cost"),
        help="global states-tracking weight (default %(default)s)",
    )  # fmt: skip
    effort_weight: float = option(
        1e-3, unit="1", config=_MOCO, range=Range(0, 1e6, "weight of the control-effort cost"),
        help="control-effort weight (default %(default)s)",
    )  # fmt: skip
    optimal_force_Nm: float = 250.0  # both sides, at control 1
    max_control: float = 5.0
    max_iterations: int = 1000
    threads: int = option(
        2, range=Range(1, 64, "CasADi threads"), help="CasADi threads (default %(default)s)"
    )
    transcription: str = "hermite-simpson"
    bound_margin_rad: float = 0.5  # state bounds: the reference's range +- this

    def to_json_dict(self) -> dict:
        return asdict(self)
