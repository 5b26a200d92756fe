"""Draw a simulated world: rooms, walls, doors, furniture, places, bodies, trajectories.

The map is the counterpart of the paper's Figure 2 (the PEIS home with its three rooms) and
the background of trial animations.  It only reads data: a world file's
:class:`~smtplan.sim.layout.WorldConfig` (bodies drawn at their start places) or a
:class:`~smtplan.sim.world.SimWorld` (bodies drawn where they are now), plus recorded
trajectories; it never steps the physics.  matplotlib is imported inside the functions, so the
module is cheap to import and safe under the Agg backend.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import smtplan.sim.geometry as geo
from smtplan.sim.geometry import Point
from smtplan.sim.layout import ROBOT, WorldConfig
from smtplan.sim.recording import TrajectorySample, read_trajectory_csv, trajectories_by_body
from smtplan.viz.palette import BODY_COLOURS

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from smtplan.sim.world import SimWorld

__all__ = ["draw_bodies", "draw_world", "render_world"]

_ROOM_COLOURS = ("#f3ead8", "#e6e6e6", "#dfeaf5", "#f1e3ee", "#e4f1e1")
_FURNITURE_COLOURS = {"bed": "#c9b79c", "desk": "#a98c6a"}
_WALL_COLOUR = "#333333"

Trajectories = Mapping[str, Sequence[Point]] | Iterable[TrajectorySample] | str | Path


def draw_world(
    config_or_world: WorldConfig | SimWorld,
    ax: Axes | None = None,
    *,
    trajectories: Trajectories | None = None,
    show_places: bool = True,
    show_bodies: bool = True,
    title: str | None = None,
    marker_legend: bool = False,
    legend: bool = True,
) -> Axes:
    """Draw the building, its furniture and bodies, and optionally recorded trajectories.

    Parameters
    ----------
    config_or_world:
        A world file's configuration (bodies at their start places) or a world (bodies
        where they are now).
    ax:
        The axes to draw on; a new figure is made when None.
    trajectories:
        ``{body: [(x, y), ...]}``, trajectory samples, or the path of a ``trajectory.csv``;
        each body's line is drawn with a circle at its start and a square at its end.
    show_places:
        Mark and name the world file's places and areas.
    show_bodies:
        Draw the robot and the children as circles with a heading tick.
    title:
        An optional title.
    marker_legend:
        Also explain the start and end markers of the trajectories in the legend.
    legend:
        Draw the legend of the trajectories, under the map.

    Returns
    -------
    Axes
        The axes drawn on.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon, Rectangle
    from matplotlib.transforms import Affine2D

    # a world is only read: its config for the building, bodies() for where they are
    config = config_or_world if isinstance(config_or_world, WorldConfig) else config_or_world.config
    if ax is None:
        _, ax = plt.subplots(figsize=_figsize(config))
    colours = _body_colours(config)
    # metres on both axes, with a margin so the outer walls are not clipped
    (x0, y0), (x1, y1) = _bounds(config)
    ax.set_xlim(x0 - 0.3, x1 + 0.3)
    ax.set_ylim(y0 - 0.3, y1 + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title)

    for i, room in enumerate(config.rooms):
        ax.add_patch(
            Polygon(
                room.polygon,
                closed=True,
                facecolor=_ROOM_COLOURS[i % len(_ROOM_COLOURS)],
                edgecolor="none",
                zorder=0,
            )
        )
        # the label sits near the top of the room, out of the way of the bodies
        xs, ys = zip(*room.polygon, strict=True)
        cx, _ = geo.centroid(room.polygon)
        ax.text(
            cx,
            max(ys) - 0.2,
            room.name,
            ha="center",
            va="top",
            fontsize=10,
            fontweight="bold",
            color="#555555",
            zorder=1,
        )

    for item in config.furniture:
        w, h = item.size
        rect = Rectangle(
            (item.center[0] - w / 2, item.center[1] - h / 2),
            w,
            h,
            facecolor=_FURNITURE_COLOURS.get(item.kind, "#bbbbbb"),
            edgecolor="#7a6a55",
            linewidth=0.8,
            zorder=1,
        )
        if item.angle:
            rect.set_transform(
                Affine2D().rotate_deg_around(*item.center, item.angle) + ax.transData
            )
        ax.add_patch(rect)
        # the name goes at the foot of the piece, clear of a child lying or sitting on it
        ax.text(
            item.center[0],
            item.center[1] - h / 2 + 0.06,
            item.name,
            ha="center",
            va="bottom",
            fontsize=7,
            color="#4a3f30",
            zorder=2,
        )

    # walls over furniture, bodies over everything: the zorders keep that in any order
    for a, b in config.wall_segments:
        ax.plot(
            [a[0], b[0]],
            [a[1], b[1]],
            color=_WALL_COLOUR,
            linewidth=3.0,
            solid_capstyle="butt",
            zorder=3,
        )
    # a faint dotted line marks each doorway so the gap reads as a door, not a hole
    for a, b in config.door_gaps:
        ax.plot([a[0], b[0]], [a[1], b[1]], color="#999999", linewidth=1.0, linestyle=":", zorder=3)

    if show_places:
        for name, poly in config.areas:
            ax.add_patch(
                Polygon(
                    poly,
                    closed=True,
                    fill=False,
                    edgecolor="#999999",
                    linestyle="--",
                    linewidth=0.8,
                    zorder=2,
                )
            )
            # named in its top-left corner: its centre is where the child starts and plays
            left, top = min(p[0] for p in poly), max(p[1] for p in poly)
            ax.text(
                left + 0.05,
                top - 0.05,
                name,
                ha="left",
                va="top",
                fontsize=8,
                color="#777777",
                zorder=2,
            )
        for _name, (x, y) in config.places:
            ax.plot([x], [y], marker="+", color="#666666", markersize=5, zorder=4)

    if trajectories is not None:
        for body, points in _trajectory_lines(trajectories).items():
            if not points:
                continue
            colour = colours.get(body, "#444444")
            xs, ys = zip(*points, strict=True)
            ax.plot(xs, ys, color=colour, linewidth=1.2, alpha=0.85, zorder=5, label=body)
            # a circle where the body started, a square where it ended
            ax.plot([xs[0]], [ys[0]], marker="o", color=colour, markersize=5, zorder=6)
            ax.plot([xs[-1]], [ys[-1]], marker="s", color=colour, markersize=5, zorder=6)

    if show_bodies:
        for name, (x, y, angle, radius) in _body_poses(config_or_world).items():
            colour = colours.get(name, "#444444")
            ax.add_patch(
                Circle(
                    (x, y),
                    radius,
                    facecolor=colour,
                    edgecolor="white",
                    linewidth=0.8,
                    alpha=0.9,
                    zorder=7,
                )
            )
            # the heading tick: the robot's front is where its screen faces
            ax.plot(
                [x, x + radius * math.cos(angle)],
                [y, y + radius * math.sin(angle)],
                color="white",
                linewidth=1.2,
                zorder=8,
            )
            _body_name(ax, name, (x, y), colour)

    if show_places:
        # named last, where they cover neither the other names nor the bodies
        poses = _body_poses(config_or_world) if show_bodies else {}
        _name_places(ax, config, poses.values())
    if trajectories is not None and legend:
        handles, labels = _legend_entries(ax, marker_legend)
        if handles:
            ax.legend(handles, labels, loc="lower right", fontsize=7, framealpha=0.8)
    return ax


