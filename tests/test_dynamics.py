"""arm3's rigid-body dynamics: consistency, energy, and an independent derivation."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nrc_cli.plants import Arm3
from nrc_cli.plants.arms.arm3_dynamics import Arm3Dynamics, LinkInertia, default_links, simulate
from nrc_cli.testing import toolbox_model

from .newton_euler import rne_inverse_dynamics


def dyn(payload: float = 0.0, friction: bool = True) -> Arm3Dynamics:
    links = default_links(0.4, 0.5, 0.4)
    if not friction:
        links = [replace(link, B=0.0) for link in links]
    return Arm3Dynamics(Arm3(l1=0.4, l2=0.5, l3=0.4), links, payload=payload)


def general(payload: float = 0.0, seed: int = 11) -> Arm3Dynamics:
    """Links with centres of mass off their axes and full inertia tensors: every grouped
    parameter of the closed form non-zero."""
    rng = np.random.default_rng(seed)
    links = []
    for m in (4.0, 3.0, 2.0):
        A = rng.normal(scale=0.1, size=(3, 3))
        links.append(LinkInertia(m, rng.uniform(-0.2, 0.2, 3), A @ A.T + 0.01 * np.eye(3), rng.uniform(0, 0.3)))
    return Arm3Dynamics(Arm3(l1=0.4, l2=0.5, l3=0.4), links, payload=payload)


def sample(n: int, seed: int):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, 3)), rng.normal(size=(n, 3)), rng.normal(size=(n, 3))


def test_forward_dynamics_inverts_inverse_dynamics():
    d = dyn(payload=0.3)
    q, qd, qdd = sample(50, 0)
    assert np.allclose(d.forward_dynamics(q, qd, d.inverse_dynamics(q, qd, qdd)), qdd, atol=1e-9)


def test_mass_matrix_is_symmetric_positive_definite():
    M = dyn().mass_matrix(sample(200, 1)[0])
    assert np.allclose(M, np.swapaxes(M, 1, 2), atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 0


def test_gravity_is_the_gradient_of_the_potential():
    d = dyn()
    q = sample(20, 2)[0]
    h = 1e-6
    grad = np.stack([(d.potential(q + h * e) - d.potential(q - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    assert np.allclose(d.gravity(q), grad, atol=1e-6)


def test_kinetic_energy_from_link_velocities_matches_the_mass_matrix():
    """An independent derivation: 1/2 sum (m |v_c|^2 + w^T I w) from finite differences of the
    links' poses against 1/2 qd^T M qd from Newton-Euler."""
    d = dyn(payload=0.5)
    q, qd, _ = sample(10, 3)
    h = 1e-6
    plus, minus, now = d.frames(q + h * qd), d.frames(q - h * qd), d.frames(q)
    K = np.zeros(len(q))
    for (Rp, pp), (Rm, pm), (R0, _), link in zip(plus, minus, now, d.effective_links(), strict=True):
        cp = pp + np.einsum("nij,j->ni", Rp, link.r)
        cm = pm + np.einsum("nij,j->ni", Rm, link.r)
        v = (cp - cm) / (2 * h)
        Rdot = (Rp - Rm) / (2 * h)
        W = np.swapaxes(R0, 1, 2) @ Rdot  # skew matrix of the angular velocity in the link frame
        w = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
        K += 0.5 * link.m * np.sum(v * v, axis=1) + 0.5 * np.einsum("ni,ij,nj->n", w, link.I, w)
    M = d.mass_matrix(q)
    assert np.allclose(K, 0.5 * np.einsum("ni,nij,nj->n", qd, M, qd), rtol=1e-6)


def test_coriolis_vector_matches_christoffel_symbols_of_the_mass_matrix():
    d = dyn()
    q, qd, _ = sample(5, 4)
    h = 1e-6
    dM = np.stack([(d.mass_matrix(q + h * e) - d.mass_matrix(q - h * e)) / (2 * h) for e in np.eye(3)], axis=3)
    # c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) qd_j qd_k
    c = np.einsum("nijk,nj,nk->ni", dM, qd, qd) - 0.5 * np.einsum("njki,nj,nk->ni", dM, qd, qd)
    assert np.allclose(d.coriolis(q, qd), c, atol=1e-6)


def test_energy_is_conserved_without_friction_or_torque():
    d = dyn(friction=False)
    q0, qd0 = np.array([0.3, 0.4, -1.0]), np.array([0.5, -0.3, 0.8])
    Q, V = simulate(d, q0, qd0, lambda t, q, qd: np.zeros(3), seconds=10.0, dt=5e-3)  # RK4, 2000 steps
    E = d.energy(Q[::10], V[::10])
    # RK4's error falls as dt^4: measured 6.4e-5 of E at 5 ms, 2.5e-6 at 2.5 ms
    assert np.ptp(E) < 2e-4 * abs(E[0])


def test_a_payload_changes_the_dynamics_not_the_kinematics():
    q, qd, qdd = sample(10, 5)
    light, heavy = dyn(), dyn(payload=1.0)
    assert not np.allclose(light.inverse_dynamics(q, qd, qdd), heavy.inverse_dynamics(q, qd, qdd))
    assert np.allclose(light.kin.fk(q), heavy.kin.fk(q))
    # the hand is frame 3's origin: the kinematics and the dynamics' frames agree
    assert np.allclose(heavy.frames(q)[2][1], heavy.kin.fk(q))


def test_the_closed_form_equals_newton_euler_for_a_general_mass_distribution():
    """Two derivations: the Lagrangian's closed form (Lumped) against recursive Newton-Euler."""
    for d in (general(), general(payload=0.7, seed=12), dyn(payload=0.3)):
        q, qd, qdd = sample(200, 7)
        assert np.abs(d.inverse_dynamics(q, qd, qdd) - rne_inverse_dynamics(d, q, qd, qdd)).max() < 1e-9
        assert np.allclose(d.forward_dynamics(q, qd, rne_inverse_dynamics(d, q, qd, qdd)), qdd, atol=1e-9)


def test_one_state_and_a_batch_agree():
    d = general()
    q, qd, qdd = sample(4, 8)
    assert d.inverse_dynamics(q[2], qd[2], qdd[2]).shape == (3,)
    assert np.allclose(d.inverse_dynamics(q, qd, qdd)[2], d.inverse_dynamics(q[2], qd[2], qdd[2]))
    assert d.mass_matrix(q[0]).shape == (3, 3) and d.forward_dynamics(q, qd, qdd).shape == (4, 3)


def test_inverse_dynamics_agrees_with_the_robotics_toolbox():
    """The peer: Corke's Robotics Toolbox for Python (a dev dependency), given the same standard-DH
    table and the same inertial parameters in its convention (m, r and I about the centre of
    mass in link frame i, I as (Ixx, Iyy, Izz, Ixy, Iyz, Ixz)), gravity along -z."""
    d = general(payload=0.6)
    robot = toolbox_model(d)
    q, qd, qdd = sample(100, 9)
    assert np.abs(robot.rne(q, qd, qdd) - d.inverse_dynamics(q, qd, qdd)).max() < 1e-9
    assert np.abs(robot.inertia(q) - d.mass_matrix(q)).max() < 1e-9
    assert np.abs(robot.gravload(q) - d.gravity(q)).max() < 1e-9
