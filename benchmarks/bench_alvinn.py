"""Speed of ALVINN's loop (section 8.3.2), in one run, as ratios.

    python benchmarks/bench_alvinn.py [--frames 3000] [--views 1200] [--epochs 40]

Targets (one core): control frames per second with both retinas rendered, the network run and
the physics stepped (five 50 Hz steps a 10 Hz frame) >= 1,000; the training of the network on
1,200 views x 40 epochs < 5 s; and the same training with scikit-learn's MLPRegressor (the
``bench`` extra; the same sizes, tanh, Adam, batch 16, 40 epochs, no early stopping) as a ratio.
The parts of a frame are timed one by one too.
"""

from __future__ import annotations

import os

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core, before numpy is imported

import argparse  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from nrc_cli.methods.driving.alvinn import Alvinn, AlvinnConfig  # noqa: E402
from nrc_cli.plants.driving.road_vehicle import RoadVehicleConfig  # noqa: E402


def per_call_ms(fn, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return 1e3 * (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=3000)
    ap.add_argument("--views", type=int, default=1200)
    ap.add_argument("--epochs", type=int, default=40)
    args = ap.parse_args()
    plant = RoadVehicleConfig(kind="road-vehicle").build(rng=np.random.default_rng(1))
    method = Alvinn(AlvinnConfig(kind="alvinn", epochs=args.epochs, closed_loop=False))
    t0 = time.perf_counter()
    method.fit(plant, np.random.default_rng(2), args.views)
    fit_s = time.perf_counter() - t0

    # the closed loop: sense, decide, drive, on a held-out road
    world = plant.world("test", 0)
    driver = method.controller(np.random.default_rng(3))
    rng = np.random.default_rng(4)
    frames = 0
    t0 = time.perf_counter()
    while frames < args.frames:
        if world.at_end:
            world = plant.world("test", 1 + frames % 4)
        cam, las = world.sense(rng)
        world.act(driver.step(cam, las, world))
        frames += 1
    loop_s = time.perf_counter() - t0
    fps = frames / loop_s
    # the parts, from one pose
    cam, las = world.sense(rng)
    parts = {
        "camera render": per_call_ms(lambda: world.camera.render(world.scene, world.pose), 500),
        "laser (32 pymunk segment queries)": per_call_ms(
            lambda: world.laser.scan(world.car.space, world.pose, world.heights, world.car.shape.filter), 500
        ),
        "lighting and noise": per_call_ms(lambda: world.sense(rng), 500) - 0.0,
        "network + decode": per_call_ms(lambda: driver.step(cam, las, world), 2000),
        "physics (5 steps) + offset": per_call_ms(lambda: world.act(0.0), 500),
    }
    parts["lighting and noise"] -= parts["camera render"] + parts["laser (32 pymunk segment queries)"]

    # the training alone, on the views already made, against scikit-learn's MLPRegressor
    views = method.training_views(plant, args.views, np.random.default_rng(5))
    cam_ = np.stack([v.camera for v in views])
    las_ = np.stack([v.laser for v in views])
    lighter = np.array([1.0 if v.lighter else -1.0 for v in views])
    x = method.inputs(cam_, las_, lighter)
    hill = method.hill()
    y = np.hstack([hill.encode(np.array([v.kappa for v in views])), lighter[:, None]])
    ours_s, sk_s = method.train_s_, None
    try:
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.neural_network import MLPRegressor

        sk = MLPRegressor(hidden_layer_sizes=(29,), activation="tanh", solver="adam", learning_rate_init=1e-3,
                          batch_size=16, max_iter=args.epochs, shuffle=True, random_state=0, tol=0,
                          n_iter_no_change=10**9)  # fmt: skip
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            t0 = time.perf_counter()
            sk.fit(x, y)
            sk_s = time.perf_counter() - t0
    except ImportError:
        pass

    table = Table(
        title=f"ALVINN on one core: {frames:,} closed-loop frames, {args.views:,} views x {args.epochs} epochs"
    )
    for col in ("what", "measured", "target", "note"):
        table.add_column(col)
    table.add_row("control frames per second", f"{fps:,.0f}", ">= 1,000", f"{fps / 10:.0f}x real time at 10 Hz")
    for name, ms in parts.items():
        table.add_row(f"  {name}", f"{ms:.3f} ms", "", f"{100 * ms / (1e3 / fps):.0f}% of a frame")
    table.add_row("making the training views", f"{method.views_s_:.2f} s", "", f"{args.views:,} views rendered")
    table.add_row("training (nrc, numpy)", f"{ours_s:.2f} s", "< 5 s", f"fit in all {fit_s:.2f} s")
    if sk_s is not None:
        table.add_row("training (scikit-learn MLPRegressor)", f"{sk_s:.2f} s", "", f"{sk_s / ours_s:.2f}x nrc's time")
    else:
        table.add_row("training (scikit-learn MLPRegressor)", "-", "", "pip install -e '.[bench]' for the comparison")
    Console().print(table)


if __name__ == "__main__":
    main()
