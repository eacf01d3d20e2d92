"""Rigid-body dynamics of arm3 (the chapter's introduction: "a complex set of torque functions
must be applied by the joint actuators"; section 8.2).

Inertial parameters follow the standard Denavit-Hartenberg link-frame convention of Corke's
Robotics Toolbox for Python: link i has mass m_i, centre of mass r_i in link frame i, inertia I_i
about the centre of mass expressed in frame i; gravity acts along -z of the base frame; joint i
has viscous friction B_i. arm3's DH table: (d, a, alpha) = (l1, 0, +90 deg), (0, l2, 0),
(0, l3, 0). Frame i sits at the far end of link i, so a payload at the hand is a point mass at
the origin of frame 3: grabbing an object changes the dynamics, not the kinematics.

    tau = M(q) qdd + c(q, qd) + g(q) + B qd.

Two derivations of the same equations, each checking the other (tests/test_dynamics.py):

- closed form, from the Lagrangian (what the simulator uses): the arm's kinetic and potential
  energy depend on its 33 inertial parameters only through the 15 grouped ones of
  :class:`Lumped` (plus three frictions), and M, c, g are short sums of those times
  trigonometric functions of theta_2 and theta_2 + theta_3, written once in :func:`mass_entries`
  and :func:`bias_entries`. They are plain arithmetic, so the same code runs on Python floats
  (one arm: a few microseconds a step, where small numpy arrays cost far more) and on numpy
  arrays (a batch of arms);
- the recursive Newton-Euler algorithm (Luh, Walker & Paul 1980; Craig 1989, ch. 6),
  vectorised over a leading batch axis, in the 33 parameters: :meth:`Arm3Dynamics.rne`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import ClassVar, Literal, NamedTuple

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.arrays import as_batch, unbatch
from nrc_cli.bounds import MAX_METRES, Metres, Setting, Vec3
from nrc_cli.plants.arms.arm3 import Arm3
from nrc_cli.plants.arms.configs import JOINT_BOX, PerturbConfig
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.plants.base import Command, Traits
from nrc_cli.registry import Config
from nrc_cli.sensors.camera import DirectSensorConfig

GRAVITY = 9.81


def rod_inertia(m: float, length: float, axis: int) -> np.ndarray:
    """Inertia of a thin uniform rod about its centre, its length along ``axis``."""
    I = np.full(3, m * length**2 / 12.0)
    I[axis] = 0.0
    return np.diag(I)


@dataclass
class LinkInertia:
    """One link's inertial parameters in its DH frame (SI units)."""

    m: float
    r: np.ndarray
    I: np.ndarray
    B: float = 0.0


def default_links(l1: float, l2: float, l3: float) -> list[LinkInertia]:
    """Uniform rods: a 5 kg column (along -y of frame 1), a 3 kg upper arm and a 2 kg forearm
    (along -x of frames 2 and 3), a little viscous friction."""
    return [
        LinkInertia(5.0, np.array([0.0, -l1 / 2, 0.0]), rod_inertia(5.0, l1, 1) + np.diag([0, 0.01, 0]), 0.1),
        LinkInertia(3.0, np.array([-l2 / 2, 0.0, 0.0]), rod_inertia(3.0, l2, 0) + np.diag([0.002, 0, 0]), 0.1),
        LinkInertia(2.0, np.array([-l3 / 2, 0.0, 0.0]), rod_inertia(2.0, l3, 0) + np.diag([0.001, 0, 0]), 0.1),
    ]