def _legend_entries(ax: Axes, marker_legend: bool) -> tuple[list[Any], list[str]]:
    """The trajectories drawn (one per body) and, if asked, the start and end markers."""
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    if marker_legend and handles:
        for marker, text in (("o", "start of a path"), ("s", "end of a path")):
            handles.append(Line2D([0], [0], marker=marker, color="#555555", linestyle="none", ms=5))
            labels.append(text)
    return handles, labels


def draw_bodies(
    config: WorldConfig, ax: Axes, positions: Mapping[str, Point], *, size: float = 9.0
) -> None:
    """Mark where each body is (a dot in its colour) and name it, e.g. on an animation frame."""
    colours = _body_colours(config)
    for name, (x, y) in positions.items():
        colour = colours.get(name, "#444444")
        ax.plot([x], [y], "o", color=colour, markersize=size, zorder=7)
        _body_name(ax, name, (x, y), colour)


def _body_name(ax: Axes, name: str, p: Point, colour: str) -> None:
    """A body's name under it, on a white halo so that paths and furniture do not hide it."""
    from matplotlib import patheffects

    ax.annotate(
        name,
        p,
        xytext=(0, -9),
        textcoords="offset points",
        ha="center",
        va="top",
        fontsize=8,
        color=colour,
        zorder=8,
        path_effects=[patheffects.withStroke(linewidth=2.0, foreground="white")],
    )


