"""Pushing physics: the PR2's gripper, driven along an IK path by joint PD control, pushes a
box across the table in a discrete SAP contact simulation.

The arm is gravity-compensated (its gravity is off, as on the real PR2's controllers); the
box and the table feel gravity and friction. The outcome comes from the box's final pose:
moved at least ``min_move`` along the push, not tipped, still on the table.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from fsa_evolve.drake.pr2 import (FINGERS, Pr2Kinematics, RigidTransform, TableSpec, add_pr2, add_table,
                                  filter_self_collisions)
from fsa_evolve.drake.reachability import ObjectSpec, kinematics, tool_target

from pydrake.geometry import Box  # noqa: E402
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig  # noqa: E402
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains, SpatialInertia, UnitInertia  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import TrajectorySource  # noqa: E402
from pydrake.trajectories import PiecewisePolynomial  # noqa: E402

GAINS = {"torso_lift_joint": (20000.0, 2000.0), "r_shoulder_pan_joint": (2000.0, 150.0),
         "r_shoulder_lift_joint": (2000.0, 150.0), "r_upper_arm_roll_joint": (800.0, 60.0),
         "r_elbow_flex_joint": (800.0, 60.0), "r_forearm_roll_joint": (300.0, 20.0),
         "r_wrist_flex_joint": (300.0, 20.0), "r_wrist_roll_joint": (100.0, 8.0),
         "r_gripper_l_finger_joint": (500.0, 20.0), "r_gripper_r_finger_joint": (500.0, 20.0)}
TIPPED = np.radians(30.0)  # the box's up axis further than this from vertical
MAX_JOINT_STEP = 0.5  # radians between consecutive waypoints; more means another IK branch


@dataclass(frozen=True)
class BoxObject(ObjectSpec):
    mass: float = 0.3
    friction: float = 0.5


@dataclass(frozen=True)
class PushResult:
    outcome: str  # succeeded | failed | unreachable
    reason: str
    moved: float = 0.0  # metres along the push direction
    lateral: float = 0.0
    tilt: float = 0.0  # radians of the box's up axis from vertical
    on_table: bool = True
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0


def push_path(kin: Pr2Kinematics, x: float, y: float, distance: float, table: TableSpec,
              obj: ObjectSpec, waypoints: int = 8) -> list[np.ndarray] | None:
    """Joint waypoints from 5 cm behind the box to ``distance`` past first contact.

    Each waypoint's IK starts from the previous solution, then restarts. The local solver
    sometimes misses a pose between two it solves; such an isolated waypoint is dropped
    (the PD tracking interpolates across it), but the first and last must be solved and no
    two in a row may be missing.
    """
    p_contact, axis = tool_target("push", x, y, table, obj)
    start = np.array(p_contact) - [0.04, 0.0, 0.0]
    end = np.array(p_contact) + [distance + 0.01, 0.0, 0.0]
    rng = np.random.default_rng(0)
    path: list[np.ndarray] = []
    missed = 0
    previous = None
    for k, s in enumerate(np.linspace(0.0, 1.0, waypoints)):
        result = kin.ik(start + s * (end - start), x_axis_B=axis, angle_tolerance=0.2, initial_guess=previous,
                        stay_near=previous, seeds=kin.random_seeds(4, rng=rng))
        jump = 0.0 if previous is None or not result.reachable else float(np.abs(result.q - previous).max())
        if not result.reachable or jump > MAX_JOINT_STEP:
            missed += 1
            if k in (0, waypoints - 1) or missed > 1:
                return None
            continue
        missed = 0
        path.append(result.q)
        previous = result.q
    return path


def simulate_push(
    x: float,
    y: float,
    *,
    distance: float = 0.10,
    min_move: float = 0.05,
    table: TableSpec = TableSpec(),
    obj: BoxObject = BoxObject(),
    time_step: float = 0.002,
    speed: float = 0.10,
) -> PushResult:
    """Push the box standing at (x, y) in the base frame forward by ``distance``."""
    started = time.perf_counter()
    kin = kinematics(table)
    path = push_path(kin, x, y, distance, table, ObjectSpec(obj.depth, obj.width, obj.height))
    if path is None:
        return PushResult("unreachable", "no collision-free IK path for the push",
                          wall_seconds=time.perf_counter() - started)

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=time_step, discrete_contact_approximation="sap"), builder)
    model = add_pr2(plant, X_WB=RigidTransform())
    add_table(plant, table)
    box = plant.AddRigidBody("box", plant.AddModelInstance("box"), SpatialInertia(
        obj.mass, np.zeros(3), UnitInertia.SolidBox(obj.depth, obj.width, obj.height)))
    shape = Box(obj.depth, obj.width, obj.height)
    plant.RegisterCollisionGeometry(box, RigidTransform(), shape, "box", CoulombFriction(obj.friction, obj.friction))
    plant.RegisterVisualGeometry(box, RigidTransform(), shape, "box", [0.2, 0.4, 0.8, 1.0])
    plant.set_gravity_enabled(model, False)
    for i in range(plant.num_actuators()):  # GetJointActuatorIndices(model) is empty before Finalize
        actuator = plant.get_mutable_joint_actuator(JointActuatorIndex(i))
        kp, kd = GAINS[actuator.joint().name()]
        actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))
    plant.Finalize()
    filter_self_collisions(plant, scene_graph, model)

    # Desired joint trajectory, in actuator order, including closed fingers.
    actuated = [plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices(model)]
    names = list(kin.joints)
    approach = 0.04 / speed
    duration = (distance + 0.05) / speed
    times = np.concatenate([[0.0], approach * 0.5 + np.linspace(0.0, duration, len(path))])
    knots = np.array([[q[names.index(n)] if n in names else 0.0 for n in actuated] for q in [path[0], *path]]).T
    trajectory = PiecewisePolynomial.FirstOrderHold(times, knots)
    desired = builder.AddSystem(TrajectorySource(trajectory, output_derivative_order=1))
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(model))
    diagram = builder.Build()

    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.get_actuation_input_port(model).FixValue(plant_context, np.zeros(len(actuated)))
    q0 = plant.GetPositions(plant_context)  # position_start() indexes the whole plant's vector
    for name, q in zip(names, path[0]):
        q0[plant.GetJointByName(name, model).position_start()] = q
    for name in FINGERS:
        q0[plant.GetJointByName(name, model).position_start()] = 0.0
    plant.SetPositions(plant_context, q0)
    z0 = table.height + obj.height / 2
    plant.SetFreeBodyPose(plant_context, box, RigidTransform([x, y, z0]))
    end_time = times[-1] + 0.5  # let the box settle
    simulator.AdvanceTo(end_time)

    X_WO = plant.EvalBodyPoseInWorld(plant_context, box)
    p = X_WO.translation()
    tilt = float(np.arccos(np.clip(X_WO.rotation().matrix()[2, 2], -1.0, 1.0)))
    on_table = bool(p[2] > table.height and table.near_x <= p[0] <= table.near_x + table.depth
                    and abs(p[1]) <= table.width / 2)
    moved, lateral = float(p[0] - x), float(p[1] - y)
    wall = time.perf_counter() - started
    common = dict(moved=moved, lateral=lateral, tilt=tilt, on_table=on_table, sim_seconds=end_time,
                  wall_seconds=wall)
    if not on_table:
        return PushResult("failed", "the box fell off the table", **common)
    if tilt > TIPPED:
        return PushResult("failed", f"the box tipped over ({np.degrees(tilt):.0f} degrees)", **common)
    if moved < min_move:
        return PushResult("failed", f"the box moved {moved * 100:.1f} cm, less than {min_move * 100:.0f} cm",
                          **common)
    return PushResult("succeeded", f"pushed {moved * 100:.1f} cm", **common)
