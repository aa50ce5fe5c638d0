#!/usr/bin/env bash
# Install the Debian packages fsa_evolve needs, only those missing: a second run installs nothing.
set -euo pipefail
packages=(
  python3-rospy python3-roslaunch python3-rosmaster rosout rosbash python3-rostopic
  python3-rosservice python3-rosparam python3-rosmsg python3-rosnode python3-rostest
  python3-genpy python3-genmsg ros-std-msgs python3-std-msgs catkin ros-message-generation
  libstd-msgs-dev librostest-dev python3-venv cmake g++ make
  python3-actionlib python3-actionlib-msgs python3-geometry-msgs python3-move-base-msgs
  ros-actionlib-msgs libactionlib-msgs-dev
  python3-sensor-msgs python3-trajectory-msgs python3-visualization-msgs python3-tf2-ros
  graphviz chromium chromium-driver
  ros-robot-state-publisher rviz xvfb
)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "apt: all ${#packages[@]} Debian packages present"
  exit 0
fi
echo "apt: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "apt: these packages are missing and installing them needs root: ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
