"""The car of ALVINN's plant, simulated in pymunk (groundwork, section 8.3.2).

A rigid box (default 4.5 x 1.8 m, 1500 kg) in a gravity-free pymunk space seen from above, moved
by the forces of two axles (the bicycle model): each tyre's lateral force is linear in its slip
angle, C alpha, and saturates at mu F_z, so the car slides when asked for more grip than the
road has; the rear axle also pushes the car towards a target speed (a proportional speed
controller, its force within the same grip). The steering follows its command with a first-
order lag and within a rate and an angle limit; a curvature command kappa is the steering angle
atan(kappa L) of a car with wheelbase L. Physics runs at a fixed step (default 50 Hz); the
space is built anew on reset, so the same commands give the same drive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymunk

G = 9.81


@dataclass
class CarParams:
    """The car: size, mass, axle positions (from the centre of mass), tyres and actuators."""

    length: float = 4.5
    width: float = 1.8
    mass: float = 1500.0
    front: float = 1.2  # a: centre of mass to the front axle, m
    rear: float = 1.5  # b: to the rear axle, m
    cornering: float = 80_000.0  # C: lateral force per radian of slip, per axle, N/rad
    mu: float = 0.9  # tyre-road friction
    speed_gain: float = 3000.0  # the speed controller's force per m/s of error, N s/m
    steer_max: float = math.radians(35.0)
    steer_rate: float = math.radians(60.0)  # rad/s
    steer_lag: float = 0.15  # s
    dt: float = 0.02  # physics step, s

    @property
    def wheelbase(self) -> float:
        return self.front + self.rear


class Car:
    """The car in its own pymunk space (``space``), started at ``pose`` = (x, y, heading) and
    ``speed``; ``shape`` is in the filter group of the car so a sensor's ray cast can leave it out."""

    GROUP = 1

    def __init__(self, params: CarParams, pose: tuple[float, float, float], speed: float) -> None:
        self.p = params
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.reset(pose, speed)

    def reset(self, pose: tuple[float, float, float], speed: float) -> None:
        """Put the car at pose, moving at ``speed`` along its heading, steering straight (its
        body and shape rebuilt, the static world kept)."""
        p = self.p
        if getattr(self, "body", None) is not None:
            self.space.remove(self.body, self.shape)
        self.body = pymunk.Body(p.mass, pymunk.moment_for_box(p.mass, (p.length, p.width)))
        self.body.position = (pose[0], pose[1])
        self.body.angle = pose[2]
        self.body.velocity = (speed * math.cos(pose[2]), speed * math.sin(pose[2]))
        self.shape = pymunk.Poly.create_box(self.body, (p.length, p.width))
        self.shape.filter = pymunk.ShapeFilter(group=self.GROUP)
        self.space.add(self.body, self.shape)
        self.steer = 0.0
        self.target_speed = speed
        self.slipping = False

    # -- state -----------------------------------------------------------------------------------------
    @property
    def pose(self) -> tuple[float, float, float]:
        return (float(self.body.position.x), float(self.body.position.y), float(self.body.angle))

    @property
    def speed(self) -> float:
        return float(self.body.velocity.length)

    def body_velocity(self) -> tuple[float, float, float]:
        """(v_x forward, v_y to the left, yaw rate r) in the car's frame."""
        v = self.body.velocity.rotated(-self.body.angle)
        return float(v.x), float(v.y), float(self.body.angular_velocity)

    # -- driving ---------------------------------------------------------------------------------------
    def steer_for(self, kappa: float) -> float:
        """The steering angle of a curvature command, within the limit."""
        return max(-self.p.steer_max, min(self.p.steer_max, math.atan(kappa * self.p.wheelbase)))

    def step(self, steer_command: float, dt: float | None = None) -> None:
        """One physics step: the steering moves towards its command (lag, rate, limit), the
        axles' tyre forces and the speed controller act, pymunk integrates."""
        p = self.p
        dt = p.dt if dt is None else dt
        want = max(-p.steer_max, min(p.steer_max, steer_command))
        rate = (want - self.steer) / p.steer_lag
        rate = max(-p.steer_rate, min(p.steer_rate, rate))
        self.steer = max(-p.steer_max, min(p.steer_max, self.steer + rate * dt))
        vx, vy, r = self.body_velocity()
        vx_safe = max(abs(vx), 0.5)
        fz_front, fz_rear = p.mass * G * p.rear / p.wheelbase, p.mass * G * p.front / p.wheelbase
        alpha_f = math.atan2(vy + p.front * r, vx_safe) - self.steer
        alpha_r = math.atan2(vy - p.rear * r, vx_safe)
        fy_f = -p.cornering * alpha_f
        fy_r = -p.cornering * alpha_r
        fx_r = p.speed_gain * (self.target_speed - vx)
        limit_f, limit_r = p.mu * fz_front, p.mu * fz_rear
        self.slipping = abs(fy_f) > limit_f or math.hypot(fx_r, fy_r) > limit_r
        fy_f = max(-limit_f, min(limit_f, fy_f))
        total_r = math.hypot(fx_r, fy_r)
        if total_r > limit_r:  # the friction circle of the driven axle
            fx_r, fy_r = fx_r * limit_r / total_r, fy_r * limit_r / total_r
        c, s = math.cos(self.steer), math.sin(self.steer)
        front = self.body.local_to_world((p.front, 0.0))
        rear = self.body.local_to_world((-p.rear, 0.0))
        ang = self.body.angle
        self.body.apply_force_at_world_point(_rot((-fy_f * s, fy_f * c), ang), front)
        self.body.apply_force_at_world_point(_rot((fx_r, fy_r), ang), rear)
        self.space.step(dt)


def _rot(v: tuple[float, float], angle: float) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])
