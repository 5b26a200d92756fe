"""The simulated world: a pymunk building with the robot and up to two people.

Its building, people and binding to a domain come from a world file: the built-in one is the
paper's hospital (the robot, Tom and John), ``domains/office_world.toml`` a second world.

The package reads bottom-up: pure geometry (:mod:`~smtplan.sim.geometry`), the world's layout
and parameters (:mod:`~smtplan.sim.layout`), the binding of a domain's behaviours and sensors to
world actions and readings (:mod:`~smtplan.sim.binding`), the world-file reader
(:mod:`~smtplan.sim.worldfile`; the default file is the paper's three rooms), then the live
parts: navigation, bodies, the people (:mod:`~smtplan.sim.children`), perception, behaviours
and recording, and the world facade :class:`~smtplan.sim.world.SimWorld`, built from a world
file and a seed, whose sensors and executor plug into the closed-loop executive.  Nothing is
imported here, so that the geometry, the layout and the world-file reader can be used without
loading pymunk.
"""
