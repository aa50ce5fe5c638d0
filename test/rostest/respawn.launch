<!-- For test_executive.py: a skill server that roslaunch respawns under its fixed name. -->
<launch>
  <node pkg="fsa_evolve" type="skill_server.py" name="skill_server" output="screen" respawn="true" respawn_delay="1">
    <param name="task" value="reach"/>
    <param name="seed" value="2"/>
    <param name="delay" value="1.0"/>
  </node>
  <node pkg="fsa_evolve" type="executive.py" name="executive" output="screen">
    <param name="skill_timeout" value="3"/>
  </node>
</launch>
