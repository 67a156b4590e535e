"""The swing amplitude, written once (``orchestration.crane.signals``) and used per row of a record
(``orchestration.analysis.largest_swing_amplitude_deg``): hand-computed values."""
import math

import numpy as np
import pytest

from orchestration.analysis import largest_swing_amplitude_deg, pendulum_lengths
from orchestration.crane.signals import G, pendulum_length, swing_amplitude
from tests.helpers.results import c, record, results


def test_amplitude_of_a_free_pendulum():
    # g = 8, L = 2: omega = 2 rad/s; theta 0.03 rad moving at 0.08 rad/s reaches 0.05 rad (3-4-5)
    assert swing_amplitude(0.03, 0.08, 2.0, 8.0) == pytest.approx(0.05, rel=1e-15)
    assert swing_amplitude(0.0, 0.0, 1.0) == 0.0
    theta, omega = np.array([0.03, -0.04]), np.array([0.08, 0.06])
    assert np.allclose(swing_amplitude(theta, omega, np.array([2.0, 2.0]), 8.0), [0.05, 0.05], rtol=1e-15)
    assert G == 9.81


def test_pendulum_length_from_the_load():
    assert pendulum_length(1.0, 2.0, 0.5) == 0.5                          # no load position: the rope
    assert pendulum_length(1.0, 2.0, 0.5, 1.3, 2.4, -1.2) == pytest.approx(math.sqrt(0.09 + 0.16 + 1.44))


def test_largest_amplitude_per_row_of_a_record():
    # the hand-made record: rope 2 m, no load position; with g = 8, omega = 2 rad/s
    r = results(record())
    assert np.array_equal(pendulum_lengths(r), r[c("l")])
    amp = largest_swing_amplitude_deg(r, 8.0)
    assert amp[6] == pytest.approx(math.degrees(math.hypot(0.03, 0.04)), rel=1e-15)     # theta_x 0.03, omega_x 0.08
    assert amp[20] == pytest.approx(math.degrees(math.hypot(0.04, 0.09)), rel=1e-15)    # theta_y -0.04, omega_y 0.18
    assert amp[10] == 0.0
