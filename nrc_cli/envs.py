"""nrc's plants as Gymnasium environments (``pip install 'nrc[gym]'``), for reinforcement learning.

    import gymnasium
    import nrc_cli.envs  # registers the nrc/ environments (or: gymnasium.make("nrc_cli.envs:nrc/Arm3Reach-v0"))

    env = gymnasium.make("nrc/Arm3Reach-v0", l2=0.6)
    obs, info = env.reset(seed=1)

Each environment is built from the same spec models a YAML experiment uses: its keyword
arguments are the plant's settings (``l2=0.6``, ``sensor={"kind": "direct"}``), validated as a
spec's ``plant:`` is and refused with the same sentences (:class:`~nrc_cli.errors.SpecError`);
the environment's own settings (steps, tolerances) are named apart below. ``wear`` takes a
spec's ``perturb:`` list: the events are met during each episode on the plant's own clock
(plant calls, frames, simulated seconds), as in an experiment. ``reset(seed=...)`` seeds
everything random in an episode (the target, the start, the sensors' noise); a random rollout
is the same for the same seed. Actions are scaled to [-1, 1] (Gymnasium's convention; a finite
action beyond is clipped); an action of the wrong shape, not finite, or (``Rooms``) not a
whole number in range is a ValueError; the unscaled command is in ``info["command"]``.

- ``nrc/PlanarReach-v0`` and ``nrc/Arm3Reach-v0``: reach a target. Observation: the sensor's view
  of the target and of the hand (for arm3's two cameras, 4 image coordinates each, and whether
  each is seen), and the joint angles, each scaled from its range to [-1, 1] (a seen flag stays
  0 or 1): an image coordinate from 0 to the image's size, a position (a direct sensor's) over
  the box of the targets and of the hands the joint limits allow, 5% wider, a joint angle over its
  limits. Action: a joint step of at most ``step`` per joint. Reward: minus the hand's distance
  to the target (m); the episode ends when it is within ``tolerance_mm`` (success).
- ``nrc/Arm3Track-v0``: follow the book's joint pattern (figure 8.7) with arm3-dynamics. Observation:
  the joint angles and the desired ones over pi, their rates over RATE (10 rad/s); action: joint
  torques up to ``max_torque``; reward: minus the squared tracking error (rad^2); truncated
  where the pattern ends, after ``seconds``.
- ``nrc/RoadFollow-v0``: steer the pymunk car along a wooded road (section 8.3.2). Observation:
  the camera and the laser range finder retinas (30 x 32 and 8 x 32, flattened, in [0, 1]);
  action: the steering curvature; reward: minus the lateral offset (m); an intervention (more
  than the plant's ``off_road_m`` off the centre line) ends the episode.
- ``nrc/SoftArmReach-v0``: the rubber-muscle arm: reach with pressure steps (bar) seen by its two
  cameras; the arm's hysteresis and any temperature wear are the plant's.
- ``nrc/Rooms-v0``: find the way from the door to a goal cell in one of the rooms (section 8.3.1),
  drawn at reset, seeing it through the sonar. Observation: the fused scan from the robot's cell
  (+1 occupied, -1 free, 0 unseen, a cell each) and the robot's and the goal's cells (scaled to
  [0, 1]); action: one of the eight moves; reward: minus the step's length in cells, minus
  ``collision_penalty`` for a step into a wall or across a corner (which ends the episode).

Each id's episode limit is registered (``ENVS``): ``gymnasium.make`` wraps the environment in
``TimeLimit``, which truncates (``max_episode_steps=`` changes it). The raw observation (pixels,
metres, radians, bars, rad/s) is ``info["raw_observation"]``. ``render_mode="rgb_array"``:
``render()`` draws the live state with matplotlib off screen, an (H, W, 3) uint8 frame. The
reaches of a kinematic arm and the tracking arm have a vector form (``VECTOR``;
``gymnasium.make_vec(id, n, vectorization_mode="vector_entry_point")``), the plant batched in numpy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from pydantic import TypeAdapter, ValidationError

from nrc_cli.errors import SpecError
from nrc_cli.plants import PLANTS
from nrc_cli.plants.arms.configs import PerturbConfig
from nrc_cli.spec import format_errors

#: Joint angles and rates past this (rad, rad/s) end a tracking episode: the arm was flung off.
LIMIT = 1000.0
#: What a joint rate is observed over (rad/s), as an angle is over pi.
RATE = 10.0


def positive(**settings: float) -> None:
    """Refuse an environment setting that must be a finite number above 0, in a spec error's words."""
    bad = []
    for k, v in settings.items():
        number = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
        if not (number and math.isfinite(v) and v > 0):
            bad.append(f"{k}: must be a finite number above 0, got {v!r}")
    if bad:
        raise SpecError(bad)


def box_action(space: spaces.Box, action: Any) -> list[float]:
    """An action for a Box space of one dimension, as plain floats: of the space's shape and
    finite, else a ValueError saying which (a NaN would poison the episode, a wrong shape be
    broadcast silently); a finite action beyond the bounds is clipped to them, as the scaled
    [-1, 1] convention intends."""
    try:
        a = np.asarray(action, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"action {action!r}: not numbers; give an array of shape {space.shape}") from None
    if a.shape != space.shape:
        raise ValueError(f"action of shape {a.shape}: this environment takes shape {space.shape}")
    values = a.tolist()
    if not all(map(math.isfinite, values)):
        raise ValueError(f"action {values}: not finite (NaN or infinite); give numbers in [-1, 1]")
    return [
        lo if v < lo else hi if v > hi else v
        for v, lo, hi in zip(values, space.low.tolist(), space.high.tolist(), strict=True)
    ]


