"""A subject's contact laws from its loaded trials, and the two documents the stage writes.

``fit_subject`` fits the Gaussian and Kelvin-Voigt laws (``contact.fit``) to the trials
that contribute (``contact.trials.LoadedTrial``) and returns a ``SubjectContact``, whose
``gaussian_json`` and ``kelvin_voigt_json`` are results/contact/S/gaussian.json and
kelvin_voigt.json without provenance (docs/contracts.md). No I/O: the stage reads the
tables and writes the files.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sts_pipeline.contact.fit import ContactFits, fit_contact
from sts_pipeline.contact.trials import LoadedTrial, cop_summary
from sts_pipeline.errors import DataError
from sts_pipeline.model.contact_geometry import ContactGeometry

GAUSSIAN_LAW = "F = sum_i a_i exp(-((x - b_i)/c_i)^2) for x < 1, 0 for x >= 1 (gauss5, eq. 3.7)"
KELVIN_VOIGT_LAW = (
    "F = -F_spring + clamp(c L dx/dt, |F_spring|), F_spring = mu1 (x - x^-2) + "
    "mu2 (x^-3 - 1), x < 1; 0 for x >= 1 (eq. 3.4, 3.6)"
)
#: The figures of ``contact.figures.draw_figures``, by key (the file stems).
FIGURES = ("vertical_time", "horizontal_time", "vertical_ratio", "horizontal_ratio")


def loaded_line(trial: LoadedTrial) -> str:
    """One line on what a trial contributes (the stage logs it)."""
    c, shift = trial.contact, trial.cop_shift
    return (
        f"{c.name}: seat-off {c.seat_off_s:.3f} s, lambda seated {float(c.lam[0]):.3f}, "
        f"eta seated {float(c.eta[0]):.3f}, COP shift seated {shift.seated_m:.4f} m, "
        f"max {shift.max_before_seat_off_m:.4f} m"
    )


@dataclass(frozen=True)
class SubjectContact:
    """A subject's fitted contact laws and what they were fitted on.

    Attributes
    ----------
    subject : the subject's name
    body_mass_kg : m [kg]
    geometry : the contact geometry L, R, x_ref the ratios used
    lowpass_hz : the link angles' low-pass before the ratios [Hz]
    trials : the trials used
    skipped : the trials skipped, each {"trial", "file", "reason"}
    fits : the fits and the thesis's parameters scored on the same data
    """

    subject: str
    body_mass_kg: float
    geometry: ContactGeometry
    lowpass_hz: float
    trials: tuple[LoadedTrial, ...]
    skipped: tuple[Mapping[str, str], ...]
    fits: ContactFits

    def _common(self) -> dict[str, Any]:
        shifts = [(t.contact.name, t.cop_shift) for t in self.trials]
        sources = " / ".join(sorted({t.cop_source for t in self.trials}))
        return {
            "subject": self.subject,
            "body_mass_kg": self.body_mass_kg,
            "body_weight_N": self.fits.body_weight_N,
            "contact_geometry": self.geometry.to_json_dict(),
            "trials_used": [t.contact.name for t in self.trials],
            "lowpass_hz": self.lowpass_hz,
            "trials_skipped": [dict(s) for s in self.skipped],
            "n_trials": len(self.trials),
            "cop_shift": cop_summary(shifts, sources),
        }

    def _document(self, law: str, vertical, horizontal, thesis: Mapping, source: str) -> dict:
        return {
            "law": law,
            "vertical": vertical.to_json_dict(),
            "horizontal": horizontal.to_json_dict(),
            "reference_thesis": {
                "source": source,
                "vertical": thesis["vertical"].to_json_dict(),
                "horizontal": thesis["horizontal"].to_json_dict(),
            },
            **self._common(),
        }

    def gaussian_json(self) -> dict[str, Any]:
        """gaussian.json (without provenance)."""
        f = self.fits
        source = "thesis Tables 3.4 (vertical) and 3.5 (horizontal) on our mean data"
        return self._document(
            GAUSSIAN_LAW, f.gauss_vertical, f.gauss_horizontal, f.thesis_gauss, source
        )

    def kelvin_voigt_json(self) -> dict[str, Any]:
        """kelvin_voigt.json (without provenance)."""
        f = self.fits
        source = "thesis Tables 3.2 (vertical) and 3.3 (horizontal) with our L, R"
        return self._document(KELVIN_VOIGT_LAW, f.kv_vertical, f.kv_horizontal, f.thesis_kv, source)

    def fit_times_line(self) -> str:
        """The fits' wall times, one line (logged, never written: outputs stay byte-stable)."""
        f = self.fits
        times = [x.wall_time_s for x in (f.gauss_vertical, f.gauss_horizontal,
                                         f.kv_vertical, f.kv_horizontal)]  # fmt: skip
        return (
            "fit times: gauss5 vertical {:.2f} s, horizontal {:.2f} s; Kelvin-Voigt vertical "
            "{:.2f} s, horizontal {:.2f} s".format(*times)
        )

    def summary_line(self) -> str:
        """The fits' errors and the trials used, one line."""
        f = self.fits
        return (
            f"{self.subject}: Gaussian RMSE vertical {f.gauss_vertical.score.rmse_pct_bw:.2f} "
            f"% BW, horizontal {f.gauss_horizontal.score.rmse_pct_bw:.2f} % BW; Kelvin-Voigt "
            f"vertical {f.kv_vertical.score.rmse_pct_bw:.2f} % BW, horizontal "
            f"{f.kv_horizontal.score.rmse_pct_bw:.2f} % BW; {len(self.trials)} trial(s) used, "
            f"{len(self.skipped)} skipped"
        )


def fit_subject(
    trials: Sequence[LoadedTrial],
    skipped: Sequence[Mapping[str, str]],
    *,
    subject: str,
    body_mass_kg: float,
    body_weight_N: float,
    geometry: ContactGeometry,
    lowpass_hz: float,
    n_starts: int,
) -> SubjectContact:
    """Fit the subject's contact laws to the trials that contribute.

    Parameters
    ----------
    trials : the loaded trials (``contact.trials.trial_contact``)
    skipped : the trials skipped, each {"trial", "file", "reason"}
    subject : name; body_mass_kg : m [kg]; body_weight_N : m g [N]
    geometry : the contact geometry (L, R, x_ref)
    lowpass_hz : the low-pass the trials were loaded with [Hz] (recorded)
    n_starts : deterministic starts per Gaussian fit

    Raises
    ------
    DataError : (not tied to one file) no trial has a chair plate, none is usable, or
        the fit is impossible
    """
    if not trials:
        if all(s["reason"].startswith("no chair plate") for s in skipped):
            raise DataError(None, f"no trial of subject {subject} has a chair plate")
        why = "; ".join(f"{s['file']}: {s['reason']}" for s in skipped)
        raise DataError(None, f"no usable trial of subject {subject} ({why})")
    try:
        fits = fit_contact(
            [t.contact for t in trials],
            body_weight_N=body_weight_N,
            L_m=geometry.L_m,
            R_m=geometry.R_m,
            n_starts=n_starts,
        )
    except ValueError as exc:
        raise DataError(None, f"subject {subject}: contact fit impossible ({exc})") from None
    return SubjectContact(
        subject=subject,
        body_mass_kg=body_mass_kg,
        geometry=geometry,
        lowpass_hz=lowpass_hz,
        trials=tuple(trials),
        skipped=tuple(skipped),
        fits=fits,
    )
