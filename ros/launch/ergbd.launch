<!-- The sensor as a ROS node. One source: replay:=REC.raw (with loop, speed), follow:=LIVE.raw, or sim:=SCENE.
     roslaunch ergbd ergbd.launch replay:=out/sim/recording.raw
     roslaunch ergbd ergbd.launch sim:=duck camera:=left
     Topics under /$(arg camera)/ (docs/ros.md); add rviz:=true to look at them. -->
<launch>
  <arg name="camera" default="ergbd" doc="the topics' namespace and the frames' prefix"/>
  <arg name="rig" default="" doc="the rig file (default: the session's or rig.yaml beside the recording)"/>
  <arg name="replay" default="" doc="a recording (RAW, DAT, CSV) replayed at its own pace"/>
  <arg name="loop" default="1" doc="replay: this many times back to back"/>
  <arg name="speed" default="1.0" doc="replay: this many times as fast as recorded"/>
  <arg name="follow" default="" doc="a RAW file still being written"/>
  <arg name="sim" default="" doc="a scene of the digital twin (duck, plane, ball, ... or a scene file)"/>
  <arg name="duration" default="1.0" doc="sim: seconds of rig time"/>
  <arg name="sequence" default="" doc="the sequences the projector shows, comma-separated (default: the session's)"/>
  <arg name="frame_rate" default="30.0" doc="depth, colour and clouds at most this often, Hz (0: every scan)"/>
  <arg name="bag" default="" doc="also record the topics into this bag"/>
  <arg name="rviz" default="false" doc="start RViz too"/>

  <node pkg="ergbd" type="ergbd_ros" name="$(arg camera)_node" output="screen" required="true">
    <param name="camera" value="$(arg camera)"/>
    <param name="rig" value="$(arg rig)"/>
    <param name="replay" value="$(arg replay)"/>
    <param name="loop" value="$(arg loop)"/>
    <param name="speed" value="$(arg speed)"/>
    <param name="follow" value="$(arg follow)"/>
    <param name="sim" value="$(arg sim)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="sequence" value="$(arg sequence)"/>
    <param name="frame_rate" value="$(arg frame_rate)"/>
    <param name="bag" value="$(arg bag)"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="$(arg camera)_rviz"/>
</launch>
