"""The simulated hospital: a pymunk world with the robot, Tom and John.

:class:`~smtplan.sim.world.SimWorld` is built from a world file (:mod:`smtplan.sim.config`; the
default is the paper's three rooms) and a seed; its sensors and executor plug into the
closed-loop executive.  Nothing is imported here, so that the pure geometry
(:mod:`smtplan.sim.geometry`) can be used without loading pymunk.
"""
