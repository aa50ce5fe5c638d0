<!-- The live view in a browser: the FSA the executive runs and an evolution, on http://HOST:PORT/.
       roslaunch fsa_evolve viewer.launch [port:=8765] [host:=127.0.0.1]
     The other launch files start it with viewer:=true (and viewer_port:=PORT). -->
<launch>
  <arg name="port" default="8765"/>
  <arg name="host" default="127.0.0.1"/>
  <arg name="executive" default="/executive"/>
  <arg name="evolve" default="/evolve"/>
  <node pkg="fsa_evolve" type="viewer.py" name="viewer" output="screen">
    <param name="port" value="$(arg port)"/>
    <param name="host" value="$(arg host)"/>
    <param name="executive" value="$(arg executive)"/>
    <param name="evolve" value="$(arg evolve)"/>
  </node>
</launch>
