"""Closed-loop execution: sensors, dispatching, feedback, replanning on a simulated clock.

The loop (:mod:`~smtplan.execution.executive`) composes its parts, each a module:
``records`` (what is known of each activity and goal), ``intake`` (readings to
observations), ``live`` (the network given to the planner, and freezing), ``adoption`` (what
is taken from a plan), ``dispatch`` (starting due steps), ``feedback`` (results and timeouts),
``monitor`` (the norm violations that happened), ``summary`` and ``runrecord`` (what a run
writes and is drawn from).  ``interfaces`` says what it exchanges with sensors, executors and
its planner; ``sensors`` and ``executors`` are the built-in ones.
"""
