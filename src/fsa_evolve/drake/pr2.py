"""The project's PR2 in Drake: loading the model, a table scene, forward and inverse kinematics.

Only this subpackage imports pydrake. Frames follow Drake's monogram notation: ``X_WB`` is
the pose of frame B in frame W, ``p_BO`` the position of point O in frame B. Here B is the
robot's ``base_footprint`` and T the ``r_gripper_tool_frame`` (between the fingertips).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from fsa_evolve.paths import pr2_model

os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

from pydrake.geometry import Box, CollisionFilterDeclaration, SceneGraph  # noqa: E402
from pydrake.math import RigidTransform, RotationMatrix  # noqa: E402
from pydrake.multibody.inverse_kinematics import InverseKinematics  # noqa: E402
from pydrake.multibody.parsing import Parser  # noqa: E402
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction, MultibodyPlant  # noqa: E402
from pydrake.multibody.tree import ModelInstanceIndex, PlanarJoint  # noqa: E402
from pydrake.solvers import Solve  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402

MODEL_PATH = pr2_model()
TORSO = "torso_lift_joint"
ARM = ("r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint", "r_elbow_flex_joint",
       "r_forearm_roll_joint", "r_wrist_flex_joint", "r_wrist_roll_joint")
FINGERS = ("r_gripper_l_finger_joint", "r_gripper_r_finger_joint")
TOOL = "r_gripper_tool_frame"
BASE_LINK_HEIGHT = 0.051  # base_footprint -> base_link
CLEARANCE = 0.005  # metres between any two bodies that may collide, in an IK solution
# Neighbouring links whose primitive shapes touch in normal poses: not collisions.
_FILTER_GROUPS = (
    ("torso_lift_link", "r_shoulder_pan_link", "r_shoulder_lift_link", "r_upper_arm_link"),
    ("r_upper_arm_link", "r_elbow_flex_link", "r_forearm_link"),
    ("r_forearm_link", "r_wrist_flex_link", "r_gripper_palm_link", "r_gripper_l_finger_link",
     "r_gripper_r_finger_link"),
    ("base_link", "torso_lift_link"),
)


@dataclass(frozen=True)
class TableSpec:
    """A table in front of the robot: its near edge at ``near_x`` in the base frame, its middle
    ``centre_y`` to the base's left."""

    height: float = 0.75
    near_x: float = 0.40
    depth: float = 1.2
    width: float = 2.4
    thickness: float = 0.05
    centre_y: float = 0.0

    def X_BT(self) -> RigidTransform:  # centre of the table top's box, in the base frame
        return RigidTransform([self.near_x + self.depth / 2, self.centre_y, self.height - self.thickness / 2])


def _offline_cache() -> Path:
    """A private Drake download cache whose ``drake_models`` is an empty local package.

    drake 1.51.1's default PackageMap registers ``drake_models`` as a remote package, and
    under DRAKE_ALLOW_NETWORK=none that registration throws unless the archive is already
    cached, so no Parser could be made offline at all. This stand-in satisfies the cache
    check without any network; a ``package://drake_models/...`` reference then fails at
    once with "file not found". It lives in the temp dir, never in the user's own cache.
    """
    import pydrake

    meta = json.loads((Path(pydrake.__file__).parent / "share" / "drake" / "multibody" / "parsing"
                       / "drake_models.json").read_text())
    root = Path(tempfile.gettempdir()) / f"fsa_evolve-drake-cache-{os.getuid()}"
    package = root / "drake" / "package_map" / (
        meta["sha256"] + "-" + hashlib.sha256(meta["strip_prefix"].encode()).hexdigest())
    if not (package / "package.xml").exists():
        package.mkdir(parents=True, exist_ok=True)
        (package / "package.xml").write_text(
            '<?xml version="1.0"?><package format="2"><name>drake_models</name><version>0.0.0</version>'
            "<description>empty offline stand-in (fsa_evolve)</description>"
            '<maintainer email="none@invalid">none</maintainer><license>none</license></package>\n')
    return root


def make_parser(plant: MultibodyPlant, scope: str | None = None) -> Parser:
    """A Parser that works with networking denied (see ``_offline_cache``)."""
    if "package_map" in os.environ.get("DRAKE_ALLOW_NETWORK", "package_map").split(":"):
        return Parser(plant, scope) if scope else Parser(plant)
    old = os.environ.get("XDG_CACHE_HOME")
    os.environ["XDG_CACHE_HOME"] = str(_offline_cache())
    try:
        return Parser(plant, scope) if scope else Parser(plant)
    finally:
        if old is None:
            del os.environ["XDG_CACHE_HOME"]
        else:
            os.environ["XDG_CACHE_HOME"] = old


