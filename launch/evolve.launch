<?xml version="1.0"?>
<!-- Offline evolution as a ROS node; the node ends when the run ends and takes the launch with it.
     roslaunch fsa_evolve evolve.launch out:=/absolute/run/dir task:=reach seed:=1 args:="(more evolve flags)" -->
<launch>
  <arg name="viewer" default="false"/>
  <arg name="viewer_port" default="8765"/>
  <arg name="task" default="reach"/>
  <arg name="seed" default="1"/>
  <arg name="out"/>
  <arg name="args" default=""/>
  <node pkg="fsa_evolve" type="evolve.py" name="evolve" output="screen" required="true"
        args="--ros --task $(arg task) --seed $(arg seed) --out $(arg out) $(arg args)"/>
  <include if="$(arg viewer)" file="$(find fsa_evolve)/launch/viewer.launch">
    <arg name="port" value="$(arg viewer_port)"/>
  </include>
</launch>
