"""Each generator's derivatives are its own, and it is as continuous as it says."""

from __future__ import annotations

import numpy as np
import pytest

from nrc_cli.trajectories import MinimumJerk, Sinusoids, Trapezoid, ViaPoints, kawato_pattern

Q0, Q1 = np.array([0.0, 0.5, -1.0]), np.array([1.0, -0.2, 0.3])
GENERATORS = {
    "min-jerk": MinimumJerk(Q0, Q1, 2.0),
    "trapezoid": Trapezoid(Q0, Q1, speed=1.0, accel=2.0),
    "via-points": ViaPoints([Q0, Q1, Q0 + 0.1], [1.5, 1.0]),
    "sinusoids": kawato_pattern([0.0, 0.5, -1.0], [0.5, 0.4, 0.3], omega1=2.0),
    "two-sinusoids": Sinusoids(
        np.zeros(3), np.full((3, 2), 0.2), np.array([[1, 2.3], [1.4, 3.1], [1.7, 2.9]]), np.zeros((3, 2))
    ),
}


@pytest.mark.parametrize("name", GENERATORS)
def test_velocity_and_acceleration_are_the_derivatives(name):
    traj = GENERATORS[name]
    t = np.linspace(0.013, 2.4, 400)
    h = 1e-6
    q_p, qd_p, _ = traj(t + h)
    q_m, qd_m, _ = traj(t - h)
    _, qd, qdd = traj(t)
    assert np.allclose((q_p - q_m) / (2 * h), qd, atol=1e-6)
    if traj.order >= 2:
        assert np.allclose((qd_p - qd_m) / (2 * h), qdd, atol=1e-4)


@pytest.mark.parametrize("name", ["min-jerk", "trapezoid", "via-points"])
def test_rest_to_rest_moves_start_and_end_at_rest_where_asked(name):
    traj = GENERATORS[name]
    end = traj.duration if name == "trapezoid" else {"min-jerk": 2.0, "via-points": 2.5}[name]
    q, qd, _ = traj([0.0, end])
    assert np.allclose(q[0], Q0) and np.allclose(qd, 0.0, atol=1e-12)
    target = Q0 + 0.1 if name == "via-points" else Q1
    assert np.allclose(q[1], target)


def test_trapezoid_glides_at_its_speed_and_is_only_c1():
    traj = GENERATORS["trapezoid"]
    _, qd, qdd = traj(np.array([traj.duration / 2, traj.ramp - 1e-9, traj.ramp + 1e-9]))
    assert np.isclose(np.abs(qd[0]).max(), 1.0)  # the farthest joint glides at the speed
    assert not np.allclose(qdd[1], qdd[2])  # the acceleration jumps when the glide starts


def test_kawato_pattern_frequency_ratios():
    pat = kawato_pattern([0, 0, 0], [1, 1, 1], omega1=1.5)
    assert np.allclose(pat.omega[:, 0] / pat.omega[0, 0], [1, np.sqrt(2), np.sqrt(3)])
