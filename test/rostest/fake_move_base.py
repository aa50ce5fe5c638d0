#!/usr/bin/env python3
"""A fake move_base action server for the tests (not collected by pytest): succeeds every goal
whose x is not negative, aborts the others, and records each goal on /fake_move_base/goals
(latched) as 'N frame x y', N counting the goals so far."""

import actionlib
import rospy
from move_base_msgs.msg import MoveBaseAction, MoveBaseResult
from std_msgs.msg import String


def main():
    rospy.init_node("fake_move_base")
    goals = rospy.Publisher("/fake_move_base/goals", String, queue_size=10, latch=True)
    server = None
    count = [0]

    def execute(goal):
        p = goal.target_pose.pose.position
        count[0] += 1
        goals.publish(String(data=f"{count[0]} {goal.target_pose.header.frame_id} {p.x:.3f} {p.y:.3f}"))
        rospy.sleep(0.1)
        if p.x < 0:
            server.set_aborted(MoveBaseResult())
        else:
            server.set_succeeded(MoveBaseResult())

    server = actionlib.SimpleActionServer("move_base", MoveBaseAction, execute_cb=execute, auto_start=False)
    server.start()
    rospy.spin()


if __name__ == "__main__":
    main()
