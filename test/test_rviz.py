"""RViz on the simulated PR2: ``sim_robot.launch rviz:=true`` under Xvfb draws the robot from
``/robot_description`` and robot_state_publisher's tf, and follows its arm as it moves; the
description is the model the simulation uses, capsules drawn as cylinders."""

from __future__ import annotations

import contextlib
import os
import struct
import subprocess
from pathlib import Path
from typing import Iterator

import numpy as np
import pytest

from fsa_evolve.browser import wait_for
from fsa_evolve.paths import pr2_model
from fsa_evolve.ros.description import robot_description
from fsa_evolve.ros.processes import roscore, stop_group

BACKGROUND = (48, 48, 48)  # rviz/fsa_evolve.rviz's background colour
ARM = ["r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint", "r_elbow_flex_joint",
       "r_forearm_roll_joint", "r_wrist_flex_joint", "r_wrist_roll_joint"]


def test_the_description_is_the_simulated_model_with_cylinders_for_capsules() -> None:
    model, description = pr2_model().read_text(), robot_description()
    assert "<capsule" in model and "<capsule" not in description
    assert description == model.replace("<capsule", "<cylinder")


@contextlib.contextmanager
def xvfb(folder: Path) -> Iterator[tuple[str, Path]]:
    """An X server of its own (a free display it picks), its screen kept in ``folder`` as an
    XWD file: (the DISPLAY, the file)."""
    folder.mkdir(parents=True, exist_ok=True)
    read, write = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1024x768x24", "-fbdir",
                               str(folder), "-nolisten", "tcp"], pass_fds=(write,), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    os.close(write)
    try:
        with os.fdopen(read) as said:
            number = said.readline().strip()  # written once the server is up; '' if it died
        assert number.isdigit(), "Xvfb did not start"
        yield f":{number}", folder / "Xvfb_screen0"
    finally:
        stop_group(server)


def screen(path: Path) -> np.ndarray:
    """The screen (height x width x RGB) from Xvfb's XWD frame buffer file."""
    data = path.read_bytes()
    header = struct.unpack(">25I", data[:100])
    size, width, height, order, bytes_per_line, colours = header[0], header[4], header[5], header[7], header[12], \
        header[19]
    pixels = np.frombuffer(data, np.uint8, bytes_per_line * height, size + 12 * colours)
    pixels = pixels.reshape(height, bytes_per_line)[:, :4 * width].reshape(height, width, 4)
    return pixels[..., 2::-1] if order == 0 else pixels[..., 1:]


def robot_pixels(image: np.ndarray) -> tuple[np.ndarray, float]:
    """Where the robot is drawn (RViz draws a link without a material red) in the 3-D view, and
    its share of a 120-pixel square at the view's centre, where the base's column projects (the
    view looks at the base, 0.7 m up)."""
    background = np.all(np.abs(image.astype(int) - BACKGROUND) <= 2, axis=2)
    rows, cols = np.nonzero(background.mean(axis=1) > 0.3)[0], np.nonzero(background.mean(axis=0) > 0.3)[0]
    if not len(rows) or not len(cols):  # no 3-D view yet
        return np.zeros(image.shape[:2], bool), 0.0
    cy, cx = (rows.min() + rows.max()) // 2, (cols.min() + cols.max()) // 2
    red = (image[..., 0] > 120) & (image[..., 1] < 70) & (image[..., 2] < 70)
    return red, float(red[cy - 60:cy + 60, cx - 60:cx + 60].mean())


@pytest.mark.ros
@pytest.mark.slow
def test_rviz_draws_the_simulated_pr2_where_its_base_stands_and_follows_its_arm(tmp_path: Path) -> None:
    with xvfb(tmp_path / "x") as (display, frames), roscore(tmp_path / "ros") as env:
        env = {**env, "DISPLAY": display, "LIBGL_ALWAYS_SOFTWARE": "1", "XDG_RUNTIME_DIR": str(tmp_path)}
        with open(tmp_path / "launch.log", "w") as log:
            launch = subprocess.Popen(["roslaunch", "fsa_evolve", "sim_robot.launch", "rviz:=true"], env=env,
                                      stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            wait_for(lambda: robot_pixels(screen(frames))[1] > 0.3, 180, "the robot drawn at the view's centre")
            last = [robot_pixels(screen(frames))[0]]

            def settled() -> bool:  # the same picture twice in a row: the arm stands still
                now = robot_pixels(screen(frames))[0]
                same, last[0] = bool((now == last[0]).all()), now
                return same

            wait_for(settled, 60, "a still picture of the robot")
            before = last[0]
            point = "{positions: [0.3, 0.2, 0.0, -0.6, 0.0, -0.5, 0.0], time_from_start: {secs: 1}}"
            subprocess.run(["rostopic", "pub", "-1", "/r_arm_controller/command", "trajectory_msgs/JointTrajectory",
                            f"{{joint_names: [{', '.join(ARM)}], points: [{point}]}}"], env=env, check=True,
                           timeout=60, capture_output=True, start_new_session=True)
            wait_for(lambda: (robot_pixels(screen(frames))[0] != before).sum() > 3000, 60, "the arm moving in RViz")
        finally:
            stop_group(launch)
    text = (tmp_path / "launch.log").read_text()
    assert "Could not parse visual element" not in text and "Unknown geometry type" not in text, text[-3000:]
