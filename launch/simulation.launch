<!-- The whole robot loop without a robot: the simulated PR2 (sim_robot.launch) with the task's
     skills on it through ROS and the executive (pr2.launch). What validation through ROS (fsa-evolve validate, backend
     ros) starts, once per worker:
       roslaunch fsa_evolve simulation.launch task:=reach rate:=4 [rviz:=true]
       rosrun fsa_evolve run_fsa.py config/fsa/reach.yaml -->
<launch>
  <arg name="viewer" default="false"/>
  <arg name="viewer_port" default="8765"/>
  <arg name="task" default="reach"/>
  <arg name="seed" default="1"/>
  <arg name="trial" default="0"/>
  <arg name="rate" default="1.0"/>
  <arg name="budget" default="50"/>
  <arg name="skill_timeout" default="300"/>
  <arg name="rviz" default="false"/>
  <arg name="robot_state_publisher" default="true"/>
  <include file="$(find fsa_evolve)/launch/sim_robot.launch">
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="robot_state_publisher" value="$(arg robot_state_publisher)"/>
    <arg name="task" value="$(arg task)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="trial" value="$(arg trial)"/>
    <arg name="rate" value="$(arg rate)"/>
  </include>
  <include file="$(find fsa_evolve)/launch/pr2.launch">
    <arg name="viewer" value="$(arg viewer)"/>
    <arg name="viewer_port" value="$(arg viewer_port)"/>
    <arg name="task" value="$(arg task)"/>
    <arg name="budget" value="$(arg budget)"/>
    <arg name="skill_timeout" value="$(arg skill_timeout)"/>
  </include>
</launch>