def discrete_action(space: spaces.Discrete, action: Any) -> int:
    """An action for a Discrete space: a whole number in range (a Python or numpy integer, or a
    0-d array of one), else a ValueError, as Gymnasium's own discrete environments refuse it."""
    a = np.asarray(action)
    if a.shape != () or a.dtype.kind not in "iu" or not space.contains(a.astype(np.int64)):
        raise ValueError(f"action {action!r}: give a whole number from 0 to {int(space.n) - 1}")
    return int(a)


def plant_config(kind: str, settings: dict[str, Any], defaults: dict[str, Any] | None = None):
    """The plant's spec model from keyword arguments, validated as a spec's ``plant:``."""
    if "max_steps" in settings:
        raise SpecError(["max_steps: the episode limit is Gymnasium's: gymnasium.make(id, max_episode_steps=N)"])
    model = PLANTS.get(kind)
    data = {**(defaults or {}), **settings, "kind": kind}
    try:
        return model(**data)
    except ValidationError as exc:
        raise SpecError([f"plant.{line}" for line in format_errors(exc, model)]) from None


def wear_events(wear: Sequence[dict] | None, plant) -> list:
    """A spec's ``perturb:`` list, validated, each checked against the plant."""
    adapter = TypeAdapter(PerturbConfig)
    events = []
    for i, item in enumerate(wear or []):
        try:
            event = adapter.validate_python(item)
        except ValidationError as exc:  # in a spec's perturb: words, located in the wear list
            lines = format_errors(exc, PerturbConfig)
            raise SpecError(
                [f"wear[{i}]: {line[11:]}" if line.startswith("top level: ") else f"wear[{i}].{line}" for line in lines]
            ) from None
        if problem := event.problem(plant):
            raise SpecError([f"wear[{i}]: {problem}"])
        events.append(event)
    return events


#: A rendered frame's size in pixels (width, height) and its dots per inch.
FRAME_PX, FRAME_DPI = (480, 360), 80


class _NrcEnv(gymnasium.Env):
    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 10}  # noqa: RUF012 (Gymnasium's)
    render_mode: str | None = None

    def _render_mode(self, render_mode: str | None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise SpecError([f"render_mode: {render_mode!r} is not one of {self.metadata['render_modes']}"])
        self.render_mode = render_mode

    def render(self) -> np.ndarray | None:
        """The live state as an (H, W, 3) uint8 frame (``render_mode="rgb_array"``; None without
        one): the environment's own drawing (:meth:`_draw`) with matplotlib, off screen."""
        if self.render_mode != "rgb_array":
            return None
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(FRAME_PX[0] / FRAME_DPI, FRAME_PX[1] / FRAME_DPI), dpi=FRAME_DPI, layout="constrained")
        canvas = FigureCanvasAgg(fig)
        self._draw(fig)
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def _draw(self, fig) -> None:  # each environment draws its own state
        raise NotImplementedError

    def _streams(self) -> tuple[np.random.Generator, np.random.Generator]:
        """The plant's and the sensors' generators, drawn from the episode's (reset's seed)."""
        return (
            np.random.default_rng(self.np_random.integers(2**63)),
            np.random.default_rng(self.np_random.integers(2**63)),
        )


