#!/usr/bin/env python3
"""rostest node (not collected by pytest): the evolve node's status messages arrive in order."""

import unittest

import rospy
import rostest

from fsa_evolve.msg import EvolutionStatus


class EvolveStatus(unittest.TestCase):
    def test_one_status_per_generation(self) -> None:
        seen = []
        rospy.Subscriber("/evolve/status", EvolutionStatus, seen.append)
        deadline = rospy.Time.now() + rospy.Duration(90)
        while not rospy.is_shutdown() and rospy.Time.now() < deadline and len(seen) < 5:
            rospy.sleep(0.02)
        self.assertGreaterEqual(len(seen), 5, "fewer than 5 EvolutionStatus messages arrived")
        generations = [m.generation for m in seen]
        self.assertEqual(generations, sorted(generations))
        for m in seen:
            self.assertEqual((m.task, m.seed, m.generations), ("grasp", 1, 300))
            self.assertEqual(m.evaluations, (m.generation + 1) * 30)
            self.assertLessEqual(m.best_so_far, m.best_fitness + 1e-12)
            self.assertLessEqual(m.best_fitness, m.mean_fitness + 1e-12)
            self.assertGreaterEqual(m.best_states, 1)

if __name__ == "__main__":
    rospy.init_node("evolve_status_check")
    rostest.rosrun("fsa_evolve", "evolve_status", EvolveStatus)
