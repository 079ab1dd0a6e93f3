"""The chair-contact options (``ContactSettings``: config ``contact.``), apart from the fit
that uses them: the standard library only, so that the workflow reads the declarations
without loading scipy (``benchmarks/dryrun_time.py``). ``sts contact`` offers ``--starts``,
``sts model`` ``--eta-seated`` (the seated ratio is part of the model's contact geometry).
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.settings import Range, option


@dataclass(frozen=True, kw_only=True)
class ContactSettings:
    """Attributes
    ----------
    starts : deterministic starts of the Gaussian least-squares fit
    eta_seated : the displacement ratio assigned to quiet sitting (docs/contracts.md)
    """

    starts: int = option(
        8, config="contact.",
        range=Range(1, 100, "least-squares starts, each a full fit (config schema)"),
        help="deterministic starts per Gaussian fit (default %(default)s)",
    )  # fmt: skip
    eta_seated: float = option(
        0.5, unit="1", config="contact.",
        range=Range(0, 1, "a displacement ratio (config schema)", True, True),
        core=("sts_pipeline.model.subject:build_subject_model.eta_seated",
              "sts_pipeline.model.contact_geometry:ContactGeometry.eta_seated"),
        help="displacement ratio of quiet sitting (default %(default)s)",
    )  # fmt: skip
