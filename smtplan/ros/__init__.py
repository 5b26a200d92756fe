"""smtplan on ROS 1: the planner and executive as a ROS node, the simulated hospital as another.

- :mod:`~smtplan.ros.env`: how smtplan's environment reaches ROS (Debian's packages), and what
  to install when it cannot;
- :mod:`~smtplan.ros.messages`: smtplan's behaviour action, generated from the ``.action``
  file shipped in ``msg/`` where no catkin workspace has built it;
- :mod:`~smtplan.ros.config`: a scenario's ``[ros]`` table (topics, message fields, which
  behaviours are navigations and where they go);
- :mod:`~smtplan.ros.master`: a ROS master reached, or started on a free loopback port;
- :mod:`~smtplan.ros.clock`: the run's time, following ROS time (``/clock`` under
  ``use_sim_time``);
- :mod:`~smtplan.ros.bridge`: the executive's sensor source and executor over ROS topics and
  actionlib;
- :mod:`~smtplan.ros.planner_node`: ``smtplan ros``, the planner and executive as a node;
- :mod:`~smtplan.ros.world_node`: ``smtplan ros-world``, the simulated hospital as a node;
- :mod:`~smtplan.ros.trial`: ``smtplan ros-trial``, a master and both nodes in one command;
- :mod:`~smtplan.ros.commands`: the three commands' arguments, registered on the command line.

Nothing here imports ROS at import time: :func:`smtplan.ros.env.load_ros` does, when a command
needs it, so the rest of smtplan imports and works where ROS is not installed.
"""
