<?xml version="1.0"?>
<package format="3">
  <name>fsa_evolve</name>
  <version>0.1.0</version>
  <description>
    Evolve finite state automata whose states are robot skills (detect, move, grasp, place,
    recurrent-network skills) in a fast symbolic simulator, validate them in Drake, run them
    on the robot with an executive, and evolve Moore automata on board a Jasmine swarm.
  </description>
  <maintainer email="fsa-evolve@example.org">fsa_evolve developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>std_msgs</build_depend>
  <build_depend>actionlib_msgs</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-networkx</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>graphviz</exec_depend>
  <test_depend>rostest</test_depend>
</package>
