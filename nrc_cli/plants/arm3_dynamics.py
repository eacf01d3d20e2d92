"""Rigid-body dynamics of arm3 (the chapter's introduction: "a complex set of torque functions
must be applied by the joint actuators"; section 8.2).

Inertial parameters follow the standard Denavit-Hartenberg link-frame convention of Corke's
Robotics Toolbox for Python: link i has mass m_i, centre of mass r_i in link frame i, inertia I_i
about the centre of mass expressed in frame i; gravity acts along -z of the base frame; joint i
has viscous friction B_i. arm3's DH table: (d, a, alpha) = (l1, 0, +90 deg), (0, l2, 0),
(0, l3, 0). Frame i sits at the far end of link i, so a payload at the hand is a point mass at
the origin of frame 3: grabbing an object changes the dynamics, not the kinematics.

The dynamics are computed by the recursive Newton-Euler algorithm (Luh, Walker & Paul 1980;
Craig 1989, ch. 6), vectorised over a leading batch axis:

    tau = M(q) qdd + c(q, qd) + g(q) + B qd.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from nrc_cli.arrays import as_batch, unbatch
from nrc_cli.plants.arm3 import Arm3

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


@dataclass
class Arm3Dynamics:
    """arm3 with masses, centres of mass, inertias, friction and an optional hand payload."""

    kin: Arm3
    links: list[LinkInertia] = field(default_factory=list)
    payload: float = 0.0

    def __post_init__(self) -> None:
        if not self.links:
            self.links = default_links(self.kin.l1, self.kin.l2, self.kin.l3)
        if len(self.links) != 3:
            raise ValueError("arm3 has three links")
        self._alpha = np.array([np.pi / 2, 0.0, 0.0])
        self._a = np.array([0.0, self.kin.l2, self.kin.l3])
        self._d = np.array([self.kin.l1, 0.0, 0.0])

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

    # -- Newton-Euler ------------------------------------------------------------------------------
    def _rotations(self, q: np.ndarray) -> list[np.ndarray]:
        """^{i-1}R_i for each joint: (N, 3, 3) each."""
        out = []
        for i in range(3):
            c, s = np.cos(q[:, i]), np.sin(q[:, i])
            ca, sa = np.cos(self._alpha[i]), np.sin(self._alpha[i])
            R = np.zeros((q.shape[0], 3, 3))
            R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = c, -s * ca, s * sa
            R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = s, c * ca, -c * sa
            R[:, 2, 1], R[:, 2, 2] = sa, ca
            out.append(R)
        return out

    def parameters(self) -> np.ndarray:
        """The 33 dynamic parameters the torques are linear in: per link (m, m r_x, m r_y, m r_z,
        J_xx, J_yy, J_zz, J_xy, J_xz, J_yz) with J the inertia about the link frame's origin
        (J = I + m (|r|^2 E - r r^T), parallel axes), then the three friction coefficients."""
        out = []
        for link in self.effective_links():
            J = link.I + link.m * (np.dot(link.r, link.r) * np.eye(3) - np.outer(link.r, link.r))
            out += [link.m, *(link.m * link.r), J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]]
        return np.array(out + [link.B for link in self.links])

    def rne(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        qdd: np.ndarray,
        gravity: float = GRAVITY,
        friction: bool = True,
        params: np.ndarray | None = None,
    ) -> np.ndarray:
        """Joint torques (N, 3) by recursive Newton-Euler, written in the parameters of
        :meth:`parameters` (default this arm's), in which they are linear; a base acceleration
        of +g upwards stands in for gravity.

        Forward, link by link: angular velocity w_i, acceleration wd_i, and the linear
        acceleration vd_i of frame i's origin. The inertial force and its moment about O_i are
        F_i = m vd_i + wd_i x h + w_i x (w_i x h) and N_i = J wd_i + w_i x (J w_i) + h x vd_i
        (h = m r). Backward: f_i = R f_{i+1} + F_i, n_i = R n_{i+1} + N_i + p*_i x f_i about
        joint i, and tau_i is n_i along joint i's axis.
        """
        pi = self.parameters() if params is None else np.asarray(params, dtype=float)
        n = q.shape[0]
        Rs = self._rotations(q)
        z = np.array([0.0, 0.0, 1.0])
        w = np.zeros((n, 3))
        wd = np.zeros((n, 3))
        vd = np.tile([0.0, 0.0, gravity], (n, 1))
        F, N, pstar = [], [], []
        for i in range(3):
            m, h = pi[10 * i], pi[10 * i + 1 : 10 * i + 4]
            Jxx, Jyy, Jzz, Jxy, Jxz, Jyz = pi[10 * i + 4 : 10 * i + 10]
            J = np.array([[Jxx, Jxy, Jxz], [Jxy, Jyy, Jyz], [Jxz, Jyz, Jzz]])
            Rt = np.swapaxes(Rs[i], 1, 2)
            p = np.array([self._a[i], self._d[i] * np.sin(self._alpha[i]), self._d[i] * np.cos(self._alpha[i])])
            w_prev = w
            w = np.einsum("nij,nj->ni", Rt, w_prev + qd[:, i : i + 1] * z)
            wd = np.einsum("nij,nj->ni", Rt, wd + qdd[:, i : i + 1] * z + np.cross(w_prev, qd[:, i : i + 1] * z))
            vd = np.cross(wd, p) + np.cross(w, np.cross(w, p)) + np.einsum("nij,nj->ni", Rt, vd)
            F.append(m * vd + np.cross(wd, h) + np.cross(w, np.cross(w, h)))
            N.append(wd @ J.T + np.cross(w, w @ J.T) + np.cross(h, vd))
            pstar.append(p)
        f = np.zeros((n, 3))
        nn = np.zeros((n, 3))
        tau = np.zeros((n, 3))
        for i in range(2, -1, -1):
            if i < 2:
                f = np.einsum("nij,nj->ni", Rs[i + 1], f)
                nn = np.einsum("nij,nj->ni", Rs[i + 1], nn)
            f = f + F[i]
            nn = nn + N[i] + np.cross(pstar[i], f)
            axis = Rs[i][:, 2, :]  # z_{i-1} in frame i: the third row of ^{i-1}R_i
            tau[:, i] = np.sum(nn * axis, axis=1)
            if friction:
                tau[:, i] += pi[30 + i] * qd[:, i]
        return tau

    def regressor(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Y(q, qd, qdd), (N, 3, 33), with tau = Y @ parameters() exactly: column k is the
        torque of an arm whose only parameter is the k-th, set to 1 (the torques are linear in
        the parameters, so this is the whole basis)."""
        (q, single), (qd, _), (qdd, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd"), as_batch(qdd, 3, "qdd")
        n = len(q)
        Y = np.zeros((n, 3, 33))
        for k in range(30):
            e = np.zeros(33)
            e[k] = 1.0
            Y[:, :, k] = self.rne(q, qd, qdd, friction=False, params=e)
        Y[:, [0, 1, 2], [30, 31, 32]] = qd
        return unbatch(Y, single)

    # -- the pieces --------------------------------------------------------------------------------
    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """tau = M qdd + c + g + B qd: (N, 3) or (3,)."""
        (q, single), (qd, _), (qdd, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd"), as_batch(qdd, 3, "qdd")
        return unbatch(self.rne(q, qd, qdd), single)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q): (N, 3, 3) or (3, 3), column j the torques of a unit acceleration of joint j."""
        q, single = as_batch(q, 3, "q")
        return unbatch(self._mass_matrix(q), single)

    def _mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M for a batch, from one Newton-Euler pass over 3N rows (a unit acceleration of each
        joint in turn, no velocity, no gravity)."""
        n = len(q)
        unit = np.repeat(np.eye(3), n, axis=0)  # rows: joint 1 for every q, then joint 2, joint 3
        cols = self.rne(np.tile(q, (3, 1)), np.zeros((3 * n, 3)), unit, gravity=0.0, friction=False)
        return np.stack(np.split(cols, 3), axis=2)

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The Coriolis and centrifugal torque *vector* c(q, qd) = C(q, qd) qd: (N, 3) or (3,)."""
        (q, single), (qd, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd")
        return unbatch(self.rne(q, qd, np.zeros_like(q), gravity=0.0, friction=False), single)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques g(q): (N, 3) or (3,)."""
        q, single = as_batch(q, 3, "q")
        zero = np.zeros_like(q)
        return unbatch(self.rne(q, zero, zero, friction=False), single)

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """Viscous friction torques B qd."""
        return np.asarray(qd) * np.array([link.B for link in self.links])

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """qdd = M^-1 (tau - c - g - B qd): (N, 3) or (3,)."""
        (q, single), (qd, _), (tau, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd"), as_batch(tau, 3, "tau")
        bias = self.rne(q, qd, np.zeros_like(q))
        qdd = np.linalg.solve(self._mass_matrix(q), (tau - bias)[..., None])[..., 0]
        return unbatch(qdd, single)

    def energy(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Kinetic plus potential energy (J): ½ qd^T M qd + sum m_i g z_ci."""
        (q, single), (qd, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd")
        kinetic = 0.5 * np.einsum("ni,nij,nj->n", qd, self._mass_matrix(q), qd)
        return unbatch(kinetic + self.potential(q), single)

    def frames(self, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(^0R_i, origin of frame i) in the base frame for i = 1..3: (N, 3, 3) and (N, 3)."""
        Rs = self._rotations(q)
        R0 = np.tile(np.eye(3), (q.shape[0], 1, 1))
        p0 = np.zeros((q.shape[0], 3))
        out = []
        for i in range(3):
            # standard DH: frame i's origin is d_i along z_{i-1}, then a_i along x_i
            step = np.array([0.0, 0.0, self._d[i]]) + self._a[i] * Rs[i][:, :, 0]
            p0 = p0 + np.einsum("nij,nj->ni", R0, step)
            R0 = R0 @ Rs[i]
            out.append((R0, p0))
        return out

    def potential(self, q: np.ndarray) -> np.ndarray:
        """sum_i m_i g z of link i's centre of mass (J)."""
        V = np.zeros(q.shape[0])
        for (R0, p0), link in zip(self.frames(q), self.effective_links(), strict=True):
            V += link.m * GRAVITY * (p0 + np.einsum("nij,j->ni", R0, link.r))[:, 2]
        return V


def rk4_step(
    dyn: Arm3Dynamics, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """One fourth-order Runge-Kutta step of (q, qd) under a torque held constant over dt."""

    def f(qq, vv):
        return vv, dyn.forward_dynamics(qq, vv, tau)

    k1q, k1v = f(q, qd)
    k2q, k2v = f(q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v)
    k3q, k3v = f(q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v)
    k4q, k4v = f(q + dt * k3q, qd + dt * k3v)
    return (q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q), qd + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))


def simulate(
    dyn: Arm3Dynamics, q0: Sequence[float], qd0: Sequence[float], tau, seconds: float, dt: float = 1e-3
) -> tuple[np.ndarray, np.ndarray]:
    """Integrate from (q0, qd0) under ``tau(t, q, qd)`` for ``seconds``; returns the trajectory
    of q and qd at every step, (steps + 1, 3) each."""
    steps = round(seconds / dt)
    q, qd = np.array(q0, dtype=float), np.array(qd0, dtype=float)
    Q, V = [q], [qd]
    for k in range(steps):
        q, qd = rk4_step(dyn, q, qd, np.asarray(tau(k * dt, q, qd), dtype=float), dt)
        Q.append(q)
        V.append(qd)
    return np.array(Q), np.array(V)
