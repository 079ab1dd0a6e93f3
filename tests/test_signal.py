"""The numpy zero-lag Butterworth (sts_pipeline.signal) against scipy.signal, bit for bit.

``signal.lowpass`` no longer imports scipy.signal (issue 30: ~0.2 s of every job); its
coefficients and its forward-backward filtering must stay the doubles scipy gives, since
every dynamics stage's outputs depend on them (byte-stable results).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, filtfilt, lfilter_zi

from sts_pipeline import signal

RNG = np.random.default_rng(20261224)
# random cut-offs, and the pipeline's own: 3.5 Hz (and the event filter) at lab sample rates
CUTOFFS = [*RNG.uniform(1e-3, 0.999, 40), *(3.5 / (0.5 * r) for r in (50, 100, 120, 150, 250))]


@pytest.mark.parametrize("wn", CUTOFFS)
def test_coefficients_are_scipys(wn: float) -> None:
    b, a = signal.butter_coefficients(wn)
    b_ref, a_ref = butter(2, wn)
    assert b.dtype == a.dtype == np.float64
    np.testing.assert_array_equal(b, b_ref)
    np.testing.assert_array_equal(a, a_ref)
    np.testing.assert_array_equal(signal.lfilter_zi(b, a), lfilter_zi(b_ref, a_ref))


@pytest.mark.parametrize("seed", range(25))
def test_filtfilt_is_scipys_on_random_signals(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(16, 4000))
    shape = (n,) if seed % 2 else (n, int(rng.integers(1, 6)))
    y = rng.standard_normal(shape).cumsum(axis=0) * rng.uniform(1e-3, 1e3)
    y += rng.uniform(-10, 10)  # an offset: the steady-state start matters
    wn = rng.uniform(0.005, 0.9)
    padlen = min(9, n - 1) if seed % 5 else int(rng.integers(0, n))
    b, a = butter(2, wn)
    got = signal.filtfilt(*signal.butter_coefficients(wn), y, padlen=padlen)
    np.testing.assert_array_equal(got, filtfilt(b, a, y, axis=0, padlen=padlen))


def test_lowpass_is_scipys_and_leaves_what_it_cannot_filter() -> None:
    t = np.arange(0, 4.0, 0.01)
    y = np.column_stack([np.sin(2 * np.pi * f * t) for f in (0.5, 2.0, 12.0, 30.0)])
    b, a = butter(2, 3.5 / 50.0)
    expected = filtfilt(b, a, y, axis=0, padlen=9)
    np.testing.assert_array_equal(signal.lowpass(y, 100.0, 3.5), expected)
    # the filter does filter: 0.5 Hz passes, 30 Hz is gone (checks beyond the scipy match)
    assert np.abs(expected[50:-50, 0] - y[50:-50, 0]).max() < 0.02
    assert np.abs(expected[50:-50, 3]).max() < 1e-3
    short = y[:15]
    np.testing.assert_array_equal(signal.lowpass(short, 100.0, 3.5), short)
    np.testing.assert_array_equal(signal.lowpass(y, 100.0, 50.0), y)


def test_bad_filter_arguments_raise() -> None:
    with pytest.raises(ValueError, match="inside"):
        signal.butter_coefficients(1.0)
    b, a = signal.butter_coefficients(0.1)
    with pytest.raises(ValueError, match="padlen"):
        signal.filtfilt(b, a, np.zeros(5), padlen=5)
    with pytest.raises(ValueError, match="biquad"):
        signal.filtfilt(np.ones(4), np.ones(4), np.zeros(20), padlen=3)


def test_signal_does_not_import_scipy_signal() -> None:
    import subprocess
    import sys

    code = (
        "import sys, numpy as np; from sts_pipeline.signal import lowpass; "
        "lowpass(np.random.default_rng(0).standard_normal(200), 100.0, 3.5); "
        "print('scipy.signal' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
