<!-- The task's skills on a robot through its standard interfaces (the ros backend), and the
     executive: what runs on a PR2, or beside sim_robot.launch. robot:= names another robot's
     interfaces (a file like config/robots/pr2.yaml).
       roslaunch fsa_evolve pr2.launch task:=reach
       rosrun fsa_evolve run_fsa.py config/fsa/reach.yaml -->
<launch>
  <arg name="viewer" default="false"/>
  <arg name="viewer_port" default="8765"/>
  <arg name="task" default="reach"/>
  <arg name="robot" default="$(find fsa_evolve)/config/robots/pr2.yaml"/>
  <arg name="budget" default="50"/>
  <arg name="skill_timeout" default="300"/>
  <node pkg="fsa_evolve" type="skill_server.py" name="skill_server" output="screen">
    <param name="task" value="$(arg task)"/>
    <param name="backend" value="ros"/>
    <param name="base_dir" value="$(optenv PWD)"/>
    <rosparam command="load" file="$(arg robot)" ns="robot"/>
  </node>
  <include file="$(find fsa_evolve)/launch/robot.launch">
    <arg name="viewer" value="$(arg viewer)"/>
    <arg name="viewer_port" value="$(arg viewer_port)"/>
    <arg name="budget" value="$(arg budget)"/>
    <arg name="skill_timeout" value="$(arg skill_timeout)"/>
  </include>
</launch>