def _name_places(
    ax: Axes, config: WorldConfig, bodies: Iterable[tuple[float, float, float, float]]
) -> None:
    """Name each place beside its cross, at the corner (up right, up left, down right, down
    left, close to the cross, then farther out; past a body drawn on the place) where the name,
    with a little room around it, covers least of the other names and bodies and sticks out
    least from the place's room (none of either, where it can)."""
    from matplotlib.transforms import Bbox

    get = getattr(ax.figure.canvas, "get_renderer", None)
    renderer = get() if get is not None else None
    ax.apply_aspect()
    poses = list(bodies)
    px_per_pt = ax.figure.dpi / 72.0

    def box_of(x0: float, y0: float, x1: float, y1: float) -> Any:
        (a0, b0), (a1, b1) = ax.transData.transform([(x0, y0), (x1, y1)])
        return Bbox([[a0, b0], [a1, b1]])

    def area(box: Any) -> float:
        return max(box.width, 0.0) * max(box.height, 0.0)

    taken = [box_of(x - r, y - r, x + r, y + r) for x, y, _a, r in poses]
    if renderer is not None:
        taken += [t.get_window_extent(renderer) for t in ax.texts]
    for name, (x, y) in config.places:
        xs, ys = zip(*config.nearest_room((x, y)).polygon, strict=True)
        room = box_of(min(xs), min(ys), max(xs), max(ys))
        # a body standing on the place: the name starts past its radius
        on = [r for bx, by, _a, r in poses if math.dist((x, y), (bx, by)) < r + 0.1]
        gap = 3.0 + (max(on) * ax.transData.get_matrix()[0, 0] / px_per_pt if on else 0.0)
        best: tuple[float, tuple[float, float, str, str]] | None = None
        # the four corners close to the cross, then farther out
        corners = [
            (dx, dy, ha, va)
            for side, lift in ((gap, 2.0), (gap + 8.0, 2.0), (gap, 7.0), (gap + 8.0, 7.0))
            for dy, va in ((lift, "bottom"), (-lift, "top"))
            for dx, ha in ((side, "left"), (-side, "right"))
        ]
        for corner in corners:
            text = _place_name(ax, name, (x, y), corner)
            if renderer is None:
                best = (0.0, corner)
                text.remove()
                break
            # a little room around it: names that touch read as one
            box = text.get_window_extent(renderer).padded(2.0)
            text.remove()
            outside = area(box) - area(Bbox.intersection(box, room) or Bbox([[0, 0], [0, 0]]))
            covered = sum(area(Bbox.intersection(box, t) or Bbox([[0, 0], [0, 0]])) for t in taken)
            score = outside + covered
            if best is None or score < best[0] - 1e-9:
                best = (score, corner)
            if score == 0:
                break
        assert best is not None
        text = _place_name(ax, name, (x, y), best[1])
        if renderer is not None:
            taken.append(text.get_window_extent(renderer))