# -- the closed form ---------------------------------------------------------------------------------
class Lumped(NamedTuple):
    """The grouped parameters the arm's dynamics depend on, derived from the Lagrangian.

    With K_2 the inertia of link 2 about the shoulder and K_3 that of link 3 about the elbow (in
    their own frames), h = (h_x, h_y, h_z) link 3's first moment about the elbow, and m_3 link
    3's mass (payload included):

    - link 1 turns about the vertical only: its kinetic energy is 1/2 J1_yy theta1_dot^2;
    - link 2 turns about the fixed shoulder with w = (thd1 sin th2, thd1 cos th2, thd2);
    - link 3 turns with w = (thd1 sin th23, thd1 cos th23, thd23) about the elbow, which moves at
      l_2 (thd2 sin th3, thd2 cos th3, -thd1 cos th2) in frame 3.

    T = 1/2 qd^T M qd then has
    M11 = A + B s2^2 + 2 C2 s2 c2 + D s23^2 + 2 C3 s23 c23 + 2 l2 c2 (hx c23 - hy s23),
    M12 = P s2 + Q c2 + M13, M13 = R s23 + S c23, M22 = U + W + 2a, M23 = W + a, M33 = W with
    a = l2 (hx c3 - hy s3), and V = g (X s2 + Z c2 + hx s23 + hy c23) + constant.
    """

    A: float  #: J1_yy + K2_yy + m3 l2^2 + K3_yy: the inertia about the base axis at theta_2 = 0
    B: float  #: K2_xx - K2_yy - m3 l2^2
    C2: float  #: K2_xy
    D: float  #: K3_xx - K3_yy
    C3: float  #: K3_xy
    hx: float  #: link 3's first moment about the elbow along x_3 (m3 times its centre's distance)
    hy: float  #: ... along y_3
    P: float  #: K2_xz - l2 h_z
    Q: float  #: K2_yz
    R: float  #: K3_xz
    S: float  #: K3_yz
    U: float  #: K2_zz + m3 l2^2
    W: float  #: K3_zz
    X: float  #: link 2's first moment about the shoulder along x_2, plus m3 l2
    Z: float  #: link 2's first moment about the shoulder along y_2
    B1: float  #: viscous friction of joint 1, N m s
    B2: float
    B3: float
    l2: float  #: upper-arm length, m
    g: float  #: gravity, m/s^2


def lumped(kin: Arm3, links: Sequence[LinkInertia], gravity: float = GRAVITY) -> Lumped:
    """The grouped parameters of an arm from its links (payload already folded in)."""
    base, upper, fore = links
    e_x = np.array([1.0, 0.0, 0.0])

    def about(link: LinkInertia, d: np.ndarray) -> np.ndarray:
        return link.I + link.m * (np.dot(d, d) * np.eye(3) - np.outer(d, d))

    d2 = upper.r + kin.l2 * e_x  # link 2's centre from the shoulder, frame 2
    d3 = fore.r + kin.l3 * e_x  # link 3's centre from the elbow, frame 3
    K2, K3 = about(upper, d2), about(fore, d3)
    h2, h3 = upper.m * d2, fore.m * d3
    J1yy = base.I[1, 1] + base.m * (base.r[0] ** 2 + base.r[2] ** 2)  # about the vertical through O_1
    m3l2 = fore.m * kin.l2**2
    return Lumped(
        A=J1yy + K2[1, 1] + m3l2 + K3[1, 1],
        B=K2[0, 0] - K2[1, 1] - m3l2,
        C2=K2[0, 1],
        D=K3[0, 0] - K3[1, 1],
        C3=K3[0, 1],
        hx=h3[0],
        hy=h3[1],
        P=K2[0, 2] - kin.l2 * h3[2],
        Q=K2[1, 2],
        R=K3[0, 2],
        S=K3[1, 2],
        U=K2[2, 2] + m3l2,
        W=K3[2, 2],
        X=h2[0] + fore.m * kin.l2,
        Z=h2[1],
        B1=base.B,
        B2=upper.B,
        B3=fore.B,
        l2=kin.l2,
        g=gravity,
    )


def mass_entries(p: Lumped, s2, c2, s3, c3, s23, c23):
    """(M11, M12, M13, M22, M23, M33) from the sines and cosines of theta_2, theta_3 and
    theta_2 + theta_3; floats or arrays alike."""
    A, B, C2, D, C3, hx, hy, P, Q, R, S, U, W, _X, _Z, _B1, _B2, _B3, l2, _g = p  # locals: fast on floats
    a = l2 * (hx * c3 - hy * s3)
    m11 = A + B * s2 * s2 + 2 * C2 * s2 * c2 + D * s23 * s23 + 2 * C3 * s23 * c23 + 2 * l2 * c2 * (hx * c23 - hy * s23)
    m13 = R * s23 + S * c23
    return m11, P * s2 + Q * c2 + m13, m13, U + W + 2 * a, W + a, W + 0 * a  # (0 * a: an array for arrays)


