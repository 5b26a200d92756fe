"""The simulated hospital: a pymunk world with the robot, Tom and John.

:class:`SimWorld` is built from a world file (:mod:`smtplan.sim.config`; the default is the
paper's three rooms) and a seed; its :attr:`~SimWorld.sensors` and :attr:`~SimWorld.executor`
plug into the closed-loop executive as a sensor source and an executor.
"""

from smtplan.sim.config import OVERRIDE_KEYS, WorldConfig, default_world_path, load_world_config
from smtplan.sim.recording import TrajectorySample, read_trajectory_csv
from smtplan.sim.world import SimExecutor, SimSensors, SimWorld

__all__ = [
    "OVERRIDE_KEYS",
    "SimExecutor",
    "SimSensors",
    "SimWorld",
    "TrajectorySample",
    "WorldConfig",
    "default_world_path",
    "load_world_config",
    "read_trajectory_csv",
]
