"""Grasp scenes in MuJoCo: a free object, a scripted supervisor, the robot under a limbsim controller.

Seed 002 §4.4 (Figs 4.12–4.14) shows the controlled arm in Visual Nastran 4D
locating a glass, detecting the collision between hand and glass and placing
it. The scenes here redo that with a free object whose motion comes only from
the contacts:

``hand9_grasp``
    hand9 mounted sideways on a servoed carriage (the "arm": slide joints along
    the scene's y and z, :class:`~limbsim.models.mjcf.Mount`) grasps a 100 g
    cylinder of 6 cm diameter standing on a table: approach, grip, lift 5 cm,
    hold 2 s, place, release, withdraw. Mounting: the hand's flexion axes
    (hand x) are vertical, its phalanges (hand z) point along the scene's x,
    and the fingers close toward the scene's +y, where the cylinder stands; a
    palm plate (a fixed box on the mount) gives the fingers something to
    squeeze against, as the power grasp of seed 000 Fig. 2.12 does.
``arm15_glass``
    arm15, fixed at the shoulder, reaches a glass on a table, grasps it, moves
    it 20 cm and puts it down (see :func:`arm15_glass`).

The supervisor is a script of phases with joint and mount set-points
(quintic rest-to-rest motions) and, for hand9, a slip response
(:class:`SlipResponse`); the grasp supervisor of issue 4 can replace it because
it drives the same :class:`~limbsim.control.base.Controller`.
The controller is PD plus gravity compensation from a limbsim model whose
gravity is the scene's gravity in the robot's frame.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable

import mujoco
import numpy as np

from ..control.base import Controller
from ..control.pd_gravity import PDGravity
from ..control.trajectory import Trajectory, through_via_points
from ..models.mjcf import ContactSettings, Mount, SceneObject, build_mujoco_model
from ..robot import Robot, load
from .mujoco_sim import CoSimulation, MujocoPlant, Record

__all__ = ["Scene", "SCENES", "make_scene", "hand9_grasp", "arm15_glass", "SlipResponse", "grasp_metrics", "GraspMetrics", "piecewise_rest"]

#: Settings of the grasp scenes: elliptic cones, impratio 10 and no-slip iterations
#: keep a held object from creeping (see limbsim.models.mjcf).
GRASP_SETTINGS = ContactSettings(timestep=2e-4, integrator="implicitfast", cone="elliptic", impratio=10.0,
                                 noslip_iterations=10, contact_timeconst=1e-3)


@dataclass
class Scene:
    """A ready-to-run scene.

    Attributes
    ----------
    name : str
    robot : Robot
        The plant's robot (the exported description).
    plant : MujocoPlant
    controller : Controller
    reference : Trajectory
        Joint set-points.
    mount_reference : Trajectory or None
        Set-points of the mount servos (one column per slide), if the robot is carried.
    phases : list of (str, float, float)
        Supervisor phases: name, start and end time [s].
    target : str
        The free object to grasp.
    control_period : float
        [s].
    camera : dict
        Default camera (lookat, distance, azimuth, elevation) for rendering.
    hand_body : str
        The body the object is held by (slip is measured relative to it).
    tracked : (sequence of int, sequence of str)
        Joints and phases whose tracking error is reported (joints not blocked by the object).
    quick : bool
        Whether the phases were shortened.
    supervisor : SlipResponse or None
        Called at every control tick (see :class:`~limbsim.sim.mujoco_sim.CoSimulation`).
    """

    name: str
    robot: Robot
    plant: MujocoPlant
    controller: Controller
    reference: Trajectory
    mount_reference: Trajectory | None
    phases: list[tuple[str, float, float]]
    target: str
    control_period: float
    camera: dict
    hand_body: str
    tracked: tuple
    quick: bool = False
    supervisor: object = None

    @property
    def duration(self) -> float:
        """End of the last phase [s]."""
        return self.phases[-1][2]

    def phase_at(self, t: float) -> str:
        """Name of the phase running at time `t`."""
        for name, start, end in self.phases:
            if start <= t < end:
                return name
        return self.phases[-1][0]

    def simulation(self) -> CoSimulation:
        """The co-simulation of this scene, from the plant's current state."""
        mount = None if self.mount_reference is None else (lambda t: self.mount_reference.evaluate(t).q)
        return CoSimulation(self.plant, self.controller, self.reference.evaluate, self.control_period,
                            mount_reference=mount, watch=[self.target, self.hand_body], supervisor=self.supervisor)

    def run(self, progress: Callable[[float], None] | None = None) -> Record:
        """Simulate the whole scene; the record's ``meta["scene"]`` names it (for replay)."""
        record = self.simulation().run(self.duration, progress=progress)
        record.meta.update(scene=self.name, quick=self.quick)
        return record


