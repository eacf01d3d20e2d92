"""A second derivation of arm3's dynamics, independent of the closed form in
``nrc_cli/plants/arms/arm3_dynamics.py``: recursive Newton-Euler over the arm's public frames (its
Denavit-Hartenberg table and joint rotations), for the tests that check one against the other."""

from __future__ import annotations

import numpy as np

from nrc_cli.arrays import as_batch, unbatch
from nrc_cli.plants import Arm3Dynamics


def dynamic_parameters(dyn: Arm3Dynamics) -> np.ndarray:
    """The 33 dynamic parameters the torques are linear in: per link (m, m r_x, m r_y, m r_z,
    J_xx, J_yy, J_zz, J_xy, J_xz, J_yz) with J the inertia about the link frame's origin
    (J = I + m (|r|^2 E - r r^T), parallel axes), then the three friction coefficients."""
    out = []
    for link in dyn.effective_links():
        J = link.I + link.m * (np.dot(link.r, link.r) * np.eye(3) - np.outer(link.r, link.r))
        out += [link.m, *(link.m * link.r), J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]]
    return np.array(out + [link.B for link in dyn.links])


def newton_euler(
    dyn: Arm3Dynamics,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    gravity: float | None = None,
    friction: bool = True,
) -> np.ndarray:
    """Joint torques (N, 3) of the arm ``dyn`` by recursive Newton-Euler: a second derivation,
    independent of the closed form, written in the 33 parameters of :func:`dynamic_parameters`
    (in which the torques are linear); a base acceleration of +g upwards stands in for gravity.

    Forward, link by link: angular velocity w_i, acceleration wd_i, and the linear
    acceleration vd_i of frame i's origin. The inertial force and its moment about O_i are
    F_i = m vd_i + wd_i x h + w_i x (w_i x h) and N_i = J wd_i + w_i x (J w_i) + h x vd_i
    (h = m r). Backward: f_i = R f_{i+1} + F_i, n_i = R n_{i+1} + N_i + p*_i x f_i about
    joint i, and tau_i is n_i along joint i's axis.
    """
    pi = dynamic_parameters(dyn)
    gravity = dyn.gravity_accel if gravity is None else gravity
    n = q.shape[0]
    Rs = dyn.rotations(q)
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
        p = np.array([dyn.a[i], dyn.d[i] * np.sin(dyn.alpha[i]), dyn.d[i] * np.cos(dyn.alpha[i])])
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


def rne_inverse_dynamics(dyn: Arm3Dynamics, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """tau by Newton-Euler (the independent derivation): (N, 3) or (3,)."""
    (q, single), (qd, _), (qdd, _) = as_batch(q, 3, "q"), as_batch(qd, 3, "qd"), as_batch(qdd, 3, "qdd")
    return unbatch(newton_euler(dyn, q, qd, qdd, gravity=dyn.gravity_accel), single)