def add_pr2(plant: MultibodyPlant, *, X_WB: RigidTransform | None = None) -> ModelInstanceIndex:
    """Add the PR2; on a planar base joint ``base_planar`` (x, y, theta), or welded at ``X_WB``."""
    (model,) = make_parser(plant).AddModels(str(MODEL_PATH))
    footprint = plant.GetFrameByName("base_footprint", model)
    if X_WB is None:
        plant.AddJoint(PlanarJoint("base_planar", plant.world_frame(), footprint, damping=[0.0, 0.0, 0.0]))
    else:
        plant.WeldFrames(plant.world_frame(), footprint, X_WB)
    return model


def filter_self_collisions(plant: MultibodyPlant, scene_graph: SceneGraph, model: ModelInstanceIndex) -> None:
    manager = scene_graph.collision_filter_manager()
    for group in _FILTER_GROUPS:
        bodies = [plant.GetBodyByName(name, model) for name in group]
        geometries = plant.CollectRegisteredGeometries(bodies)
        manager.Apply(CollisionFilterDeclaration().ExcludeWithin(geometries))


def ignore_torso_at_table(plant: MultibodyPlant, scene_graph: SceneGraph, model: ModelInstanceIndex) -> None:
    """For IK: no clearance between the torso column and the table (the world's geometry).

    The column stands on the base, so its distance from the table is the base's doing, never
    the arm's: the base motion stops it at first contact (``BaseMotion``), 0 to 2 cm from the
    edge, and with IK's 5 mm clearance applied to it no pose at all was reachable from there
    (the column is 0 mm from the table with its edge 5 cm ahead of the base). Only IK models
    do this; the base motion still checks the column against the table.
    """
    torso = plant.CollectRegisteredGeometries([plant.GetBodyByName("torso_lift_link", model)])
    table = plant.CollectRegisteredGeometries([plant.world_body()])
    scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeBetween(torso, table))


def add_table(plant: MultibodyPlant, table: TableSpec, X_WB: RigidTransform | None = None) -> None:
    X_WB = X_WB or RigidTransform()
    X_WT = X_WB @ table.X_BT()
    shape = Box(table.depth, table.width, table.thickness)
    friction = CoulombFriction(0.5, 0.4)
    plant.RegisterCollisionGeometry(plant.world_body(), X_WT, shape, "table", friction)
    plant.RegisterVisualGeometry(plant.world_body(), X_WT, shape, "table", [0.55, 0.4, 0.25, 1.0])


def joint_limits(plant: MultibodyPlant, names: Sequence[str]) -> np.ndarray:
    """(n, 2) lower and upper position limits; continuous joints get (-pi, pi)."""
    rows = []
    for name in names:
        joint = plant.GetJointByName(name)
        lo, hi = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
        rows.append((max(lo, -np.pi), min(hi, np.pi)))
    return np.array(rows)


@dataclass(frozen=True)
class IkResult:
    reachable: bool
    q: np.ndarray | None  # torso then the 7 arm joints, when reachable
    reason: str = ""