def piecewise_rest(times, points) -> Trajectory:
    """Rest-to-rest quintics between successive via points (the robot stops at every one).

    Parameters
    ----------
    times : (k,) array_like
        Increasing times [s].
    points : (k, n) array_like
        Positions at those times; equal successive points make a hold.

    Returns
    -------
    Trajectory
        :func:`~limbsim.control.trajectory.through_via_points` with ``stops=True``.

    Raises
    ------
    ValueError
        If the lengths differ, the times do not increase, or a value is NaN or infinite.

    Examples
    --------
    >>> traj = piecewise_rest([0, 1, 2], [[0.0], [1.0], [1.0]])
    >>> traj.evaluate(1.0).qd.tolist(), traj.evaluate(0.5).q.tolist()
    ([0.0], [0.5])
    """
    times = np.asarray(times, float)
    points = np.asarray(points, float)
    if times.ndim != 1 or len(times) < 2 or points.ndim == 0 or points.shape[0] != len(times):
        raise ValueError(f"times and points must have the same length >= 2, got {times.shape}, {points.shape}")
    return through_via_points(times, points, stops=True)


def with_gravity(robot: Robot, rotation: np.ndarray, gravity=(0.0, 0.0, -9.81)) -> Robot:
    """The robot's model with the scene's gravity expressed in its world frame (the controller's model)."""
    g = np.asarray(rotation, float).T @ np.asarray(gravity, float)
    return Robot(dataclasses.replace(robot.description, gravity=g))


class SlipResponse:
    """Tighten the grip when the held object slips.

    An addition to the supervisor phases of seed 000 Fig. 2.12, which has no slip
    response.

    While active, the object's position in the hand's frame is compared with the
    position at the last event; when it has moved more than `threshold`, the
    proportional gains of the gripping joints are multiplied by `step` (up to
    `max_gain` times their initial value) and the position becomes the new
    reference. The slip sensor is ideal: MuJoCo's object pose relative to the
    hand (a prosthesis would infer slip from its tactile signals).

    Parameters
    ----------
    controller : Controller
        With a ``kp`` array (PD + gravity, PID).
    joints : sequence of int
        The gripping joints whose gains are raised.
    target, hand : str
        The object's and the hand's body names.
    window : (float, float)
        Times between which the response is active [s] (while the object is carried).
    threshold : float
        Slip that triggers an event [m].
    step, max_gain : float
        Gain factor per event and its cap.
    refractory : float
        Minimum time between events [s].

    Attributes
    ----------
    events : list of float
        Times of the events [s].
    """

    def __init__(self, controller: Controller, joints, target: str, hand: str, window: tuple[float, float],
                 threshold: float = 3e-4, step: float = 1.5, max_gain: float = 8.0, refractory: float = 0.02):
        if not (threshold > 0 and step > 1 and max_gain >= 1 and refractory >= 0):
            raise ValueError("threshold must be > 0, step > 1, max_gain >= 1, refractory >= 0")
        self.controller = controller
        self.joints = np.asarray(joints, dtype=int)
        self.target, self.hand = target, hand
        self.window = window
        self.threshold, self.step, self.max_gain, self.refractory = threshold, step, max_gain, refractory
        self._kp0 = np.array(controller.kp, float)
        self.reset()

    def reset(self) -> None:
        """Restore the controller's gains and forget the events."""
        self.controller.kp[:] = self._kp0
        self.events: list[float] = []
        self._reference = None

    def __call__(self, t: float, plant: MujocoPlant) -> None:
        if not self.window[0] <= t < self.window[1]:
            return
        data = plant.data
        hand = data.body(self.hand)
        position = hand.xmat.reshape(3, 3).T @ (data.body(self.target).xpos - hand.xpos)
        if self._reference is None:
            self._reference = position
            return
        slipped = np.linalg.norm(position - self._reference) > self.threshold
        rested = not self.events or t - self.events[-1] >= self.refractory
        gain = self.controller.kp[self.joints] / self._kp0[self.joints]
        if slipped and rested and np.all(gain * self.step <= self.max_gain + 1e-12):
            self.controller.kp[self.joints] *= self.step
            self._reference = position
            self.events.append(t)


