<?xml version="1.0"?>
<!-- ergbd as a ROS 1 package, so that rosrun and roslaunch find its node and launch file (docs/ros.md). -->
<package format="2">
  <name>ergbd</name>
  <version>0.1.0</version>
  <description>Event camera and projector as an RGB-D sensor (E-RGB-D): the live sensor as a ROS node</description>
  <maintainer email="ergbd@example.org">ergbd</maintainer>
  <license>BSD-3-Clause</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>std_msgs</depend>
  <depend>rosbag_storage</depend>
</package>