class Pr2Kinematics:
    """The PR2 with its base at the origin, a table, and IK queries for the tool frame.

    Queries are in the base frame B (``base_footprint``), so a map built here is relative
    to the robot. ``reachable`` means: an IK solution within joint limits that puts the
    tool within 2 mm of the target on each axis (and its orientation within the mode's tolerance) and
    collides neither with the table nor with the robot itself.
    """

    def __init__(self, table: TableSpec | None = None) -> None:
        self.table = table
        builder = DiagramBuilder()
        self.plant, self.scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        self.model = add_pr2(self.plant, X_WB=RigidTransform())
        if table is not None:
            add_table(self.plant, table)
        self.plant.Finalize()
        filter_self_collisions(self.plant, self.scene_graph, self.model)
        if table is not None:
            ignore_torso_at_table(self.plant, self.scene_graph, self.model)
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = self.plant.GetMyContextFromRoot(self.context)
        self.sg_context = self.scene_graph.GetMyContextFromRoot(self.context)
        plant = self.plant
        self.tool = plant.GetFrameByName(TOOL, self.model)
        self.base_link = plant.GetFrameByName("base_link", self.model)
        self.joints = (TORSO, *ARM)
        self.q_index = [plant.GetJointByName(name).position_start() for name in self.joints]
        self.limits = joint_limits(plant, self.joints)
        self.q_nominal = plant.GetPositions(self.plant_context).copy()
        # A comfortable pose in front of the robot: elbow bent, wrist level.
        for name, value in zip(self.joints, (0.2, -0.5, 0.3, -1.5, -1.6, 0.0, -0.6, 0.0)):
            self.q_nominal[plant.GetJointByName(name).position_start()] = value

    def set_joints(self, q: Sequence[float]) -> None:
        positions = self.plant.GetPositions(self.plant_context).copy()
        positions[self.q_index] = q
        self.plant.SetPositions(self.plant_context, positions)

    def fk(self, q: Sequence[float], *, frame: str = "base_link") -> RigidTransform:
        """Pose of the tool frame in ``base_link`` (IKFast's base) or ``base_footprint``."""
        self.set_joints(q)
        base = self.base_link if frame == "base_link" else self.plant.world_frame()
        return self.plant.CalcRelativeTransform(self.plant_context, base, self.tool)

    def in_collision(self, q: Sequence[float]) -> bool:
        self.set_joints(q)
        query = self.scene_graph.get_query_output_port().Eval(self.sg_context)
        return query.HasCollisions()

    def ik(
        self,
        p_BT: Sequence[float],
        *,
        x_axis_B: Sequence[float] | None = None,
        R_BT: RotationMatrix | None = None,
        angle_tolerance: float = 0.25,
        torso: float | None = None,
        seeds: Sequence[np.ndarray] = (),
        position_tolerance: float = 0.002,
        check_collisions: bool = True,
        avoid_collisions: bool = True,
        initial_guess: np.ndarray | None = None,
        stay_near: np.ndarray | None = None,
        max_step: float | None = None,
        clearance: float = CLEARANCE,
    ) -> IkResult:
        """Joints that put the tool at ``p_BT``, its x axis (the approach) along ``x_axis_B``
        within ``angle_tolerance``, or its whole orientation at ``R_BT``. With ``stay_near``
        and ``max_step``, no joint may move further than ``max_step`` from ``stay_near``.
        ``clearance``: metres kept between any two bodies that may collide."""
        plant = self.plant
        ik = InverseKinematics(plant, self.plant_context, with_joint_limits=True)
        q = ik.q()
        prog = ik.get_mutable_prog()
        fixed = np.ones(plant.num_positions(), dtype=bool)
        fixed[self.q_index] = False
        if torso is not None:
            fixed[self.q_index[0]] = True
        nominal = self.q_nominal.copy()
        if torso is not None:
            nominal[self.q_index[0]] = torso
        for i in np.flatnonzero(fixed):
            prog.AddBoundingBoxConstraint(nominal[i], nominal[i], q[i])
        if stay_near is not None and max_step is not None:
            near = np.asarray(stay_near, dtype=float)
            lower = np.maximum(self.limits[:, 0], near - max_step)
            upper = np.minimum(self.limits[:, 1], near + max_step)
            prog.AddBoundingBoxConstraint(lower, upper, q[self.q_index])
        tol = np.full(3, position_tolerance)
        p = np.asarray(p_BT, dtype=float)
        ik.AddPositionConstraint(self.tool, np.zeros(3), plant.world_frame(), p - tol, p + tol)
        if R_BT is not None:
            ik.AddOrientationConstraint(plant.world_frame(), R_BT, self.tool, RotationMatrix(), angle_tolerance)
        elif x_axis_B is not None:
            ik.AddAngleBetweenVectorsConstraint(plant.world_frame(), np.asarray(x_axis_B, dtype=float),
                                                self.tool, np.array([1.0, 0.0, 0.0]), 0.0, angle_tolerance)
        # Prefer joints near the nominal pose, or near ``stay_near`` (the previous waypoint of a
        # path, so that consecutive waypoints stay on one IK branch).
        reference = nominal[self.q_index] if stay_near is None else np.asarray(stay_near)
        prog.AddQuadraticErrorCost((1.0 if stay_near is not None else 0.01) * np.eye(len(self.q_index)),
                                   reference, q[self.q_index])
        if check_collisions and avoid_collisions:
            # Search among collision-free poses, not only filter afterwards: otherwise the answer
            # depends on which local solution the restarts happen to land on.
            ik.AddMinimumDistanceLowerBoundConstraint(clearance, clearance + 0.045)
        reason = "no IK solution"
        guesses = [nominal, *seeds]
        if initial_guess is not None:  # e.g. the previous waypoint of a path, for continuity
            start = nominal.copy()
            start[self.q_index] = initial_guess
            guesses.insert(0, start)
        for guess in guesses:
            result = Solve(prog, guess)
            if not result.is_success():
                continue
            solution = result.GetSolution(q)[self.q_index]
            if check_collisions and self.in_collision(solution):
                reason = "every solution found collides"
                continue
            return IkResult(True, solution)
        return IkResult(False, None, reason)

    def random_seeds(self, n: int, *, rng: np.random.Generator) -> list[np.ndarray]:
        seeds = []
        for _ in range(n):
            guess = self.q_nominal.copy()
            guess[self.q_index] = rng.uniform(self.limits[:, 0], self.limits[:, 1])
            seeds.append(guess)
        return seeds


__all__ = ["Pr2Kinematics", "TableSpec", "IkResult", "add_pr2", "add_table", "filter_self_collisions",
           "ignore_torso_at_table",
           "ARM", "TORSO", "FINGERS", "TOOL", "MODEL_PATH", "BASE_LINK_HEIGHT", "RigidTransform",
           "RotationMatrix"]