class ReachEnv(_NrcEnv):
    """Reach a target with a kinematic arm (planar-arm, arm3) or the soft arm: see the module."""

    def __init__(
        self,
        kind: str = "arm3",
        *,
        step: float = 0.05,
        tolerance_mm: float = 1.0,
        wear: Sequence[dict] | None = None,
        defaults: dict[str, Any] | None = None,
        render_mode: str | None = None,
        **plant: Any,
    ) -> None:
        positive(step=step, tolerance_mm=tolerance_mm)
        self._render_mode(render_mode)
        self.config = plant_config(kind, plant, defaults)
        self.wear = wear_events(wear, self.config)
        self.step_size, self.tolerance_m = float(step), tolerance_mm / 1000.0
        probe = self.config.build(self.wear, np.random.default_rng(0))
        if not hasattr(probe.sensor, "observe_points"):
            raise SpecError([f"plant.sensor: a reach sees the target and the hand through a fixed sensor (direct or "
                             f"stereo), not a {self.config.sensor.kind!r} one"])  # fmt: skip
        command = probe.command
        self.dof = command.size
        self.lower, self.upper = np.asarray(command.lower, float), np.asarray(command.upper, float)
        cameras = getattr(probe.sensor, "cameras", None)
        if cameras:  # image coordinates, inside each image
            v_lo = np.zeros(2 * len(cameras))
            v_hi = np.array([d for c in cameras for d in (c.width_px, c.height_px)], float)
        else:  # positions (m): the box of the targets and of the hands the joint limits allow, 5% wider
            rng = np.random.default_rng(0)
            q = rng.uniform(np.maximum(self.lower, -np.pi), np.minimum(self.upper, np.pi), size=(4096, self.dof))
            points = np.concatenate([probe.targets(1000, rng), probe.hand(q)])
            lo, hi = points.min(axis=0), points.max(axis=0)
            margin = 0.05 * (hi - lo) + 0.01
            v_lo, v_hi = lo - margin, hi + margin
        self.view_size = len(v_lo)
        # the target's and the hand's views (each with its seen flag), the command: raw, and as
        # observed, each scaled from its range to [-1, 1] (a seen flag stays 0 or 1)
        self.raw_low = np.concatenate([v_lo, [0.0], v_lo, [0.0], self.lower])
        self.raw_high = np.concatenate([v_hi, [1.0], v_hi, [1.0], self.upper])
        self.flags = np.zeros(len(self.raw_low), dtype=bool)
        self.flags[[self.view_size, 2 * self.view_size + 1]] = True
        # the same as plain floats, for a step's arithmetic
        bounds = zip(self.raw_low.tolist(), self.raw_high.tolist(), self.flags.tolist(), strict=True)
        self._raw_bounds = [(lo, hi, hi - lo, flag) for lo, hi, flag in bounds]
        self._command_bounds = list(zip(self.lower.tolist(), self.upper.tolist(), strict=True))
        low = np.where(self.flags, 0.0, -1.0).astype(np.float32)
        self.observation_space = spaces.Box(low, np.ones(len(low), dtype=np.float32), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.dof,), dtype=np.float32)

    def _views(self) -> list[float]:
        """The sensor's view of the target and of the hand, in one call (its noise drawn for the
        target first), each followed by whether it was seen (an unseen one reads 0)."""
        views = []
        for u in self.plant.sensor.observe_points((self.target_xyz, self.hand.tolist()), self.sensor_rng):
            seen = all(map(math.isfinite, u))
            views += [*u, 1.0] if seen else [0.0] * len(u) + [0.0]
        return views

    def _observation(self) -> tuple[np.ndarray, np.ndarray]:
        """(observation, raw): the raw views and command (pixels or m, rad or bar), each clipped
        to its range, and each scaled from its range to [-1, 1] (a seen flag stays 0 or 1). In
        plain floats: a step's few dozen numbers cost less so than in numpy calls."""
        raw, scaled = [], []
        for r, (lo, hi, span, flag) in zip(self._views() + self.command.tolist(), self._raw_bounds, strict=True):
            r = lo if r < lo else hi if r > hi else r  # as np.clip
            raw.append(r)
            scaled.append(r if flag else 2.0 * (r - lo) / span - 1.0)
        return np.array(scaled, dtype=np.float32), np.array(raw)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        plant_rng, self.sensor_rng = self._streams()
        self.plant = self.config.build(self.wear, plant_rng)
        self.target = self.plant.targets(1, self.np_random)[0]
        self.target_xyz = self.target.tolist()
        lo, hi = np.maximum(self.lower, -1.0), np.minimum(self.upper, 1.0)  # a start within 1 unit of the zero command
        self.command = self.np_random.uniform(lo, hi)
        self.hand = np.asarray(self.plant.act(self.command), float)
        obs, raw = self._observation()
        return obs, {"distance_m": self._distance(), "command": self.command.copy(), "raw_observation": raw}

    def _distance(self) -> float:
        """The hand's distance to the target (m), its squares summed in order as np.linalg.norm's
        product sums them."""
        square = 0.0
        for h, t in zip(self.hand.tolist(), self.target_xyz, strict=True):
            square += (h - t) * (h - t)
        return math.sqrt(square)

    def plant_is_kinematic(self) -> bool:
        """Whether the arm is a kinematic one whose hand follows from the command alone (planar-arm,
        arm3): what the vector form batches."""
        return self.config.kind in ("planar-arm", "arm3")

    def step(self, action):
        a = box_action(self.action_space, action)
        command = []
        for c, a_i, (lo, hi) in zip(self.command.tolist(), a, self._command_bounds, strict=True):
            c += self.step_size * a_i
            command.append(lo if c < lo else hi if c > hi else c)  # as np.clip
        self.command = np.array(command)
        self.hand = np.asarray(self.plant.act(self.command), float)
        d = self._distance()
        reached = d <= self.tolerance_m
        obs, raw = self._observation()
        info = {"distance_m": d, "command": self.command.copy(), "is_success": reached, "plant_calls": self.plant.cost,
                "raw_observation": raw}  # fmt: skip
        return obs, -d, reached, False, info

    def _draw(self, fig) -> None:
        """The arm as it stands (base, joints, hand), the target and the tolerance: from above for
        a planar arm, from above and from the side for one in 3-D."""
        from matplotlib.patches import Circle

        arm = self.plant.arm
        q = getattr(self.plant, "phi", None)  # the soft arm's joints are where its muscles put them
        q = self.command + getattr(self.plant, "offset", 0.0) if q is None else q
        links = arm.link_positions(np.asarray(q, float)[None])[0]
        views = [(0, 1, "from above")] if links.shape[1] == 2 else [(0, 1, "from above"), (0, 2, "from the side")]
        length = float(np.sum(np.linalg.norm(np.diff(links, axis=0), axis=1)))  # the arm stretched out
        reach = 1.05 * max(length, float(np.abs(self.target).max())) + 0.05
        for k, (i, j, title) in enumerate(views):
            ax = fig.add_subplot(1, len(views), k + 1)
            ax.plot(links[:, i], links[:, j], "-o", color="tab:blue", lw=3, ms=5)
            ax.plot(self.target[i], self.target[j], "x", color="tab:red", ms=10, mew=2)
            ax.add_patch(Circle((self.target[i], self.target[j]), max(self.tolerance_m, 0.01), fill=False,
                                color="tab:red"))  # fmt: skip
            ax.set_xlim(-reach, reach)
            ax.set_ylim(-reach, reach)
            ax.set_aspect("equal")
            ax.set_title(f"{title}: {1000 * self._distance():.0f} mm to go", fontsize=8)
            ax.tick_params(labelsize=6)


