"""Kinematics of the arms: closed forms, IK completeness, limits, unreachable targets."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nrc_cli.errors import NoClosedForm
from nrc_cli.plants import SOLUTION_NAMES, Arm3, PlanarArm
from nrc_cli.testing import angle_gap

angles = st.floats(-np.pi, np.pi, allow_nan=False)
lengths = st.floats(0.05, 2.0)


def test_arm3_fk_matches_the_issue_convention():
    arm = Arm3(l1=0.3, l2=0.5, l3=0.4)
    t1, t2, t3 = 0.3, -0.7, 1.1
    rho = 0.5 * np.cos(t2) + 0.4 * np.cos(t2 + t3)
    expected = [np.cos(t1) * rho, np.sin(t1) * rho, 0.3 + 0.5 * np.sin(t2) + 0.4 * np.sin(t2 + t3)]
    assert np.allclose(arm.fk([t1, t2, t3]), expected, atol=1e-15)


def test_planar_fk_of_known_postures():
    arm = PlanarArm(lengths=[0.5, 0.5])
    assert np.allclose(arm.fk([0.0, 0.0]), [1.0, 0.0])
    assert np.allclose(arm.fk([np.pi / 2, -np.pi / 2]), [0.5, 0.5])


@settings(max_examples=200, deadline=None)
@given(q=st.tuples(angles, angles, angles), l1=st.floats(0, 1), l2=lengths, l3=lengths)
def test_arm3_posture_is_among_its_ik_solutions(q, l1, l2, l3):
    arm = Arm3(l1=l1, l2=l2, l3=l3)
    q = np.array(q)
    x = arm.fk(q)
    if np.hypot(x[0], x[1]) < 1e-6:  # on the z axis theta_1 is arbitrary
        return
    sols, valid = arm.ik(x)
    assert valid.any()
    assert np.linalg.norm(arm.fk(sols[valid]) - x, axis=1).max() < 1e-9
    assert angle_gap(sols[valid], q).min() < 1e-6


@settings(max_examples=200, deadline=None)
@given(q=st.tuples(angles, angles), l1=lengths, l2=lengths)
def test_planar_posture_is_among_its_ik_solutions(q, l1, l2):
    arm = PlanarArm(lengths=[l1, l2])
    q = np.array(q)
    x = arm.fk(q)
    if np.linalg.norm(x) < 1e-6:  # base of an arm with equal links: q_1 arbitrary
        return
    sols, valid = arm.ik(x)
    assert valid.any()
    assert np.linalg.norm(arm.fk(sols[valid]) - x, axis=1).max() < 1e-9
    assert angle_gap(sols[valid], q).min() < 1e-6


def test_unreachable_targets_are_reported_not_answered():
    arm = Arm3()
    sols, valid = arm.ik(np.array([[2.0, 0.0, 0.5], [0.0, 0.0, 0.5 + 1.0001]]))
    assert not valid.any()
    assert np.isnan(sols).all()
    arm2 = PlanarArm(lengths=[0.5, 0.3])
    _, valid = arm2.ik(np.array([[0.1, 0.0], [0.9, 0.0]]))  # inside the inner hole; beyond reach
    assert not valid.any()
    assert not arm2.reachable(np.array([0.1, 0.0]))


def test_arm3_solution_order_and_elbow_branches():
    arm = Arm3()
    x = np.array([0.6, 0.2, 0.7])
    sols, valid = arm.ik(x)
    assert valid.all() and len(SOLUTION_NAMES) == 4
    front = np.arctan2(x[1], x[0])
    assert np.isclose(sols[0, 0], front) and np.isclose(sols[1, 0], front)
    assert sols[0, 2] < 0 < sols[1, 2]  # front: elbow up is theta_3 < 0
    assert sols[2, 2] > 0 > sols[3, 2]  # back: mirrored
    for k in (0, 2):  # elbow up: the elbow lies above the shoulder-hand line
        elbow, shoulder, hand = arm.link_positions(sols[k])[2], np.array([0, 0, arm.l1]), x
        t = np.dot(elbow - shoulder, hand - shoulder) / np.dot(hand - shoulder, hand - shoulder)
        assert elbow[2] > (shoulder + t * (hand - shoulder))[2]


def test_joint_limits_filter_solutions_and_respect_their_window():
    arm = Arm3(lower=[-np.pi, -np.pi / 2, -np.pi], upper=[np.pi, np.pi / 2, 0.0])  # front, elbow up only
    x = np.array([0.5, 0.1, 0.8])
    sols, valid = arm.ik(x)
    assert valid.tolist() == [True, False, False, False]
    arm2 = PlanarArm(lengths=[0.5, 0.5], lower=[0.0, 0.0], upper=[2 * np.pi, 2 * np.pi])
    q = np.array([5.0, 4.0])  # in [0, 2 pi)
    sols, valid = arm2.ik(arm2.fk(q))
    assert angle_gap(sols[valid], q).min() < 1e-9
    assert (sols[valid] >= 0).all() and (sols[valid] < 2 * np.pi).all()


def test_redundant_planar_arm_has_no_closed_form_but_a_reach():
    arm = PlanarArm(lengths=[0.4, 0.35, 0.25])
    with pytest.raises(NoClosedForm, match="dls-ik"):
        arm.ik(np.array([0.5, 0.0]))
    assert arm.reachable(np.array([[0.5, 0.0], [1.2, 0.0]])).tolist() == [True, False]
    J = arm.jacobian(np.zeros(3))
    assert np.allclose(J, [[0, 0, 0], [1.0, 0.6, 0.25]])


def test_shapes_are_checked():
    with pytest.raises(ValueError, match="shape"):
        Arm3().fk(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="positive"):
        PlanarArm(lengths=[0.5, -1.0])


def test_sample_workspace_is_reachable_and_seeded():
    arm = Arm3()
    a = arm.sample_workspace(500, np.random.default_rng(5))
    b = arm.sample_workspace(500, np.random.default_rng(5))
    assert np.array_equal(a, b)
    assert arm.reachable(a).all()