def bias_entries(p: Lumped, s2, c2, s3, c3, s23, c23, v1, v2, v3):
    """c(q, qd) + g(q) + B qd per joint: the Euler-Lagrange equations' terms without the
    accelerations, d/dt(dT/dqd) - M qdd - dT/dq + dV/dq, worked out from :class:`Lumped`."""
    _A, B, C2, D, C3, hx, hy, P, Q, R, S, _U, _W, X, Z, B1, B2, B3, l2, g = p
    v23 = v2 + v3
    cos2_2, cos2_23 = c2 * c2 - s2 * s2, c23 * c23 - s23 * s23
    sin_2_23, cos_2_23 = s2 * c23 + c2 * s23, c2 * c23 - s2 * s23  # of 2 theta_2 + theta_3
    tilt2 = B * s2 * c2 + C2 * cos2_2  # -dM11/dtheta_2 / 2 from link 2's own inertia
    tilt3 = D * s23 * c23 + C3 * cos2_23  # ... from link 3's
    h1 = (
        v1 * 2 * (v2 * tilt2 + v23 * tilt3)
        - 2 * l2 * v1 * (hx * (s2 * c23 * v2 + c2 * s23 * v23) + hy * (c2 * c23 * v23 - s2 * s23 * v2))
        + (P * c2 - Q * s2) * v2 * v2
        + (R * c23 - S * s23) * v23 * v23
        + B1 * v1
    )
    grav3 = g * (hx * c23 - hy * s23)
    h2 = (
        -v1 * v1 * (tilt2 + tilt3)
        + l2
        * (hx * (v1 * v1 * sin_2_23 - s3 * v3 * (2 * v2 + v3)) + hy * (v1 * v1 * cos_2_23 - c3 * v3 * (2 * v2 + v3)))
        + grav3
        + g * (X * c2 - Z * s2)
        + B2 * v2
    )
    h3 = (
        -v1 * v1 * tilt3
        + l2 * (hx * (s3 * v2 * v2 + v1 * v1 * c2 * s23) + hy * (c3 * v2 * v2 + v1 * v1 * c2 * c23))
        + grav3
        + B3 * v3
    )
    return h1, h2, h3


def solve_symmetric3(m11, m12, m13, m22, m23, m33, b1, b2, b3):
    """x = M^-1 b for a symmetric 3 x 3 M, by cofactors (floats or arrays)."""
    a11 = m22 * m33 - m23 * m23
    a12 = m13 * m23 - m12 * m33
    a13 = m12 * m23 - m13 * m22
    a22 = m11 * m33 - m13 * m13
    a23 = m12 * m13 - m11 * m23
    a33 = m11 * m22 - m12 * m12
    det = m11 * a11 + m12 * a12 + m13 * a13
    return (
        (a11 * b1 + a12 * b2 + a13 * b3) / det,
        (a12 * b1 + a22 * b2 + a23 * b3) / det,
        (a13 * b1 + a23 * b2 + a33 * b3) / det,
    )


def trig(q: np.ndarray) -> tuple[np.ndarray, ...]:
    """(sin th2, cos th2, sin th3, cos th3, sin th23, cos th23) of a batch of postures (N, 3)."""
    s2, c2, s3, c3 = np.sin(q[:, 1]), np.cos(q[:, 1]), np.sin(q[:, 2]), np.cos(q[:, 2])
    return s2, c2, s3, c3, s2 * c3 + c2 * s3, c2 * c3 - s2 * s3


