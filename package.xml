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

  <!-- Every dependency with a rosdep key. Installed with pip instead (requirements.txt, see the
       README): drake, dask and distributed, cloudpickle, and the test tools atheris and pr2-ikfast. -->
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-networkx</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>graphviz</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-psutil</test_depend>
  <test_depend>chromium</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>python3-selenium</test_depend>
</package>
