"""The pymunk car of ALVINN's plant (groundwork): the bicycle model's known limits."""

from __future__ import annotations

import math

import numpy as np

from nrc_cli.plants.driving.vehicle import Car, CarParams


def circle_radius(points: np.ndarray) -> float:
    """The least-squares circle through points (Kasa's algebraic fit)."""
    x, y = points[:, 0], points[:, 1]
    a = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    cx, cy, c = np.linalg.lstsq(a, b, rcond=None)[0]
    return float(math.sqrt(c + cx * cx / 4 + cy * cy / 4))


def drive(speed: float, kappa: float, seconds: float, settle: float = 10.0):
    p = CarParams()
    car = Car(p, (0.0, 0.0, 0.0), speed)
    pts = []
    for k in range(int(seconds / p.dt)):
        car.step(car.steer_for(kappa))
        if k * p.dt >= settle:
            pts.append(car.pose[:2])
    return car, np.array(pts)


def test_at_walking_pace_the_car_drives_the_kinematic_circle():
    car, pts = drive(2.0, 1 / 25, 120.0)
    assert abs(circle_radius(pts) - 25.0) < 0.03 * 25.0  # R = L / tan(delta) = 1 / kappa
    assert not car.slipping


def test_faster_it_understeers_as_the_linear_bicycle_model_says():
    p = CarParams()
    _, pts = drive(15.0, 1 / 25, 60.0)
    delta = math.atan(p.wheelbase / 25.0)
    k_us = p.mass / p.wheelbase * (p.rear / p.cornering - p.front / p.cornering)  # understeer gradient
    expected = (p.wheelbase + k_us * 15.0**2) / delta
    assert abs(circle_radius(pts) - expected) < 0.05 * expected and circle_radius(pts) > 25.0


def test_asked_for_more_grip_than_the_road_has_it_slides():
    car, _ = drive(25.0, 1 / 25, 10.0, settle=0.0)  # 25 m/s on 25 m: 25 m/s^2 of grip wanted, 8.8 there
    assert car.slipping or car.speed < 20.0


def test_the_steering_lags_and_is_rate_limited_and_the_drive_is_deterministic():
    p = CarParams()
    car = Car(p, (0.0, 0.0, 0.0), 5.0)
    angles = []
    for _ in range(100):
        car.step(p.steer_max)
        angles.append(car.steer)
    assert max(np.diff([0.0, *angles])) <= p.steer_rate * p.dt + 1e-12
    assert abs(angles[-1] - p.steer_max) < 1e-3
    a, b = drive(8.0, 1 / 40, 5.0, settle=0.0), drive(8.0, 1 / 40, 5.0, settle=0.0)
    assert a[0].pose == b[0].pose
