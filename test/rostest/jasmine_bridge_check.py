#!/usr/bin/env python3
"""A ROS node for test_jasmine_bridge.py (not collected by pytest): checks one phase of the
bridge's life against a simulated station and prints OK or FAIL: reason.

    jasmine_bridge_check.py connected|down|back PATTERN_HEX OTHER_PHENOME_HEX
"""

import sys
import time

import rospy

from fsa_evolve.msg import JasmineBridgeStatus, JasmineFitness, JasminePhenome, JasmineSensors, JasmineShadow
from fsa_evolve.srv import UploadPhenome


def wait(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def main():
    phase, pattern, other = sys.argv[1], bytes.fromhex(sys.argv[2]), bytes.fromhex(sys.argv[3])
    rospy.init_node("jasmine_check", anonymous=True, disable_signals=True)
    seen = {1: [], 2: []}
    fitness, phenomes, status = [], [], []
    rospy.Subscriber("/jasmine/1/sensors", JasmineSensors, lambda m: seen[1].append(bytes(m.values)))
    rospy.Subscriber("/jasmine/2/sensors", JasmineSensors, lambda m: seen[2].append(bytes(m.values)))
    rospy.Subscriber("/jasmine/1/fitness", JasmineFitness, fitness.append)
    rospy.Subscriber("/jasmine/1/phenome", JasminePhenome, lambda m: phenomes.append(bytes(m.data)))
    rospy.Subscriber("/jasmine_bridge/status", JasmineBridgeStatus, status.append)
    shadow = []
    rospy.Subscriber("/jasmine/2/shadow", JasmineShadow, shadow.append)
    rospy.wait_for_service("/jasmine_bridge/upload", timeout=20)
    upload = rospy.ServiceProxy("/jasmine_bridge/upload", UploadPhenome)
    if phase in ("connected", "back"):
        wait(lambda: len(seen[1]) >= 5 and len(seen[2]) >= 5 and fitness, 20, "sensors and fitness of robots 1, 2")
        assert all(v == pattern for v in seen[2]), "robot 2 published values it never sent"
        wait(lambda: status and status[-1].connected, 10, "status: connected")
    if phase == "connected":
        reply = upload(robot=1, phenome=other)
        assert reply.installed, reply.reason
        print(f"retransmissions {reply.retransmissions}")
        wait(lambda: phenomes and phenomes[-1] == other, 10, "robot 1 reporting the uploaded phenome")
        bad = upload(robot=1, phenome=bytes((1, 2, 3, 1, 0x01, 9)))
        assert not bad.installed and "byte 5" in bad.reason, bad.reason
        wait(lambda: status and status[-1].frames_bad_crc + status[-1].frames_truncated > 0, 15,
             "the bridge counting corrupted frames")
    if phase == "shadow":  # robot 2 always reads 1..6: the start automaton cruises (state 1, MOVE)
        wait(lambda: len(shadow) >= 10, 20, "shadow messages for robot 2")
        assert all((m.state, m.instruction, m.param) == (1, 2, 200) for m in shadow), shadow[:3]
        for a, b in zip(shadow, shadow[1:]):
            assert b.fitness in (a.fitness + 2, int((a.fitness + 2) / 2)), (a.fitness, b.fitness)
    if phase == "down":
        wait(lambda: status and not status[-1].connected, 15, "status: not connected")
        reply = upload(robot=1, phenome=other)
        assert not reply.installed and "not connected" in reply.reason, reply.reason
    if phase == "back":
        wait(lambda: status and status[-1].reconnects >= 1, 10, "a reconnect")
    print("OK")


if __name__ == "__main__":
    try:
        main()
    except Exception as exc:  # noqa: BLE001 - the test reads the reason
        print(f"FAIL: {exc}")
        sys.exit(1)
