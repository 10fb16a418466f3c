"""The orientation measures of analysis/paper_check.py on PDFs whose answers are known."""

import math

import numpy as np
import pytest

from wallfriction.analysis.paper_check import orientation

EDGES = np.linspace(-math.pi, math.pi, 37)  # reduce/profiles.py's 36 bins of 10 degrees
ANGLE = 0.5 * (EDGES[:-1] + EDGES[1:])


def _wrapped_normal(mean, sigma):
    """Bin-averaged PDF of a wrapped normal: its circular standard deviation is sigma exactly
    (R = exp(-sigma^2 / 2)); binning shrinks R by sin(b/2)/(b/2) = 0.9987 for b = 10 degrees."""
    fine = np.linspace(-math.pi, math.pi, 36 * 200 + 1)
    th = 0.5 * (fine[:-1] + fine[1:])
    p = sum(np.exp(-0.5 * ((th - mean + 2 * math.pi * k) / sigma) ** 2) for k in range(-3, 4))
    p /= p.sum() * (th[1] - th[0])
    return p.reshape(36, 200).mean(1)


def test_uniform_orientation_is_as_likely_vertical_as_against_the_flow():
    pdf = np.full(36, 1 / (2 * math.pi))
    o = orientation(ANGLE, pdf, np.zeros(36))
    assert o["vertical_over_counterflow"] == pytest.approx(1.0, rel=1e-12)
    assert o["spread_deg"] > 150  # R = 0 up to round-off: no preferred direction


@pytest.mark.parametrize("sigma_deg", [15.0, 30.0, 60.0])
def test_spread_of_a_wrapped_normal_against_the_flow(sigma_deg):
    sigma = math.radians(sigma_deg)
    pdf = _wrapped_normal(math.pi, sigma)
    o = orientation(ANGLE, pdf, 0.01 * pdf)
    # binning: sqrt(sigma^2 - 2 ln 0.9987) - sigma < 0.6 degrees for these sigma
    assert o["spread_deg"] == pytest.approx(sigma_deg, abs=0.6)
    # the measure averages the two bins each side of a direction, i.e. the PDF over 20 degrees
    # around it: for the normal, (Phi(b) - Phi(a)) / (b - a) over offsets 80-100 degrees from
    # the mean against -10-10 degrees (wrapping adds < 1e-3 relative for sigma <= 60 degrees)
    def window(lo, hi):
        cdf = lambda t: 0.5 * (1 + math.erf(math.radians(t) / (sigma * math.sqrt(2))))  # noqa: E731
        return cdf(hi) - cdf(lo)

    expected = window(80.0, 100.0) / window(-10.0, 10.0)
    assert o["vertical_over_counterflow"] == pytest.approx(expected, rel=2e-3)
    # 1 % errors on both PDF values: the ratio's relative error is sqrt(2) %
    ratio = o["vertical_over_counterflow"]
    assert o["vertical_over_counterflow_err"] == pytest.approx(math.sqrt(2) * 0.01 * ratio, rel=1e-9)


def test_vertical_orientations_likelier_than_horizontal():
    """An 'ellipsoidal' PDF elongated along z, as in the creep zone of regime A."""
    pdf = 1.0 + 0.5 * np.cos(2 * (ANGLE - math.pi / 2))
    pdf /= pdf.sum() * (2 * math.pi / 36)
    o = orientation(ANGLE, pdf, np.zeros(36))
    assert o["vertical_over_counterflow"] == pytest.approx(1.5 / 0.5, rel=0.02)
