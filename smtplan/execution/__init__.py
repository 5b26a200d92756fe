"""Closed-loop execution: sensors, dispatching, feedback, replanning on a simulated clock."""
