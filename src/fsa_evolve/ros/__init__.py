"""The ROS 1 layer: the only place that imports rospy. Thin adapters onto the core."""
