"""A pneumatic rubber-muscle arm (the chapter's closing remark of section 8.2; Hesselroth,
Sarkar, van der Smagt & Schulten 1994): arm3's kinematics with each joint driven by an
antagonistic pair of McKibben muscles over a pulley, seen by two fixed cameras.

The static model (Chou & Hannaford 1996). Joint j sits at theta_j = theta_n,j + phi_j; its two
muscles are contracted by eps_1,2 = eps_0 +- r phi / L_0 and pull with
F = P A_0 (a (1 - eps)^2 - b), clipped at 0, where a = 3 / tan^2(alpha_0) and b = 1 / sin^2(alpha_0)
come from the braid angle alpha_0 and A_0 = pi D^2 / 4. The pressures are P_1,2 = P_m +- dP/2
within [0, P_max]: the command is dP per joint (bar), the mean P_m sets the stiffness. The net
torque on a joint is

    T_j(phi) = r (F_1 - F_2) - k_el phi_j - dV/dtheta_j,

a rubber elastic term k_el and gravity (light links of masses m_2, m_3 and a hand mass; the base
joint carries none). Without friction the arm comes to rest where T = 0.

Hysteresis. The muscles' braid rubs: a joint does not move while |T_j| <= f_j, a friction
band f = mu_f r A_0 P_m proportional to the mean pressure. After a command each joint slides
along its net torque, from where it was, to the first angle inside the band (Gauss-Seidel over
the joints, Newton steps with bisection on each); the previous posture is never reset, or the
hysteresis would be erased. The width of the loop (joint angle against dP swept up and down) is
``loop_width``: about 1 degree at mu_f = 0.075.

Temperature. Warming by dT lengthens the muscles' rest length by ``rest_per_c`` per degree on
a fixed mount (so eps_0 grows) and softens the rubber by ``stiffness_per_c`` (k_el shrinks):
+0.1 %/degC and -1 %/degC by default, assumptions (no datasheet gives them), met as wear on the
plant's own clock (``perturb: [{kind: temperature, at: ..., delta_c: 10}]``).

Motion (``dynamics``, for trajectory control). One joint moves, the others held where they
rest: I phi'' = T_j(phi, dP_a) - c phi' + friction, with I the moment of inertia of the links
beyond the joint (rigid, the held joints locked), c = 2 zeta sqrt(k I) from a damping ratio zeta
and the joint's stiffness k at rest, and the pressures lagging the command, a first-order lag
dP_a' = (dP - dP_a) / tau. The friction is the band's in motion: Coulomb's f sign(phi') while
the joint moves, and while it is still it stays so until |T_j| > f (Karnopp's stick-slip), so a
slow sweep traces the static loop. ``MuscleJoint`` integrates it at fixed steps (1 ms).

The model a controller may use is given apart (``nominal``): ``exact``, or a datasheet error
(braid angle, masses, rubber stiffness off by what the spec says), always frictionless and at
the nominal temperature; ``static_inverse`` solves it for the dP that holds a posture.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from nrc_cli.bounds import MAX_METRES, Metres, Radians
from nrc_cli.errors import Diverged
from nrc_cli.plants.arms.arm3 import Arm3
from nrc_cli.plants.arms.configs import BoxConfig, _check_workspace
from nrc_cli.plants.arms.workcell import Sensor, Workspace
from nrc_cli.plants.base import Command, Perturbation, Traits, WearAndTear
from nrc_cli.registry import Config
from nrc_cli.sensors.camera import StereoConfig

BAR = 1e5  # Pa
G = 9.81


@dataclass(frozen=True)
class Muscles:
    """The muscles, the rubber, the links' masses and the friction: everything the static model
    needs beyond the kinematics (SI units; pressures in Pa)."""

    r: float = 0.03  # pulley radius, m
    L0: float = 0.25  # rest length, m
    D: float = 0.025  # muscle diameter, m
    eps0: float = 0.15  # contraction at phi = 0
    alpha0_deg: float = 22.0  # braid angle
    k_el: float = 3.0  # rubber elastic stiffness, N m / rad
    Pm: float = 2.0 * BAR  # mean pressure
    Pmax: float = 4.0 * BAR
    masses: tuple[float, float, float] = (1.0, 0.6, 0.4)  # links 1..3, kg (link 1 turns about z: no torque)
    hand: float = 0.1  # kg
    mu_f: float = 0.0  # friction band per unit of r A0 Pm

    @property
    def A0(self) -> float:
        return math.pi * self.D**2 / 4

    @property
    def a(self) -> float:
        return 3.0 / math.tan(math.radians(self.alpha0_deg)) ** 2

    @property
    def b(self) -> float:
        return 1.0 / math.sin(math.radians(self.alpha0_deg)) ** 2

    @property
    def eps_max(self) -> float:
        """The contraction at which the muscle's force falls to zero, 1 - 1 / (sqrt 3 cos alpha_0):
        a (1 - eps)^2 = b (Chou & Hannaford's static model, eq. 8 of their paper)."""
        return 1.0 - 1.0 / (math.sqrt(3.0) * math.cos(math.radians(self.alpha0_deg)))

    @property
    def band(self) -> float:
        """The friction band f, N m: a joint stays while its net torque is within +-f."""
        return self.mu_f * self.r * self.A0 * self.Pm

    def warmed(self, delta_c: float, rest_per_c: float = 1e-3, stiffness_per_c: float = -0.01) -> Muscles:
        """The muscles dT warmer: the rest length longer on a fixed mount (eps0 grows), the rubber softer."""
        eps0 = 1.0 - (1.0 - self.eps0) / (1.0 + rest_per_c * delta_c)
        return replace(self, eps0=eps0, k_el=self.k_el * (1.0 + stiffness_per_c * delta_c))


@dataclass
class SoftArm(WearAndTear):
    """The arm as it really is (kinematics, muscles, the posture it is in), its two cameras and
    the target region; commanded with dP per joint (bar). ``act`` is the robot moving
    (counted); ``hand`` what the experimenter measures."""

    cost_unit = "plant calls"
    kind = "soft-arm"
    traits: ClassVar[Traits] = Traits(arm=True, muscles=True, history=True)

    arm: Arm3  # its kinematics (commanded through the muscles)
    muscles: Muscles
    theta_n: np.ndarray
    phi_max: float
    sensor: Sensor
    workspace: Workspace
    dynamics: DynamicsConfig = None  # the dynamic mode's settings (the spec's plant.dynamics)
    moves: int = 0
    temperature: float = 0.0  # degC above the nominal
    rest_per_c: float = 1e-3
    stiffness_per_c: float = -0.01
    phi: np.ndarray = field(default_factory=lambda: np.zeros(3))
    pending: list[Perturbation] = field(default_factory=list)
    happened: list[tuple[int, Perturbation]] = field(default_factory=list)

    def __post_init__(self) -> None:
        events = [step for e in self.pending for step in (e.steps() if hasattr(e, "steps") else [e])]  # ramps in steps
        self.pending = sorted(events, key=lambda e: e.at)
        self.nominal_muscles = self.muscles  # at the nominal temperature
        self._start = copy.deepcopy(vars(self))

    # -- the contract -------------------------------------------------------------------------------
    @property
    def command(self) -> Command:
        """dP per joint, bar: the pressure difference of each antagonistic pair."""
        m = self.muscles
        span = 2 * min(m.Pm, m.Pmax - m.Pm) / BAR
        return Command("muscle pressure differences", "bar", 3, np.full(3, -span), np.full(3, span))

    @property
    def cost(self) -> int:
        return self.moves

    def reset(self, rng: np.random.Generator | None = None) -> SoftArm:
        other = copy.copy(self)
        vars(other).update(copy.deepcopy(self._start))
        return other

    def joint_in_motion(self) -> MuscleJoint:
        """The dynamic mode's joint (``dynamics.joint``), the others held where the arm rests
        now; it moves this arm (its posture, its clock)."""
        d = self.dynamics
        j = d.joint - 1
        theta = self.theta.copy()
        inertia = self.locked_inertia(d.joint, theta)
        joint = MuscleJoint(self, self.arm, self.theta_n, theta, d.joint, inertia, 0.0, d.lag_s,
                            self.phi_max, d.step_s, phi=float(self.phi[j]))  # fmt: skip
        h = 1e-5
        k = -(joint.torque(joint.phi + h, 0.0) - joint.torque(joint.phi - h, 0.0)) / (2 * h)  # stiffness at rest
        joint.damping = 2.0 * d.damping_ratio * math.sqrt(max(k, 0.0) * inertia)
        return joint

    def locked_inertia(self, joint: int, theta: np.ndarray) -> float:
        """The moment of inertia, kg m^2, about joint 2 or 3 of the links beyond it held rigid
        (thin rods of the links' masses, the hand a point mass)."""
        _, m2, m3 = self.muscles.masses
        l2, l3, hand = self.arm.l2, self.arm.l3, self.muscles.hand
        if joint == 3:
            return m3 * l3**2 / 3 + hand * l3**2
        c3 = math.cos(float(theta[2]))
        d3 = math.sqrt(l2**2 + (l3 / 2) ** 2 + l2 * l3 * c3)  # to the forearm's centre
        dh = math.sqrt(l2**2 + l3**2 + 2 * l2 * l3 * c3)  # to the hand
        return m2 * l2**2 / 3 + m3 * (l3**2 / 12 + d3**2) + hand * dh**2

    def warm(self, delta_c: float) -> None:
        """The muscles' temperature rises by delta_c (from where it is)."""
        self.temperature += delta_c
        self.muscles = self.nominal_muscles.warmed(self.temperature, self.rest_per_c, self.stiffness_per_c)

    # -- the robot ------------------------------------------------------------------------------------
    def _count_move(self) -> None:
        """A plant call: the wear due now met first, then counted."""
        if self.pending:
            self.apply_due()
        self.moves += 1

    def act(self, dp: np.ndarray) -> np.ndarray:
        """Send pressure differences dp (bar, (3,)) and return where the hand comes to rest. Counted."""
        self._count_move()
        self.phi = settle(self.muscles, self.arm, self.theta_n, np.asarray(dp, float) * BAR, self.phi, self.phi_max)
        return self.hand()

    def hand(self, phi: np.ndarray | None = None) -> np.ndarray:
        """Where the hand is (at posture phi, default the arm's own). Not counted."""
        return self.arm.fk(self.theta_n + (self.phi if phi is None else phi))

    @property
    def theta(self) -> np.ndarray:
        return self.theta_n + self.phi

    def targets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return self.workspace.sample(n, rng, self.arm)

    def measuring_copy(self) -> SoftArm:
        """A copy of the arm as it is now (its posture, its temperature) that meets no wear: the
        experimenter's, to measure on without spending the arm's plant calls."""
        arm = copy.deepcopy(self)
        arm.pending = []
        return arm

    def hands(self, commands: np.ndarray) -> np.ndarray:
        """Where the hand comes to rest after each of the commands (N, 3) in turn, each from
        where the last left the arm, on a copy of the arm as it is now: the experimenter's
        measurement, not counted."""
        arm = self.measuring_copy()
        return np.array([arm.act(c) for c in np.atleast_2d(commands)])

    def posture_for(self, x: np.ndarray) -> np.ndarray | None:
        """The closed-form IK solution of x nearest the muscles' neutral posture theta_n (the one
        within the stops), or None if x is out of reach."""
        sols, ok = self.arm.ik(np.asarray(x, float)[None])
        cands = sols[0][ok[0]]
        if not len(cands):
            return None
        phi = np.angle(np.exp(1j * (cands - self.theta_n)))
        return self.theta_n + phi[int(np.argmin(np.max(np.abs(phi), axis=1)))]

    def true_commands(self, x: np.ndarray) -> np.ndarray:
        """The commands (N, 3), bar, that hold the hand at targets x in the real arm's static
        model without friction at its present temperature (NaN rows out of reach): the exact
        inverse a learner is compared with."""
        exact = replace(self.muscles, mu_f=0.0)
        out = np.full((len(x), 3), np.nan)
        for i, target in enumerate(x):
            theta = self.posture_for(target)
            if theta is not None:
                out[i] = static_inverse(exact, self.arm, self.theta_n, theta)
        return out

    def look(self, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return self.sensor.locate(self.sensor.observe(x, rng))

    def loop(self, joint: int = 2, steps: int = 60) -> np.ndarray:
        """The hysteresis loop of joint ``joint`` (0-based), on a copy of the arm as built: dP
        swept from -span/2 to +span/2 and back, the others at 0; rows (dP in bar, the angle going
        up, the angle coming down at the same dP, both in degrees)."""
        arm = self.reset()
        span = float(self.command.upper[0]) * 0.5
        ramp = np.linspace(-span, span, steps)
        dp = np.zeros(3)
        dp[joint] = -span
        arm.act(dp)
        up, down = [], []
        for v in ramp:
            dp[joint] = v
            arm.act(dp)
            up.append(arm.theta[joint])
        for v in ramp[::-1]:
            dp[joint] = v
            arm.act(dp)
            down.append(arm.theta[joint])
        return np.stack([ramp, np.degrees(up), np.degrees(down[::-1])], axis=1)

    def loop_width(self, joint: int = 2, steps: int = 60) -> float:
        """The hysteresis loop's width, degrees: the largest gap between the angle going up and
        coming down at the same dP (``loop``)."""
        rows = self.loop(joint, steps)
        return float(np.max(np.abs(rows[:, 1] - rows[:, 2])))


# -- one joint in motion ------------------------------------------------------------------------------
@dataclass
class MuscleJoint:
    """Joint ``joint`` (1-based: 2 the shoulder, 3 the elbow) of the soft arm ``plant`` in motion,
    the other joints held at ``theta`` (see the module's "Motion"); commanded with dP (bar) at
    the controller's rate, integrated at ``step_s`` inside. State: phi, its rate, the pressure
    difference as it is (lagging the command). Each command is a plant call on the arm's clock,
    so wear (a temperature change) is met in motion too, and the arm's posture follows."""

    plant: SoftArm
    arm: Arm3  # its kinematics
    theta_n: np.ndarray
    theta: np.ndarray  # the whole posture; the moving joint's entry follows phi
    joint: int
    inertia: float  # kg m^2
    damping: float  # N m s / rad
    lag_s: float
    phi_max: float
    step_s: float = 1e-3
    phi: float = 0.0
    phi_dot: float = 0.0
    dp: float = 0.0  # Pa, as it is in the muscles

    @property
    def muscles(self) -> Muscles:
        """The muscles as they are now (warmed, if the arm has met a temperature change)."""
        return self.plant.muscles

    def torque(self, phi: float, dp: float) -> float:
        """T_j: the muscles' torque less the rubber's and gravity's, N m (friction and damping apart)."""
        m, j = self.muscles, self.joint - 1
        theta = self.theta.copy()
        theta[j] = self.theta_n[j] + phi
        tau, _ = muscle_torque(m, phi, dp)
        return tau - m.k_el * phi - gravity(m, self.arm, theta)[j]

    def act(self, dp_bar: float, seconds: float) -> None:
        """Hold the command dP (bar) for ``seconds``: the pressure lags towards it, the joint
        moves under its torque, damping and stick-slip friction, within the stops. Counted (a
        plant call of the soft arm's)."""
        self.plant._count_move()
        h, f, inertia, c = self.step_s, self.muscles.band, self.inertia, self.damping
        decay = 1.0 - math.exp(-h / self.lag_s) if self.lag_s > 0 else 1.0
        target = dp_bar * BAR
        phi, v, dp = self.phi, self.phi_dot, self.dp
        for _ in range(max(1, round(seconds / h))):
            dp += (target - dp) * decay
            t = self.torque(phi, dp) - c * v
            if v == 0.0:
                if abs(t) <= f:  # stuck: the friction holds it
                    continue
                v = h * (t - math.copysign(f, t)) / inertia
            else:
                v_new = v + h * (t - math.copysign(f, v)) / inertia
                v = 0.0 if v_new * v < 0 else v_new  # friction stops it, it does not reverse it
            phi += h * v
            if abs(phi) >= self.phi_max:
                phi, v = math.copysign(self.phi_max, phi), 0.0
        self.phi, self.phi_dot, self.dp = phi, v, dp
        self.plant.phi[self.joint - 1] = phi


# -- the static model ---------------------------------------------------------------------------------
def muscle_torque(m: Muscles, phi: float, dp: float) -> tuple[float, float]:
    """(r (F_1 - F_2), its derivative in phi) for one joint: the muscles' torque."""
    p1 = min(max(m.Pm + dp / 2, 0.0), m.Pmax)
    p2 = min(max(m.Pm - dp / 2, 0.0), m.Pmax)
    e1, e2 = m.eps0 + m.r * phi / m.L0, m.eps0 - m.r * phi / m.L0
    g1, g2 = m.a * (1 - e1) ** 2 - m.b, m.a * (1 - e2) ** 2 - m.b
    f1 = p1 * m.A0 * g1 if g1 > 0 else 0.0
    f2 = p2 * m.A0 * g2 if g2 > 0 else 0.0
    d1 = p1 * m.A0 * m.a * 2 * (1 - e1) * (-m.r / m.L0) if g1 > 0 else 0.0
    d2 = p2 * m.A0 * m.a * 2 * (1 - e2) * (m.r / m.L0) if g2 > 0 else 0.0
    return m.r * (f1 - f2), m.r * (d1 - d2)


def gravity(m: Muscles, arm: Arm3, theta: np.ndarray) -> tuple[float, float, float]:
    """dV/dtheta: the torque gravity asks of each joint, N m (z = l1 + l2 sin t2 + l3 sin(t2 + t3))."""
    _, m2, m3 = m.masses
    t2, t23 = theta[1], theta[1] + theta[2]
    elbow = G * (m3 * arm.l3 / 2 + m.hand * arm.l3) * math.cos(t23)
    return 0.0, G * (m2 * arm.l2 / 2 + (m3 + m.hand) * arm.l2) * math.cos(t2) + elbow, elbow


def settle(m: Muscles, arm: Arm3, theta_n: np.ndarray, dp: np.ndarray, phi: np.ndarray, phi_max: float,
           sweeps: int = 50, tol: float = 1e-10) -> np.ndarray:  # fmt: skip
    """Where the joints come to rest from ``phi`` under pressure differences dp (Pa): each joint
    whose net torque T_j is outside the friction band slides to the first angle where it is at
    the band's edge (at 0 without friction), joint after joint (Gauss-Seidel) until none moves;
    within the stops +-phi_max. Each joint's search is Newton's on T_j (its slope the muscles',
    the rubber's and gravity's) kept inside a bracket that bisection shrinks. Plain floats: a
    reach costs tens of us."""
    r, L0, A0, a, b, eps0, k_el, Pm, Pmax = m.r, m.L0, m.A0, m.a, m.b, m.eps0, m.k_el, m.Pm, m.Pmax
    _, m2, m3 = m.masses
    g_shoulder = G * (m2 * arm.l2 / 2 + (m3 + m.hand) * arm.l2)
    g_elbow = G * (m3 * arm.l3 / 2 + m.hand * arm.l3)
    tn1, tn2 = float(theta_n[1]), float(theta_n[2])
    p = [(min(max(Pm + d / 2, 0.0), Pmax), min(max(Pm - d / 2, 0.0), Pmax)) for d in np.asarray(dp, float).tolist()]
    q = np.asarray(phi, float).tolist()
    cos, sin = math.cos, math.sin
    f = m.band
    k = r / L0
    rA0, slope_k = r * A0, -2 * r * A0 * a * k  # the products' leading factors, as they are evaluated left to right

    def torque(j: int, x: float) -> tuple[float, float]:
        """T_j with joint j at x (the others where they are), and dT_j/dx."""
        p1, p2 = p[j]
        kx = k * x
        u1, u2 = 1 - (eps0 + kx), 1 - (eps0 - kx)  # 1 - e_1, 1 - e_2: the muscles' strains
        g1, g2 = a * u1**2 - b, a * u2**2 - b
        tau = rA0 * ((p1 * g1 if g1 > 0 else 0.0) - (p2 * g2 if g2 > 0 else 0.0))
        slope = slope_k * ((p1 * u1 if g1 > 0 else 0.0) + (p2 * u2 if g2 > 0 else 0.0))
        if j == 0:
            return tau - k_el * x, slope - k_el
        t2 = tn1 + (x if j == 1 else q[1])
        t23 = t2 + tn2 + (x if j == 2 else q[2])
        elbow, d_elbow = g_elbow * cos(t23), -g_elbow * sin(t23)
        if j == 1:
            shoulder, d_shoulder = g_shoulder * cos(t2), -g_shoulder * sin(t2)
            return tau - k_el * x - shoulder - elbow, slope - k_el - d_shoulder - d_elbow
        return tau - k_el * x - elbow, slope - k_el - d_elbow

    for _ in range(sweeps):
        moved = 0.0
        for j in range(3):
            start = q[j]
            t, slope = torque(j, start)
            if abs(t) <= f:
                continue
            goal = f if t > 0 else -f  # the band's edge it stops at
            lo, hi = (start, phi_max) if t > 0 else (-phi_max, start)
            x = start
            for _ in range(60):  # T_j and its slope at x are t, slope
                err = t - goal
                if abs(err) < 1e-10:
                    break
                if err > 0:
                    lo = x
                else:
                    hi = x
                if hi - lo < 1e-13:
                    break
                step = x - err / slope if slope < 0 else 0.5 * (lo + hi)
                x = step if lo < step < hi else 0.5 * (lo + hi)
                t, slope = torque(j, x)
            q[j] = min(max(x, -phi_max), phi_max)
            moved = max(moved, abs(q[j] - start))
        if moved < tol:
            return np.array(q)
    raise Diverged(
        f"the soft arm did not come to rest in {sweeps} sweeps over its joints (dP = {np.round(dp / BAR, 3)} bar): "
        "the joints' coupling outweighs their stiffness"
    )


def static_inverse(m: Muscles, arm: Arm3, theta_n: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The dP (bar, (3,)) that holds posture theta in the frictionless model ``m``: T = 0 is
    linear in dP, r A0 [P_m (g1 - g2) + dP (g1 + g2) / 2] = k_el phi + dV/dtheta (closed form;
    the pressures' limits are not enforced here)."""
    phi = np.asarray(theta, float) - theta_n
    grav = gravity(m, arm, np.asarray(theta, float))
    out = np.zeros(3)
    for j in range(3):
        e1, e2 = m.eps0 + m.r * phi[j] / m.L0, m.eps0 - m.r * phi[j] / m.L0
        g1, g2 = m.a * (1 - e1) ** 2 - m.b, m.a * (1 - e2) ** 2 - m.b
        need = m.k_el * phi[j] + grav[j]
        out[j] = 2 * (need / (m.r * m.A0) - m.Pm * (g1 - g2)) / (g1 + g2)
    return out / BAR


# -- the spec section ---------------------------------------------------------------------------------
#: The two fixed cameras of the soft-arm's bench (800 px focal length, 0.3 px of noise: about
#: 1 mm of triangulation error at the targets) and the block of targets in front of the arm.
SOFT_CAMERAS = {
    "kind": "stereo",
    "left": {"position": [1.9, -1.0, 1.2], "look_at": [0.6, 0.0, 0.45], "focal_px": 800.0},
    "right": {"position": [1.7, 1.1, 0.9], "look_at": [0.6, 0.0, 0.45], "focal_px": 800.0},
    "noise_px": 0.3,
}
SOFT_TARGETS = {"kind": "box", "lo": [0.45, -0.3, 0.25], "hi": [0.80, 0.3, 0.65]}


Kilograms = Annotated[float, Field(gt=0, le=1000)]


class NominalConfig(Config):
    """The model a controller is given: the muscles as the datasheet says (frictionless, at the
    nominal temperature), ``exact`` or off by these errors."""

    braid_deg: float = Field(0.0, ge=-10, le=10, description="Error of the braid angle alpha_0, degrees.")
    mass_scale: float = Field(1.0, gt=0, le=10, description="The links' and the hand's masses, times this.")
    k_el_scale: float = Field(1.0, ge=0, le=10, description="The rubber's stiffness k_el, times this.")

    def muscles(self, real: Muscles) -> Muscles:
        return replace(
            real,
            alpha0_deg=real.alpha0_deg + self.braid_deg,
            masses=tuple(v * self.mass_scale for v in real.masses),
            hand=real.hand * self.mass_scale,
            k_el=real.k_el * self.k_el_scale,
            mu_f=0.0,
        )


class DynamicsConfig(Config):
    """The dynamic mode (trajectory control): which joint moves, its damping, the pressure lag."""

    joint: Literal[2, 3] = Field(3, description="The joint that moves (2 the shoulder, 3 the elbow); the others held.")
    damping_ratio: float = Field(0.1, ge=0, le=10, description="zeta: c = 2 zeta sqrt(k I), k the stiffness at rest.")
    lag_s: float = Field(0.05, ge=0, le=10, description="The pressures' first-order lag behind the command, s.")
    step_s: float = Field(
        1e-3,
        ge=1e-4,
        le=0.01,
        description="The integration step, s (0.1 ms at least: 10,000 steps a simulated second).",
    )


class SoftArmConfig(Config):
    """arm3's kinematics driven by antagonistic McKibben muscle pairs, with hysteresis and
    temperature drift, seen by two fixed cameras (Hesselroth et al. 1994)."""

    name: ClassVar[str] = "soft-arm"
    summary: ClassVar[str] = "arm3 driven by antagonistic rubber-muscle pairs (pressures), hysteresis, temperature"
    reference: ClassVar[str] = "ch. 8.2 (closing remark); Hesselroth et al. 1994; Chou & Hannaford 1996"
    example_wear: ClassVar[dict | None] = {"kind": "temperature", "delta_c": 10.0}

    kind: Literal["soft-arm"]
    l1: float = Field(0.5, ge=0, le=MAX_METRES, description="Shoulder height above the base, m.")
    l2: Metres = Field(0.5, description="Upper-arm length, m.")
    l3: Metres = Field(0.5, description="Forearm length, m.")
    theta_n: tuple[Radians, Radians, Radians] = Field(
        (0.0, 0.85, -1.55), description="The posture with both muscles of every pair equally long, rad."
    )
    phi_max: float = Field(1.2, gt=0, le=3.0, description="The joints' stops about theta_n, rad.")
    pulley_m: float = Field(0.03, gt=0, le=1, description="Pulley radius r, m.")
    rest_length_m: float = Field(0.25, gt=0, le=10, description="Muscle rest length L_0, m.")
    diameter_m: float = Field(0.025, gt=0, le=1, description="Muscle diameter D, m.")
    eps0: float = Field(0.15, ge=0, lt=0.5, description="Contraction of both muscles at theta_n.")
    braid_deg: float = Field(22.0, gt=5, lt=54, description="Braid angle alpha_0, degrees.")
    k_el: float = Field(3.0, ge=0, le=1e4, description="The rubber's elastic stiffness, N m / rad.")
    mean_bar: float = Field(2.0, gt=0, le=100, description="Mean pressure P_m of each pair, bar (sets stiffness).")
    max_bar: float = Field(4.0, gt=0, le=100, description="Highest pressure P_max, bar.")
    masses: tuple[Kilograms, Kilograms, Kilograms] = Field((1.0, 0.6, 0.4), description="Link masses, kg (each > 0).")
    hand_kg: float = Field(0.1, ge=0, le=100, description="Mass at the hand, kg.")
    friction: float = Field(
        0.0, ge=0, le=10, description="mu_f: the friction band in units of r A_0 P_m (0.075: a loop of about 1 degree)."
    )
    rest_per_c: float = Field(1e-3, ge=-0.1, le=0.1, description="Rest length change per degree C (an assumption).")
    stiffness_per_c: float = Field(-0.01, ge=-0.1, le=0.1, description="k_el change per degree C (an assumption).")
    nominal: NominalConfig = Field(
        NominalConfig(), description="The model a controller is given: exact (the default), or datasheet errors."
    )
    dynamics: DynamicsConfig = Field(DynamicsConfig(), description="The dynamic mode, for trajectory control.")
    sensor: StereoConfig = Field(StereoConfig(**SOFT_CAMERAS), description="The two fixed cameras.")
    workspace: BoxConfig = Field(BoxConfig(**SOFT_TARGETS), description="Where targets come from.")

    @field_validator("nominal", mode="before")
    @classmethod
    def _exact(cls, v):
        if v == "exact":
            return {}
        if isinstance(v, str):
            raise ValueError(f"give 'exact' or the datasheet's errors (braid_deg, mass_scale, k_el_scale), got {v!r}")
        return v

    @model_validator(mode="after")
    def _pressures(self) -> SoftArmConfig:
        _check_workspace(self.workspace, 2, 3, None, None)  # a box in space: lo below hi, 3 values each
        if self.mean_bar >= self.max_bar:
            raise ValueError(f"mean_bar: {self.mean_bar:g} bar leaves no room below max_bar ({self.max_bar:g} bar)")
        m = self.muscles()
        at_stop = m.eps0 + m.r * self.phi_max / m.L0
        if at_stop >= m.eps_max:
            raise ValueError(
                f"rest_length_m: at a stop the pulling muscle would contract by {at_stop:.3g} (eps0 + pulley_m "
                f"phi_max / rest_length_m), beyond the {m.eps_max:.3g} at which a muscle of braid angle "
                f"{self.braid_deg:g} degrees pulls nothing (Chou & Hannaford); lengthen rest_length_m, or lower "
                "pulley_m, phi_max or eps0"
            )
        return self

    def muscles(self) -> Muscles:
        return Muscles(
            r=self.pulley_m, L0=self.rest_length_m, D=self.diameter_m, eps0=self.eps0, alpha0_deg=self.braid_deg,
            k_el=self.k_el, Pm=self.mean_bar * BAR, Pmax=self.max_bar * BAR, masses=tuple(self.masses),
            hand=self.hand_kg, mu_f=self.friction,
        )  # fmt: skip

    def nominal_muscles(self) -> Muscles:
        """The frictionless model at the nominal temperature that a controller is given."""
        return self.nominal.muscles(self.muscles())

    def build(self, perturb: Sequence = (), rng: np.random.Generator | None = None) -> SoftArm:
        """The runtime plant, resting at theta_n with no pressure difference (it draws nothing
        at random to be built)."""
        arm = Arm3(self.l1, self.l2, self.l3)
        theta_n = np.array(self.theta_n, float)
        plant = SoftArm(arm, self.muscles(), theta_n, self.phi_max, self.sensor.build(3), self.workspace.build(arm),
                        dynamics=self.dynamics, rest_per_c=self.rest_per_c, stiffness_per_c=self.stiffness_per_c,
                        phi=np.zeros(3), pending=list(perturb))  # fmt: skip
        plant.phi = settle(plant.muscles, arm, theta_n, np.zeros(3), np.zeros(3), self.phi_max)
        plant.model = self.nominal_muscles()
        plant._start = copy.deepcopy({k: v for k, v in vars(plant).items() if k != "_start"})
        return plant
