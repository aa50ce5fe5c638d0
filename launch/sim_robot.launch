<!-- The simulated PR2 (Drake) behind a PR2's ROS interfaces: /joint_states, /tf, the arm's,
     torso's and gripper's command topics, move_base, detections (see drake_robot.py). With the
     skills and the executive of pr2.launch it is the whole robot loop without a robot:
       roslaunch fsa_evolve sim_robot.launch task:=reach seed:=1 trial:=0 rate:=2
       roslaunch fsa_evolve pr2.launch task:=reach
       rosrun fsa_evolve run_fsa.py config/fsa/reach.yaml
     rosservice call /sim_robot/reset SEED TRIAL draws validation's scenario TRIAL of SEED.
     The model simulated is /robot_description; robot_state_publisher puts its links on /tf
     (robot_state_publisher:=false: only the base and the tool frame, from the simulation).
     rviz:=true opens RViz on it (rviz/fsa_evolve.rviz: the robot, tf, detections, the FSA's state). -->
<launch>
  <arg name="task" default="reach"/>
  <arg name="seed" default="1"/>
  <arg name="trial" default="0"/>
  <arg name="rate" default="1.0"/>
  <arg name="detection_rate" default="0"/>
  <arg name="detection_frame" default="base_link"/>
  <arg name="rviz" default="false"/>
  <arg name="robot_state_publisher" default="true"/>
  <param name="robot_description" command="rosrun fsa_evolve robot_description.py"/>
  <node if="$(arg robot_state_publisher)" pkg="robot_state_publisher" type="robot_state_publisher"
        name="robot_state_publisher"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find fsa_evolve)/rviz/fsa_evolve.rviz"/>
  <node pkg="fsa_evolve" type="drake_robot.py" name="sim_robot" output="screen">
    <param name="task" value="$(arg task)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="trial" value="$(arg trial)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="detection_rate" value="$(arg detection_rate)"/>
    <param name="detection_frame" value="$(arg detection_frame)"/>
    <param name="base_dir" value="$(optenv PWD)"/>
    <param if="$(arg robot_state_publisher)" name="robot_tf" value="false"/>
  </node>
</launch>