# -- hand9: the free cylinder ---------------------------------------------------------

#: Hand frame → scene: flexion axes (hand x) vertical, phalanges (hand z) along scene x.
HAND_SIDEWAYS = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
TABLE_TOP = 0.40  # [m]


def hand9_grasp(quick: bool = False, mass: float = 0.1, radius: float = 0.03, lift: float = 0.05,
                hold_time: float = 2.0, friction: float = 0.8, slip_response: bool = True) -> Scene:
    """hand9 grasps, lifts, holds, places and releases a free cylinder.

    Parameters
    ----------
    quick : bool
        Shorter approach and release phases (the hold keeps `hold_time`).
    mass, radius : float
        The cylinder's mass [kg] and radius [m] (100 g, 6 cm diameter by default).
    lift : float
        Height the carriage lifts [m].
    hold_time : float
        Duration of the hold phase [s].
    friction : float
        The cylinder's sliding friction (the fingers' is 1; MuJoCo uses the larger).
    slip_response : bool
        Raise the fingers' gains when the cylinder slips (:class:`SlipResponse`).

    Returns
    -------
    Scene
    """
    robot = load("hand9")
    glass_pos = np.array([0.0, 0.0, TABLE_TOP + 0.05])
    # The cylinder's axis, in hand coordinates: in front of the palm (−y_hand) just short of
    # touching it, between the middle and index fingers' heights (hand x), on the palm
    # toward the wrist (−z_hand) so that the flexed fingers wrap it against the palm.
    centre_in_hand = np.array([0.01, -(radius + 0.003), -(radius + 0.002)])
    grasp_mount = glass_pos - HAND_SIDEWAYS @ centre_in_hand
    standoff = np.array([0.0, -0.05, 0.0])  # approach along +y (toward the palm's normal)
    palm = SceneObject("palm", "box", (0.024, 0.006, 0.04), pos=(0.01, 0.006, -0.04), rgba=(0.4, 0.4, 0.45, 1))
    mount = Mount(rotation=HAND_SIDEWAYS, translation=tuple(grasp_mount + standoff), slides=("y", "z"),
                  kp=2.0e4, mass=0.3, attachments=(palm,))
    objects = [
        SceneObject("table", "box", (0.25, 0.25, 0.02), pos=(0.0, 0.0, TABLE_TOP - 0.02), rgba=(0.55, 0.4, 0.3, 1)),
        SceneObject("cylinder", "cylinder", (radius, 0.05), pos=tuple(glass_pos), mass=mass, friction=friction),
    ]
    model = build_mujoco_model(robot, objects, mount, GRASP_SETTINGS)
    plant = MujocoPlant(robot, model)

    short = 0.5 if quick else 1.0
    t = np.cumsum([0.0, short, 1.0, 1.0, hold_time, 1.0, short, short])
    names = ["approach", "grip", "lift", "hold", "place", "release", "withdraw"]
    phases = [(name, float(t[k]), float(t[k + 1])) for k, name in enumerate(names)]
    # hand9's thumb (CMC 6.2 cm proximal of the MCPs, axis at 45°, eq 2.30) sweeps across
    # the palm's face, through the cylinder: it is abducted behind the palm, and the grasp is
    # the middle and index fingers wrapping the cylinder against the palm.
    open_q = np.radians([5, 5, 5, 5, 5, 5, -40, 0, 0])
    grip_q = np.radians([86, 74, 57, 86, 74, 57, -40, 0, 0])  # fingers: seed 000 Table 2.1
    joint_points = [open_q, open_q, grip_q, grip_q, grip_q, grip_q, open_q, open_q]
    # The slides start at zero (the mount's initial translation): set-points are displacements.
    a = -standoff[1]
    mount_points = [(0, 0), (a, 0), (a, 0), (a, lift), (a, lift), (a, 0), (a, 0), (0, 0)]
    mount_ref = piecewise_rest(t, mount_points)

    controller_model = with_gravity(robot, HAND_SIDEWAYS)
    inertia = np.diag(robot.mass_matrix(open_q))
    omega = 150.0  # [rad/s] joint bandwidth; the 5 kHz loop keeps ω·T = 0.03
    controller = PDGravity(controller_model, kp=inertia * omega**2 + 0.05, kv=2 * inertia * omega,
                           tau_max=np.tile([0.12, 0.06, 0.03], 3))
    plant.set_state(open_q)
    # Active while the cylinder is carried: from the start of the lift to the put-down.
    window = (phases[2][1], phases[4][1])
    supervisor = SlipResponse(controller, range(6), "cylinder", "mount", window) if slip_response else None
    return Scene(name="hand9_grasp", robot=robot, plant=plant, controller=controller,
                 reference=piecewise_rest(t, joint_points), mount_reference=mount_ref, phases=phases,
                 target="cylinder", control_period=GRASP_SETTINGS.timestep,
                 camera=dict(lookat=glass_pos + [0.02, 0, 0.02], distance=0.45, azimuth=-120, elevation=-20),
                 hand_body="mount", tracked=(list(range(robot.n)), ("approach", "withdraw")), quick=quick,
                 supervisor=supervisor)


