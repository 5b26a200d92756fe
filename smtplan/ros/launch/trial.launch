<!-- smtplan's trial under roslaunch: the simulated hospital and the planner on a simulated clock,
     as `smtplan ros-trial` runs them (docs/ros.md has the command).  roslaunch starts a master
     if none runs at ROS_MASTER_URI, and stops everything when the planner's run ends. -->
<launch>
  <!-- the scenario (an absolute path: nodes run in ROS's own working directory) -->
  <arg name="scenario"/>
  <!-- the interpreter with smtplan installed -->
  <arg name="python" default="$(optenv SMTPLAN_PYTHON python3)"/>
  <!-- how many times faster than real time the world runs -->
  <arg name="rate" default="10"/>
  <!-- more options of `smtplan ros` and of `smtplan ros-world` -->
  <arg name="planner_args" default=""/>
  <arg name="world_args" default=""/>

  <param name="use_sim_time" value="true"/>
  <env name="SMTPLAN_PYTHON" value="$(arg python)"/>

  <node pkg="smtplan" type="smtplan_node" name="smtplan_world" output="screen"
        args="ros-world $(arg scenario) --rate $(arg rate) $(arg world_args)"/>
  <node pkg="smtplan" type="smtplan_node" name="smtplan" output="screen" required="true"
        args="ros $(arg scenario) $(arg planner_args)"/>
</launch>
