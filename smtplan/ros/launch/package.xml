<?xml version="1.0"?>
<!-- The ROS package roslaunch finds smtplan's launch file and node entry in (put this directory
     on ROS_PACKAGE_PATH, or link it into a catkin workspace's src/). -->
<package format="2">
  <name>smtplan</name>
  <version>0.1.0</version>
  <description>smtplan's ROS nodes: the planner and executive, and the simulated hospital.</description>
  <maintainer email="smtplan@users.noreply.github.com">smtplan</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
</package>