def torques(p: Lumped, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """tau = M qdd + c + g + B qd for a batch (N, 3), from grouped parameters p alone (an arm, or
    a model of one)."""
    t = trig(q)
    m11, m12, m13, m22, m23, m33 = mass_entries(p, *t)
    h1, h2, h3 = bias_entries(p, *t, qd[:, 0], qd[:, 1], qd[:, 2])
    a1, a2, a3 = qdd.T
    return np.stack(
        [
            m11 * a1 + m12 * a2 + m13 * a3 + h1,
            m12 * a1 + m22 * a2 + m23 * a3 + h2,
            m13 * a1 + m23 * a2 + m33 * a3 + h3,
        ],
        axis=1,
    )


def accel(p: Lumped, q2, q3, v1, v2, v3, t1, t2, t3, sin=math.sin, cos=math.cos):
    """Forward dynamics, theta_ddot = M^-1 (tau - c - g - B qd), joint by joint; ``sin``/``cos``
    from :mod:`math` for one arm in floats, from numpy for arrays."""
    s2, c2, s3, c3 = sin(q2), cos(q2), sin(q3), cos(q3)
    s23, c23 = s2 * c3 + c2 * s3, c2 * c3 - s2 * s3
    h1, h2, h3 = bias_entries(p, s2, c2, s3, c3, s23, c23, v1, v2, v3)
    return solve_symmetric3(*mass_entries(p, s2, c2, s3, c3, s23, c23), t1 - h1, t2 - h2, t3 - h3)


@dataclass
class Arm3Dynamics:
    """arm3 with masses, centres of mass, inertias, friction and an optional hand payload (kg).

    The public functions take one state ((3,) arrays) or a batch ((N, 3)) and use the closed
    form; the independent Newton-Euler derivation and the Robotics Toolbox model it is checked
    against are in :mod:`nrc_cli.testing`.
    """

    kin: Arm3
    links: list[LinkInertia] = field(default_factory=list)
    payload: float = 0.0
    gravity_accel: float = GRAVITY

    def __post_init__(self) -> None:
        if not self.links:
            self.links = default_links(self.kin.l1, self.kin.l2, self.kin.l3)
        if len(self.links) != 3:
            raise ValueError("arm3 has three links")
        #: the Denavit-Hartenberg table: twist alpha_i, length a_i and offset d_i of each joint
        self.alpha = np.array([np.pi / 2, 0.0, 0.0])
        self.a = np.array([0.0, self.kin.l2, self.kin.l3])
        self.d = np.array([self.kin.l1, 0.0, 0.0])
        #: the grouped parameters of the closed form (payload included)
        self.p = lumped(self.kin, self.effective_links(), self.gravity_accel)

    def with_payload(self, kg: float) -> Arm3Dynamics:
        """The same arm holding ``kg`` at the hand."""
        return replace(self, payload=float(kg))

    def effective_links(self) -> list[LinkInertia]:
        """The links with the payload (a point mass at the hand, frame 3's origin) folded into
        the forearm by the parallel-axis theorem."""
        if self.payload <= 0:
            return self.links
        *first, last = self.links
        m = last.m + self.payload
        r = last.m * last.r / m  # the payload sits at r = 0
        shift = lambda mass, d: mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))  # noqa: E731
        I = last.I + shift(last.m, last.r - r) + shift(self.payload, -r)
        return [*first, LinkInertia(m, r, I, last.B)]

    # -- frames ------------------------------------------------------------------------------------
    def rotations(self, q: np.ndarray) -> list[np.ndarray]:
        """^{i-1}R_i for each joint: (N, 3, 3) each."""
        out = []
        for i in range(3):
            c, s = np.cos(q[:, i]), np.sin(q[:, i])
            ca, sa = np.cos(self.alpha[i]), np.sin(self.alpha[i])
            R = np.zeros((q.shape[0], 3, 3))
            R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = c, -s * ca, s * sa
            R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = s, c * ca, -c * sa
            R[:, 2, 1], R[:, 2, 2] = sa, ca
            out.append(R)
        return out

    # -- the pieces (closed form) -------------------------------------------------------------------
    def _M(self, q: np.ndarray) -> np.ndarray:
        m11, m12, m13, m22, m23, m33 = mass_entries(self.p, *trig(q))
        return np.stack([m11, m12, m13, m12, m22, m23, m13, m23, m33], axis=1).reshape(-1, 3, 3)

    def _h(self, q: np.ndarray, qd: np.ndarray, gravity: bool = True, friction: bool = True) -> np.ndarray:
        p = self.p._replace(g=self.p.g if gravity else 0.0)
        if not friction:
            p = p._replace(B1=0.0, B2=0.0, B3=0.0)
        return np.stack(bias_entries(p, *trig(q), qd[:, 0], qd[:, 1], qd[:, 2]), axis=1)

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """tau = M qdd + c + g + B qd: (N, 3) or (3,)."""
        (q, single), (qd, _), (qdd, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd"), as_batch(qdd, 3, "qdd")
        return unbatch(torques(self.p, q, qd, qdd), single)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q): (N, 3, 3) or (3, 3)."""
        q, single = as_batch(q, 3, "q")
        return unbatch(self._M(q), single)

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The Coriolis and centrifugal torque *vector* c(q, qd) = C(q, qd) qd: (N, 3) or (3,)."""
        (q, single), (qd, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd")
        return unbatch(self._h(q, qd, gravity=False, friction=False), single)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques g(q): (N, 3) or (3,)."""
        q, single = as_batch(q, 3, "q")
        return unbatch(self._h(q, np.zeros_like(q), friction=False), single)

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """qdd = M^-1 (tau - c - g - B qd): (N, 3) or (3,)."""
        (q, single), (qd, _), (tau, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd"), as_batch(tau, 3, "tau")
        qdd = accel(self.p, q[:, 1], q[:, 2], *qd.T, *tau.T, sin=np.sin, cos=np.cos)
        return unbatch(np.stack(qdd, axis=1), single)

    def energy(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Kinetic plus potential energy (J): ½ qd^T M qd + sum m_i g z_ci."""
        (q, single), (qd, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd")
        kinetic = 0.5 * np.einsum("ni,nij,nj->n", qd, self._M(q), qd)
        return unbatch(kinetic + self.potential(q), single)

    def frames(self, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(^0R_i, origin of frame i) in the base frame for i = 1..3: (N, 3, 3) and (N, 3)."""
        Rs = self.rotations(q)
        R0 = np.tile(np.eye(3), (q.shape[0], 1, 1))
        p0 = np.zeros((q.shape[0], 3))
        out = []
        for i in range(3):
            # standard DH: frame i's origin is d_i along z_{i-1}, then a_i along x_i
            step = np.array([0.0, 0.0, self.d[i]]) + self.a[i] * Rs[i][:, :, 0]
            p0 = p0 + np.einsum("nij,nj->ni", R0, step)
            R0 = R0 @ Rs[i]
            out.append((R0, p0))
        return out

    def potential(self, q: np.ndarray) -> np.ndarray:
        """sum_i m_i g z of link i's centre of mass (J)."""
        V = np.zeros(q.shape[0])
        for (R0, p0), link in zip(self.frames(q), self.effective_links(), strict=True):
            V += link.m * self.gravity_accel * (p0 + np.einsum("nij,j->ni", R0, link.r))[:, 2]
        return V


INTEGRATORS = ("semi-implicit", "rk4")


def stepper(p: Lumped, dt: float, integrator: str = "semi-implicit", sin=math.sin, cos=math.cos) -> Callable:
    """``step(q1, q2, q3, v1, v2, v3, t1, t2, t3) -> (q1, q2, q3, v1, v2, v3)``: one step of dt
    under a torque held over the step, on Python floats (one arm) or, with numpy's ``sin`` and
    ``cos``, on arrays (a batch of arms).

    ``semi-implicit``: symplectic Euler, v' = v + dt a(q, v), q' = q + dt v' (one evaluation
    of the dynamics; energy error bounded, O(dt)); ``rk4``: classical fourth-order Runge-Kutta
    (four evaluations; O(dt^4)).
    """
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {integrator!r}")

    def f(q2, q3, v1, v2, v3, t1, t2, t3):
        return accel(p, q2, q3, v1, v2, v3, t1, t2, t3, sin, cos)

    if integrator == "semi-implicit":

        def step(q1, q2, q3, v1, v2, v3, t1, t2, t3):
            a1, a2, a3 = f(q2, q3, v1, v2, v3, t1, t2, t3)
            v1, v2, v3 = v1 + dt * a1, v2 + dt * a2, v3 + dt * a3
            return q1 + dt * v1, q2 + dt * v2, q3 + dt * v3, v1, v2, v3

        return step

    h = 0.5 * dt

    def step(q1, q2, q3, v1, v2, v3, t1, t2, t3):
        a1, a2, a3 = f(q2, q3, v1, v2, v3, t1, t2, t3)
        b1, b2, b3 = f(q2 + h * v2, q3 + h * v3, v1 + h * a1, v2 + h * a2, v3 + h * a3, t1, t2, t3)
        u1, u2, u3 = v1 + h * a1, v2 + h * a2, v3 + h * a3  # velocities at the first midpoint
        c1, c2, c3 = f(q2 + h * u2, q3 + h * u3, v1 + h * b1, v2 + h * b2, v3 + h * b3, t1, t2, t3)
        w1, w2, w3 = v1 + h * b1, v2 + h * b2, v3 + h * b3  # ... at the second
        x1, x2, x3 = v1 + dt * c1, v2 + dt * c2, v3 + dt * c3  # ... at the end
        d1, d2, d3 = f(q2 + dt * w2, q3 + dt * w3, x1, x2, x3, t1, t2, t3)
        k = dt / 6
        return (
            q1 + k * (v1 + 2 * u1 + 2 * w1 + x1),
            q2 + k * (v2 + 2 * u2 + 2 * w2 + x2),
            q3 + k * (v3 + 2 * u3 + 2 * w3 + x3),
            v1 + k * (a1 + 2 * b1 + 2 * c1 + d1),
            v2 + k * (a2 + 2 * b2 + 2 * c2 + d2),
            v3 + k * (a3 + 2 * b3 + 2 * c3 + d3),
        )

    return step


def simulate(
    dyn: Arm3Dynamics,
    q0: Sequence[float],
    qd0: Sequence[float],
    tau: Callable,
    seconds: float,
    dt: float = 1e-3,
    integrator: str = "rk4",
) -> tuple[np.ndarray, np.ndarray]:
    """Integrate one arm from (q0, qd0) under ``tau(t, q, qd) -> (3,)`` for ``seconds`` at fixed
    steps of dt (default 1 ms); returns q and qd at every step, (steps + 1, 3) each."""
    step = stepper(dyn.p, dt, integrator)
    steps = round(seconds / dt)
    x = (*map(float, q0), *map(float, qd0))
    out = np.empty((steps + 1, 6))
    out[0] = x
    for k in range(steps):
        t1, t2, t3 = tau(k * dt, np.array(x[:3]), np.array(x[3:]))
        x = step(*x, float(t1), float(t2), float(t3))
        out[k + 1] = x
    return out[:, :3], out[:, 3:]


# -- the spec section of this plant kind ---------------------------------------------------------
class LinkConfig(Config):
    """One link's inertial parameters in its standard-DH frame (as Corke's Robotics Toolbox for
    Python takes them): frame i sits at the far end of link i."""

    m: float = Field(gt=0, le=1e4, description="Mass, kg.")
    r: Vec3 = Field(description="Centre of mass in link frame i, m.")
    I: tuple[Setting, Setting, Setting] | tuple[Setting, Setting, Setting, Setting, Setting, Setting] = Field(
        description="Inertia about the centre of mass in frame i, kg m^2: (Ixx, Iyy, Izz) or "
        "(Ixx, Iyy, Izz, Ixy, Iyz, Ixz) as the Toolbox orders them."
    )
    B: float = Field(0.0, ge=0, le=1e4, description="Viscous friction of the joint that moves this link, N m s/rad.")

    def tensor(self) -> np.ndarray:
        xx, yy, zz, xy, yz, xz = (*self.I, 0.0, 0.0, 0.0)[:6]
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])

    @model_validator(mode="after")
    def _physical(self) -> LinkConfig:
        eig = np.linalg.eigvalsh(self.tensor())
        if eig.min() < -1e-12:
            raise ValueError(f"the inertia tensor must be positive semi-definite, eigenvalues {eig.round(6).tolist()}")
        if eig.sum() - 2 * eig.max() < -1e-9:
            raise ValueError("the inertia tensor breaks the triangle inequality (no rigid body has it)")
        return self

    def build(self) -> LinkInertia:
        return LinkInertia(self.m, np.array(self.r, float), self.tensor(), self.B)


# -- the runtime plant ----------------------------------------------------------------------------
@dataclass
class DynamicWorkcell(Workcell):
    """arm3 as a dynamical system: the real arm's dynamics (which a payload changes), the
    simulation's fixed step and integrator. The clock of its wear and tear is simulated seconds
    (met at the start of each second simulated)."""

    dyn: Arm3Dynamics = field(kw_only=True)
    dt: float = 1e-3
    integrator: str = "semi-implicit"
    #: Simulated seconds so far (the plant's cost, and the clock of its wear).
    seconds: int = 0
    #: Steps of dt made into the second now under way (a controller faster than a second's).
    into_second: int = 0
    cost_unit = "simulated seconds"
    traits: ClassVar[Traits] = Traits(arm=True, dynamics=True)

    @property
    def kind(self) -> str:
        return "arm3-dynamics"

    @property
    def command(self) -> Command:
        """Joint torques, N m (unbounded: the motors are ideal)."""
        return Command("joint torques", "N m", 3)

    @property
    def cost(self) -> int:
        return self.seconds

    @property
    def steps_per_second(self) -> int:
        return round(1.0 / self.dt)

    def act(self, x: tuple[float, ...], torque: Torque, steps: int | None = None) -> tuple[float, ...]:
        """Simulate one second from the state x = (q1, q2, q3, v1, v2, v3) (rad, rad/s, plain
        floats): first the wear due now is met (the plant's clock), then at every step i of dt the
        arm gets the torque ``torque(i, *x)`` (N m, three floats, held over the step) and is
        integrated (:func:`~nrc_cli.plants.arms.arm3_dynamics.stepper`); the second is counted.
        Returns the state at its end. A controller drives the arm by calling this once a second
        with its law for that second.

        With ``steps``, only that many steps of dt, for a controller faster than a second (an
        environment's): ``i`` counts the steps within the second under way, each second is
        counted as it completes, and the wear due is met as each one starts."""
        q1, q2, q3, v1, v2, v3 = x
        if steps is None and not self.into_second:
            self.apply_due()
            step = stepper(self.dyn.p, self.dt, self.integrator)
            for i in range(self.steps_per_second):
                t1, t2, t3 = torque(i, q1, q2, q3, v1, v2, v3)
                q1, q2, q3, v1, v2, v3 = step(q1, q2, q3, v1, v2, v3, t1, t2, t3)
            self.seconds += 1
            return q1, q2, q3, v1, v2, v3
        step = stepper(self.dyn.p, self.dt, self.integrator)
        for _ in range(self.steps_per_second - self.into_second if steps is None else steps):
            if not self.into_second and self.due():
                self.apply_due()
                step = stepper(self.dyn.p, self.dt, self.integrator)  # the wear may change the dynamics
            t1, t2, t3 = torque(self.into_second, q1, q2, q3, v1, v2, v3)
            q1, q2, q3, v1, v2, v3 = step(q1, q2, q3, v1, v2, v3, t1, t2, t3)
            self.into_second += 1
            if self.into_second == self.steps_per_second:
                self.into_second = 0
                self.seconds += 1
        return q1, q2, q3, v1, v2, v3


#: The torque law of one simulated second: torque(i, q1, q2, q3, v1, v2, v3) -> (t1, t2, t3) at
#: step i of the second, plain floats (arrays over the arms in a :class:`DynamicBatch`).
Torque = Callable[..., tuple]


class DynamicBatch:
    """Many dynamic arms advanced together, for sweeps: one step and integrator, each arm its own
    dynamics (masses, payload); states and torques are arrays over the arms (numpy's sin and cos
    in the integrator). No wear and tear: the arms must have none pending."""

    def __init__(self, cells: Sequence[DynamicWorkcell]) -> None:
        if len({(c.dt, c.integrator) for c in cells}) != 1:
            raise ValueError("a batch of arms needs the same dt and integrator for every arm")
        if any(c.pending for c in cells):
            raise ValueError("a batch of arms meets no wear and tear; run an arm with perturb on its own")
        self.cells = list(cells)
        self.dt, self.integrator = cells[0].dt, cells[0].integrator
        p = Lumped(*(np.array([getattr(c.dyn.p, name) for c in cells]) for name in Lumped._fields))
        self._step = stepper(p, self.dt, self.integrator, np.sin, np.cos)

    def __len__(self) -> int:
        return len(self.cells)

    @property
    def steps_per_second(self) -> int:
        return round(1.0 / self.dt)

    def act(self, x: list[np.ndarray], torque: Torque) -> list[np.ndarray]:
        """:meth:`DynamicWorkcell.act` (a second) for all arms at once: x is six arrays over
        the arms, ``torque(i, *x)`` three; counted on every arm."""
        for i in range(self.steps_per_second):
            x = self._step(*x, *torque(i, *x))
        for c in self.cells:
            c.seconds += 1
        return list(x)


class Arm3DynamicsConfig(Config):
    """arm3 as a dynamical system: links with mass and inertia, joint friction, gravity along
    -z, an optional payload in the hand; simulated at fixed steps (Kawato et al.'s arm)."""

    name: ClassVar[str] = "arm3-dynamics"
    summary: ClassVar[str] = "arm3 with masses, inertias, friction, gravity and a payload, simulated at 1 ms steps"
    reference: ClassVar[str] = "ch. 8 introduction (dynamics), ch. 8.2; Kawato, Furukawa & Suzuki 1987"
    #: A perturbation this kind accepts (without ``at``), for the conformance suite's wear check.
    example_wear: ClassVar[dict | None] = {"kind": "payload", "forearm_fraction": 0.2}
    dof: ClassVar[int] = 3
    closed_form_ik: ClassVar[bool] = True

    kind: Literal["arm3-dynamics"]
    l1: float = Field(0.5, ge=0, le=MAX_METRES, description="Shoulder height above the base, m.")
    l2: Metres = Field(0.5, description="Upper-arm length, m.")
    l3: Metres = Field(0.5, description="Forearm length, m.")
    links: list[LinkConfig] | None = Field(
        None,
        min_length=3,
        max_length=3,
        description="Inertial parameters of the column, upper arm and forearm; default uniform rods of "
        "5, 3 and 2 kg with 0.1 N m s/rad of friction at each joint.",
    )
    payload: float = Field(0.0, ge=0, le=1e4, description="Mass held at the hand (a point at frame 3's origin), kg.")
    gravity: float = Field(GRAVITY, ge=0, le=1000, description="Gravitational acceleration along -z, m/s^2.")
    dt: float = Field(
        1e-3, ge=1e-4, le=0.02, description="Simulation step, s (0.1 ms at least: 10,000 steps a simulated second)."
    )
    integrator: Literal["semi-implicit", "rk4"] = Field(
        "semi-implicit",
        description="semi-implicit (symplectic) Euler: one evaluation a step; rk4: four, more accurate.",
    )

    def forearm_mass(self) -> float:
        """The forearm's mass, kg (what a payload's ``forearm_fraction`` is a fraction of)."""
        return (default_links(self.l1, self.l2, self.l3) if self.links is None else self.links)[2].m

    def build(self, perturb: Sequence[PerturbConfig] = (), rng: np.random.Generator | None = None) -> DynamicWorkcell:
        """The runtime plant (an arm draws nothing at random to be built: ``rng`` is unused)."""
        arm = Arm3(self.l1, self.l2, self.l3)
        links = default_links(self.l1, self.l2, self.l3) if self.links is None else [k.build() for k in self.links]
        dyn = Arm3Dynamics(arm, links, payload=self.payload, gravity_accel=self.gravity)
        return DynamicWorkcell(
            arm,
            DirectSensorConfig(kind="direct").build(3),
            JOINT_BOX.build(arm),
            pending=list(perturb),
            dyn=dyn,
            dt=self.dt,
            integrator=self.integrator,
        )
