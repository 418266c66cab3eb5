"""Force-control scenarios on hand9 (seed 000 §2.2.3 and §3.2): the runs behind ``limbsim grasp`` and the report.

Each ``run_*`` function builds a scene (fixed surfaces at the fingertips or a
fixed object), a controller, simulates it with the contact model as the plant's
external forces, and returns a :class:`ForceRun` with the logs:

- :func:`run_explicit` — explicit proportional force control, constant 1 N,
  force from a simulated sensor (§3.2.1, Fig. 3.3);
- :func:`run_estimated` — force control without position control from the
  estimated force, polynomial set-points, Table 2.3 gains (§3.2.2, Figs 3.4–3.8);
- :func:`run_hybrid` — position until 1 s, then force, Table 2.4 gains (§3.2.3, Figs 3.9–3.12);
- :func:`run_supervised` — the supervised approach–grip–release sequence (§3.2.4, Figs 3.13–3.16).

Control rates. hand9's distal phalanges weigh 1.5–2.7 g (rotor inertia
~1e-11 kg·m²), so the contact modes are near 1 kHz: a 1 kHz sampled force loop
with the thesis's active damping is unstable. The force runs use 2–10 kHz
(stated in each run's ``meta``); the thesis's Simulink loops were continuous.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..control.computed_torque import ComputedTorque
from ..control.force import ExplicitForceControl, HybridForcePosition, force_profile, selection_switch
from ..control.grips import grip_setpoint
from ..control.presets import position_setup
from ..control.supervisor import GraspPlan, GraspSupervisor
from ..control.trajectory import hold, rest_to_rest
from ..sim import SimulationDiverged, simulate
from .model import ContactModel
from .points import finger_points, fingertip
from .surfaces import Box, Cylinder, Plane, Sphere

__all__ = ["FINGERS", "TABLE_2_3", "TABLE_2_4", "ForceRun", "pressing_directions", "run_explicit",
           "run_estimated", "run_hybrid", "run_supervised", "grasp_object", "OBJECTS"]

FINGERS = ("middle", "index", "thumb")

#: Seed 000 Table 2.3 (force control without position control): KFp, KFi per axis x, y, z.
TABLE_2_3 = {
    "middle": {"kfp": (0.0, 200.0, 100.0), "kfi": (10.0, 10.0, 10.0)},
    "index": {"kfp": (0.0, 200.0, 100.0), "kfi": (10.0, 10.0, 10.0)},
    "thumb": {"kfp": (9e4, 2e4, 1e5), "kfi": (200.0, 200.0, 200.0)},
}

#: Seed 000 Table 2.4 (force/position control). The printed index row "Kv_7 2000" in place of
#: KFv_7 is read as KFv_7 = 100, the middle finger's value (docs/errata.md).
TABLE_2_4 = {
    "middle": {"kp": (1.6e6, 1.2e6, 1.2e6), "kv": (2e3, 2e3, 2e3), "kfp": (0.0, 200.0, 100.0), "kfi": (0.0, 0.0, 0.0)},
    "index": {"kp": (1.6e6, 1.2e6, 1.2e6), "kv": (2e3, 2e3, 2e3), "kfp": (0.0, 200.0, 100.0), "kfi": (0.0, 0.0, 0.0)},
    "thumb": {"kp": (4.8e5, 4.2e5, 4.2e5), "kv": (600.0, 600.0, 600.0), "kfp": (9e4, 2e4, 1e5),
              "kfi": (200.0, 200.0, 200.0)},
}

#: Objects of ``limbsim grasp --object``.
OBJECTS = ("cylinder", "sphere", "box", "wall")


@dataclass
class ForceRun:
    """The logs of one force-control run.

    Attributes
    ----------
    name : str
    result : SimulationResult
        Joint states, references and torques.
    t : (m,) ndarray
        Controller tick times [s].
    force_ref, force_estimate, force_true : (m, k, 3) ndarray
        Desired force, the force the controller believed (sensor or estimate)
        and the contact model's true force at each point [N].
    points : list of str
    diverged : str
        Empty, or the divergence message (the logs stop there).
    meta : dict
    supervisor : GraspSupervisor or None
    """

    name: str
    result: object
    t: np.ndarray
    force_ref: np.ndarray
    force_estimate: np.ndarray
    force_true: np.ndarray
    points: list
    diverged: str = ""
    meta: dict = field(default_factory=dict)
    supervisor: object = None


def pressing_directions(robot, q) -> dict[str, np.ndarray]:
    """Unit direction in which each fingertip moves when all its joints flex together; {finger: (3,)}."""
    out = {}
    for finger in FINGERS:
        tip = f"{finger}_tip"
        J = robot.point_jacobian(q, tip, (0, 0, 0))
        joints = [i for i, j in enumerate(robot.joint_names) if j.startswith(finger)]
        v = J[:, joints] @ np.ones(len(joints))
        out[finger] = v / np.linalg.norm(v)
    return out


def _walls_at_tips(robot, q, directions, fingers) -> list[Plane]:
    """A plane touching each fingertip, facing it (the thesis's rigid surface); one finger only."""
    return [Plane(point=robot.frame_pose(q, f"{f}_tip")[:3, 3], normal=-directions[f]) for f in fingers]


#: Radius of the fixed balls that stand for the object at each fingertip [m]: small enough that a
#: ball never reaches another finger (the middle and index tips are 21 mm apart), unlike a plane.
TIP_BALL_RADIUS = 0.008


def _balls_at_tips(robot, q, directions, fingers) -> list[Sphere]:
    """A fixed ball touching each fingertip, ahead of it along its pressing direction."""
    return [Sphere(center=robot.frame_pose(q, f"{f}_tip")[:3, 3] + TIP_BALL_RADIUS * directions[f],
                   radius=TIP_BALL_RADIUS) for f in fingers]


class _Recorder:
    """Wraps a controller to log, at each tick, the force set-point and the force the controller
    believed (``belief() -> (f_ref, f_believed)``, (k, 3) each) beside the contact model's true force."""

    def __init__(self, controller, contact, names, belief):
        self.controller, self.contact, self.names, self.belief = controller, contact, names, belief
        self.n, self.stateful, self.rows = controller.n, True, []

    def reset(self):
        self.controller.reset()
        self.rows = []

    def torque(self, t, q, qd, reference):
        tau = self.controller.torque(t, q, qd, reference)
        f_ref, believed = self.belief()
        self.rows.append((t, np.array(f_ref, float), np.array(believed, float),
                          self.contact.reading(q, qd, self.names).force))
        return tau


def _force_belief(fc: ExplicitForceControl):
    return lambda: (fc.last_reference, fc.last_measured)


def _per_joint(robot, gains: dict, key: str) -> np.ndarray:
    """A per-finger gain table as an (n,) vector in the robot's joint order."""
    order = {"middle": ("mcp", "pip", "dip"), "index": ("mcp", "pip", "dip"), "thumb": ("cmc", "mcp", "ip")}
    values = []
    for joint in robot.joint_names:
        finger, name = joint.split("_", 1)
        values.append(gains[finger][key][order[finger].index(name)])
    return np.array(values, float)


def _finish(name, run_sim, recorder, meta) -> ForceRun:
    diverged = ""
    try:
        with np.errstate(over="ignore", invalid="ignore"):   # a diverging run overflows before it is caught
            result = run_sim()
    except SimulationDiverged as exc:
        result, diverged = exc.result, str(exc)
    rows = recorder.rows[:len(result.t)]
    t = np.array([r[0] for r in rows])
    stack = lambda i: np.array([r[i] for r in rows])
    return ForceRun(name, result, t, stack(1), stack(2), stack(3), list(recorder.names), diverged, meta)


def run_explicit(robot, duration: float = 0.5, force: float = 1.0, kfp: float = 1.0, kv: float = 1.0,
                 control_rate: float = 10000.0, progress=None) -> ForceRun:
    """Explicit P force control of the index tip against a plane, constant `force` [N] (§3.2.1, Fig. 3.3).

    The index finger starts at (30°, 40°, 20°) touching a plane that faces its
    pressing direction; f_r = `force` into the plane; the sensor is the contact
    model. Gains as in §2.2.3: K_v = 1, K_pf = [1, 1, 1].
    """
    q0 = np.zeros(robot.n)
    for j, deg in zip(("index_mcp", "index_pip", "index_dip"), (30.0, 40.0, 20.0)):
        q0[robot.joint_index(j)] = np.radians(deg)
    direction = pressing_directions(robot, q0)["index"]
    contact = ContactModel(robot, [fingertip(robot, "index")], _walls_at_tips(robot, q0, {"index": direction}, ["index"]))
    names = ["index_tip"]
    ctrl = ExplicitForceControl(robot.copy(), [("index_tip", (0, 0, 0))], [force * direction], law="P", kfp=kfp,
                                kv=kv, sensor=contact.sensor(names))
    rec = _Recorder(ctrl, contact, names, _force_belief(ctrl))
    meta = {"scheme": "explicit", "law": "P (eq 2.10)", "kfp": kfp, "kv": kv, "control_rate": control_rate,
            "direction": direction.tolist()}
    return _finish("explicit", lambda: simulate(robot, rec, hold(q0, duration), duration, control_rate=control_rate,
                                                step=1.0 / control_rate, external_forces=contact, progress=progress),
                   rec, meta)


def _force_targets(directions, magnitude: float) -> np.ndarray:
    return np.array([magnitude * directions[f] for f in FINGERS])


def _tip_ball_scene(robot):
    """Seed 000's grasp posture (Table 2.1) with a fixed ball touching each fingertip.

    Returns
    -------
    (q, directions, contact, names)
        The posture within the joint ranges, :func:`pressing_directions` there, the
        :class:`ContactModel` of the tips against the balls and the tip frame names.
    """
    q = np.clip(position_setup(robot).goal, robot.q_min, robot.q_max)
    directions = pressing_directions(robot, q)
    contact = ContactModel(robot, [fingertip(robot, f) for f in FINGERS], _balls_at_tips(robot, q, directions, FINGERS))
    return q, directions, contact, [f"{f}_tip" for f in FINGERS]


def _pi_force_control(model, names, profile, gains: dict, measurement: str, contact: ContactModel):
    """The PI force loop (eq 2.12) on every tip with one finger's gains per tip (Tables 2.3, 2.4).

    ``measurement="sensor"`` closes it on `contact`'s true force, ``"command"`` on the
    force estimated from the commanded torque.
    """
    return ExplicitForceControl(model, [(n, (0, 0, 0)) for n in names], profile, law="PI",
                                kfp=[gains[f]["kfp"] for f in FINGERS], kfi=[gains[f]["kfi"] for f in FINGERS],
                                measurement=measurement, sensor=contact.sensor(names) if measurement == "sensor" else None)


def run_estimated(robot, duration: float = 2.0, rise_time: float = 1.0, force: float = 1.0,
                  measurement: str = "command", gains: dict = TABLE_2_3, control_rate: float = 2000.0,
                  progress=None) -> ForceRun:
    """Force control without position control, Table 2.3 gains, polynomial set-points (§3.2.2).

    The hand holds seed 000's grasp posture (Table 2.1) with a fixed ball
    touching each fingertip; each tip's set-point rises along a quintic to `force` [N] along
    its pressing direction in `rise_time`, then holds. ``measurement="command"``
    is the thesis's loop (the force estimated from the commanded torque);
    ``"sensor"`` closes the same gains on the contact model's true force.
    """
    q0, directions, contact, names = _tip_ball_scene(robot)
    targets = _force_targets(directions, force)
    ctrl = _pi_force_control(robot.copy(), names, force_profile(targets, rise_time), gains, measurement, contact)
    rec = _Recorder(ctrl, contact, names, _force_belief(ctrl))
    meta = {"scheme": "estimated", "law": "PI (eq 2.12)", "measurement": measurement, "control_rate": control_rate,
            "targets": targets.tolist()}
    return _finish(f"estimated-{measurement}", lambda: simulate(
        robot, rec, hold(q0, duration), duration, control_rate=control_rate, step=min(1.0 / control_rate, 2.5e-4),
        external_forces=contact, progress=progress), rec, meta)


def run_hybrid(robot, duration: float = 2.0, switch_time: float = 1.0, rise_time: float = 0.5, force: float = 1.0,
               measurement: str = "command", gains: dict = TABLE_2_4, control_rate: float = 2000.0,
               cartesian: bool = False, progress=None) -> ForceRun:
    """Position control to the grasp posture until `switch_time`, then force control (§3.2.3, Table 2.4).

    Computed torque (Table 2.4's Kp, Kv) moves the open hand to the Table 2.1
    posture along a quintic ending at `switch_time`, where a fixed ball touches
    each tip; then the selection matrix blends every joint to force control in 20 ms
    (bumpless) and the force set-points rise along a quintic to `force` [N].
    """
    goal, directions, contact, names = _tip_ball_scene(robot)
    model = robot.copy()
    ctc = ComputedTorque(model, _per_joint(robot, gains, "kp"), _per_joint(robot, gains, "kv"))
    targets = _force_targets(directions, force)
    fc = _pi_force_control(model, names, force_profile(targets, rise_time, start=switch_time), gains, measurement,
                           contact)
    selection = selection_switch(robot.n, range(robot.n), switch_time, 0.02)
    hybrid = HybridForcePosition(ctc, fc, selection, cartesian=cartesian)
    rec = _Recorder(hybrid, contact, names, _force_belief(fc))
    trajectory = rest_to_rest(np.clip(robot.q_zero, robot.q_min, robot.q_max), goal, switch_time).then(
        hold(goal, duration - switch_time))
    meta = {"scheme": "hybrid", "law": "CTC then PI (eq 2.12)", "measurement": measurement, "cartesian": cartesian,
            "control_rate": control_rate, "switch_time": switch_time, "targets": targets.tolist()}
    return _finish(f"hybrid-{measurement}" + ("-cartesian" if cartesian else ""), lambda: simulate(
        robot, rec, trajectory, duration, control_rate=control_rate, step=min(1.0 / control_rate, 2.5e-4),
        external_forces=contact, progress=progress), rec, meta)


def grasp_object(robot, kind: str = "cylinder", grip: str = "tripod", size: float = 0.012, offset=(0.0, 0.0, 0.0)):
    """A fixed object at the point where the grip's fingertips meet (shifted by `offset` [m]).

    Parameters
    ----------
    kind : {"cylinder", "sphere", "box", "wall"}
        Cylinder along x (the flexion axes), sphere, cube, or a plane facing the fingertips.
    size : float
        Radius or half side [m].
    """
    if kind not in OBJECTS:
        raise ValueError(f"kind must be one of {OBJECTS}, got {kind!r}")
    q = grip_setpoint(grip, robot.joint_names)
    tips = [f"{f}_tip" for f in GraspPlan(grip=grip).fingers]
    center = np.mean([robot.frame_pose(q, t)[:3, 3] for t in tips], axis=0) + np.asarray(offset, float)
    if kind == "cylinder":
        return Cylinder(center=center, axis=(1.0, 0.0, 0.0), radius=size)
    if kind == "sphere":
        return Sphere(center=center, radius=size)
    if kind == "box":
        return Box(center=center, half_extents=(size, size, size))
    # A wall facing the index tip's approach: the plane through the grip centre, normal toward the open tip.
    normal = robot.frame_pose(robot.q_zero, "index_tip")[:3, 3] - center
    return Plane(point=center + size * normal / np.linalg.norm(normal), normal=normal)


def run_supervised(robot, plan: GraspPlan | None = None, obj=None, duration: float = 3.0,
                   control_rate: float = 2000.0, progress=None) -> ForceRun:
    """The supervised sequence approach → grasping → gripping → holding → releasing → withdrawing (§3.2.4).

    The plant's contact points are the midpoints of every phalanx and the
    fingertips (Appendix B); the supervisor reads the tips' forces.
    """
    plan = GraspPlan() if plan is None else plan
    obj = grasp_object(robot, "cylinder", plan.grip) if obj is None else obj
    points = [p for f in FINGERS for p in finger_points(robot, f)]
    contact = ContactModel(robot, points, [obj])
    names = [f"{f}_tip" for f in plan.fingers]
    sup = GraspSupervisor(robot.copy(), contact.sensor(names), plan)

    def belief():
        push = -sup._normal   # each finger pushes against its contact normal
        return sup.log.force_ref[-1][:, None] * push, sup.log.normal_force[-1][:, None] * push

    rec = _Recorder(sup, contact, names, belief)
    meta = {"scheme": "supervised", "grip": plan.grip, "force_target": plan.force, "control_rate": control_rate,
            "object": type(obj).__name__}
    run = _finish("supervised", lambda: simulate(robot, rec, hold(sup.q_start, duration), duration,
                                                 control_rate=control_rate, step=min(1.0 / control_rate, 2.5e-4),
                                                 external_forces=contact, progress=progress), rec, meta)
    run.supervisor = sup
    return run
