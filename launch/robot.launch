<!-- The executive alone, for a robot whose skill servers already run (/skills/<name>).
     Run an FSA through its action: rostopic pub /executive/run/goal ... or actionlib's axclient;
     or load one first: rosparam load FILE /executive/fsa -->
<launch>
  <arg name="budget" default="50"/>
  <arg name="skill_timeout" default="30"/>
  <node pkg="fsa_evolve" type="executive.py" name="executive" output="screen">
    <param name="budget" value="$(arg budget)"/>
    <param name="skill_timeout" value="$(arg skill_timeout)"/>
  </node>
</launch>
