"""Speed of ALVINN's loop (section 8.3.2), in one run, as ratios.

    python benchmarks/bench_alvinn.py [--frames 3000] [--views 1200] [--epochs 40] [--repeat 5]

Targets (one core): control frames per second with both retinas rendered, the network run and
the physics stepped (five 50 Hz steps a 10 Hz frame) >= 1,000, and a frame within 1.5x of the
floor of its parts measured in the same run: a KD-tree query of the camera's ground pixels, the
laser's 32 bare pymunk segment queries, five bare ``space.step``, the network's matrix-vector
products (frames and floor alternate, ``--repeat`` rounds of frames / repeat each; minimum and
median of each, the ratio of the minima); the training of the network on 1,200 views x 40
epochs < 5 s; and the same training with scikit-learn's MLPRegressor (the ``bench`` extra; the
same sizes, tanh, Adam, batch 16, 40 epochs, no early stopping), alternated with nrc's, as a ratio. The parts of a frame
are timed one by one beside their floors.
"""

from __future__ import annotations

import os

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core, before numpy is imported

import argparse  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402
from timing import MIN_ROUNDS, alternate_reported, min_median, ratio  # noqa: E402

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
    ap.add_argument("--repeat", type=int, default=MIN_ROUNDS)
    args = ap.parse_args()
    plant = RoadVehicleConfig(kind="road-vehicle").build(rng=np.random.default_rng(1))
    method = Alvinn(AlvinnConfig(kind="alvinn", epochs=args.epochs, closed_loop=False))
    t0 = time.perf_counter()
    method.fit(plant, np.random.default_rng(2), args.views)
    fit_s = time.perf_counter() - t0

    # the closed loop: sense, decide, drive, on held-out roads; against the floor of its parts
    world = plant.world("test", 0)
    driver = method.controller(np.random.default_rng(3))
    rng = np.random.default_rng(4)
    frames = 0

    def frame() -> None:
        nonlocal world, frames
        if world.at_end:
            world = plant.world("test", 1 + frames % 4)
        cam, las = world.sense(rng)
        world.act(driver.step(cam, las, world))
        frames += 1

    for _ in range(200):  # off the start, where the trees and the road are as they are further on
        frame()
    floor_world = plant.world("test", 0)  # its car is stepped by the floor, not the frame's
    steps = max(1, round(1.0 / (floor_world.config.control_hz * floor_world.car.p.dt)))
    cam, las = world.sense(rng)
    x_in = method.inputs(cam[None], las[None], [0.0])

    def floor_parts(pose) -> dict[str, object]:
        """The floor of each part of a frame from ``pose``: what no implementation of it avoids."""
        x, y, heading = pose
        ground = world.camera.ground_points(pose)
        laser = world.laser
        ends = [(x + laser.max_range * math.cos(heading + a), y + laser.max_range * math.sin(heading + a))
                for a in laser.azimuth.tolist()]  # fmt: skip
        space, flt = world.car.space, world.car.shape.filter
        net = method.net_

        def products() -> None:
            a = x_in
            for W, b in zip(net.W, net.b, strict=True):
                a = a @ W + b

        return {
            "camera: a KD-tree query of the ground pixels": lambda: world.scene.index.query(ground),
            f"laser: {len(ends)} pymunk segment queries": lambda: [
                space.segment_query_first((x, y), e, 0.0, flt) for e in ends
            ],
            f"physics: {steps} bare space.step": lambda: [
                floor_world.car.space.step(floor_world.car.p.dt) for _ in range(steps)
            ],
            "network: its matrix-vector products": products,
        }

    floor_fns = floor_parts(world.pose)

    def floor() -> None:
        for fn in floor_fns.values():
            fn()

    n = args.frames // args.repeat
    t_frame, t_floor = [], []
    for _ in range(args.repeat):  # the frame and its floor in turn, n of each
        for fn, out in ((frame, t_frame), (floor, t_floor)):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            out.append(1e3 * (time.perf_counter() - t0) / n)
    fps = 1e3 / min(t_frame)
    # the parts, from one pose, each beside its floor
    cam, las = world.sense(rng)
    parts = {
        "camera render": lambda: world.camera.render(world.scene, world.pose),
        "laser scan": lambda: world.laser.scan(world.car.space, world.pose, world.heights, world.car.shape.filter),
        "sensing in all (render, lighting, noise)": lambda: world.sense(rng),
        "network + decode": lambda: driver.step(cam, las, world),
        "physics + offset (act)": lambda: floor_world.act(0.0),
    }
    floors = {f"floor: {name}": fn for name, fn in floor_parts(world.pose).items()}
    per_call = alternate_reported({name: lambda fn=fn: per_call_ms(fn, 300) for name, fn in (parts | floors).items()},
                                  args.repeat)  # fmt: skip
    part_ms = {name: min(per_call[name]) for name in parts}
    floor_ms = {name: min(per_call[name]) for name in floors}

    # the training alone, on the views already made, against scikit-learn's MLPRegressor
    views = method.training_views(plant, args.views, np.random.default_rng(5))
    cam_ = np.stack([v.camera for v in views])
    las_ = np.stack([v.laser for v in views])
    lighter = np.array([1.0 if v.lighter else -1.0 for v in views])
    x = method.inputs(cam_, las_, lighter)
    hill = method.hill()
    y = np.hstack([hill.encode(np.array([v.kappa for v in views])), lighter[:, None]])
    training = None
    try:
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.neural_network import MLPRegressor

        def sklearn_s() -> float:
            sk = MLPRegressor(hidden_layer_sizes=(29,), activation="tanh", solver="adam", learning_rate_init=1e-3,
                              batch_size=16, max_iter=args.epochs, shuffle=True, random_state=0, tol=0,
                              n_iter_no_change=10**9)  # fmt: skip
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                t0 = time.perf_counter()
                sk.fit(x, y)
                return time.perf_counter() - t0

        def nrc_s() -> float:  # the training section of a fit (its views are made anew, not timed)
            return method.fit(plant, np.random.default_rng(2), args.views).train_s_

        training = alternate_reported({"nrc": nrc_s, "sklearn": sklearn_s}, args.repeat)
    except ImportError:
        pass

    table = Table(
        title=f"ALVINN on one core: {frames:,} closed-loop frames, {args.views:,} views x {args.epochs} epochs"
    )
    for col in ("what", "measured", "target", "note"):
        table.add_column(col)
    table.add_row("control frames per second", f"{fps:,.0f}", ">= 1,000", f"{fps / 10:.0f}x real time at 10 Hz")
    table.add_row(
        "a frame against its parts' floor",
        f"{min_median(t_frame, 1, 3)} ms",
        "<= 1.5x",
        f"floor {min_median(t_floor, 1, 3)} ms (min / median of {args.repeat}): {ratio(t_frame, t_floor):.2f}x",
    )
    frame_ms = min(t_frame)
    for name, ms in part_ms.items():
        table.add_row(f"  {name}", f"{ms:.3f} ms", "", f"{100 * ms / frame_ms:.0f}% of a frame")
    for name, ms in floor_ms.items():
        table.add_row(f"  {name}", f"{ms:.3f} ms", "", f"{100 * ms / frame_ms:.0f}% of a frame")
    table.add_row("making the training views", f"{method.views_s_:.2f} s", "", f"{args.views:,} views rendered")
    table.add_row("training (nrc, numpy), first fit", f"{method.train_s_:.2f} s", "< 5 s", f"fit in all {fit_s:.2f} s")
    if training is not None:
        table.add_row("training, alternated: nrc", f"{min_median(training['nrc'], 1)} s", "< 5 s", "")
        table.add_row(
            "training, alternated: scikit-learn MLPRegressor", f"{min_median(training['sklearn'], 1)} s", "",
            f"{ratio(training['sklearn'], training['nrc']):.2f}x nrc's time (minima)",
        )  # fmt: skip
    else:
        table.add_row("training (scikit-learn MLPRegressor)", "-", "", "pip install -e '.\\[bench]' for the comparison")
    Console(width=150).print(table)


if __name__ == "__main__":
    main()