def _place_name(ax: Axes, name: str, p: Point, corner: tuple[float, float, str, str]) -> Any:
    dx, dy, ha, va = corner
    return ax.annotate(
        name,
        p,
        xytext=(dx, dy),
        textcoords="offset points",
        ha=ha,
        va=va,
        fontsize=7,
        color="#555555",
        zorder=4,
    )


def render_world(
    path: str | Path,
    config_or_world: WorldConfig | SimWorld,
    *,
    trajectories: Trajectories | None = None,
    size: tuple[float, float] | None = None,
    dpi: int = 100,
    caption: str | None = None,
    **options: Any,
) -> Path:
    """Draw the world (see :func:`draw_world`) into image files (PNG, PDF, SVG).

    ``size`` is the figure's size in inches (by default proportional to the building), so
    the PNG is ``size x dpi`` pixels; ``caption`` is written beside it
    (:func:`~smtplan.viz.save.save_figure`).  Returns the PNG's path.
    """
    # a bare Figure needs no pyplot, no backend switch and no global figure registry
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from smtplan.viz.save import save_figure

    config = config_or_world if isinstance(config_or_world, WorldConfig) else config_or_world.config
    width, height = size or _figsize(config)
    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    marker_legend = bool(options.pop("marker_legend", False))
    draw_world(config_or_world, ax, trajectories=trajectories, legend=False, **options)
    handles, labels = _legend_entries(ax, marker_legend)
    # the legend goes under the map, where it covers nothing
    legend_in = 0.35 if handles else 0.0
    if handles:
        fig.legend(
            handles, labels, loc="lower center", ncol=len(handles), fontsize=9, frameon=False
        )
    fig.tight_layout(rect=(0, legend_in / height, 1, 1))
    return save_figure(fig, Path(path), caption=caption, dpi=dpi)


def _bounds(config: WorldConfig) -> tuple[Point, Point]:
    """Return the lower-left and upper-right corners of the building."""
    xs = [p[0] for room in config.rooms for p in room.polygon]
    ys = [p[1] for room in config.rooms for p in room.polygon]
    return (min(xs), min(ys)), (max(xs), max(ys))


def _figsize(config: WorldConfig) -> tuple[float, float]:
    """Return a figure size (inches) with the building's aspect ratio, 7 inches wide."""
    (x0, y0), (x1, y1) = _bounds(config)
    width = 7.0
    return (width, max(2.5, width * (y1 - y0 + 0.6) / (x1 - x0 + 0.6) + 0.6))


def _body_colours(config: WorldConfig) -> dict[str, str]:
    """Return the colour of each body by its name in this world (the people by their part)."""
    out = {ROBOT: BODY_COLOURS["robot"]}
    if config.tom is not None:
        out[config.tom.name] = BODY_COLOURS["tom"]
    if config.john is not None:
        out[config.john.name] = BODY_COLOURS["john"]
    return out


def _body_poses(
    config_or_world: WorldConfig | SimWorld,
) -> dict[str, tuple[float, float, float, float]]:
    """Return ``{body: (x, y, angle, radius)}``: now for a world, at the start for a file."""
    if isinstance(config_or_world, WorldConfig):
        c = config_or_world
        out = {ROBOT: (*c.place(c.robot.start), math.radians(c.robot.heading), c.robot.radius)}
        if c.tom is not None:
            out[c.tom.name] = (*c.place(c.tom.start), 0.0, c.tom.radius)
        if c.john is not None:
            out[c.john.name] = (*c.place(c.john.bed), 0.0, c.john.radius)
        return out
    c = config_or_world.config
    radii = {ROBOT: c.robot.radius}
    radii.update({p.name: p.radius for p in (c.tom, c.john) if p is not None})
    return {
        name: (x, y, angle, radii[name])
        for name, (x, y, angle, _room) in config_or_world.bodies().items()
    }


def _trajectory_lines(trajectories: Trajectories) -> dict[str, list[Point]]:
    """Return one line of points per body from any accepted trajectory form."""
    if isinstance(trajectories, str | Path):
        return trajectories_by_body(read_trajectory_csv(trajectories))
    return trajectories_by_body(trajectories)
