<!-- Skill servers and the executive; runs the FSA once and ends (roslaunch's status is not the
     FSA's outcome: run_fsa.py against robot.launch exits 0 only on succeeded). The executive is
     required, so its end ends the launch: roslaunch's "REQUIRED process [executive-N] has died!"
     after the outcome line is that end, not a crash.
     roslaunch fsa_evolve executive.launch fsa:=runs/reach-s1-001/best.yaml [task:=reach] [backend:=symbolic]
     viewer:=true [viewer_port:=8765] also serves the live view (it ends with the run).
     A relative fsa (and a task module of one's own) is found from the directory roslaunch runs in. -->
<launch>
  <arg name="viewer" default="false"/>
  <arg name="viewer_port" default="8765"/>
  <arg name="fsa"/>
  <arg name="task" default="reach"/>
  <arg name="backend" default="symbolic"/>
  <arg name="seed" default="1"/>
  <arg name="budget" default="50"/>
  <node pkg="fsa_evolve" type="skill_server.py" name="skill_server" output="screen">
    <param name="task" value="$(arg task)"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="base_dir" value="$(optenv PWD)"/>
  </node>
  <node pkg="fsa_evolve" type="executive.py" name="executive" output="screen" required="true">
    <param name="fsa_path" value="$(arg fsa)"/>
    <param name="run_once" value="true"/>
    <param name="budget" value="$(arg budget)"/>
    <param name="base_dir" value="$(optenv PWD)"/>
  </node>
  <include if="$(arg viewer)" file="$(find fsa_evolve)/launch/viewer.launch">
    <arg name="port" value="$(arg viewer_port)"/>
  </include>
</launch>