class TrackEnv(_NrcEnv):
    """Follow the book's joint pattern (``kawato``) with arm3-dynamics: see the module."""

    def __init__(
        self,
        *,
        control_dt: float = 0.01,
        seconds: float = 10.0,
        max_torque: float = 50.0,
        wear: Sequence[dict] | None = None,
        render_mode: str | None = None,
        **plant: Any,
    ) -> None:
        from nrc_cli.trajectories import KawatoPatternConfig

        positive(control_dt=control_dt, seconds=seconds, max_torque=max_torque)
        self._render_mode(render_mode)
        self.config = plant_config("arm3-dynamics", plant)
        self.wear = wear_events(wear, self.config)
        self.pattern = KawatoPatternConfig(kind="kawato").build(seconds, np.random.default_rng(0))
        probe = self.config.build(self.wear, np.random.default_rng(0))
        self.substeps = max(1, round(control_dt / probe.dt))
        self.control_dt, self.max_t, self.max_torque = self.substeps * probe.dt, float(seconds), float(max_torque)
        #: angles observed over pi, rates over RATE: the book's pattern keeps both within about 1
        self.scale = np.repeat([math.pi, RATE, math.pi, RATE], 3)
        self._scale = self.scale.tolist()
        #: the pattern's angles and rates at the control steps' times (step k at row k), the
        #: times summed as the steps sum them; grown as the steps reach past it (pattern_upto)
        self.times, self.qd, self.vd = np.zeros(1), *(a.reshape(1, 3) for a in self.pattern(np.zeros(1))[:2])
        bound = (LIMIT / self.scale).astype(np.float32)
        self.observation_space = spaces.Box(-bound, bound, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)

    def pattern_upto(self, k: int) -> None:
        """The pattern's table through step k: the rows past its end added in one evaluation,
        a block at least as long as the table (np.cumsum adds the control step one after the
        other, as a step adds it to ``t``)."""
        n = len(self.times)
        if k < n:
            return
        steps = np.full(max(k + 1 - n, n, 128), self.control_dt)
        steps[0] += self.times[-1]
        times = np.cumsum(steps)
        q, v, _ = self.pattern(times)
        self.times, self.qd, self.vd = (
            np.concatenate([self.times, times]),
            np.vstack([self.qd, q]),
            np.vstack([self.vd, v]),
        )

    def _desired_now(self) -> tuple[list[float], list[float]]:
        """The pattern's angles and rates at this step's time."""
        self.pattern_upto(self.steps)
        return self.qd[self.steps].tolist(), self.vd[self.steps].tolist()

    def _observation(self, qd: Sequence[float], vd: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """(observation, raw): the joint angles and rates and the desired ones now (rad, rad/s),
        and the same scaled (angles over pi, rates over RATE); in plain floats, as the state is."""
        raw = [min(max(v, -LIMIT), LIMIT) for v in (*self.x, *qd, *vd)]
        return np.array([r / s for r, s in zip(raw, self._scale, strict=True)], dtype=np.float32), np.array(raw)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        plant_rng, _ = self._streams()
        self.plant = self.config.build(self.wear, plant_rng)
        self.t, self.steps = 0.0, 0
        qd, vd = self._desired_now()
        self.x = (*(np.array(qd) + self.np_random.normal(0, 0.02, 3)).tolist(), *vd)
        obs, raw = self._observation(qd, vd)
        return obs, {"raw_observation": raw}

    def step(self, action):
        held = tuple(self.max_torque * a for a in box_action(self.action_space, action))  # over the control step
        self.x = self.plant.act(self.x, lambda i, *state: held, steps=self.substeps)
        self.t += self.control_dt
        self.steps += 1
        qd, vd = self._desired_now()  # once a step: the reward's and the observation's
        diverged = not all(map(math.isfinite, self.x)) or max(map(abs, self.x)) > LIMIT
        err = sum((d - q) * (d - q) for d, q in zip(qd, self.x[:3], strict=True)) if not diverged else 1e6
        if diverged:  # the arm was flung off: the episode ends, the state kept finite
            self.x = tuple(0.0 if math.isnan(v) else min(max(v, -LIMIT), LIMIT) for v in self.x)
        obs, raw = self._observation(qd, vd)
        info = {"tracking_err_rad2": err, "command": np.array(held), "diverged": diverged, "raw_observation": raw}
        return obs, -err, diverged, self.t >= self.max_t - 1e-9 and not diverged, info

    def _draw(self, fig) -> None:
        """The arm as it is and, faint, where the pattern wants it, from the side (x, z)."""
        qd = self.qd[self.steps]
        kin = self.plant.arm
        ax = fig.add_subplot(1, 1, 1)
        for q, style in ((qd, dict(color="tab:gray", alpha=0.5, ls="--")), (self.x[:3], dict(color="tab:blue"))):
            links = kin.link_positions(np.asarray(q, float)[None])[0]
            ax.plot(links[:, 0], links[:, 2], marker="o", lw=3, ms=5, **style)
        r = kin.l1 + kin.l2 + kin.l3
        ax.set_xlim(-r, r)
        ax.set_ylim(-r + kin.l1, r + kin.l1)
        ax.set_aspect("equal")
        err = float(np.sqrt(np.sum((qd - self.x[:3]) ** 2)))
        ax.set_title(f"t = {self.t:.2f} s, {np.degrees(err):.1f} deg from the pattern", fontsize=8)
        ax.tick_params(labelsize=6)


class RoadEnv(_NrcEnv):
    """Steer the car along a road of its world: see the module."""

    def __init__(
        self, *, world_seed: int = 0, wear: Sequence[dict] | None = None, render_mode: str | None = None, **plant: Any
    ):
        self._render_mode(render_mode)
        self.config = plant_config("road-vehicle", plant)
        self.wear = wear_events(wear, self.config)
        self.world = self.config.build(self.wear, np.random.default_rng(world_seed))
        cam, las = self.world.sense(None)
        self.sizes = (cam.size, las.size)
        k = self.world.command
        self.kappa_max = float(k.upper[0])
        self.observation_space = spaces.Box(0.0, 1.0, shape=(cam.size + las.size,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    def _observation(self) -> np.ndarray:
        self.retinas = self.world.sense(self.sensor_rng)
        cam, las = self.retinas
        return np.clip(np.concatenate([np.ravel(cam), np.ravel(las)]), 0.0, 1.0).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        _, self.sensor_rng = self._streams()
        w = self.world.reset()
        room = len(w.road.s) - int(200 / w.road.ds)
        i = int(self.np_random.integers(int(10 / w.road.ds), max(int(10 / w.road.ds) + 1, room)))
        w.start(i, float(self.np_random.uniform(-0.3, 0.3)), float(self.np_random.uniform(-0.05, 0.05)))
        return self._observation(), {}

    def step(self, action):
        kappa = self.kappa_max * float(box_action(self.action_space, action)[0])
        intervened = self.world.act(kappa)
        off = float(self.world.last_offset)
        info = {"offset_m": off, "command": kappa, "intervention": intervened, "frames": self.world.cost}
        truncated = not intervened and self.world.at_end  # the road ran out (the episode limit is TimeLimit's)
        return self._observation(), -abs(off), intervened, truncated, info

    def _draw(self, fig) -> None:
        """From above, 60 m around the car: the road, its edges, the trees and the car; beside it
        the camera's and the laser's retinas as the network sees them."""
        w = self.world
        x, y, h = w.pose
        grid = fig.add_gridspec(2, 2, width_ratios=(1.4, 1))
        ax = fig.add_subplot(grid[:, 0])
        near = np.flatnonzero(np.hypot(*(w.road.xy - (x, y)).T) < 60)
        if near.size:
            xy, hd, half = w.road.xy[near], w.road.heading[near], w.road.width[near] / 2
            normal = np.stack([-np.sin(hd), np.cos(hd)], axis=1)
            ax.plot(*xy.T, "--", color="tab:gray", lw=0.8)
            for side in (1, -1):
                ax.plot(*(xy + side * half[:, None] * normal).T, color="black", lw=1)
        trees = w.trees[np.hypot(*(w.trees - (x, y)).T) < 60] if len(w.trees) else np.zeros((0, 2))
        ax.plot(*trees.T, "o", color="tab:green", ms=4)
        c, s_ = math.cos(h), math.sin(h)
        corners = np.array([[2.25, 0.9], [2.25, -0.9], [-2.25, -0.9], [-2.25, 0.9], [2.25, 0.9]])
        ax.plot(x + c * corners[:, 0] - s_ * corners[:, 1], y + s_ * corners[:, 0] + c * corners[:, 1], color="tab:red")
        ax.set_xlim(x - 30, x + 30)
        ax.set_ylim(y - 30, y + 30)
        ax.set_aspect("equal")
        ax.set_title(f"{w.last_offset:+.2f} m off the centre line", fontsize=8)
        ax.tick_params(labelsize=6)
        for k, (image, title) in enumerate(zip(self.retinas, ("camera", "laser"), strict=True)):
            sub = fig.add_subplot(grid[k, 1])
            sub.imshow(image, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
            sub.set_title(title, fontsize=8)
            sub.set_axis_off()


class RoomsEnv(_NrcEnv):
    """Find the way to a goal cell in one of the rooms, seeing them through the sonar: see the module."""

    #: The eight moves (row, column), and their lengths in cells.
    MOVES = ((-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1))

    def __init__(self, *, collision_penalty: float = 10.0, wear: Sequence[dict] | None = None,
                 render_mode: str | None = None, **plant: Any) -> None:  # fmt: skip
        self._render_mode(render_mode)
        if not (
            isinstance(collision_penalty, (int, float)) and math.isfinite(collision_penalty) and collision_penalty >= 0
        ):
            raise SpecError([f"collision_penalty: must be a finite number of at least 0, got {collision_penalty!r}"])
        self.config = plant_config("rooms", plant)
        self.wear = wear_events(wear, self.config)
        self.rooms = self.config.build(self.wear, np.random.default_rng(self.config.layout_seed or 0))
        n = self.rooms.cells
        self.penalty = float(collision_penalty)
        low = np.concatenate([np.full(n, -1.0), np.zeros(4)]).astype(np.float32)
        self.observation_space = spaces.Box(low, np.ones(n + 4, dtype=np.float32), dtype=np.float32)
        self.action_space = spaces.Discrete(8)

    def _observation(self, heading: float) -> np.ndarray:
        r, c = self.cell
        scan = self.plant.scan(self.room, (r + 0.5, c + 0.5, heading), self.sensor_rng).astype(np.float32)
        self.last_scan = scan
        h, w = self.plant.layout.height - 1, self.plant.layout.width - 1
        where = np.array([r / h, c / w, self.goal[0] / h, self.goal[1] / w], dtype=np.float32)
        return np.concatenate([scan, where])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        _, self.sensor_rng = self._streams()
        self.plant = self.rooms.reset()
        self.room = int(self.np_random.integers(len(self.plant.rooms)))
        self.cell = tuple(int(v) for v in self.plant.layout.entry)
        self.goal = tuple(int(v) for v in self.plant.goals(self.room, 1, self.np_random)[0])
        return self._observation(-math.pi / 2), {"room": self.room, "goal": self.goal}

    def step(self, action):
        dr, dc = self.MOVES[discrete_action(self.action_space, action)]
        path = [self.cell, (self.cell[0] + dr, self.cell[1] + dc)]
        h, w = self.plant.layout.height, self.plant.layout.width
        inside = 0 <= path[1][0] < h and 0 <= path[1][1] < w
        collided = not inside or self.plant.act(self.room, path, path[1]) == "collided"
        if not collided:
            self.cell = path[1]
        reached = self.cell == self.goal
        obs = self._observation(math.atan2(dr, dc))
        info = {
            "room": self.room,
            "goal": self.goal,
            "collided": collided,
            "is_success": reached,
            "scans": self.plant.cost,
        }
        if collided:  # the step ran into a wall or cut a corner: the robot stays, the episode ends
            return obs, -self.penalty, True, False, info
        return obs, -math.hypot(dr, dc), reached, False, info

    def _draw(self, fig) -> None:
        """The room (walls and furniture black), what the last scan saw (occupied red, free
        blue, faint), the robot and its goal."""
        room = self.plant.rooms[self.room]
        scan = self.last_scan[: room.size].reshape(room.shape)
        image = np.ones((*room.shape, 3))
        image[room] = 0.0
        image[~room & (scan > 0)] = (1.0, 0.6, 0.6)
        image[~room & (scan < 0)] = (0.8, 0.9, 1.0)
        ax = fig.add_subplot(1, 1, 1)
        ax.imshow(image, interpolation="nearest")
        ax.plot(self.goal[1], self.goal[0], "*", color="tab:green", ms=14)
        ax.plot(self.cell[1], self.cell[0], "o", color="tab:red", ms=8)
        ax.set_title(f"room {self.room}: the robot (red) and its goal (green)", fontsize=8)
        ax.set_axis_off()


class _VectorForm(gymnasium.vector.VectorEnv):
    """What the vector forms share: an episode generator for each environment, seeded as
    ``SyncVectorEnv`` seeds its environments, and autoreset on the next step."""

    metadata: dict[str, Any] = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP, "render_modes": []}  # noqa: RUF012

    def __init__(self, single: _NrcEnv, num_envs: int, max_episode_steps: int) -> None:
        """``num_envs`` copies of ``single``'s spaces, each environment's step count, generator
        and autoreset flag; ``max_episode_steps`` as TimeLimit's."""
        positive(num_envs=num_envs, max_episode_steps=max_episode_steps)
        self.single = single
        self.num_envs, self.limit = int(num_envs), int(max_episode_steps)
        self.single_observation_space = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self.steps = np.zeros(self.num_envs, dtype=int)
        self.autoreset = np.zeros(self.num_envs, dtype=bool)
        self.rngs: list[np.random.Generator | None] = [None] * self.num_envs

    @staticmethod
    def refuse_wear(settings: dict[str, Any]) -> None:
        if settings.get("wear"):
            raise SpecError(["wear: the vector form takes no wear (each single environment meets its own)"])

    def _actions(self, actions: Any) -> np.ndarray:
        """The actions (num_envs, *action shape), finite, clipped to [-1, 1]; else a ValueError
        saying which, as the single environment's."""
        a = np.asarray(actions, dtype=float)
        if a.shape != self.action_space.shape:
            raise ValueError(f"actions of shape {a.shape}: this vector form takes shape {self.action_space.shape}")
        if not np.isfinite(a).all():
            raise ValueError("actions: not finite (NaN or infinite); give numbers in [-1, 1]")
        return np.clip(a, -1.0, 1.0)

    def _rng(self, i: int, seed: int | None) -> np.random.Generator:
        """Environment i's generator: seeded anew with a seed (or at the first reset), else
        going on, as ``Env.reset`` keeps its ``np_random``."""
        from gymnasium.utils import seeding

        if seed is not None or self.rngs[i] is None:
            self.rngs[i], _ = seeding.np_random(seed)
        return self.rngs[i]

    def _reset_one(self, i: int, seed: int | None) -> None:  # each form draws its own episode
        raise NotImplementedError

    def _reset_all(self, seed: int | list[int] | None) -> None:
        seeds = [None] * self.num_envs if seed is None else seed
        if isinstance(seeds, int):
            seeds = [seeds + i for i in range(self.num_envs)]  # as SyncVectorEnv seeds its environments
        for i, s in enumerate(seeds):
            self._reset_one(i, s)
        self.autoreset[:] = False


class ReachVectorEnv(_VectorForm):
    """``num_envs`` reaches of one kinematic arm, the plant batched in numpy: every arm's hand
    from one batched ``act`` (forward kinematics over the batch), and the sensor's views of
    every target and hand in one call when the sensor has no noise. Each environment draws its
    target, start and sensor noise from its own generators, as :class:`ReachEnv` draws them, so
    for the same seeds it observes what ``gymnasium.vector.SyncVectorEnv`` of the single
    environment observes (to the last bits of a batched product). Autoreset on the next step
    (``metadata["autoreset_mode"]``), the episode limit ``max_episode_steps`` as TimeLimit's.
    No wear: a batch of plants shares one clock, the single environment has its own."""

    def __init__(self, kind: str = "planar-arm", num_envs: int = 8, *, max_episode_steps: int = 200, **settings: Any):
        self.refuse_wear(settings)
        single = ReachEnv(kind, **settings)
        if not single.plant_is_kinematic():
            raise SpecError([f"{kind}: the vector form batches kinematic arms (planar-arm, arm3)"])
        super().__init__(single, num_envs, max_episode_steps)
        self.plant = single.config.build([], np.random.default_rng(0))  # a kinematic arm: nothing drawn
        n = self.num_envs
        self.target = np.zeros((n, self.plant.targets(1, np.random.default_rng(0)).shape[1]))
        self.command, self.hand = np.zeros((n, single.dof)), np.zeros_like(self.target)
        self.sensor_rngs: list[np.random.Generator | None] = [None] * n

    def _reset_one(self, i: int, seed: int | None) -> None:
        """Environment i's episode, drawn as ReachEnv.reset draws it."""
        rng = self._rng(i, seed)
        rng.integers(2**63)  # the plant's stream (a kinematic arm draws nothing from it)
        self.sensor_rngs[i] = np.random.default_rng(rng.integers(2**63))
        self.target[i] = self.plant.targets(1, rng)[0]
        lo, hi = np.maximum(self.single.lower, -1.0), np.minimum(self.single.upper, 1.0)
        self.command[i] = rng.uniform(lo, hi)
        self.steps[i] = 0

    def _observe(self) -> tuple[np.ndarray, np.ndarray]:
        env, n = self.single, self.num_envs
        points = np.stack([self.target, self.hand], axis=1).reshape(2 * n, -1)
        if not self.plant.sensor.noisy:  # no draws: one call for the batch
            u = np.asarray(self.plant.sensor.observe(points, None), float).reshape(n, 2, -1)
        else:  # each environment's noise from its own generator, target then hand
            u = np.stack([np.asarray(self.plant.sensor.observe(points[2 * i : 2 * i + 2], self.sensor_rngs[i]), float)
                          for i in range(n)])  # fmt: skip
        seen = np.isfinite(u).all(axis=2)
        views = np.concatenate([np.where(seen[..., None], np.nan_to_num(u), 0.0), seen[..., None]], axis=2)
        raw = np.clip(np.concatenate([views.reshape(n, -1), self.command], axis=1), env.raw_low, env.raw_high)
        scaled = np.where(env.flags, raw, 2.0 * (raw - env.raw_low) / (env.raw_high - env.raw_low) - 1.0)
        return scaled.astype(np.float32), raw

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        self._reset_all(seed)
        self.hand = np.asarray(self.plant.act(self.command), float)
        obs, raw = self._observe()
        return obs, {"distance_m": np.linalg.norm(self.hand - self.target, axis=1), "raw_observation": raw}

    def step(self, actions):
        a = self._actions(actions)
        moving = ~self.autoreset
        for i in np.flatnonzero(self.autoreset):  # the environments that ended last step start again
            self._reset_one(i, None)
        step = np.clip(self.command + self.single.step_size * a, self.single.lower, self.single.upper)
        self.command = np.where(moving[:, None], step, self.command)
        self.hand = np.asarray(self.plant.act(self.command), float)
        self.steps += moving
        d = np.linalg.norm(self.hand - self.target, axis=1)
        reached = moving & (d <= self.single.tolerance_m)
        truncated = moving & ~reached & (self.steps >= self.limit)
        rewards = np.where(moving, -d, 0.0)
        self.autoreset = reached | truncated
        obs, raw = self._observe()
        info = {"distance_m": d, "is_success": reached, "raw_observation": raw}
        return obs, rewards, reached, truncated, info


class TrackVectorEnv(_VectorForm):
    """``num_envs`` trackings of the book's pattern, the arms batched in numpy: the plant's own
    integrator (:func:`~nrc_cli.plants.arms.arm3_dynamics.stepper`) on arrays over the arms,
    with numpy's sin and cos as :class:`~nrc_cli.plants.arms.arm3_dynamics.DynamicBatch` steps
    them, and the pattern read from the single environment's table at each one's step. Each
    environment draws its start from its own generator as :class:`TrackEnv` draws it, so for
    the same seeds it observes what ``gymnasium.vector.SyncVectorEnv`` of the single
    environment observes (to the last bits of numpy's sin and cos against the math module's).
    Autoreset on the next step, the episode limit ``max_episode_steps`` as TimeLimit's and the
    pattern's end as TrackEnv's. No wear: a batch of arms shares one clock."""

    def __init__(self, num_envs: int = 8, *, max_episode_steps: int = 1000, **settings: Any):
        from nrc_cli.plants.arms.arm3_dynamics import stepper

        self.refuse_wear(settings)
        super().__init__(TrackEnv(**settings), num_envs, max_episode_steps)
        plant = self.single.config.build([], np.random.default_rng(0))
        self._step = stepper(plant.dyn.p, plant.dt, plant.integrator, np.sin, np.cos)
        self.x = np.zeros((self.num_envs, 6))
        self.t = np.zeros(self.num_envs)  # each one's time, summed as TrackEnv sums it

    def _reset_one(self, i: int, seed: int | None) -> None:
        """Environment i's start, drawn as TrackEnv.reset draws it."""
        rng = self._rng(i, seed)
        rng.integers(2**63), rng.integers(2**63)  # the plant's and the sensors' streams (the arm draws nothing)
        self.x[i, :3] = self.single.qd[0] + rng.normal(0, 0.02, 3)
        self.x[i, 3:] = self.single.vd[0]
        self.steps[i], self.t[i] = 0, 0.0

    def _desired(self) -> tuple[np.ndarray, np.ndarray]:
        """Each environment's desired angles and rates now, (num_envs, 3) each."""
        self.single.pattern_upto(int(self.steps.max()))
        return self.single.qd[self.steps], self.single.vd[self.steps]

    def _observe(self, qd: np.ndarray, vd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raw = np.clip(np.concatenate([self.x, qd, vd], axis=1), -LIMIT, LIMIT)
        return (raw / self.single.scale).astype(np.float32), raw

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        self._reset_all(seed)
        obs, raw = self._observe(*self._desired())
        return obs, {"raw_observation": raw}

    def step(self, actions):
        tau = self.single.max_torque * self._actions(actions)
        moving = ~self.autoreset
        for i in np.flatnonzero(self.autoreset):  # the environments that ended last step start again
            self._reset_one(i, None)
        x = tuple(self.x.T)
        for _ in range(self.single.substeps):
            x = self._step(*x, *tau.T)
        self.x = np.where(moving[:, None], np.stack(x, axis=1), self.x)
        self.steps += moving
        self.t = np.where(moving, self.t + self.single.control_dt, self.t)
        qd, vd = self._desired()
        with np.errstate(invalid="ignore", over="ignore"):
            diverged = moving & ~(np.isfinite(self.x).all(axis=1) & (np.abs(self.x).max(axis=1) <= LIMIT))
            d = qd - self.x[:, :3]
            err = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]  # joint by joint, as the single one sums
        self.x[diverged] = np.nan_to_num(self.x[diverged], nan=0.0, posinf=LIMIT, neginf=-LIMIT).clip(-LIMIT, LIMIT)
        rewards = np.where(moving, np.where(diverged, -1e6, -err), 0.0)
        ended = self.t >= self.single.max_t - 1e-9  # the pattern's end, as TrackEnv's
        truncated = moving & ~diverged & (ended | (self.steps >= self.limit))
        self.autoreset = diverged | truncated
        obs, raw = self._observe(qd, vd)
        return (
            obs,
            rewards,
            diverged,
            truncated,
            {"tracking_err_rad2": np.where(diverged, 1e6, err), "raw_observation": raw},
        )


def _soft_reach(**kwargs) -> ReachEnv:
    from nrc_cli.plants.arms.soft_arm import SOFT_CAMERAS, SOFT_TARGETS

    kwargs.setdefault("step", 0.05)
    kwargs.setdefault("tolerance_mm", 5.0)
    return ReachEnv("soft-arm", defaults={"sensor": SOFT_CAMERAS, "workspace": SOFT_TARGETS}, **kwargs)


def _arm3_reach(**kwargs) -> ReachEnv:
    from nrc_cli.plants.arms.arm3 import ARM3_STEREO  # the map's cameras and targets

    return ReachEnv("arm3", defaults=ARM3_STEREO, **kwargs)


def _planar_reach(**kwargs) -> ReachEnv:
    return ReachEnv("planar-arm", **kwargs)


def _planar_reach_vector(num_envs: int = 8, **kwargs) -> ReachVectorEnv:
    return ReachVectorEnv("planar-arm", num_envs, **kwargs)


def _arm3_reach_vector(num_envs: int = 8, **kwargs) -> ReachVectorEnv:
    from nrc_cli.plants.arms.arm3 import ARM3_STEREO

    return ReachVectorEnv("arm3", num_envs, defaults=ARM3_STEREO, **kwargs)


#: id -> (entry point, the episode limit Gymnasium is told of: gymnasium.make wraps the environment
#: in TimeLimit, which truncates; ``max_episode_steps=`` to make changes it)
ENVS = {
    "nrc/PlanarReach-v0": ("nrc_cli.envs:_planar_reach", 200),
    "nrc/Arm3Reach-v0": ("nrc_cli.envs:_arm3_reach", 200),
    "nrc/Arm3Track-v0": ("nrc_cli.envs:TrackEnv", 1000),  # the pattern's 10 s at 10 ms a step
    "nrc/RoadFollow-v0": ("nrc_cli.envs:RoadEnv", 600),
    "nrc/SoftArmReach-v0": ("nrc_cli.envs:_soft_reach", 200),
    "nrc/Rooms-v0": ("nrc_cli.envs:RoomsEnv", 300),
}


#: id -> the vector form (gymnasium.make_vec(id, num_envs, vectorization_mode="vector_entry_point"))
VECTOR = {
    "nrc/PlanarReach-v0": "nrc_cli.envs:_planar_reach_vector",
    "nrc/Arm3Reach-v0": "nrc_cli.envs:_arm3_reach_vector",
    "nrc/Arm3Track-v0": "nrc_cli.envs:TrackVectorEnv",
}


def register_envs() -> None:
    """Register nrc's environments with Gymnasium (importing this module does it)."""
    for env_id, (entry, limit) in ENVS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id, entry_point=entry, max_episode_steps=limit, vector_entry_point=VECTOR.get(env_id)
            )


register_envs()

__all__ = [
    "ENVS",
    "VECTOR",
    "ReachEnv",
    "ReachVectorEnv",
    "RoadEnv",
    "RoomsEnv",
    "TrackEnv",
    "TrackVectorEnv",
    "register_envs",
]
