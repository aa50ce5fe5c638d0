<!-- The executive alone, for a robot whose skill servers already run (/skills/<name>); it serves
     runs until stopped. Run an FSA through its action (exit 0 on succeeded):
       rosrun fsa_evolve run_fsa.py FILE
     or load one onto ~fsa first (delete first: rosparam load merges into what is there):
       rosparam delete /executive/fsa; rosparam load FILE /executive/fsa
     viewer:=true [viewer_port:=8765] also serves the live view on http://127.0.0.1:8765/. -->
<launch>
  <arg name="viewer" default="false"/>
  <arg name="viewer_port" default="8765"/>
  <arg name="budget" default="50"/>
  <arg name="skill_timeout" default="30"/>
  <node pkg="fsa_evolve" type="executive.py" name="executive" output="screen">
    <param name="budget" value="$(arg budget)"/>
    <param name="skill_timeout" value="$(arg skill_timeout)"/>
    <param name="base_dir" value="$(optenv PWD)"/>
    <!-- whatever an earlier launch left on the master: this executive serves runs -->
    <param name="run_once" value="false"/>
    <param name="fsa_path" value=""/>
  </node>
  <include if="$(arg viewer)" file="$(find fsa_evolve)/launch/viewer.launch">
    <arg name="port" value="$(arg viewer_port)"/>
  </include>
</launch>
