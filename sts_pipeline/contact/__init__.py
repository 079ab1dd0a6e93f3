"""Chair-contact laws fitted to a subject's trials: the ``contact`` stage's core (thesis 3.2.4).

* ``contact.trials``: one trial's chair forces and contact ratios, their seat-off-aligned
  mean over trials, the COP shift between plate and seat surface;
* ``contact.fit``: the Gaussian-sum and Kelvin-Voigt fits and the thesis's parameters
  scored on the same data;
* ``contact.figures``: the fit figures.

The laws themselves (evaluation) and the ratios are the model core's
(``sts_pipeline.model.contact_laws``, ``sts_pipeline.model.contact_ratios``).
"""

#: the public modules
__all__ = ["figures", "fit", "trials"]
