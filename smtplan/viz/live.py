"""A live window of a run (``smtplan run --sim --view``): the world above, the timeline below.

Each tick the run calls :meth:`LiveView.update` with the run's record so far, which redraws
both panels from the world's bodies and recorded paths and the record (it never solves or steps
the world).  Without a display (no ``DISPLAY``/``WAYLAND_DISPLAY`` on Linux) the view cannot open
and the caller is told so; with a non-interactive backend it still draws, which the tests use.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING

from smtplan.execution.runrecord import RunRecord
from smtplan.viz.timeline import plot_timeline, timeline_from_run

if TYPE_CHECKING:
    from smtplan.sim.world import SimWorld

__all__ = ["LiveView", "display_available"]


def display_available() -> bool:
    """Whether a window can be opened here."""
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


class LiveView:
    """Redraws the world and the timeline every ``every`` ticks."""

    def __init__(
        self, world: SimWorld, title: str = "", *, every: int = 1, interactive: bool = True
    ) -> None:
        import matplotlib

        if not interactive:
            matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt

        self.plt = plt
        self.world = world
        self.title = title
        self.every = max(1, every)
        self.interactive = interactive
        self.frames = 0
        self._ticks = 0
        self.fig = plt.figure(figsize=(10, 8))
        self.ax_world = self.fig.add_axes((0.05, 0.52, 0.9, 0.44))
        self.ax_time = self.fig.add_axes((0.17, 0.06, 0.78, 0.40))
        if interactive:
            plt.ion()
            plt.show(block=False)

    def update(self, record: RunRecord) -> None:
        """Redraw from the run's record at ``record.now`` (every ``every`` ticks)."""
        self._ticks += 1
        if (self._ticks - 1) % self.every:
            return
        from smtplan.viz.worldmap import draw_world

        self.ax_world.clear()
        self.ax_time.clear()
        paths = self.world.trajectories()
        draw_world(
            self.world,
            self.ax_world,
            trajectories=paths,
            show_places=False,
            title=f"{self.title}  t = {record.now / 1000:.0f} s",
        )
        plot_timeline(timeline_from_run(record), ax=self.ax_time)
        self.frames += 1
        if self.interactive:
            self.fig.canvas.draw_idle()
            self.plt.pause(0.001)

    def close(self) -> None:
        self.plt.close(self.fig)
