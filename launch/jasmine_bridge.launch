<!-- The Jasmine bridge: a serial base station to /jasmine/N/{sensors,fitness,phenome} and
     /jasmine_bridge/upload. roslaunch fsa_evolve jasmine_bridge.launch port:=/dev/ttyUSB0 -->
<launch>
  <arg name="port"/>
  <arg name="baud" default="115200"/>
  <arg name="record_dir" default=""/>
  <node pkg="fsa_evolve" type="jasmine_bridge.py" name="jasmine_bridge" output="screen" required="true">
    <param name="port" value="$(arg port)"/>
    <param name="baud" value="$(arg baud)"/>
    <param name="record_dir" value="$(arg record_dir)"/>
  </node>
</launch>