# -- arm15: the glass on a table -------------------------------------------------------


def _pose_shifted(T: np.ndarray, shift) -> np.ndarray:
    out = T.copy()
    out[:3, 3] += shift
    return out


def arm15_glass(quick: bool = False, mass: float = 0.05, radius: float = 0.02, move=(0.0, -0.20, 0.0),
                lift: float = 0.05, friction: float = 0.8) -> Scene:
    """arm15 reaches a glass on a table, grasps it, carries it `move` and puts it down (seed 002 Figs 4.12–4.14).

    The shoulder is fixed at the scene's origin. The grasp posture is the
    forearm horizontal and pronated so that the palm faces the body's midline
    (elbow 90°, pronation −90°: the fingers' flexion axes are vertical); the
    glass stands on the table in front of the palm, between the middle and index
    fingers' heights. Every other posture is the inverse kinematics of the
    palm (the wrist-deviation frame) at a shifted position and the same orientation:
    a standoff 6 cm toward the palm's back (approach), 5 cm up (lift), `move`
    across (carry), down (place). The joints follow quintic rest-to-rest motions
    between these postures under the thesis's computed-torque controller
    (seed 002 Tables 3.2–3.3 gains; fingers closing to Table 3.3's 1.2 rad, stopped
    by the glass), at a 5 kHz control rate.

    Parameters
    ----------
    quick : bool
        Shorter approach and withdraw phases.
    mass, radius : float
        The glass [kg], [m]. The thesis does not size its glass; arm15's fingers
        are 6.6 cm long, so the default is a 4 cm glass of 50 g.
    move : (3,) tuple
        Displacement of the glass between pick-up and put-down [m]; the default
        20 cm lateral is within the arm's reach at a fixed hand orientation.
    lift : float
        [m].
    friction : float

    Returns
    -------
    Scene
    """
    from ..control.presets import position_setup

    robot = load("arm15")
    setup = position_setup(robot)
    fingers = slice(6, 15)
    q_grasp = np.zeros(robot.n)
    q_grasp[robot.joint_index("elbow_flexion")] = np.pi / 2
    q_grasp[robot.joint_index("forearm_pronation")] = -np.pi / 2
    # Thumb adducted 60° toward the index, in the palm plane: flexing, it closes the side of
    # the glass toward the wrist while the fingers wrap the other side.
    q_grasp[robot.joint_index("thumb_cmc")] = np.radians(60)
    T_grasp = robot.frame_pose(q_grasp, "middle_mcp")
    palm_radius = 0.0098  # the palm capsules' radius in the export (mass-derived, mjcf module)
    # Glass centre in the middle MCP frame (x along the palm to the finger, y toward flexion,
    # z the flexion axis, up): against the palm, just short of the knuckle, between the fingers.
    centre = T_grasp[:3, :3] @ np.array([-0.012, radius + palm_radius + 0.002, 0.009]) + T_grasp[:3, 3]
    half_height = 0.06  # a 12 cm glass: the table stays clear of the horizontal forearm
    table_top = centre[2] - half_height
    objects = [
        SceneObject("table", "box", (0.15, 0.3, 0.02), pos=(centre[0], centre[1] + move[1] / 2, table_top - 0.02),
                    rgba=(0.55, 0.4, 0.3, 1)),
        SceneObject("glass", "cylinder", (radius, half_height), pos=tuple(centre), mass=mass, friction=friction),
    ]
    model = build_mujoco_model(robot, objects, None, GRASP_SETTINGS)
    plant = MujocoPlant(robot, model)

    # Postures place the palm (the wrist-deviation frame, moved by the six arm joints only);
    # the MCP frames turn with their own joints, which the inverse kinematics would use.
    T_palm = robot.frame_pose(q_grasp, "wrist_deviation")

    def posture(shift, q_fingers):
        result = robot.inverse_kinematics("wrist_deviation", _pose_shifted(T_palm, shift), q0=q_grasp)
        if not result.success:
            raise ValueError(f"move: the posture shifted by {np.round(shift, 3).tolist()} m is out of reach")
        q = result.q.copy()
        q[fingers] = q_fingers
        return q

    open_f = q_grasp[fingers]
    wrapped_f = open_f.copy()
    wrapped_f[:6] = 1.2  # middle and index close first: seed 002 Table 3.3 set-points
    closed_f = wrapped_f.copy()
    closed_f[7:] = 0.6  # then the thumb's MCP and IP, which touch the glass from about 0.3 rad;
    # the release reverses the order: thumb first, then the fingers.
    move = np.asarray(move, float)
    up = np.array([0.0, 0.0, lift])
    standoff = T_grasp[:3, :3] @ np.array([0.0, -0.06, 0.0])
    at = np.zeros(3)
    # The glass is lowered to 3 mm above the table and released there: pressing a glass
    # held by the stiff computed-torque fingers into the table wedges it and squirts it out.
    down = move + [0.0, 0.0, 0.003]
    postures = [
        posture(standoff, open_f), posture(at, open_f), posture(at, wrapped_f), posture(at, closed_f),
        posture(up, closed_f), posture(up + move / 2, closed_f), posture(up + move, closed_f),
        posture(down, closed_f), posture(down, wrapped_f), posture(down, open_f), posture(down + standoff, open_f),
    ]
    short = 0.6 if quick else 1.0
    # The carry stops half-way: joint-space quintics between distant postures would let the
    # hand sag by centimetres in between.
    t = np.cumsum([0.0, short, 1.0, 0.5, 1.0, 0.8, 0.8, 1.0, 0.4, 0.6, short])
    names = ["approach", "grip", "grip", "lift", "carry", "carry", "place", "release", "release", "withdraw"]
    phases = [(name, float(t[k]), float(t[k + 1])) for k, name in enumerate(names)]
    tau_max = np.r_[np.full(6, 50.0), np.tile([0.3, 0.15, 0.08], 3)]
    controller = setup.controller("ctc", robot, robot.copy(), tau_max=tau_max)
    plant.set_state(postures[0])
    return Scene(name="arm15_glass", robot=robot, plant=plant, controller=controller,
                 reference=piecewise_rest(t, postures), mount_reference=None, phases=phases, target="glass",
                 control_period=GRASP_SETTINGS.timestep,
                 camera=dict(lookat=centre + move / 2, distance=0.9, azimuth=-150, elevation=-25),
                 hand_body="wrist_deviation", tracked=(list(range(6)), tuple(names)), quick=quick)


