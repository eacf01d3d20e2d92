"""The MLP's gradients against finite differences, its scaling, and the optimisers."""

from __future__ import annotations

import numpy as np
import pytest

from nrc_cli.nets import MLP, Adam, make_optimizer


@pytest.mark.parametrize("hidden", ["tanh", "sigmoid", "linear"])
@pytest.mark.parametrize("output", ["linear", "tanh", "sigmoid"])
def test_gradients_match_finite_differences(hidden, output):
    rng = np.random.default_rng(0)
    net = MLP(
        [3, 5, 4, 2],
        rng,
        hidden=hidden,
        output=output,
        init_gain=0.7,
        in_range=(np.array([-1, 0, 2.0]), np.array([1, 3, 5.0])),
        out_range=(np.array([-2.0, 0]), np.array([2.0, 1])),
    )
    x = rng.uniform([-1, 0, 2], [1, 3, 5], size=(6, 3))
    g_out = rng.normal(size=(6, 2))  # an arbitrary output-side error: L = sum(g_out * y)
    _, trace = net.forward(x)
    grads, dx = net.backward(trace, g_out)
    h = 1e-6
    for p, g in zip(net.params, grads, strict=True):
        fd = np.zeros_like(p)
        for idx in np.ndindex(p.shape):
            old = p[idx]
            p[idx] = old + h
            up = np.sum(g_out * net(x))
            p[idx] = old - h
            down = np.sum(g_out * net(x))
            p[idx] = old
            fd[idx] = (up - down) / (2 * h)
        assert np.allclose(g, fd, atol=1e-6, rtol=1e-5)
    fdx = np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        xp, xm = x.copy(), x.copy()
        xp[idx] += h
        xm[idx] -= h
        fdx[idx] = (np.sum(g_out * net(xp)) - np.sum(g_out * net(xm))) / (2 * h)
    assert np.allclose(dx, fdx, atol=1e-6, rtol=1e-5)


def test_tanh_output_stays_in_its_box_and_small_gain_is_nearly_constant():
    rng = np.random.default_rng(1)
    box = (np.array([0.0, -np.pi]), np.array([1.0, 0.0]))
    net = MLP([2, 8, 2], rng, output="tanh", init_gain=100.0, out_range=box)
    y = net(rng.normal(size=(1000, 2)) * 10)
    assert (y >= box[0]).all() and (y <= box[1]).all()
    flat = MLP([2, 8, 2], rng, init_gain=1e-4, out_range=box)(rng.uniform(-1, 1, size=(100, 2)))
    assert np.ptp(flat, axis=0).max() < 1e-2


@pytest.mark.parametrize("optimizer", ["adam", "sgd"])
def test_optimisers_fit_a_smooth_function(optimizer):
    rng = np.random.default_rng(2)
    net = MLP([1, 16, 1], rng, in_range=(np.array([-np.pi]), np.array([np.pi])))
    opt = make_optimizer(optimizer, net.params, momentum=0.9)
    x = rng.uniform(-np.pi, np.pi, size=(256, 1))
    for _ in range(2000):
        y, trace = net.forward(x)
        grads, _ = net.backward(trace, (y - np.sin(x)) / len(x))
        opt.step(grads, 0.01 if optimizer == "adam" else 0.05)
    assert np.sqrt(np.mean((net(x) - np.sin(x)) ** 2)) < 0.05


def test_adam_first_step_is_lr_sized():
    p = [np.zeros(3)]
    Adam(p).step([np.array([1e-3, -5.0, 2.0])], 0.1)
    assert np.allclose(np.abs(p[0]), 0.1, rtol=1e-3)


def test_copy_is_independent_and_views_stay_bound():
    rng = np.random.default_rng(3)
    net = MLP([2, 4, 1], rng)
    twin = net.copy()
    x = rng.normal(size=(5, 2))
    assert np.array_equal(net(x), twin(x))
    twin.flat += 0.1  # moving the flat vector moves the layers that view it
    assert not np.allclose(net(x), twin(x))
    assert np.shares_memory(twin.W[0], twin.flat) and not np.shares_memory(twin.flat, net.flat)
