"""The project's PR2 model in Drake, checked against IKFast's analytic kinematics of the real PR2."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("pydrake")
from pr2_ikfast.ikRight import get_fk, get_ik  # noqa: E402

from fsa_evolve.drake.pr2 import (BASE_LINK_HEIGHT, MODEL_PATH, Pr2Kinematics,  # noqa: E402
                                  RotationMatrix, TableSpec)

REFERENCE_LIMITS = {  # the published limits of the PR2's right arm (its URDF)
    "torso_lift_joint": (0.0, 0.31), "r_shoulder_pan_joint": (-2.2854, 0.7146),
    "r_shoulder_lift_joint": (-0.5236, 1.3963), "r_upper_arm_roll_joint": (-3.9, 0.8),
    "r_elbow_flex_joint": (-2.3213, 0.0), "r_wrist_flex_joint": (-2.094, 0.0),
}


@pytest.fixture(scope="module")
def arm() -> Pr2Kinematics:
    return Pr2Kinematics()


def test_the_model_needs_no_download_and_drake_runs_offline() -> None:
    assert os.environ["DRAKE_ALLOW_NETWORK"] == "none"
    assert "package://" not in MODEL_PATH.read_text()
    code = ("from fsa_evolve.drake.pr2 import Pr2Kinematics, make_parser\n"
            "from pydrake.multibody.plant import MultibodyPlant\n"
            "p = make_parser(MultibodyPlant(0.0))\n"
            "try:\n    p.AddModelsFromUrl('package://drake_models/ycb/003_cracker_box.sdf')\n"
            "except Exception as e:\n    print('refused:', type(e).__name__)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "DRAKE_ALLOW_NETWORK": "none"})
    assert done.stdout.strip() == "refused: RuntimeError", done.stderr


def test_joint_limits_are_the_published_ones(arm) -> None:
    for name, (lo, hi) in REFERENCE_LIMITS.items():
        joint = arm.plant.GetJointByName(name)
        assert joint.position_lower_limits()[0] == pytest.approx(lo)
        assert joint.position_upper_limits()[0] == pytest.approx(hi)


def test_forward_kinematics_matches_ikfast_to_rounding(arm) -> None:
    """The README's figure: the tool frames agree within 1e-15 m over 200 random joint vectors."""
    rng = np.random.default_rng(0)
    for _ in range(200):
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1])
        X = arm.fk(q)
        p, R = get_fk(list(q))
        assert np.linalg.norm(X.translation() - np.array(p)) < 1e-15
        assert np.abs(X.rotation().matrix() - np.array(R)).max() < 1e-15


def _ikfast_reachable(R: np.ndarray, p_L: np.ndarray, torso: float, limits: np.ndarray) -> bool:
    """Any IKFast solution within the joint limits, the free upper-arm roll sampled finely."""
    checked = [1, 2, 3, 4, 6]  # the joints with limits (forearm and wrist roll are continuous)
    for roll in np.linspace(limits[3, 0], limits[3, 1], 120):
        for solution in get_ik(R.tolist(), list(p_L), [torso, roll]) or []:
            q = np.array(solution)
            if np.all(q[checked] >= limits[checked, 0] - 1e-9) and np.all(q[checked] <= limits[checked, 1] + 1e-9):
                return True
    return False


def test_drake_and_ikfast_agree_on_which_targets_are_reachable(arm) -> None:
    rng = np.random.default_rng(1)
    torso = 0.1
    agree = 0
    for i in range(200):
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1])
        q[0] = torso
        X = arm.fk(q)
        R = X.rotation().matrix()
        p_L = X.translation() + (rng.uniform(-0.25, 0.25, 3) if i % 2 else 0.0)  # half pushed off
        oracle = _ikfast_reachable(R, p_L, torso, arm.limits)
        found = arm.ik(p_L + [0, 0, BASE_LINK_HEIGHT], R_BT=RotationMatrix(R), angle_tolerance=1e-3,
                       torso=torso, position_tolerance=1e-3, seeds=arm.random_seeds(8, rng=rng),
                       check_collisions=False)
        agree += oracle == found.reachable
        if found.reachable:  # whatever Drake finds must be a real solution by IKFast's own FK
            p, R_fk = get_fk(list(found.q))
            assert np.linalg.norm(np.array(p) - p_L) < 2e-3
            assert np.abs(np.array(R_fk) - R).max() < 5e-3
    assert agree == 199, f"Drake and IKFast agree on {agree} of 200 targets, the README says 199"


def test_a_top_grasp_over_the_table_is_reachable_and_far_away_is_not() -> None:
    arm = Pr2Kinematics(TableSpec())
    near = arm.ik([0.6, -0.2, 0.80], x_axis_B=[0, 0, -1])
    assert near.reachable
    assert np.linalg.norm(arm.fk(near.q, frame="base_footprint").translation() - [0.6, -0.2, 0.80]) < 0.0035
    assert not arm.ik([1.3, -0.2, 0.80], x_axis_B=[0, 0, -1]).reachable


def test_a_pose_through_the_table_is_refused_for_collision() -> None:
    arm = Pr2Kinematics(TableSpec())
    below_the_top = [0.6, -0.2, 0.70]  # 5 cm into the table
    assert not arm.ik(below_the_top, x_axis_B=[0, 0, -1]).reachable
    assert arm.ik(below_the_top, x_axis_B=[0, 0, -1], check_collisions=False).reachable