# -- metrics --------------------------------------------------------------------------


@dataclass(frozen=True)
class GraspMetrics:
    """What a grasp scene achieved.

    Attributes
    ----------
    lift : float
        Height of the object's centre above its start when the put-down begins [m].
    slip : float
        Largest displacement of the object relative to the hand from the start of
        the lift to the start of the put-down [m].
    tilt : float
        Angle between the object's axis and the vertical at the end [rad].
    final_height : float
        The object's centre above its start at the end (≈ 0 when put down) [m].
    travel : float
        Horizontal distance from the start to the final position [m].
    grip_force : float
        Sum of the fingertip touch sensors, mean while held [N].
    tracking_error : float
        Largest |q_ref − q| of the scene's tracked joints in its tracked phases [rad].
    """

    lift: float
    slip: float
    tilt: float
    final_height: float
    travel: float
    grip_force: float
    tracking_error: float


def _in_frame(poses: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (m, 3) in the frames given by poses (m, 7) (position, quaternion w x y z)."""
    out = np.empty_like(points)
    R = np.empty(9)
    for k in range(len(points)):
        mujoco.mju_quat2Mat(R, poses[k, 3:])
        out[k] = R.reshape(3, 3).T @ (points[k] - poses[k, :3])
    return out


def _phase_start(scene: Scene, name: str) -> float:
    return next(start for phase, start, _ in scene.phases if phase == name)


def grasp_metrics(scene: Scene, record: Record) -> GraspMetrics:
    """Lift, slip, tilt and placement of the scene's object from a record of :meth:`Scene.run`.

    Parameters
    ----------
    scene : Scene
    record : Record

    Returns
    -------
    GraspMetrics
    """
    obj = record.bodies[scene.target]
    start = obj[0, :3]
    held = (record.t >= _phase_start(scene, "lift")) & (record.t <= _phase_start(scene, "place"))
    rel = _in_frame(record.bodies[scene.hand_body][held], obj[held, :3])
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, obj[-1, 3:])
    joints, phases = scene.tracked
    in_phase = np.array([scene.phase_at(t) in phases for t in record.t])
    error = np.abs(record.q_ref - record.q)[np.ix_(in_phase, joints)]
    return GraspMetrics(
        lift=float(obj[held, 2][-1] - start[2]),
        slip=float(np.max(np.linalg.norm(rel - rel[0], axis=1))),
        tilt=float(np.arccos(np.clip(R.reshape(3, 3)[2, 2], -1, 1))),
        final_height=float(obj[-1, 2] - start[2]),
        travel=float(np.linalg.norm(obj[-1, :2] - start[:2])),
        grip_force=float(np.mean(record.touch[held].sum(axis=1))),
        tracking_error=float(error.max()) if error.size else float("nan"),
    )


SCENES: dict[str, Callable[..., Scene]] = {"hand9_grasp": hand9_grasp, "arm15_glass": arm15_glass}


def make_scene(name: str, quick: bool = False) -> Scene:
    """Build a scene by name; ValueError naming the known scenes."""
    if name not in SCENES:
        raise ValueError(f"unknown scene {name!r}; scenes are {sorted(SCENES)}")
    return SCENES[name](quick=quick)
