<!-- Skill servers and the executive; runs the FSA once and ends.
     roslaunch fsa_evolve executive.launch fsa:=$(rospack find fsa_evolve)/config/fsa/reach.yaml backend:=symbolic -->
<launch>
  <arg name="fsa"/>
  <arg name="task" default="reach"/>
  <arg name="backend" default="symbolic"/>
  <arg name="seed" default="1"/>
  <arg name="budget" default="50"/>
  <node pkg="fsa_evolve" type="skill_server.py" name="skill_server" output="screen">
    <param name="task" value="$(arg task)"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
  <node pkg="fsa_evolve" type="executive.py" name="executive" output="screen" required="true">
    <param name="fsa_path" value="$(arg fsa)"/>
    <param name="run_once" value="true"/>
    <param name="budget" value="$(arg budget)"/>
  </node>
</launch>
